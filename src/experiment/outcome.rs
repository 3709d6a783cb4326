//! Scoring from ground truth (simulation only): every grasp classified by the paper's
//! Table I, and an episode's Table II rows.

use std::collections::BTreeSet;

/// Table I: a grasp attempt by the items in the target unit and the items grasped.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// (i) One item in the target, one grasped.
    Single,
    /// (ii) Several items in the target, one grasped.
    Lucky,
    /// (iii) One item in the target, several grasped (neighbours came along).
    Cluttered,
    /// (iv) Several items in the target, several grasped.
    Multiple,
    /// (v) One item in the target, none grasped.
    EmptySingle,
    /// (vi) Several items in the target, none grasped.
    EmptyMultiple,
}

impl Outcome {
    /// Classifies a grasp: `in_target` items made up the target unit, `grasped` items were
    /// lifted and delivered. A target without any item (a phantom unit) counts as a
    /// one-item target: it was taken for one.
    pub fn classify(in_target: usize, grasped: usize) -> Outcome {
        match (in_target > 1, grasped) {
            (false, 0) => Outcome::EmptySingle,
            (false, 1) => Outcome::Single,
            (false, _) => Outcome::Cluttered,
            (true, 0) => Outcome::EmptyMultiple,
            (true, 1) => Outcome::Lucky,
            (true, _) => Outcome::Multiple,
        }
    }

    /// Every class, in Table I's order.
    pub const ALL: [Outcome; 6] = [
        Outcome::Single,
        Outcome::Lucky,
        Outcome::Cluttered,
        Outcome::Multiple,
        Outcome::EmptySingle,
        Outcome::EmptyMultiple,
    ];

    /// The key used in JSON and CSV (`empty_single`).
    pub fn key(self) -> &'static str {
        match self {
            Outcome::Single => "single",
            Outcome::Lucky => "lucky",
            Outcome::Cluttered => "cluttered",
            Outcome::Multiple => "multiple",
            Outcome::EmptySingle => "empty_single",
            Outcome::EmptyMultiple => "empty_multiple",
        }
    }

    /// Table I's label, `(i) Single grasp`.
    pub fn label(self) -> &'static str {
        match self {
            Outcome::Single => "(i) Single grasp",
            Outcome::Lucky => "(ii) Lucky grasp",
            Outcome::Cluttered => "(iii) Cluttered grasp",
            Outcome::Multiple => "(iv) Multiple grasp",
            Outcome::EmptySingle => "(v) Empty single",
            Outcome::EmptyMultiple => "(vi) Empty multiple",
        }
    }
}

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

/// Counts per Table I class plus lost items (vii).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[allow(missing_docs)]
pub struct OutcomeCounts {
    pub single: u32,
    pub lucky: u32,
    pub cluttered: u32,
    pub multiple: u32,
    pub empty_single: u32,
    pub empty_multiple: u32,
    /// (vii) Items that left the scene without reaching the arrangement area.
    pub lost: u32,
}

impl OutcomeCounts {
    /// The count of one class.
    pub fn get(&self, outcome: Outcome) -> u32 {
        match outcome {
            Outcome::Single => self.single,
            Outcome::Lucky => self.lucky,
            Outcome::Cluttered => self.cluttered,
            Outcome::Multiple => self.multiple,
            Outcome::EmptySingle => self.empty_single,
            Outcome::EmptyMultiple => self.empty_multiple,
        }
    }

    fn add(&mut self, outcome: Outcome) {
        let slot = match outcome {
            Outcome::Single => &mut self.single,
            Outcome::Lucky => &mut self.lucky,
            Outcome::Cluttered => &mut self.cluttered,
            Outcome::Multiple => &mut self.multiple,
            Outcome::EmptySingle => &mut self.empty_single,
            Outcome::EmptyMultiple => &mut self.empty_multiple,
        };
        *slot += 1;
    }
}

