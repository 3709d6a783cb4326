//! The decision context as the rest of a decision sees it once the keep clause has dropped
//! the last target: the target just dropped is given up (one more drop), for `select` too,
//! and the unit `select` chooses starts afresh (Sec. VI-A: "for a new target, grasp attempts
//! are only considered after two pushes"). The loop applies the same change to its memory
//! after the decision (`State::target`). Without this view, `confident` and the action of
//! the cycle that chose the unit read its old pushes and ratio (a dropped target chosen
//! again was grasped at once), and `select` saw the target it had just dropped as open (a
//! rolling ball given up after ten pushes was chosen again at once, for 90 cycles).

use super::context::DecisionContext;
use super::value::{UnitId, Value};
use crate::builtins::{HistoryAttr, LastAttr, UnitAttr};

/// `inner` with `chosen`'s memory fresh and `dropped` (the last target, not kept) given up.
pub struct Afresh<'a> {
    /// The context of the decision.
    pub inner: &'a dyn DecisionContext,
    /// The unit `select` chose (`None` while it chooses).
    pub chosen: Option<UnitId>,
    /// The last target, which the strategy did not keep.
    pub dropped: Option<UnitId>,
}

impl DecisionContext for Afresh<'_> {
    fn units(&self) -> Vec<UnitId> {
        self.inner.units()
    }

    fn unit_field(&self, unit: UnitId, attr: UnitAttr) -> Option<f64> {
        let value = self.inner.unit_field(unit, attr)?;
        if self.dropped == Some(unit) {
            match attr {
                UnitAttr::GivenUp => return Some(1.0),
                UnitAttr::Drops => return Some(value + 1.0),
                _ => {}
            }
        }
        if Some(unit) != self.chosen {
            return Some(value);
        }
        // The memory's fields, as `UnitMemory::start_afresh` leaves them.
        Some(match attr {
            UnitAttr::Pushes
            | UnitAttr::Grasps
            | UnitAttr::PushesSinceGrasp
            | UnitAttr::Unmoved
            | UnitAttr::LastMatch
            | UnitAttr::Candidates => 0.0,
            UnitAttr::Ratio | UnitAttr::Trend => 1.0,
            _ => value,
        })
    }

    fn last_target(&self) -> Option<UnitId> {
        self.inner.last_target()
    }

    fn last(&self, attr: LastAttr) -> Option<Value> {
        self.inner.last(attr)
    }

    fn history(&self, attr: HistoryAttr) -> Option<f64> {
        self.inner.history(attr)
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use super::*;
    use crate::framework::LoopContext;
    use crate::framework::memory::UnitMemory;
    use crate::framework::memory::tests::scene;
    use crate::framework::state::LoopState;

    /// Every memory field the afresh view rewrites reads as `UnitMemory::start_afresh`
    /// leaves it, so that the decision and the loop's memory after it agree.
    #[test]
    fn the_afresh_view_reads_as_the_memory_started_afresh() {
        let scene = scene(std::slice::from_ref(&(0..400)));
        let mut used = UnitMemory {
            pushes: 7,
            grasps: 2,
            pushes_since_grasp: 3,
            drops: 1,
            unmoved: 2,
            last_match: 0.93,
            directions: vec![Vector2::x()],
            ratios: vec![0.5, 2.9],
            candidates: 4,
            ..UnitMemory::default()
        };
        used.ratio.push(0.5);
        let mut before = LoopState::default();
        *before.memory.of(UnitId(0)) = used.clone();
        let mut after = LoopState::default();
        used.start_afresh();
        *after.memory.of(UnitId(0)) = used;
        let (before, after) = (
            LoopContext::new(&scene, &before),
            LoopContext::new(&scene, &after),
        );
        let view = Afresh {
            inner: &before,
            chosen: Some(UnitId(0)),
            dropped: None,
        };
        for attr in [
            UnitAttr::Pushes,
            UnitAttr::Grasps,
            UnitAttr::PushesSinceGrasp,
            UnitAttr::Ratio,
            UnitAttr::GivenUp,
            UnitAttr::Drops,
            UnitAttr::Unmoved,
            UnitAttr::LastMatch,
            UnitAttr::Candidates,
            UnitAttr::Trend,
        ] {
            assert_eq!(
                view.unit_field(UnitId(0), attr),
                after.unit_field(UnitId(0), attr),
                "{attr:?}"
            );
        }
    }
}
