//! Scoring from ground truth (simulation only): every grasp classified by the paper's
//! Table I, and an episode's Table II rows.

use std::collections::BTreeSet;

pub use crate::framework::{OutcomeCounts, Summary};
use crate::vocab::EndReason;
pub use crate::vocab::Outcome;

/// One grasp attempt with its ground truth.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraspRecord {
    /// Interaction cycle of the attempt.
    pub cycle: u32,
    /// Item ids in the target unit when it was grasped.
    pub target_items: BTreeSet<u32>,
    /// Item ids lifted and delivered to the arrangement area.
    pub grasped_items: BTreeSet<u32>,
    /// The robot's own verdict: the fingers did not close fully.
    pub counted: bool,
    /// The Table I class.
    pub outcome: Outcome,
}

impl GraspRecord {
    /// A record with its class computed from the item sets.
    pub fn new(
        cycle: u32,
        target_items: BTreeSet<u32>,
        grasped_items: BTreeSet<u32>,
        counted: bool,
    ) -> GraspRecord {
        let outcome = Outcome::classify(target_items.len(), grasped_items.len());
        GraspRecord {
            cycle,
            target_items,
            grasped_items,
            counted,
            outcome,
        }
    }
}

/// An episode's Table II rows from its scored grasps: the loop's own counts replaced by
/// those of ground truth, and the Table I classes filled in.
pub fn summarise(
    items: u32,
    grasps: &[GraspRecord],
    pushes: u32,
    lost: u32,
    robot_seconds: f64,
    cycles: u32,
    end: EndReason,
) -> Summary {
    let mut outcomes = OutcomeCounts {
        lost,
        ..OutcomeCounts::default()
    };
    for g in grasps {
        outcomes.add(g.outcome);
    }
    Summary {
        items,
        counted: grasps.iter().filter(|g| g.counted).count() as u32,
        grasp_attempts: grasps.len() as u32,
        pushes,
        outcomes,
        robot_seconds,
        cycles,
        end,
        ..Summary::default()
    }
    .rated()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(ids: &[u32]) -> BTreeSet<u32> {
        ids.iter().copied().collect()
    }

    #[test]
    fn table_one() {
        assert_eq!(Outcome::classify(1, 1), Outcome::Single);
        assert_eq!(Outcome::classify(3, 1), Outcome::Lucky);
        assert_eq!(Outcome::classify(1, 2), Outcome::Cluttered);
        assert_eq!(Outcome::classify(2, 2), Outcome::Multiple);
        assert_eq!(Outcome::classify(1, 0), Outcome::EmptySingle);
        assert_eq!(Outcome::classify(4, 0), Outcome::EmptyMultiple);
        assert_eq!(Outcome::classify(0, 0), Outcome::EmptySingle);
    }

    #[test]
    fn the_paper_s_adaptive_case_d() {
        // Table II, adaptive (d): 12 items, 12 attempts, 11 single, 1 empty single, 1 lost.
        let mut grasps: Vec<GraspRecord> = (0..11)
            .map(|i| GraspRecord::new(i, set(&[i]), set(&[i]), true))
            .collect();
        grasps.push(GraspRecord::new(11, set(&[11]), set(&[]), false));
        let s = summarise(12, &grasps, 67, 1, 11.0 * 2.9 * 60.0, 80, EndReason::Done);
        assert_eq!(
            (
                s.counted,
                s.grasp_attempts,
                s.outcomes.single,
                s.outcomes.empty_single,
                s.outcomes.lost
            ),
            (11, 12, 11, 1, 1)
        );
        assert_eq!(format!("{:.2}", s.count_accuracy), "0.92");
        assert_eq!(format!("{:.2}", s.single_rate), "0.92");
        assert_eq!(format!("{:.1}", s.grasps_per_counted.unwrap()), "1.1");
        assert_eq!(format!("{:.1}", s.pushes_per_counted.unwrap()), "6.1");
        assert_eq!(
            format!("{:.1}", s.seconds_per_counted.unwrap() / 60.0),
            "2.9"
        );
    }

    #[test]
    fn nothing_counted_has_no_per_item_costs() {
        let s = summarise(3, &[], 0, 0, 10.0, 1, EndReason::Error);
        assert_eq!(s.grasps_per_counted, None);
        assert_eq!(s.single_rate, 0.0);
    }

    #[test]
    fn without_ground_truth_the_fingers_count() {
        let s = Summary {
            counted: 3,
            grasp_attempts: 4,
            pushes: 12,
            robot_seconds: 300.0,
            cycles: 20,
            ..Summary::default()
        }
        .rated();
        assert_eq!((s.counted, s.grasp_attempts, s.items), (3, 4, 0));
        assert_eq!(s.pushes_per_counted, Some(4.0));
        assert_eq!(s.seconds_per_counted, Some(100.0));
        assert_eq!(s.outcomes, OutcomeCounts::default());
    }
}
