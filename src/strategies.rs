//! The shipped strategies (`strategies/*.pile`), embedded so that `pile` runs them by name.

/// Grasping only (Sec. VI-A(1)).
pub const GRASP_ONLY: &str = include_str!("../strategies/grasp_only.pile");
/// Fixed pushing and grasping (Sec. VI-A(2)).
pub const FIXED: &str = include_str!("../strategies/fixed.pile");
/// Adaptive interaction (Sec. VI-A(3)).
pub const ADAPTIVE: &str = include_str!("../strategies/adaptive.pile");
/// Adaptive interaction with shape-based perception (Sec. VI-D).
pub const SHAPE_BASED: &str = include_str!("../strategies/shape_based.pile");

/// Every shipped strategy file: (file name, text).
pub const ALL: &[(&str, &str)] = &[
    ("strategies/grasp_only.pile", GRASP_ONLY),
    ("strategies/fixed.pile", FIXED),
    ("strategies/adaptive.pile", ADAPTIVE),
    ("strategies/shape_based.pile", SHAPE_BASED),
];
