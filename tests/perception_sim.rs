//! Perception on rendered pushes with exactly known geometry (tests/common's ray-cast boxes
//! with Kinect-like depth noise): a single item moves rigidly, two items shift against each
//! other, a pile splits, a textureless item needs the shape-based module. The same claims on
//! pushes in the physics simulator, judged by its ground truth, are in
//! `tests/perception_simulator.rs`.

mod common;

use common::{Item, render, with_noise};
use pile::observation::Observation;
use pile::perception::{
    Candidate, EvaluateParams, Evidence, LikelihoodModel, Module, SceneState, SegmentParams,
    ShapeFallback, Target, Topology, UnitId, View, evaluate, segment,
};

fn scene(obs: &Observation) -> SceneState {
    segment(obs, &SegmentParams::default()).unwrap()
}

/// The unit whose centroid is nearest (x, y) on the table.
fn unit_at(s: &SceneState, x: f64, y: f64) -> UnitId {
    s.units
        .iter()
        .min_by(|a, b| {
            let d = |u: &pile::perception::SpatialUnit| (u.centroid.x - x).hypot(u.centroid.y - y);
            d(a).total_cmp(&d(b))
        })
        .unwrap()
        .id
}

fn push(before: &[Item], after: &[Item], at: (f64, f64), module: Module) -> Evidence {
    let params = EvaluateParams {
        module,
        ..EvaluateParams::default()
    };
    push_with(before, after, at, &params)
}

fn push_with(before: &[Item], after: &[Item], at: (f64, f64), params: &EvaluateParams) -> Evidence {
    let (ob, oa) = (with_noise(render(before), 1), with_noise(render(after), 2));
    let (sb, sa) = (scene(&ob), scene(&oa));
    let ev = evaluate(
        View {
            observation: &ob,
            scene: &sb,
        },
        View {
            observation: &oa,
            scene: &sa,
        },
        Target::Unit(unit_at(&sb, at.0, at.1)),
        params,
    )
    .unwrap();
    eprintln!(
        "{}: best {:?} shift {:?}",
        ev.topology.name(),
        ev.best().map(|b| b.match_fraction),
        ev.translation()
    );
    ev
}

/// A textureless 10 x 6 x 6 cm box at (0, 0.2).
fn plain_box() -> Item {
    Item {
        texture: None,
        ..Item::textured(0.0, 0.2, [0.1, 0.06, 0.06], 0)
    }
}

fn other() -> Item {
    Item::textured(0.2, 0.35, [0.07, 0.07, 0.05], 9)
}

#[test]
fn rendered_scene_segments_into_its_items() {
    let s = scene(&render(&[
        Item::textured(0.0, 0.2, [0.1, 0.06, 0.06], 1),
        other(),
    ]));
    assert_eq!(
        s.units.len(),
        2,
        "{:?}",
        s.units.iter().map(|u| u.point_count()).collect::<Vec<_>>()
    );
    let u = &s.units[unit_at(&s, 0.0, 0.2).0 as usize];
    assert!((u.height - 0.06).abs() < 0.006, "height {}", u.height);
    // Partial view (no back faces), but the footprint is close to 10 x 6 cm.
    assert!(
        u.footprint_area > 0.004 && u.footprint_area < 0.0075,
        "area {}",
        u.footprint_area
    );
}

#[test]
fn pushed_single_item_matches_well_with_a_ratio_above_one() {
    let a = Item::textured(0.0, 0.2, [0.1, 0.06, 0.06], 1);
    let ev = push(
        &[a, other()],
        &[a.pushed(0.025, 0.01, 0.08), other()],
        (0.0, 0.2),
        Module::Sparse,
    );
    assert!(
        matches!(ev.topology, Topology::Matched { .. }),
        "{:?}",
        ev.topology
    );
    let best = ev.best().expect("evidence");
    assert!(best.match_fraction > 0.75, "match {}", best.match_fraction);
    let t = ev.translation().unwrap();
    assert!((t - 0.0269).abs() < 0.006, "translation {t}");
    let (_, ratio) = LikelihoodModel::shipped().assess(&ev).unwrap();
    assert!(ratio > 1.0, "ratio {ratio}");
}

#[test]
fn two_items_shifting_against_each_other_match_worse_with_a_ratio_below_one() {
    let a = Item::textured(-0.045, 0.2, [0.08, 0.07, 0.06], 1);
    let b = Item::textured(0.04, 0.2, [0.08, 0.07, 0.05], 2); // 5 mm gap: one unit
    let before = [a, b, other()];
    let after = [
        a.pushed(0.03, 0.0, 0.0),
        b.pushed(0.012, 0.012, -0.2),
        other(),
    ];
    let sb = scene(&render(&before));
    assert_eq!(sb.units.len(), 2, "the pair is one unit");
    let ev = push(&before, &after, (0.0, 0.2), Module::Sparse);
    assert!(
        matches!(ev.topology, Topology::Matched { .. }),
        "{:?}",
        ev.topology
    );
    let f = ev.best().expect("evidence").match_fraction;
    assert!(f < 0.7, "match {f}");
    let (_, ratio) = LikelihoodModel::shipped().assess(&ev).unwrap();
    assert!(ratio < 1.0, "ratio {ratio} at match {f}");
}

