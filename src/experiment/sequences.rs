//! Recording push sequences for training (paper Sec. V-D) through the loop's own stages
//! (`framework::cycle`: observe, plan_push, push, evaluate_push), every push labelled by
//! ground truth.
//!
//! Two ways of choosing what to push:
//! - [`Pick::Largest`]: the paper's procedure on the small training piles: one sequence on
//!   the pile's largest spatial unit.
//! - [`Pick::Smallest`]: the population the loop meets: inside a dropped heap, the smallest
//!   unit by footprint area (the adaptive strategy's choice), then the next smallest when the
//!   target splits, merges or vanishes, or after `target_pushes` pushes, until the drop's
//!   push budget is spent.
//!
//! A push is labelled by what the simulator knows, never by what perception saw: **single**
//! when the target unit's pixels show exactly one item (each item counted when it covers at
//! least [`ITEM_FRACTION`] of them, as Table I's scoring counts) and that item moved (its pose
//! changed by at least [`MOVED_TRANSLATION`] or [`MOVED_ROTATION_DEG`]); **multiple** when they
//! show more than one item. Anything else (no item, or one item that did not move) is no
//! training data and ends the sequence, as does a push whose label differs from the
//! sequence's first: a sequence has one label.

use std::collections::BTreeSet;

use super::error::ExperimentError;
use crate::perception::{SceneState, Topology, UnitId};
use crate::robot::GroundTruth;
use crate::robot::sim::{ItemId, Scene, SimRobot};

/// An item counts as shown in a unit's pixels when it covers this fraction of them (the
/// fraction Table I's scoring uses).
pub const ITEM_FRACTION: f64 = 0.05;
/// An item moved when its centre moved this far (metres)...
pub const MOVED_TRANSLATION: f64 = 0.003;
/// ... or it turned this much (degrees).
pub const MOVED_ROTATION_DEG: f64 = 2.0;

/// A heap's sequence moves on to the next unit after this many pushes in a row without
/// evidence (nothing moved, or no candidate motion), rather than spend the drop's budget.
pub const NO_EVIDENCE_RUN: u32 = 3;

/// Which unit a sequence pushes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Pick {
    /// The largest unit by points (the paper's training piles).
    Largest,
    /// The smallest by footprint area, then the next smallest (the adaptive strategy's
    /// choice inside a heap).
    Smallest,
}

/// How sequences are recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// Pushes per [`Pick::Largest`] sequence, drawn uniformly from this range (the paper:
    /// 5-12).
    pub pushes: (u32, u32),
    /// Pushes per drop of a heap ([`Pick::Smallest`]), over all its sequences.
    pub heap_pushes: u32,
    /// Pushes on one target of a heap before the next smallest unit is taken (the adaptive
    /// strategy's `max_pushes`: 10).
    pub target_pushes: u32,
    /// Longest push, metres (the strategies' 4 cm).
    pub max_push: f64,
    /// Camera downscale (1 = 640 x 480, as the test piles are run).
    pub downscale: Option<u32>,
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions {
            pushes: (5, 12),
            heap_pushes: 20,
            target_pushes: 10,
            max_push: 0.04,
            downscale: None,
        }
    }
}

/// Why a sequence ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "detail")]
pub enum SequenceEnd {
    /// All planned pushes were made.
    Complete,
    /// The target split, merged or vanished; the rest is discarded.
    TopologyChange(String),
    /// A push had no ground-truth label (no item, or one item that did not move).
    Unlabelled(String),
    /// A push's label differed from the sequence's first.
    LabelChanged(String),
    /// [`NO_EVIDENCE_RUN`] pushes in a row gave no evidence.
    NoEvidence(String),
    /// The planner or the robot could not push (the message says why).
    Stopped(String),
}

/// One recorded push: what the evaluation saw, and its ground truth.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PushSample {
    /// Translation of the target's centroid under the best transform, metres.
    pub translation: f64,
    /// Rotation of the best transform, degrees.
    pub rotation_deg: f64,
    /// Best dense match fraction.
    pub match_fraction: f64,
    /// Items in the target's pixels before the push (ground truth).
    pub items: u32,
    /// The label: one item that moved (see [`label`]).
    pub single: bool,
}

