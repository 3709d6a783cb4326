//! An episode's Table II rows. The loop fills in its own counts (grasps, items counted by
//! the fingers, pushes, robot time, cycles); scoring from ground truth (an observer in
//! `experiment`) adds the pile's size, the Table I classes and lost items.

use crate::vocab::{EndReason, Outcome};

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

    /// Adds one grasp of class `outcome`.
    pub fn add(&mut self, outcome: Outcome) {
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
    /// Why the episode ended.
    pub end: EndReason,
}

impl Summary {
    /// The same rows with the rates and per-item costs computed from the counts.
    pub fn rated(mut self) -> Summary {
        let ratio = |a: f64, b: u32| if b == 0 { 0.0 } else { a / f64::from(b) };
        let counted = self.counted;
        let per_counted = |x: f64| (counted > 0).then(|| x / f64::from(counted));
        let (o, attempts) = (self.outcomes, self.grasp_attempts);
        self.count_accuracy = ratio(f64::from(counted), self.items);
        self.single_rate = ratio(f64::from(o.single), attempts);
        self.single_or_lucky_rate = ratio(f64::from(o.single + o.lucky), attempts);
        self.grasps_per_counted = per_counted(f64::from(attempts));
        self.pushes_per_counted = per_counted(f64::from(self.pushes));
        self.seconds_per_counted = per_counted(self.robot_seconds);
        self
    }
}
