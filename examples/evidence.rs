//! Measures the evidence of pushes on the training piles (never the test piles
//! `scenes/fig8*`) at 640 x 480 and 320 x 240, labelled by ground truth, with the paper's
//! evaluation and with pile's (visibility-aware dense match, shape candidates when the
//! sparse module finds none).
//!
//! Each sequence pushes the largest unit of a freshly dropped training pile as `pile train`
//! does (the strategies' planner, up to 4 cm); after each push the same world is rendered
//! at both resolutions, so both see the same pushes. A push is single when ground truth
//! finds one item in the target unit before it.
//!
//! `cargo run --release --example evidence -- [SEEDS] [PUSHES] [SCENE...]`
//! (default 4 seeds of 8 pushes on `scenes/train_*.toml`) prints one line per evaluation
//! and the distributions of the best match fraction per label. With `EVIDENCE_ROTATE=1`
//! each push takes the next unit of the pile (largest first) instead of following one.

use std::collections::BTreeMap;
use std::time::Instant;

use pile::eval::{Direction, PushAction, UnitId as EvalUnitId};
use pile::framework::geometry::{bounds, crop, footprint, heights, other_footprints};
use pile::observation::{Intrinsics, Observation};
use pile::perception::{
    EvaluateParams, Evidence, SceneState, SegmentParams, ShapeFallback, Source, Target, Topology,
    UnitId, View, evaluate, segment,
};
use pile::planning::{Footprint, PushPlanner};
use pile::robot::sim::{Scene, SimRobot, camera};
use pile::robot::{GroundTruth, PushCommand, Robot};

fn configs() -> Vec<(&'static str, EvaluateParams)> {
    let mut paper = EvaluateParams::default();
    paper.dense.visibility.enabled = false;
    paper.dense.min_radius_px = 0.0;
    paper.dense.shading = None;
    paper.features.reference_width = 0;
    paper.shape_fallback = ShapeFallback::Never;
    let visible = EvaluateParams {
        shape_fallback: ShapeFallback::Never,
        ..EvaluateParams::default()
    };
    let below = |f: f64| EvaluateParams {
        shape_fallback: ShapeFallback::Below(f),
        ..EvaluateParams::default()
    };
    let mut rgb = EvaluateParams::default();
    rgb.dense.shading = None;
    let mut rgb_below = below(0.95);
    rgb_below.dense.shading = None;
    // The match without its colour test.
    let mut geom = EvaluateParams::default();
    geom.dense = geom.dense.without_colour();
    vec![
        ("geom", geom),
        ("paper", paper),
        ("rgb", rgb),
        ("rgb-below0.95", rgb_below),
        ("no-fallback", visible),
        ("pile", EvaluateParams::default()),
        ("below0.9", below(0.9)),
        ("below0.95", below(0.95)),
    ]
}

/// One frame at 640 x 480 and its downscaled twin of the same world state.
fn observe(robot: &mut SimRobot, crop_box: [f32; 4], frame: u64) -> [(Observation, SceneState); 2] {
    let params = SegmentParams {
        workspace: Some(crop_box),
        ..SegmentParams::default()
    };
    let full = robot.observe().expect("observe");
    let saved = robot.world().camera;
    robot.world_mut().camera.intrinsics = Intrinsics::KINECT_V1.downscaled(2);
    let (half, _) = camera::render(robot.world(), 1_000_000 + frame);
    robot.world_mut().camera = saved;
    [full, half].map(|o| {
        let s = segment(&o, &params).expect("segment");
        (o, s)
    })
}

fn nearest(scene: &SceneState, to: &SceneState, id: UnitId) -> Option<UnitId> {
    let c = to.unit(id)?.centroid;
    scene
        .units
        .iter()
        .min_by(|a, b| {
            let d = |u: &pile::perception::SpatialUnit| (u.centroid - c).norm();
            d(a).total_cmp(&d(b))
        })
        .filter(|u| (u.centroid - c).norm() < 0.03)
        .map(|u| u.id)
}

