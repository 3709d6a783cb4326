//! Perception on pushes in the simulator (rapier physics, the ray-cast Kinect with noise),
//! judged by the simulator's ground truth: a pushed single item matches its moved self; two
//! items that shift against each other match worse and give a ratio below 1; a split is a
//! topology change that ground truth confirms; a textureless item still gets evidence from
//! the shape-based module, alone or when the sparse module finds nothing; the same pushes
//! seen at 320 x 240 and at 640 x 480 give similar evidence.

use pile::eval::{Direction, PushAction, UnitId as EvalUnitId};
use pile::framework::geometry::{bounds, crop, footprint, heights, other_footprints};
use pile::observation::Intrinsics;
use pile::observation::Observation;
use pile::perception::{
    EvaluateParams, Evidence, LikelihoodModel, Module, SceneState, SegmentParams, ShapeFallback,
    Source, Target, Topology, UnitId, View, evaluate, segment,
};
use pile::planning::{Footprint, PushPlanner};
use pile::robot::sim::SimRobot;
use pile::robot::{GroundTruth, PushCommand, Robot};

struct Bench {
    robot: SimRobot,
    obs: Observation,
    units: SceneState,
}

impl Bench {
    fn new(scene: &str, seed: u64) -> Bench {
        let mut scene = pile::robot::sim::Scene::load(scene).unwrap();
        scene.seed = seed;
        let mut robot = SimRobot::new(scene).unwrap();
        let (obs, units) = observe(&mut robot);
        Bench { robot, obs, units }
    }

    fn largest(&self) -> Option<UnitId> {
        self.units
            .units
            .iter()
            .max_by_key(|u| u.point_count())
            .map(|u| u.id)
    }

    /// Items (ground truth) in a unit of the current observation.
    fn items_in(&self, unit: UnitId) -> std::collections::BTreeSet<u32> {
        let u = self.units.unit(unit).unwrap();
        self.robot.items_in_pixels(&u.cloud.pixels, 0.05)
    }

    /// Distances between every pair of items' centres, for judging relative motion.
    fn pair_distances(&self) -> Vec<f64> {
        let items = self.robot.items();
        let mut d = Vec::new();
        for (i, a) in items.iter().enumerate() {
            for b in &items[i + 1..] {
                let v: f64 = (0..3)
                    .map(|k| (a.position[k] - b.position[k]).powi(2))
                    .sum();
                d.push(v.sqrt());
            }
        }
        d
    }

    /// Pushes `target` as every strategy does (clearance rule, up to 4 cm) and evaluates it.
    fn push(&mut self, target: UnitId, module: Module) -> Option<(Evidence, SceneState)> {
        let params = EvaluateParams {
            module,
            ..EvaluateParams::default()
        };
        self.push_with(target, &params)
    }

    /// [`Bench::push`] with the given evaluation parameters.
    fn push_with(
        &mut self,
        target: UnitId,
        params: &EvaluateParams,
    ) -> Option<(Evidence, SceneState)> {
        let (mut ev, before) = self.push_each(target, std::slice::from_ref(params))?;
        Some((ev.remove(0), before))
    }

    /// One push evaluated with each of `params`.
    fn push_each(
        &mut self,
        target: UnitId,
        params: &[EvaluateParams],
    ) -> Option<(Vec<Evidence>, SceneState)> {
        self.push_only(target)?;
        let (obs, units) = observe(&mut self.robot);
        let ev = params
            .iter()
            .map(|p| {
                evaluate(
                    View {
                        observation: &self.obs,
                        scene: &self.units,
                    },
                    View {
                        observation: &obs,
                        scene: &units,
                    },
                    Target::Unit(target),
                    p,
                )
                .unwrap()
            })
            .collect();
        let before = std::mem::replace(&mut self.units, units);
        self.obs = obs;
        Some((ev, before))
    }

    /// Plans and makes the push, without observing.
    fn push_only(&mut self, target: UnitId) -> Option<()> {
        let unit = self.units.unit(target).unwrap();
        let others = other_footprints(&self.units, target);
        let others: Vec<&Footprint> = others.iter().collect();
        let bounds = bounds(&self.robot.workspace());
        let action = PushAction {
            unit: EvalUnitId(target.0),
            max_length: 0.04,
            min_length: pile::planning::MIN_PUSH,
            angle: 0.0,
            direction: Direction::Away,
            height: 0.02,
        };
        let plan = PushPlanner::default()
            .plan(
                &footprint(unit),
                heights(unit),
                &others,
                &bounds,
                &action,
                1,
            )
            .ok()?;
        self.robot
            .push(&PushCommand {
                start: plan.start,
                direction: plan.direction,
                length: plan.length,
                height: plan.height,
            })
            .ok()?;
        Some(())
    }
}