/// One push sequence on one target.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sequence {
    /// Scene name.
    pub scene: String,
    /// Seed the pile was dropped with.
    pub seed: u64,
    /// How the target was chosen.
    pub pick: Pick,
    /// Which sequence of its drop (the rank of its unit for [`Pick::Smallest`]).
    pub rank: u32,
    /// Items in the pushed unit (ground truth, at its first labelled push).
    pub items: usize,
    /// Pushes planned.
    pub planned: u32,
    /// Pushes made (including those without evidence).
    pub made: u32,
    /// Pushes that moved nothing (no evidence).
    pub unmoved: u32,
    /// Pushes that moved the target without evidence (no candidate motion).
    pub no_evidence: u32,
    /// Labelled pushes with evidence, in order, all with the same label.
    pub samples: Vec<PushSample>,
    /// Why it ended.
    pub end: SequenceEnd,
}

impl Sequence {
    /// A single-item sequence (the positive class).
    pub fn single(&self) -> bool {
        self.samples.first().map_or(self.items == 1, |s| s.single)
    }
}

/// The ground-truth label of one push: `Some(true)` single, `Some(false)` multiple, `None`
/// no training data (no item in the pixels, or a single item that did not move).
pub fn label(items: usize, moved: bool) -> Option<bool> {
    match items {
        0 => None,
        1 => moved.then_some(true),
        _ => Some(false),
    }
}

/// Records the sequences of one drop of `scene` with `seed`.
pub fn record_drop(
    scene: &Scene,
    seed: u64,
    pick: Pick,
    options: &RecordOptions,
) -> Result<Vec<Sequence>, ExperimentError> {
    let mut scene = scene.clone();
    scene.seed = seed;
    if let Some(d) = options.downscale {
        scene.camera.downscale = d;
    }
    let mut robot = SimRobot::new(scene)?;
    record_on(&mut robot, seed, pick, options)
}