#[derive(Default)]
struct Tally {
    fractions: Vec<f64>,
    no_evidence: usize,
    unmoved: usize,
    reset: usize,
    shape_best: usize,
    millis: f64,
    evaluated: usize,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds: u64 = args.first().map_or(Ok(4), |s| s.parse())?;
    let pushes: u32 = args.get(1).map_or(Ok(8), |s| s.parse())?;
    let mut scenes: Vec<String> = args.iter().skip(2).cloned().collect();
    if scenes.is_empty() {
        for kind in ["single", "multi"] {
            for k in 1..=4 {
                scenes.push(format!("scenes/train_{kind}_{k}.toml"));
            }
        }
    }
    assert!(
        scenes.iter().all(|s| !s.contains("fig8")),
        "the test piles are not for tuning"
    );
    let only = std::env::var("EVIDENCE_CONFIGS").ok();
    let configs: Vec<_> = configs()
        .into_iter()
        .filter(|(n, _)| only.as_ref().is_none_or(|o| o.split(',').any(|x| x == *n)))
        .collect();
    let rotate = std::env::var_os("EVIDENCE_ROTATE").is_some();
    let mut tally: BTreeMap<(String, &str, &str), Tally> = BTreeMap::new();
    println!(
        "scene\tseed\tpush\tres\tconfig\titems\ttopology\tsource\tmatch\tplain\tvisible\tpoints\tms"
    );
    for path in &scenes {
        for seed in 1..=seeds {
            let mut scene = Scene::load(path)?;
            scene.seed = 7000 + seed;
            let mut robot = SimRobot::new(scene)?;
            let w = robot.workspace();
            let mut frame = 0;
            let mut views = observe(&mut robot, crop(&w), frame);
            let Some(mut target) = views[0]
                .1
                .units
                .iter()
                .max_by_key(|u| u.point_count())
                .map(|u| u.id)
            else {
                continue;
            };
            for k in 0..pushes {
                let (_, units) = &views[0];
                if rotate {
                    // Every unit in turn, largest first: singles inside heaps get pushed too.
                    let mut ids: Vec<_> = units.units.iter().collect();
                    ids.sort_by_key(|u| std::cmp::Reverse(u.point_count()));
                    target = ids[k as usize % ids.len()].id;
                }
                let unit = units.unit(target).expect("target");
                let items = robot.items_in_pixels(&unit.cloud.pixels, 0.05).len();
                let others = other_footprints(units, target);
                let others: Vec<&Footprint> = others.iter().collect();
                let action = PushAction {
                    unit: EvalUnitId(target.0),
                    max_length: 0.04,
                    direction: Direction::Away,
                    height: 0.02,
                    min_length: pile::planning::MIN_PUSH,
                    angle: 0.0,
                };
                let Ok(plan) = PushPlanner::default().plan(
                    &footprint(unit),
                    heights(unit),
                    &others,
                    &bounds(&w),
                    &action,
                    seed * 100 + u64::from(k),
                ) else {
                    break;
                };
                if robot
                    .push(&PushCommand {
                        start: plan.start,
                        direction: plan.direction,
                        length: plan.length,
                        height: plan.height,
                    })
                    .is_err()
                {
                    break;
                }
                frame += 1;
                let after = observe(&mut robot, crop(&w), frame);
                let label = if items == 1 { "single" } else { "multi" };
                let mut next = None;
                for (r, res) in ["640", "320"].into_iter().enumerate() {
                    let (bo, bs) = &views[r];
                    let (ao, as_) = &after[r];
                    let t = if r == 0 {
                        Some(target)
                    } else {
                        nearest(bs, &views[0].1, target)
                    };
                    let Some(t) = t else { continue };
                    for (name, params) in &configs {
                        let start = Instant::now();
                        let ev: Evidence = evaluate(
                            View {
                                observation: bo,
                                scene: bs,
                            },
                            View {
                                observation: ao,
                                scene: as_,
                            },
                            Target::Unit(t),
                            params,
                        )?;
                        let ms = start.elapsed().as_secs_f64() * 1e3;
                        let e = tally.entry((res.to_string(), name, label)).or_default();
                        e.millis += ms;
                        e.evaluated += 1;
                        match (&ev.topology, ev.best()) {
                            (Topology::Unmoved { .. }, _) => e.unmoved += 1,
                            (t, _) if t.is_reset() => e.reset += 1,
                            (_, None) => e.no_evidence += 1,
                            (_, Some(b)) => {
                                e.fractions.push(b.match_fraction);
                                e.shape_best += usize::from(b.source == Source::Shape);
                            }
                        }
                        let b = ev.best();
                        println!(
                            "{path}\t{seed}\t{k}\t{res}\t{name}\t{items}\t{}\t{}\t{:.4}\t{:.4}\t{}\t{}\t{ms:.2}",
                            ev.topology.name(),
                            b.map_or("-", |b| match b.source {
                                Source::Sparse => "sparse",
                                Source::Shape => "shape",
                                Source::Refined => "refined",
                            }),
                            b.map_or(f64::NAN, |b| b.match_fraction),
                            b.map_or(f64::NAN, |b| b.plain_fraction),
                            b.map_or(0, |b| b.visible),
                            ev.dense_points,
                        );
                        if r == 0 && *name == "paper" {
                            next = Some(ev.topology.clone());
                        }
                    }
                }
                views = after;
                match next {
                    Some(Topology::Matched { after }) | Some(Topology::Unmoved { after }) => {
                        target = after
                    }
                    _ if rotate && !views[0].1.units.is_empty() => {}
                    _ => break,
                }
            }
        }
    }
    println!();
    println!(
        "res\tconfig\tlabel\tevidence\tnone\tunmoved\treset\tp10\tp25\tmedian\tp75\t>=0.98\t<0.95\tshape_best\tms/eval"
    );
    for ((res, name, label), t) in &mut tally {
        let f = &mut t.fractions;
        f.sort_by(f64::total_cmp);
        let q = |p: f64| {
            if f.is_empty() {
                f64::NAN
            } else {
                f[((f.len() - 1) as f64 * p).round() as usize]
            }
        };
        let share = |pred: &dyn Fn(f64) -> bool| {
            f.iter().filter(|&&x| pred(x)).count() as f64 / f.len().max(1) as f64
        };
        println!(
            "{res}\t{name}\t{label}\t{}\t{}\t{}\t{}\t{:.3}\t{:.3}\t{:.3}\t{:.3}\t{:.2}\t{:.2}\t{}\t{:.2}",
            f.len(),
            t.no_evidence,
            t.unmoved,
            t.reset,
            q(0.1),
            q(0.25),
            q(0.5),
            q(0.75),
            share(&|x| x >= 0.98),
            share(&|x| x < 0.95),
            t.shape_best,
            t.millis / t.evaluated.max(1) as f64
        );
    }
    Ok(())
}