fn observe(robot: &mut SimRobot) -> (Observation, SceneState) {
    let obs = robot.observe().unwrap();
    segmented(robot, obs)
}

fn segmented(robot: &SimRobot, obs: Observation) -> (Observation, SceneState) {
    let w = robot.workspace();
    let params = SegmentParams {
        workspace: Some(crop(&w)),
        ..SegmentParams::default()
    };
    let units = segment(&obs, &params).unwrap();
    (obs, units)
}

/// The current world seen by the same camera at 320 x 240 (its own noise frame).
fn observe_half(robot: &mut SimRobot, frame: u64) -> (Observation, SceneState) {
    let saved = robot.world().camera;
    robot.world_mut().camera.intrinsics = Intrinsics::KINECT_V1.downscaled(2);
    let (obs, _) = pile::robot::sim::camera::render(robot.world(), 1_000_000 + frame);
    robot.world_mut().camera = saved;
    segmented(robot, obs)
}

#[test]
fn a_pushed_single_item_matches_its_moved_self_with_a_ratio_above_one() {
    let model = LikelihoodModel::shipped();
    let mut seen = 0;
    for (scene, seed) in [
        ("scenes/train_single_1.toml", 1),
        ("scenes/train_single_3.toml", 2),
    ] {
        let mut b = Bench::new(scene, seed);
        let mut target = b.largest().expect("the item is a unit");
        assert_eq!(b.items_in(target).len(), 1);
        let mut cumulative = 1.0;
        for _ in 0..3 {
            let Some((ev, _)) = b.push(target, Module::Sparse) else {
                break;
            };
            let Topology::Matched { after } = ev.topology else {
                panic!("{scene}: a single item pushed is {:?}", ev.topology);
            };
            let (best, t) = (ev.best().expect("evidence"), ev.translation().unwrap());
            assert!(
                best.match_fraction > 0.85,
                "{scene}: match {}",
                best.match_fraction
            );
            // A single push may be weak evidence against a single item (the refitted model
            // gives the 0.95-0.98 bin 0.43), but together the pushes are evidence for it.
            let (_, ratio) = model.assess(&ev).unwrap();
            assert!(ratio > 0.0, "{scene}: ratio {ratio} at {t} m");
            cumulative *= ratio;
            target = after;
            seen += 1;
        }
        assert!(cumulative > 1.0, "{scene}: cumulative ratio {cumulative}");
    }
    assert!(seen >= 4, "{seen} pushes with evidence");
}

#[test]
fn items_shifting_against_each_other_match_worse_and_a_split_is_confirmed_by_ground_truth() {
    let model = LikelihoodModel::shipped();
    let (mut shifted, mut splits) = (Vec::new(), 0);
    let piles = (1..=5).map(|s| ("scenes/train_multi_1.toml", s));
    // Not train_multi_3: its scissors are YCB, read from ../shared only when present.
    let piles = piles.chain((1..=5).map(|s| ("scenes/train_multi_2.toml", s)));
    for (scene, seed) in piles.chain((1..=5).map(|s| ("scenes/train_multi_4.toml", s))) {
        let mut b = Bench::new(scene, seed);
        let Some(mut target) = b.largest() else {
            continue;
        };
        if b.items_in(target).len() < 2 {
            continue;
        }
        for _ in 0..6 {
            let distances = b.pair_distances();
            let Some((ev, _before)) = b.push(target, Module::Sparse) else {
                break;
            };
            // How far the two items moved relative to each other (a rigid motion of the
            // pair keeps their distance).
            let relative = distances
                .iter()
                .zip(b.pair_distances())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            match &ev.topology {
                Topology::Matched { after } => {
                    if relative > 0.01
                        && let Some(best) = ev.best()
                    {
                        let ratio = model.assess(&ev).map_or(1.0, |(_, r)| r);
                        shifted.push((best.match_fraction, ratio, relative));
                    }
                    target = *after;
                }
                Topology::Unmoved { after } => target = *after,
                Topology::Split { after } => {
                    // Ground truth: the moved units hold different items.
                    let holding: Vec<_> = after
                        .iter()
                        .map(|&u| b.items_in(u))
                        .filter(|s| !s.is_empty())
                        .collect();
                    assert!(holding.len() >= 2, "{scene} {seed}: split into {holding:?}");
                    assert!(holding[0].is_disjoint(&holding[1]), "{holding:?}");
                    splits += 1;
                    break;
                }
                other => {
                    eprintln!("{scene} {seed}: {other:?}");
                    break;
                }
            }
        }
    }
    eprintln!("shifted pushes (match, ratio, relative shift m): {shifted:?}; splits {splits}");
    assert!(
        shifted.len() >= 2,
        "pushes that shifted the items: {shifted:?}"
    );
    assert!(splits >= 1, "no push split a pile");
    let mean = shifted.iter().map(|s| s.0).sum::<f64>() / shifted.len() as f64;
    assert!(
        mean < 0.85,
        "items shifting against each other still match {mean}"
    );
    // Their evidence speaks against a single item: the geometric mean ratio is below 1.
    let log_ratio = shifted.iter().map(|s| s.1.ln()).sum::<f64>() / shifted.len() as f64;
    assert!(log_ratio < 0.0, "mean ln ratio {log_ratio}");
}