#[test]
fn a_split_is_a_topology_change() {
    let a = Item::textured(-0.045, 0.2, [0.08, 0.07, 0.06], 1);
    let b = Item::textured(0.04, 0.2, [0.08, 0.07, 0.05], 2);
    let ev = push(
        &[a, b, other()],
        &[a, b.pushed(0.05, -0.01, 0.1), other()],
        (0.0, 0.2),
        Module::Sparse,
    );
    assert!(
        matches!(ev.topology, Topology::Split { .. }),
        "{:?}",
        ev.topology
    );
    assert!(ev.topology.is_reset() && ev.best().is_none());
    assert_eq!(LikelihoodModel::shipped().assess(&ev), None);
}

#[test]
fn a_textureless_item_gets_evidence_from_the_shape_module() {
    let plain = plain_box();
    let before = [plain, other()];
    let after = [plain.pushed(0.02, 0.015, 0.05), other()];
    let shape = push(&before, &after, (0.0, 0.2), Module::Shape);
    assert!(
        matches!(shape.topology, Topology::Matched { .. }),
        "{:?}",
        shape.topology
    );
    let best = shape.best().expect("shape evidence");
    assert!(
        best.match_fraction > 0.6,
        "shape match {}",
        best.match_fraction
    );
    let t = shape.translation().unwrap();
    assert!((t - 0.025).abs() < 0.01, "translation {t}");
    // The sparse module alone (the paper's) finds next to nothing on a uniform item.
    let alone = EvaluateParams {
        shape_fallback: ShapeFallback::Never,
        ..EvaluateParams::default()
    };
    let sparse = push_with(&before, &after, (0.0, 0.2), &alone);
    let sparse_f = sparse.best().map_or(0.0, |b| b.match_fraction);
    assert!(
        best.match_fraction > sparse_f,
        "shape {} sparse {sparse_f}",
        best.match_fraction
    );
    // By default the sparse module then takes the shape-based candidates too.
    let both = push(&before, &after, (0.0, 0.2), Module::Sparse);
    let f = both.best().expect("evidence").match_fraction;
    assert!(
        f >= best.match_fraction.min(0.9),
        "{f} vs shape {}",
        best.match_fraction
    );
}

#[test]
fn evaluation_is_deterministic() {
    let a = Item::textured(0.0, 0.2, [0.1, 0.06, 0.06], 1);
    let run = || {
        push(
            &[a, other()],
            &[a.pushed(0.02, 0.0, 0.05), other()],
            (0.0, 0.2),
            Module::Sparse,
        )
    };
    assert_eq!(run(), run());
}

#[test]
fn an_untouched_target_is_unmoved_and_a_removed_one_vanished() {
    let a = Item::textured(0.0, 0.2, [0.1, 0.06, 0.06], 1);
    let still = push(&[a, other()], &[a, other()], (0.0, 0.2), Module::Sparse);
    assert!(
        matches!(still.topology, Topology::Unmoved { .. }),
        "{:?}",
        still.topology
    );
    assert!(
        still.translation().unwrap() < 0.003,
        "{:?}",
        still.translation()
    );
    let gone = push(&[a, other()], &[other()], (0.0, 0.2), Module::Sparse);
    assert_eq!(gone.topology, Topology::Vanished);
    assert!(gone.best().is_none());
}

#[test]
fn pushing_a_unit_into_its_neighbour_is_a_merge() {
    let a = Item::textured(-0.12, 0.25, [0.08, 0.06, 0.05], 1);
    let b = Item::textured(0.0, 0.2, [0.1, 0.07, 0.06], 2);
    let ev = push(
        &[a, b],
        &[a.pushed(0.02, 0.01, 0.1), b],
        (-0.12, 0.25),
        Module::Sparse,
    );
    assert!(
        matches!(ev.topology, Topology::Merged { .. }),
        "{:?}",
        ev.topology
    );
    assert!(ev.topology.is_reset());
}