/// An episode's Table II rows.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Actual number of items in the pile.
    pub items: u32,
    /// Items counted by the robot (grasps whose fingers did not close fully).
    pub counted: u32,
    /// Counted / items.
    pub count_accuracy: f64,
    /// Grasp attempts.
    pub grasp_attempts: u32,
    /// Perturbation pushes.
    pub pushes: u32,
    /// Table I classes and lost items.
    pub outcomes: OutcomeCounts,
    /// Single grasps / attempts.
    pub single_rate: f64,
    /// (Single + lucky) / attempts.
    pub single_or_lucky_rate: f64,
    /// Grasp attempts / counted (`null` when nothing was counted).
    pub grasps_per_counted: Option<f64>,
    /// Pushes / counted.
    pub pushes_per_counted: Option<f64>,
    /// Simulated robot seconds / counted.
    pub seconds_per_counted: Option<f64>,
    /// Simulated robot time of the episode, seconds.
    pub robot_seconds: f64,
    /// Interaction cycles.
    pub cycles: u32,
    /// Why the episode ended: `done`, `cycle_limit`, `time_limit`, `unreachable` (only units
    /// no push can reach were left) or `error`.
    pub end: String,
}

impl Summary {
    /// The rows for an episode with `items` items, these grasps, `pushes` pushes, `lost`
    /// lost items and `robot_seconds` of robot time.
    pub fn new(
        items: u32,
        grasps: &[GraspRecord],
        pushes: u32,
        lost: u32,
        robot_seconds: f64,
        cycles: u32,
        end: &str,
    ) -> Summary {
        let mut outcomes = OutcomeCounts {
            lost,
            ..OutcomeCounts::default()
        };
        for g in grasps {
            outcomes.add(g.outcome);
        }
        let counted = grasps.iter().filter(|g| g.counted).count() as u32;
        let attempts = grasps.len() as u32;
        let ratio = |a: f64, b: u32| if b == 0 { 0.0 } else { a / f64::from(b) };
        let per_counted = |x: f64| (counted > 0).then(|| x / f64::from(counted));
        Summary {
            items,
            counted,
            count_accuracy: ratio(f64::from(counted), items),
            grasp_attempts: attempts,
            pushes,
            outcomes,
            single_rate: ratio(f64::from(outcomes.single), attempts),
            single_or_lucky_rate: ratio(f64::from(outcomes.single + outcomes.lucky), attempts),
            grasps_per_counted: per_counted(f64::from(attempts)),
            pushes_per_counted: per_counted(f64::from(pushes)),
            seconds_per_counted: per_counted(robot_seconds),
            robot_seconds,
            cycles,
            end: end.to_string(),
        }
    }
}

impl Summary {
    /// Without ground truth (a real robot, or `serve-sim` over ROS 2) there are no grasp
    /// records: the loop's own count of grasps and of counted items (fingers not closed
    /// fully) stands in, and the Table I classes stay empty.
    pub fn without_ground_truth(mut self, counted: u32, attempts: u32) -> Summary {
        let per_counted = |x: f64| (counted > 0).then(|| x / f64::from(counted));
        self.counted = counted;
        self.grasp_attempts = attempts;
        self.grasps_per_counted = per_counted(f64::from(attempts));
        self.pushes_per_counted = per_counted(f64::from(self.pushes));
        self.seconds_per_counted = per_counted(self.robot_seconds);
        self
    }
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
        let s = Summary::new(12, &grasps, 67, 1, 11.0 * 2.9 * 60.0, 80, "done");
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
        let s = Summary::new(3, &[], 0, 0, 10.0, 1, "error");
        assert_eq!(s.grasps_per_counted, None);
        assert_eq!(s.single_rate, 0.0);
    }

    #[test]
    fn without_ground_truth_the_fingers_count() {
        let s = Summary::new(0, &[], 12, 0, 300.0, 20, "done").without_ground_truth(3, 4);
        assert_eq!((s.counted, s.grasp_attempts, s.items), (3, 4, 0));
        assert_eq!(s.pushes_per_counted, Some(4.0));
        assert_eq!(s.seconds_per_counted, Some(100.0));
        assert_eq!(s.outcomes, OutcomeCounts::default());
    }
}
