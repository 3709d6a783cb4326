//! Experiments: scoring grasps by the paper's Table I and episodes by its Table II.

mod outcome;

pub use outcome::{GraspRecord, Outcome, OutcomeCounts, Summary};
