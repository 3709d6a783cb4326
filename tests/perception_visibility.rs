//! Evidence where it is hard (issue 12, item 2): the visibility-aware dense match on a
//! rendered pair where a neighbour hides part of a pushed single item (high for the true
//! motion, while the paper's fraction is low), and on two items shifting against each other
//! (still low); a transform cannot win by hiding the target. Rendered with tests/common's
//! exact ray-cast boxes and Kinect-like noise.

mod common;

use common::{Item, render, with_noise};
use nalgebra::{Isometry3, Vector3};
use pile::observation::Observation;
use pile::perception::dense::{
    AfterView, DenseMatch, DenseParams, PreparedAfter, dense_match, subsample,
};
use pile::perception::visibility::{VisibilityParams, camera_normals};
use pile::perception::{
    EvaluateParams, Evidence, SceneState, SegmentParams, Target, Topology, UnitId, View, evaluate,
    segment,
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

struct Pair {
    before: (Observation, SceneState),
    after: (Observation, SceneState),
    target: UnitId,
}

impl Pair {
    fn new(before: &[Item], after: &[Item], at: (f64, f64)) -> Pair {
        let (ob, oa) = (with_noise(render(before), 1), with_noise(render(after), 2));
        let (sb, sa) = (scene(&ob), scene(&oa));
        let target = unit_at(&sb, at.0, at.1);
        Pair {
            before: (ob, sb),
            after: (oa, sa),
            target,
        }
    }

    fn evaluate(&self, params: &EvaluateParams) -> Evidence {
        evaluate(
            View {
                observation: &self.before.0,
                scene: &self.before.1,
            },
            View {
                observation: &self.after.0,
                scene: &self.after.1,
            },
            Target::Unit(self.target),
            params,
        )
        .unwrap()
    }
}

/// A tall box 14 cm high near the camera; the camera looks over it at the table behind.
fn neighbour() -> Item {
    Item::textured(0.0, 0.14, [0.05, 0.05, 0.14], 7)
}

/// A flat textured box beside the neighbour's shadow, pushed 3 cm along x into it.
fn pushed_behind_the_neighbour() -> Pair {
    let a = Item::textured(-0.065, 0.25, [0.08, 0.08, 0.04], 3);
    Pair::new(
        &[a, neighbour()],
        &[a.pushed(0.03, 0.0, 0.0), neighbour()],
        (-0.065, 0.25),
    )
}

/// The dense match of the target's before-points under `motion` (table frame), against the
/// after unit nearest `after_at`, as `evaluate` sets it up: the after unit is the mask, every
/// other unit can occlude, normals from the before depth image.
fn dense(
    pair: &Pair,
    motion: &Isometry3<f64>,
    after_at: (f64, f64),
    params: &DenseParams,
) -> DenseMatch {
    let ((ob, sb), (oa, sa)) = (&pair.before, &pair.after);
    let cloud = subsample(&sb.unit(pair.target).unwrap().cloud, params.max_points);
    let a = unit_at(sa, after_at.0, after_at.1);
    let mut mask = vec![false; oa.depth.len()];
    for &px in &sa.unit(a).unwrap().cloud.pixels {
        mask[px as usize] = true;
    }
    let occluders: Vec<bool> = sa
        .labels
        .iter()
        .map(|&l| l != u32::MAX && l != a.0)
        .collect();
    let r = sb.table_from_camera.rotation.cast::<f32>();
    let normals: Vec<_> = camera_normals(ob, &cloud.pixels, &params.visibility)
        .into_iter()
        .map(|n| r * n)
        .collect();
    let view = AfterView {
        observation: oa,
        eval_from_camera: sa.table_from_camera,
        mask: Some(&mask),
        occluders: Some(&occluders),
    };
    dense_match(
        &cloud,
        Some(&normals),
        motion,
        &PreparedAfter::new(view),
        params,
    )
}

fn shift(dx: f64) -> Isometry3<f64> {
    Isometry3::new(Vector3::new(dx, 0.0, 0.0), Vector3::zeros())
}

#[test]
fn a_single_item_pushed_behind_a_neighbour_matches_over_what_stays_visible() {
    let pair = pushed_behind_the_neighbour();
    assert_eq!(pair.before.1.units.len(), 2, "the item and its neighbour");
    assert_eq!(pair.after.1.units.len(), 2, "the item and its neighbour");
    let m = dense(&pair, &shift(0.03), (-0.05, 0.25), &DenseParams::default());
    eprintln!("true motion: {m:?}");
    assert!(
        m.plain_fraction < 0.8,
        "the neighbour hides part of the item: plain {}",
        m.plain_fraction
    );
    assert!(m.fraction > 0.9, "visibility-aware {}", m.fraction);
    assert!(m.visible < m.points * 8 / 10, "{m:?}");
    // The same pair without the visibility test: the paper's fraction.
    let mut plain = DenseParams::default();
    plain.visibility.enabled = false;
    let p = dense(&pair, &shift(0.03), (-0.05, 0.25), &plain);
    assert_eq!((p.fraction, p.visible), (m.plain_fraction, p.points));
    // A wrong motion (the push was 3 cm, not 1) does not profit from the neighbour.
    let wrong = dense(&pair, &shift(0.01), (-0.05, 0.25), &DenseParams::default());
    eprintln!("wrong motion: {wrong:?}");
    assert!(wrong.fraction < 0.5, "{wrong:?}");
}

#[test]
fn two_items_pushed_behind_a_neighbour_stay_low_under_either_motion() {
    // Two touching boxes, one unit; the push moves both 3 cm into the neighbour's shadow and
    // slides the far one 1.5 cm sideways along the other.
    let (a, b) = (
        Item::textured(-0.125, 0.25, [0.06, 0.08, 0.04], 3),
        Item::textured(-0.065, 0.25, [0.06, 0.08, 0.04], 4),
    );
    let pair = Pair::new(
        &[a, b, neighbour()],
        &[
            a.pushed(0.03, 0.015, 0.0),
            b.pushed(0.03, 0.0, 0.0),
            neighbour(),
        ],
        (-0.095, 0.25),
    );
    assert_eq!(pair.before.1.units.len(), 2, "the pair is one unit");
    assert_eq!(pair.after.1.units.len(), 2, "the pair is still one unit");
    // Either item's motion explains only that item.
    for motion in [
        shift(0.03),
        Isometry3::new(Vector3::new(0.03, 0.015, 0.0), Vector3::zeros()),
    ] {
        let m = dense(&pair, &motion, (-0.07, 0.25), &DenseParams::default());
        eprintln!("two items under {:?}: {m:?}", motion.translation.vector);
        assert!(m.fraction < 0.8, "two items still match {m:?}");
    }
    let ev = pair.evaluate(&EvaluateParams::default());
    if let Some(best) = ev.best() {
        eprintln!("two items, evaluated: {best:?}");
        assert!(best.match_fraction < 0.8, "{best:?}");
    }
}

#[test]
fn two_items_shifting_against_each_other_in_the_open_stay_low() {
    let (a, b) = (
        Item::textured(-0.03, 0.3, [0.06, 0.08, 0.05], 3),
        Item::textured(0.03, 0.3, [0.06, 0.08, 0.05], 4),
    );
    let pair = Pair::new(
        &[a, b],
        &[a.pushed(0.0, 0.03, 0.0), b.pushed(0.0, 0.015, 0.15)],
        (0.0, 0.3),
    );
    let ev = pair.evaluate(&EvaluateParams::default());
    assert!(
        matches!(ev.topology, Topology::Matched { .. }),
        "{:?}",
        ev.topology
    );
    let best = ev.best().expect("evidence");
    eprintln!(
        "open pair: visibility-aware {:.3} (visible {} of {}), plain {:.3}",
        best.match_fraction, best.visible, ev.dense_points, best.plain_fraction
    );
    assert!(best.match_fraction < 0.8, "{}", best.match_fraction);
    // Nothing hides the pair: visibility changes the fraction little.
    assert!(
        best.match_fraction - best.plain_fraction < 0.1,
        "{} vs {}",
        best.match_fraction,
        best.plain_fraction
    );
}

#[test]
fn a_transform_cannot_win_by_hiding_the_target() {
    let pair = pushed_behind_the_neighbour();
    let (_, sb) = &pair.before;
    let (oa, sa) = &pair.after;
    let p = DenseParams::default();
    let cloud = subsample(&sb.unit(pair.target).unwrap().cloud, p.max_points);
    let view = AfterView {
        observation: oa,
        eval_from_camera: sa.table_from_camera,
        mask: None,
        occluders: None,
    };
    // Out of the image: nothing is visible and nothing matches.
    let away = Isometry3::new(Vector3::new(5.0, 0.0, 0.0), Vector3::zeros());
    let m = dense_match(&cloud, None, &away, &PreparedAfter::new(view), &p);
    assert_eq!((m.matched, m.visible, m.fraction), (0, 0, 0.0));
    // With the floor off, the same cloud is still not "all matched": no points, no claim.
    let loose = DenseParams {
        visibility: VisibilityParams {
            min_visible: 0.0,
            ..VisibilityParams::default()
        },
        ..DenseParams::default()
    };
    assert_eq!(
        dense_match(&cloud, None, &away, &PreparedAfter::new(view), &loose).fraction,
        0.0
    );
    // Half-hidden: the denominator never drops below half the points.
    let true_motion = shift(0.03);
    let tight = DenseParams {
        visibility: VisibilityParams {
            min_visible: 0.9,
            ..VisibilityParams::default()
        },
        ..DenseParams::default()
    };
    let m = dense_match(
        &cloud,
        None,
        &true_motion,
        &PreparedAfter::new(view),
        &tight,
    );
    assert!(m.visible < m.points * 9 / 10, "{m:?}");
    assert!(
        (m.fraction - m.matched as f64 / (0.9 * m.points as f64).ceil()).abs() < 1e-12,
        "{m:?}"
    );
}