/// Records the sequences of one drop on a robot whose pile is ready (tests arrange it).
pub fn record_on(
    robot: &mut SimRobot,
    seed: u64,
    pick: Pick,
    options: &RecordOptions,
) -> Result<Vec<Sequence>, ExperimentError> {
    let name = robot.scene().name.clone();
    let (lo, hi) = options.pushes;
    let (budget, per_target, max_sequences) = match pick {
        Pick::Largest => {
            let planned = lo + (mix(seed, 1) % u64::from(hi - lo + 1)) as u32;
            (planned, planned, 1)
        }
        Pick::Smallest => (
            options.heap_pushes,
            options.target_pushes.max(1),
            usize::MAX,
        ),
    };
    let stages = stages::Stages::new(seed, options.max_push);
    let mut now = stages.observe(robot)?;
    let mut sequences = Vec::new();
    let (mut spent, mut rank, mut idle) = (0u32, 0usize, 0usize);
    while spent < budget && sequences.len() < max_sequences {
        let Some(mut target) = choose(&now.scene, pick, rank) else {
            break;
        };
        let mut sequence = Sequence {
            scene: name.clone(),
            seed,
            pick,
            rank: rank as u32,
            items: 0,
            planned: per_target.min(budget - spent),
            made: 0,
            unmoved: 0,
            no_evidence: 0,
            samples: Vec::new(),
            end: SequenceEnd::Complete,
        };
        let mut first: Option<bool> = None;
        let mut run = 0;
        for k in 0..sequence.planned {
            // The last observation is `now`: its instance image is the ground truth of the
            // target's pixels before this push.
            let pixels = &now
                .scene
                .unit(target)
                .expect("a unit of the scene")
                .cloud
                .pixels;
            let items = robot.items_in_pixels(pixels, ITEM_FRACTION);
            if k == 0 {
                sequence.items = items.len();
            }
            let before = poses(robot, &items);
            if let Err(e) =
                stages.plan_and_push(robot, &now, target, mix(seed, u64::from(spent) + 2))
            {
                sequence.end = SequenceEnd::Stopped(e);
                break;
            }
            sequence.made += 1;
            spent += 1;
            let moved = moved(&before, &poses(robot, &items));
            let after = stages.observe(robot)?;
            let evidence = stages.evaluate(&now, &after, target)?;
            now = after;
            match &evidence.topology {
                Topology::Matched { after } => {
                    target = *after;
                    let (Some(best), Some(t)) = (evidence.best(), evidence.translation()) else {
                        sequence.no_evidence += 1;
                        run += 1;
                        if pick == Pick::Smallest && run >= NO_EVIDENCE_RUN {
                            sequence.end = SequenceEnd::NoEvidence(format!(
                                "{run} pushes in a row, to push {}",
                                k + 1
                            ));
                            break;
                        }
                        continue;
                    };
                    run = 0;
                    let Some(single) = label(items.len(), moved) else {
                        sequence.end = SequenceEnd::Unlabelled(format!(
                            "{} item(s) in the target's pixels, moved: {moved}, at push {}",
                            items.len(),
                            k + 1
                        ));
                        break;
                    };
                    if first.is_some_and(|f| f != single) {
                        sequence.end = SequenceEnd::LabelChanged(format!(
                            "{} item(s) in the target's pixels at push {}",
                            items.len(),
                            k + 1
                        ));
                        break;
                    }
                    if first.is_none() {
                        first = Some(single);
                        sequence.items = items.len();
                    }
                    sequence.samples.push(PushSample {
                        translation: t,
                        rotation_deg: evidence.rotation_deg().unwrap_or(0.0),
                        match_fraction: best.match_fraction,
                        items: items.len() as u32,
                        single,
                    });
                }
                Topology::Unmoved { after } => {
                    sequence.unmoved += 1;
                    target = *after;
                    run += 1;
                    if pick == Pick::Smallest && run >= NO_EVIDENCE_RUN {
                        sequence.end = SequenceEnd::NoEvidence(format!(
                            "{run} pushes in a row, to push {}",
                            k + 1
                        ));
                        break;
                    }
                }
                other => {
                    sequence.end = SequenceEnd::TopologyChange(format!(
                        "{} after push {}",
                        stages::topology_word(other),
                        k + 1
                    ));
                    break;
                }
            }
        }
        // A drop whose units can no longer be pushed ends when every rank failed in a row.
        idle = if sequence.made == 0 { idle + 1 } else { 0 };
        sequences.push(sequence);
        rank += 1;
        if idle > now.scene.units.len() {
            break;
        }
    }
    if sequences.is_empty() {
        sequences.push(Sequence {
            scene: name,
            seed,
            pick,
            rank: 0,
            items: 0,
            planned: 0,
            made: 0,
            unmoved: 0,
            no_evidence: 0,
            samples: Vec::new(),
            end: SequenceEnd::Stopped("the pile shows no spatial unit".into()),
        });
    }
    Ok(sequences)
}

/// The unit a sequence of this rank pushes: the largest by points, or the `rank`-th smallest
/// by footprint area (wrapping around), ties broken by id.
pub fn choose(scene: &SceneState, pick: Pick, rank: usize) -> Option<UnitId> {
    match pick {
        Pick::Largest => scene
            .units
            .iter()
            .max_by_key(|u| u.point_count())
            .map(|u| u.id),
        Pick::Smallest => {
            let mut units: Vec<_> = scene.units.iter().collect();
            if units.is_empty() {
                return None;
            }
            units.sort_by(|a, b| {
                a.footprint_area
                    .total_cmp(&b.footprint_area)
                    .then(a.id.cmp(&b.id))
            });
            Some(units[rank % units.len()].id)
        }
    }
}

type ItemPose = ([f32; 3], rapier3d::glamx::Quat);