#[test]
fn a_textureless_item_gets_evidence_from_the_shape_module() {
    let run = |scene, module| {
        let mut b = Bench::new(scene, 5);
        let target = b.largest().expect("the item is a unit");
        b.push(target, module).expect("a push").0
    };
    // The plain box has corners only where its silhouette meets the table, far fewer than a
    // textured item of its size.
    let plain = run("tests/scenes/green_box.toml", Module::Sparse);
    let textured = run("scenes/train_single_3.toml", Module::Sparse);
    eprintln!(
        "corners: plain {:?}, textured {:?}",
        plain.features, textured.features
    );
    assert!(
        plain.features.0 * 2 < textured.features.0,
        "corners: plain {:?}, textured {:?}",
        plain.features,
        textured.features
    );
    let shape = run("tests/scenes/green_box.toml", Module::Shape);
    assert!(
        matches!(shape.topology, Topology::Matched { .. }),
        "{:?}",
        shape.topology
    );
    let best = shape.best().expect("shape-based evidence");
    assert!(
        best.match_fraction > 0.8,
        "shape match {}",
        best.match_fraction
    );
    assert!(shape.translation().unwrap() > 0.005, "it moved");
}

#[test]
fn a_textureless_box_gets_shape_candidates_when_the_sparse_module_finds_none() {
    let params = [ShapeFallback::Never, ShapeFallback::WhenNone].map(|f| EvaluateParams {
        shape_fallback: f,
        ..EvaluateParams::default()
    });
    let mut b = Bench::new("tests/scenes/green_box.toml", 7001);
    let mut target = b.largest().expect("the item is a unit");
    let mut fell_back = 0;
    for _ in 0..6 {
        let (ev, _) = b.push_each(target, &params).expect("a push");
        let (paper, pile) = (&ev[0], &ev[1]);
        let Topology::Matched { after } = pile.topology else {
            panic!("{:?}", pile.topology);
        };
        target = after;
        assert!(pile.best().is_some(), "no evidence on the plain box");
        if paper.best().is_some() {
            // The sparse module found a motion: the same evidence.
            assert_eq!(paper.candidates, pile.candidates);
            continue;
        }
        fell_back += 1;
        eprintln!("sparse alone: features {:?}, no candidate", paper.features);
        assert_eq!(pile.candidates_from(Source::Sparse), 0);
        assert!(pile.candidates_from(Source::Shape) > 0);
        let best = pile.best().unwrap();
        assert_eq!(best.source, Source::Shape);
        assert!(best.match_fraction > 0.9, "{best:?}");
        assert!(pile.translation().unwrap() > 0.005, "it moved");
    }
    assert!(fell_back >= 1, "the sparse module always found a motion");
}

#[test]
fn the_same_pushes_give_similar_evidence_at_320_x_240_and_640_x_480() {
    let model = LikelihoodModel::shipped();
    let (mut full, mut half) = (Vec::new(), Vec::new());
    for (scene, seed) in [
        ("scenes/train_single_1.toml", 1),
        ("scenes/train_single_2.toml", 2),
        ("scenes/train_single_3.toml", 3),
    ] {
        let mut b = Bench::new(scene, seed);
        let mut target = b.largest().expect("the item is a unit");
        let mut before_half = observe_half(&mut b.robot, 0);
        for k in 1..=4 {
            let Some(target_half) = nearest(&before_half.1, b.units.unit(target).unwrap()) else {
                break;
            };
            let Some((ev, _)) = b.push(target, Module::Sparse) else {
                break;
            };
            let after_half = observe_half(&mut b.robot, k);
            let ev_half = evaluate(
                View {
                    observation: &before_half.0,
                    scene: &before_half.1,
                },
                View {
                    observation: &after_half.0,
                    scene: &after_half.1,
                },
                Target::Unit(target_half),
                &EvaluateParams::default(),
            )
            .unwrap();
            let Topology::Matched { after } = ev.topology else {
                break;
            };
            assert!(
                matches!(ev_half.topology, Topology::Matched { .. }),
                "{scene}: {:?} at 320 x 240",
                ev_half.topology
            );
            let (f, h) = (ev.best().unwrap(), ev_half.best().expect("evidence at 320"));
            assert_eq!(ev_half.resolution, Some([320, 240]));
            let t = (ev.translation().unwrap(), ev_half.translation().unwrap());
            assert!((t.0 - t.1).abs() < 0.01, "{scene}: motions {t:?}");
            full.push(f.match_fraction);
            half.push(h.match_fraction);
            let (_, r) = model.assess(&ev_half).unwrap();
            eprintln!(
                "{scene} push {k}: 640 {:.3}, 320 {:.3} (ratio {r:.2})",
                f.match_fraction, h.match_fraction
            );
            target = after;
            before_half = after_half;
        }
    }
    assert!(full.len() >= 8, "{} pushes", full.len());
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (m_full, m_half) = (median(&mut full), median(&mut half));
    eprintln!("median match: 640 x 480 {m_full:.3}, 320 x 240 {m_half:.3}");
    assert!(m_half > 0.97, "320 x 240: {half:?}");
    assert!((m_full - m_half).abs() < 0.02, "{full:?} vs {half:?}");
    // The shipped model, fitted at 640 x 480, favours single items at both.
    let model_ratio = |f: f64| model.ratio_of(0.03, f);
    assert!(model_ratio(m_half) > 1.0 && model_ratio(m_full) > 1.0);
}

