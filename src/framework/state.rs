//! The loop's state between cycles (Fig. 3's SceneState and ActionHistory) and UpdateState:
//! what a decision, a push's evidence and a grasp's result do to it.

use std::collections::BTreeSet;

use super::trace::{EvaluationRow, TargetReason};
use crate::perception::{
    Accumulated, Evidence, LikelihoodModel, MotionClass, SceneState, Topology,
};
use crate::vocab::{ActionKind, Motion, UnitId};

/// The target being tested and what has been done to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracked {
    /// Its unit in the current scene.
    pub unit: UnitId,
    /// Pushes on it since it became the target.
    pub pushes: u32,
    /// Grasp attempts on it.
    pub grasps: u32,
    /// Pushes since its last grasp attempt.
    pub pushes_since_grasp: u32,
    /// Cumulative likelihood ratio.
    pub ratio: Accumulated,
}

impl Tracked {
    /// A fresh target.
    pub fn new(unit: UnitId) -> Tracked {
        Tracked {
            unit,
            pushes: 0,
            grasps: 0,
            pushes_since_grasp: 0,
            ratio: Accumulated::default(),
        }
    }
}

/// The last action and what it did (the language's `last`): the same record as a
/// snapshot's.
pub type Last = crate::eval::LastSnapshot;

/// Episode counts (the language's `history`).
pub type History = crate::eval::HistorySnapshot;

/// Everything the loop carries from one cycle to the next.
#[derive(Debug, Clone, Default)]
pub struct LoopState {
    /// The target under test, if one is tracked.
    pub tracked: Option<Tracked>,
    /// The last action's result.
    pub last: Last,
    /// Episode counts.
    pub history: History,
    /// Units of the current observation that no push can reach: left out of decisions until
    /// the next observation.
    pub unreachable: BTreeSet<UnitId>,
}

impl LoopState {
    /// A new observation: every unit is reachable again.
    pub fn observed(&mut self) {
        self.unreachable.clear();
    }

    /// The strategy chose `target` in `scene`: it is tracked (afresh when it is not the unit
    /// tracked so far), and the reason is what the trace shows.
    pub fn target(&mut self, target: UnitId, kept: bool, scene: &SceneState) -> TargetReason {
        if self.tracked.as_ref().is_none_or(|t| t.unit != target) {
            self.tracked = Some(Tracked::new(target));
        }
        if kept {
            let t = self.tracked.as_ref().expect("tracked");
            TargetReason::Kept {
                pushes: t.pushes,
                ratio: t.ratio.ratio,
            }
        } else {
            TargetReason::Selected {
                area: scene.unit(target).map_or(0.0, |u| u.footprint_area),
                units: scene.units.len() as u32,
            }
        }
    }

    /// No push of `target` stays in the workspace: it is left out until the scene changes.
    pub fn unreachable(&mut self, target: UnitId) {
        self.unreachable.insert(target);
        if self.tracked.as_ref().is_some_and(|t| t.unit == target) {
            self.tracked = None;
        }
    }

    /// A push was made (counted as soon as the robot made it, so that a failure to observe
    /// after it still counts it).
    pub fn push_made(&mut self) {
        self.history.pushes += 1;
    }

    /// A grasp was made and the robot says whether it counted an item.
    pub fn grasp_made(&mut self, counted: bool) {
        self.history.grasps += 1;
        self.history.counted += u32::from(counted);
    }

    /// UpdateState after a push with this evidence: the target follows its matched unit and
    /// accumulates the push's likelihood ratio (unless `model` is `None`: `perception none`),
    /// or it is reset. Returns the evaluation the trace records.
    pub fn pushed(
        &mut self,
        evidence: &Evidence,
        model: Option<&LikelihoodModel>,
    ) -> EvaluationRow {
        let assessed = model.and_then(|m| m.assess(evidence));
        let translation = evidence.translation();
        let mut last = Last {
            action: ActionKind::Push,
            topology: evidence.topology.symbol(),
            matched: evidence.topology.after_unit().is_some(),
            removed: false,
            counted: false,
            ratio: assessed.map_or(1.0, |(_, r)| r),
            match_fraction: evidence.best().map_or(0.0, |b| b.match_fraction),
            translation: translation.unwrap_or(0.0),
            rotation: evidence.rotation_deg().map_or(0.0, f64::to_radians),
            motion: match assessed {
                None => Motion::Still,
                Some((MotionClass::Small, _)) => Motion::Small,
                Some((MotionClass::Large, _)) => Motion::Large,
            },
        };
        match (evidence.topology.after_unit(), self.tracked.as_mut()) {
            (Some(after_unit), Some(tracked)) => {
                tracked.unit = after_unit;
                tracked.pushes += 1;
                tracked.pushes_since_grasp += 1;
                if let Some((_, r)) = assessed {
                    tracked.ratio.push(r);
                }
            }
            _ => {
                self.tracked = None;
                self.history.resets += 1;
                last.matched = false;
            }
        }
        let evaluation = EvaluationRow {
            topology: last.topology,
            matched_unit: evidence.topology.after_unit(),
            translation,
            rotation_deg: evidence.rotation_deg(),
            match_fraction: evidence.best().map(|b| b.match_fraction),
            candidates: evidence.candidates.len() as u32,
            motion: last.motion,
            ratio: last.ratio,
            cumulative_ratio: self.tracked.as_ref().map_or(1.0, |t| t.ratio.ratio),
        };
        self.last = last;
        evaluation
    }

    /// UpdateState after a grasp: a counted item removes the target; otherwise the target
    /// follows its unit in `topology` (or is reset) and the next grasp waits for more pushes.
    /// `topology` is `None` for a counted grasp (nothing is matched).
    pub fn grasped(&mut self, counted: bool, topology: Option<&Topology>) {
        let mut last = Last {
            action: ActionKind::Grasp,
            counted,
            ..Last::default()
        };
        match topology {
            None => {
                last.removed = true;
                last.topology = crate::vocab::Topology::Vanished;
                self.tracked = None;
            }
            Some(topology) => {
                last.topology = topology.symbol();
                match (topology.after_unit(), self.tracked.as_mut()) {
                    (Some(after_unit), Some(tracked)) => {
                        tracked.unit = after_unit;
                        tracked.grasps += 1;
                        tracked.pushes_since_grasp = 0;
                        last.matched = true;
                    }
                    _ => {
                        self.tracked = None;
                        self.history.resets += 1;
                    }
                }
            }
        }
        self.last = last;
    }
}