/// Ground-truth poses of `items`.
fn poses(robot: &SimRobot, items: &BTreeSet<u32>) -> Vec<ItemPose> {
    items
        .iter()
        .map(|&k| {
            let p = robot.world().pose(ItemId(k as u16));
            (p.translation.to_array(), p.rotation)
        })
        .collect()
}

/// Whether every item moved (false without items).
fn moved(before: &[ItemPose], after: &[ItemPose]) -> bool {
    !before.is_empty()
        && before.iter().zip(after).all(|((t0, r0), (t1, r1))| {
            let d = (0..3)
                .map(|i| f64::from(t1[i] - t0[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            d >= MOVED_TRANSLATION
                || f64::from(r0.angle_between(*r1)).to_degrees() >= MOVED_ROTATION_DEG
        })
}

/// A well-mixed seed from a base and an index (SplitMix64's finaliser).
pub fn mix(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The loop's stages (`framework::cycle`) as training calls them.
mod stages {
    use super::ExperimentError;
    use crate::eval::PushAction;
    use crate::framework::{Perceived, StageError, cycle};
    use crate::perception::{EvaluateParams, Evidence, SegmentParams, Topology};
    use crate::planning::PushPlanner;
    use crate::robot::Robot;
    use crate::robot::sim::SimRobot;
    use crate::vocab::{Direction, PerceptionKind, UnitId};

    pub struct Stages {
        segment: SegmentParams,
        evaluate: EvaluateParams,
        planner: PushPlanner,
        max_push: f64,
    }

    impl Stages {
        pub fn new(seed: u64, max_push: f64) -> Stages {
            let mut evaluate = EvaluateParams::default();
            evaluate.rigid.seed = seed;
            evaluate.shape.seed = seed;
            // The model is fitted on every candidate motion, half-turns too: fitted with the
            // loop's 90-degree turn limit, its validation AUC after two pushes fell from
            // .917 to .854 (docs/evidence.md, the turn limit).
            evaluate.max_turn_deg = 180.0;
            Stages {
                segment: SegmentParams::default(),
                evaluate,
                planner: PushPlanner::default(),
                max_push,
            }
        }

        pub fn observe(&self, robot: &mut SimRobot) -> Result<Perceived, ExperimentError> {
            cycle::observe(robot, &self.segment, &mut ()).map_err(|e| match e {
                StageError::Robot(e) => e.into(),
                StageError::Perception(e) => e.into(),
                StageError::Plan(e) => ExperimentError::BadOption(e.to_string()),
            })
        }

        pub fn plan_and_push(
            &self,
            robot: &mut SimRobot,
            now: &Perceived,
            target: UnitId,
            seed: u64,
        ) -> Result<(), String> {
            let action = PushAction {
                unit: target,
                max_length: self.max_push,
                min_length: crate::planning::MIN_PUSH,
                angle: 0.0,
                direction: Direction::Away,
                height: 0.02,
            };
            let workspace = robot.workspace();
            let plan = cycle::plan_push(
                &self.planner,
                &now.scene,
                target,
                &action,
                &workspace,
                seed,
                cycle::PushHistory::default(),
            )
            .map_err(|e| e.to_string())?;
            cycle::push(robot, &plan, &mut ()).map_err(|e| e.to_string())
        }

        pub fn evaluate(
            &self,
            before: &Perceived,
            after: &Perceived,
            target: UnitId,
        ) -> Result<Evidence, ExperimentError> {
            Ok(cycle::evaluate_push(
                before,
                after,
                target,
                PerceptionKind::Sparse,
                &self.evaluate,
                &mut (),
            )?)
        }
    }

    pub fn topology_word(t: &Topology) -> String {
        t.symbol().to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::label;

    #[test]
    fn one_moved_item_is_single_and_two_are_multiple() {
        assert_eq!(label(1, true), Some(true));
        assert_eq!(label(1, false), None);
        assert_eq!(label(2, true), Some(false));
        assert_eq!(label(3, false), Some(false));
        assert_eq!(label(0, true), None);
    }
}
