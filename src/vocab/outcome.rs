//! The paper's Table I: the class of a grasp attempt by the items in its target unit and the
//! items it delivered. Scoring (simulation only) classifies; the trace and reports carry it.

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
