//! Perception on pushes in the simulator (rapier physics, the ray-cast Kinect with noise),
//! judged by the simulator's ground truth: a pushed single item matches its moved self; two
//! items that shift against each other match worse and give a ratio below 1; a split is a
//! topology change that ground truth confirms; a textureless item still gets evidence from
//! the shape-based module.

use pile::eval::{Direction, PushAction, UnitId as EvalUnitId};
use pile::framework::geometry::{bounds, crop, footprint, heights, other_footprints};
use pile::observation::Observation;
use pile::perception::{
    EvaluateParams, Evidence, LikelihoodModel, Module, SceneState, SegmentParams, Target, Topology,
    UnitId, View, evaluate, segment,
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
        let unit = self.units.unit(target).unwrap();
        let others = other_footprints(&self.units, target);
        let others: Vec<&Footprint> = others.iter().collect();
        let bounds = bounds(&self.robot.workspace());
        let action = PushAction {
            unit: EvalUnitId(target.0),
            max_length: 0.04,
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
        let (obs, units) = observe(&mut self.robot);
        let params = EvaluateParams {
            module,
            ..EvaluateParams::default()
        };
        let ev = evaluate(
            View {
                observation: &self.obs,
                scene: &self.units,
            },
            View {
                observation: &obs,
                scene: &units,
            },
            Target::Unit(target),
            &params,
        )
        .unwrap();
        let before = std::mem::replace(&mut self.units, units);
        self.obs = obs;
        Some((ev, before))
    }
}

fn observe(robot: &mut SimRobot) -> (Observation, SceneState) {
    let obs = robot.observe().unwrap();
    let w = robot.workspace();
    let params = SegmentParams {
        workspace: Some(crop(&w)),
        ..SegmentParams::default()
    };
    let units = segment(&obs, &params).unwrap();
    (obs, units)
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
            let (_, ratio) = model.assess(&ev).unwrap();
            assert!(ratio > 1.0, "{scene}: ratio {ratio} at {t} m");
            target = after;
            seen += 1;
        }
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
