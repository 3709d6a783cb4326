//! Planning (Sec. IV): turning a strategy's push or grasp into a motion, from the
//! footprints of the spatial units on the table plane.

mod aim;
pub mod geometry;
mod grasp;
mod joint;
mod layers;
#[cfg(test)]
mod modes_tests;
mod push;

pub use aim::{Line, principal_axes};
pub use geometry::{Bounds, Footprint};
pub use grasp::{GraspPlan, GraspPlanner};
pub use joint::{Joint, weakest_joint};
pub use layers::{Layers, layers};
pub use push::{Heights, MIN_PUSH, PushPlan, PushPlanner, Surroundings};

/// Why no motion could be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum PlanError {
    /// The target's footprint is not a polygon.
    #[error("the target's footprint has {points} points; a push needs a polygon")]
    #[diagnostic(code(pile::plan::footprint))]
    DegenerateFootprint {
        /// Vertices it has.
        points: usize,
    },
    /// Every sampled contact is blocked or would leave the workspace.
    #[error("no feasible push: all {samples} contacts are blocked or leave the workspace")]
    #[diagnostic(
        code(pile::plan::no_push),
        help(
            "the target is boxed in by its neighbours or the workspace edge; a grasp, or a push of another unit, may free it"
        )
    )]
    NoFeasiblePush {
        /// Contacts tried.
        samples: usize,
    },
}
