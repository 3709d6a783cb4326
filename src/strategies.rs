//! The shipped strategies (`strategies/*.pile`), embedded so that `pile` runs them by name.

/// Grasping only (Sec. VI-A(1)).
pub const GRASP_ONLY: &str = include_str!("../strategies/grasp_only.pile");
/// Fixed pushing and grasping (Sec. VI-A(2)).
pub const FIXED: &str = include_str!("../strategies/fixed.pile");
/// Adaptive interaction (Sec. VI-A(3)).
pub const ADAPTIVE: &str = include_str!("../strategies/adaptive.pile");
/// Adaptive interaction with shape-based perception (Sec. VI-D).
pub const SHAPE_BASED: &str = include_str!("../strategies/shape_based.pile");

/// Beyond the paper: pushes along the weakest joint of units that look like several items,
/// quick confirmation of units that look like one (issue 15).
pub const SPLIT_THEN_CONFIRM: &str = include_str!("../strategies/split_then_confirm.pile");
/// The ten-line version a student writes: adaptive, with a split push on a neck.
pub const SPLIT_OR_TEST: &str = include_str!("../strategies/split_or_test.pile");

/// Every shipped strategy file: (file name, text).
pub const ALL: &[(&str, &str)] = &[
    ("strategies/grasp_only.pile", GRASP_ONLY),
    ("strategies/fixed.pile", FIXED),
    ("strategies/adaptive.pile", ADAPTIVE),
    ("strategies/shape_based.pile", SHAPE_BASED),
    ("strategies/split_then_confirm.pile", SPLIT_THEN_CONFIRM),
    ("strategies/split_or_test.pile", SPLIT_OR_TEST),
];