#[test]
fn a_fitted_table_plane_agrees_with_the_known_one() {
    use pile::perception::PlaneSource;
    let obs = with_noise(
        render(&[Item::textured(0.0, 0.2, [0.1, 0.06, 0.06], 1), other()]),
        3,
    );
    let known = scene(&obs);
    let fit = segment(
        &obs,
        &SegmentParams {
            plane_source: PlaneSource::Fit,
            ..SegmentParams::default()
        },
    )
    .unwrap();
    assert!(
        known.plane.normal.dot(&fit.plane.normal) > 0.9995,
        "{:?} {:?}",
        known.plane,
        fit.plane
    );
    assert!((known.plane.d - fit.plane.d).abs() < 0.003);
    assert_eq!(known.units.len(), fit.units.len());
    let e = segment(
        &pile::observation::Observation {
            camera_pose: None,
            ..obs
        },
        &SegmentParams {
            plane_source: PlaneSource::Known,
            ..SegmentParams::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("camera pose"), "{e}");
}

#[test]
fn compare_a_pushed_unit_through_toml_frames() {
    use pile::perception::cli::{compare, parse_target};
    use pile::perception::io::save_toml_frame;
    let dir = std::env::temp_dir().join(format!("pile-sim-frames-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = Item::textured(0.0, 0.2, [0.1, 0.06, 0.06], 1);
    let before = with_noise(render(&[a, other()]), 1);
    let b = save_toml_frame(&before, &dir, "before").unwrap();
    let after = with_noise(render(&[a.pushed(0.025, 0.01, 0.08), other()]), 2);
    let f = save_toml_frame(&after, &dir, "after").unwrap();
    // The frame round-trips: millimetre depth, same pose.
    let back = pile::perception::load_observation(&b).unwrap();
    let pose = back.camera_pose.unwrap();
    assert!(
        (pose.translation.vector - before.camera_pose.unwrap().translation.vector).norm() < 1e-9
    );
    assert!(
        pose.rotation
            .angle_to(&before.camera_pose.unwrap().rotation)
            < 1e-9
    );
    let id = unit_at(&scene(&back), 0.0, 0.2);
    let target = parse_target(&id.0.to_string()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&compare(&b, &f, target, true).unwrap()).unwrap();
    assert_eq!(json["topology"], "matched", "{json}");
    assert!(
        json["best"]["match_fraction"].as_f64().unwrap() > 0.75,
        "{json}"
    );
    let shift = json["best"]["centroid_shift"].as_f64().unwrap();
    assert!((shift - 0.027).abs() < 0.006, "{json}");
    assert!(json["likelihood_ratio"].as_f64().unwrap() > 1.0, "{json}");
    assert_eq!(json["motion_class"], "large");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Stopping the losing candidates' dense matches early (the loop's setting) changes no
/// evidence: the same best candidate with the same fraction and as many candidates, on the
/// shape module's hundred candidates (many of them stopped) and on the sparse module's few.
#[test]
fn stopping_losing_matches_early_keeps_the_evidence() {
    let plain = plain_box();
    let textured = Item::textured(0.0, 0.2, [0.1, 0.06, 0.06], 1);
    for (item, module) in [(plain, Module::Shape), (textured, Module::Sparse)] {
        let before = [item, other()];
        let after = [item.pushed(0.02, 0.015, 0.05), other()];
        let full = EvaluateParams {
            module,
            ..EvaluateParams::default()
        };
        let quick = EvaluateParams {
            stop_losers: true,
            ..full.clone()
        };
        let f = push_with(&before, &after, (0.0, 0.2), &full);
        let q = push_with(&before, &after, (0.0, 0.2), &quick);
        let best = |e: &Evidence| e.best().map(|b| (b.transform, b.match_fraction, b.source));
        assert!(best(&f).is_some());
        assert_eq!(best(&f), best(&q), "{module:?}");
        assert_eq!(f.topology, q.topology);
        assert_eq!(f.candidates.len(), q.candidates.len());
        assert!(f.candidates.iter().all(|c| !c.stopped));
        if module == Module::Shape {
            let stopped = q.candidates.iter().filter(|c| c.stopped).count();
            assert!(stopped > q.candidates.len() / 2, "{stopped} stopped");
        }
    }
}

/// No candidate motion that turns the unit by more than `max_turn` (90 degrees by default)
/// is evaluated: a push of a few centimetres turns no box over or around, yet the shape
/// module's principal-axes alignments of a plain box include such turns, which its symmetry
/// lets match. The true motion, a small turn, stays the best.
#[test]
fn candidates_that_turn_the_unit_over_are_not_evaluated() {
    let plain = plain_box();
    let before = [plain, other()];
    let after = [plain.pushed(0.02, 0.015, 0.05), other()];
    let every = EvaluateParams {
        module: Module::Shape,
        max_turn_deg: 180.0,
        ..EvaluateParams::default()
    };
    let limited = EvaluateParams {
        max_turn_deg: 90.0,
        ..every.clone()
    };
    let turn = |c: &Candidate| c.transform.rotation.angle().to_degrees();
    let e = push_with(&before, &after, (0.0, 0.2), &every);
    let l = push_with(&before, &after, (0.0, 0.2), &limited);
    let over = e.candidates.iter().filter(|c| turn(c) > 90.0).count();
    assert!(over > 0, "the alignments include half-turns");
    assert!(l.candidates.len() < e.candidates.len());
    assert!(l.candidates.iter().all(|c| turn(c) <= 90.0));
    let best = l.best().expect("the true motion");
    assert!(turn(best) < 10.0, "{best:?}");
    assert!(best.match_fraction > 0.9, "{best:?}");
}
