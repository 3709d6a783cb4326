//! The loop's state between cycles (Fig. 3's SceneState and ActionHistory) and UpdateState:
//! what a decision, a push's evidence and a grasp's result do to it.

use std::collections::BTreeSet;

use super::memory::{Memory, UnitMemory};
use super::trace::{EvaluationRow, TargetReason};
use crate::perception::{Evidence, LikelihoodModel, MotionClass, SceneState, Topology};
use crate::vocab::{ActionKind, Motion, UnitId};

/// The last action and what it did (the language's `last`): the same record as a
/// snapshot's.
pub type Last = crate::eval::LastSnapshot;

/// Episode counts (the language's `history`).
pub type History = crate::eval::HistorySnapshot;

/// Everything the loop carries from one cycle to the next.
#[derive(Debug, Clone, Default)]
pub struct LoopState {
    /// The target under test, if one is tracked.
    pub target: Option<UnitId>,
    /// What the loop remembers of every unit it can follow.
    pub memory: Memory,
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

    /// The memory of the tracked target.
    pub fn tracked(&self) -> Option<(UnitId, UnitMemory)> {
        self.target.map(|t| (t, self.memory.get(t)))
    }

    /// The strategy chose `target` in `scene`, keeping the last target (`kept`) or not.
    /// A target not kept is one the strategy gave up on; a unit selected (not kept) starts
    /// afresh, even when it is the target given up (Sec. VI-A: ContinueTestingLastTarget is
    /// false after more than 10 pushes, and the ratio starts again with the new target).
    /// The reason is what the trace shows.
    pub fn target(&mut self, target: UnitId, kept: bool, scene: &SceneState) -> TargetReason {
        if !kept {
            if let Some(old) = self.target {
                self.memory.of(old).drops += 1;
            }
            self.memory.of(target).start_afresh();
        }
        self.target = Some(target);
        if kept {
            let m = self.memory.get(target);
            TargetReason::Kept {
                pushes: m.pushes,
                ratio: m.ratio.ratio,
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
        if self.target == Some(target) {
            self.target = None;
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

    /// UpdateState after a push of the target from `before` to `after` with this evidence:
    /// the target follows its matched unit and accumulates the push's likelihood ratio
    /// (unless `model` is `None`: `perception none`), or it is reset; every other unit's
    /// memory follows its pixels. Returns the evaluation the trace records.
    pub fn pushed(
        &mut self,
        evidence: &Evidence,
        model: Option<&LikelihoodModel>,
        before: &SceneState,
        after: &SceneState,
    ) -> EvaluationRow {
        let assessed = model.and_then(|m| m.assess(evidence));
        let translation = evidence.translation();
        let match_fraction = evidence.best().map(|b| b.match_fraction);
        let mut last = Last {
            action: ActionKind::Push,
            topology: evidence.topology.symbol(),
            matched: evidence.topology.after_unit().is_some(),
            removed: false,
            counted: false,
            ratio: assessed.map_or(1.0, |(_, r)| r),
            match_fraction: match_fraction.unwrap_or(0.0),
            translation: translation.unwrap_or(0.0),
            rotation: evidence.rotation_deg().map_or(0.0, f64::to_radians),
            motion: match assessed {
                None => Motion::Still,
                Some((MotionClass::Small, _)) => Motion::Small,
                Some((MotionClass::Large, _)) => Motion::Large,
            },
        };
        let matched = evidence.topology.after_unit();
        match (matched, self.target) {
            (Some(_), Some(target)) => {
                let m = self.memory.of(target);
                m.pushes += 1;
                m.pushes_since_grasp += 1;
                if let Some((_, r)) = assessed {
                    m.ratio.push(r);
                    m.ratios.push(r);
                }
                m.candidates = evidence.candidates.len() as u32;
                // A push that moved the target less than perception can measure (the small
                // motion class) told as little as one that left it where it was: neither is
                // repeated as it was.
                let unmeasured = matches!(evidence.topology, Topology::Unmoved { .. })
                    || matches!(assessed, Some((MotionClass::Small, _)));
                m.unmoved = if unmeasured { m.unmoved + 1 } else { 0 };
                if let Some(f) = match_fraction {
                    m.last_match = f;
                }
            }
            _ => {
                self.history.resets += 1;
                last.matched = false;
            }
        }
        self.follow(before, after, matched);
        let evaluation = EvaluationRow {
            topology: last.topology,
            matched_unit: matched,
            translation,
            rotation_deg: evidence.rotation_deg(),
            match_fraction,
            candidates: evidence.candidates.len() as u32,
            source: evidence.best().map(|b| b.source),
            round: evidence.round.is_some(),
            motion: last.motion,
            ratio: last.ratio,
            cumulative_ratio: self.tracked().map_or(1.0, |(_, m)| m.ratio.ratio),
        };
        self.last = last;
        evaluation
    }

    /// UpdateState after a grasp: a counted item removes the target; otherwise the target
    /// follows its unit in `topology` (or is reset) and the next grasp waits for more pushes.
    /// `topology` is `None` for a counted grasp (nothing is matched).
    pub fn grasped(
        &mut self,
        counted: bool,
        topology: Option<&Topology>,
        before: &SceneState,
        after: &SceneState,
    ) {
        let mut last = Last {
            action: ActionKind::Grasp,
            counted,
            ..Last::default()
        };
        let matched = topology.and_then(Topology::after_unit);
        match topology {
            None => {
                last.removed = true;
                last.topology = crate::vocab::Topology::Vanished;
            }
            Some(topology) => {
                last.topology = topology.symbol();
                match (matched, self.target) {
                    (Some(_), Some(target)) => {
                        let m = self.memory.of(target);
                        m.grasps += 1;
                        m.pushes_since_grasp = 0;
                        last.matched = true;
                    }
                    _ => self.history.resets += 1,
                }
            }
        }
        self.follow(before, after, matched);
        self.last = last;
    }

    /// Every unit's memory from `before` to `after`; the target goes to `matched` or is
    /// dropped with its memory.
    fn follow(&mut self, before: &SceneState, after: &SceneState, matched: Option<UnitId>) {
        let target = self.target.map(|t| (t, matched));
        self.memory.follow(before, after, target);
        self.target = self.target.and(matched);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dropped-target livelock of issue 12: a target the keep clause drops (after more
    /// than 10 pushes) and `select` picks again starts afresh, and is remembered as given up.
    #[test]
    fn a_dropped_target_selected_again_starts_afresh() {
        let scene = SceneState {
            units: Vec::new(),
            table_from_camera: nalgebra::Isometry3::identity(),
            plane: crate::perception::plane::Plane {
                normal: nalgebra::Vector3::z(),
                d: 0.0,
            },
            labels: Vec::new(),
        };
        let mut state = LoopState::default();
        state.target(UnitId(4), false, &scene);
        {
            let m = state.memory.of(UnitId(4));
            m.pushes = 11;
            m.ratio.push(1e-6);
        }
        let kept = state.target(UnitId(4), true, &scene);
        assert!(matches!(kept, TargetReason::Kept { pushes: 11, .. }));
        // The keep clause turned false, and the same unit is selected again.
        state.target(UnitId(4), false, &scene);
        let m = state.memory.get(UnitId(4));
        assert_eq!((m.pushes, m.ratio.ratio, m.drops), (0, 1.0, 1));
    }
}