/// The unit of `scene` nearest `unit`'s centroid (within 3 cm).
fn nearest(scene: &SceneState, unit: &pile::perception::SpatialUnit) -> Option<UnitId> {
    scene
        .units
        .iter()
        .map(|u| ((u.centroid - unit.centroid).norm(), u.id))
        .filter(|(d, _)| *d < 0.03)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, id)| id)
}

/// A ball and a box placed touching, one unit (ground truth: two items).
fn ball_beside_box(seed: u64) -> Bench {
    let scene = format!(
        "seed = {seed}\n[pile]\nradius = 0.0\ntumble = false\n\
         [[item]]\nshape = \"sphere\"\nradius = 0.025\ncolor = [200, 30, 160]\n\
         pattern = \"noise\"\npattern_color = [250, 230, 80]\npattern_scale = 0.006\n\
         [[item]]\nshape = \"box\"\nsize = [0.06, 0.06, 0.04]\ncolor = [30, 30, 200]\n\
         pattern = \"stripes\"\n"
    );
    let scene =
        pile::robot::sim::Scene::parse(&scene, std::path::Path::new("ball_box.toml")).unwrap();
    let mut robot = SimRobot::new(scene).unwrap();
    let w = robot.world_mut();
    w.place(pile::robot::sim::ItemId(0), 0.0, 0.0, 0.0);
    w.place(pile::robot::sim::ItemId(1), 0.056, 0.0, 0.0);
    assert!(w.settle(2.0));
    let (obs, units) = observe(&mut robot);
    Bench { robot, obs, units }
}

#[test]
fn a_rolling_ball_is_matched_by_its_shape_and_a_ball_beside_a_box_is_not() {
    let colour = EvaluateParams {
        round: pile::perception::sphere::RoundParams {
            enabled: false,
            ..Default::default()
        },
        ..EvaluateParams::default()
    };
    let params = [EvaluateParams::default(), colour];
    let mut b = Bench::new("tests/scenes/ball_alone.toml", 41);
    let (mut shape, mut with_colour) = (Vec::new(), Vec::new());
    let mut target = b.largest().expect("the ball is a unit");
    for _ in 0..4 {
        let Some((ev, _)) = b.push_each(target, &params) else {
            break;
        };
        let Some(after) = ev[0].topology.after_unit() else {
            break;
        };
        let radius = ev[0].round.expect("the ball is round before and after");
        assert!((radius - 0.03).abs() < 0.004, "radius {radius}");
        assert_eq!(ev[1].round, None, "the colour test asked for");
        shape.push(ev[0].best().map_or(0.0, |c| c.match_fraction));
        with_colour.push(ev[1].best().map_or(0.0, |c| c.match_fraction));
        target = after;
    }
    eprintln!("ball alone: shape only {shape:.3?}, with colour {with_colour:.3?}");
    assert!(shape.len() >= 3, "pushes with evidence: {shape:?}");
    // Every push of the ball matches by shape as well as a box that slides does (the 0.98
    // bin of the model), better than with the colour its rolling texture fails.
    assert!(shape.iter().all(|&f| f >= 0.98), "{shape:?}");
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(
        mean(&shape) > mean(&with_colour),
        "{shape:?} {with_colour:?}"
    );

    let mut pair = ball_beside_box(3);
    let target = pair.largest().expect("a unit");
    assert_eq!(pair.items_in(target).len(), 2, "ball and box are one unit");
    let (ev, _) = pair.push(target, Module::Sparse).expect("a push");
    assert_eq!(ev.round, None, "two items are not one ball");
}
