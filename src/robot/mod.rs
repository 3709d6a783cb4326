//! Robot backends: the [`Robot`] trait the interaction loop drives, and its implementations.
//!
//! A backend observes the table as an [`Observation`](crate::observation::Observation), pushes
//! with the closed gripper and grasps-and-places top-down. Every backend guards its
//! [`Workspace`]: a motion that would leave it is refused with
//! [`RobotError::OutsideWorkspace`] before anything moves. The simulator lives in [`sim`].

mod command;
mod error;
pub mod ros2;
pub mod sim;
mod workspace;

pub use command::{GraspCommand, GraspReport, PushCommand, PushReport};
pub use error::RobotError;
pub use workspace::Workspace;

use nalgebra::Point2;
use std::collections::BTreeSet;

use crate::observation::Observation;

/// A robot that can look at the pile, push it and grasp from it.
///
/// Implemented by the simulator ([`sim::SimRobot`]) and by the ROS 2 backend. Methods take
/// `&mut self` because each action changes the world and advances the robot's clock.
pub trait Robot {
    /// Captures one RGB-D frame of the table.
    fn observe(&mut self) -> Result<Observation, RobotError>;

    /// Pushes in a straight line with the closed gripper; refused outside the workspace.
    fn push(&mut self, command: &PushCommand) -> Result<PushReport, RobotError>;

    /// Grasps top-down, lifts, carries to the next arrangement slot and releases.
    fn grasp_and_place(&mut self, command: &GraspCommand) -> Result<GraspReport, RobotError>;

    /// Looks at the arrangement area after a grasp-and-place released at `at` (table
    /// frame): an RGB-D frame with its camera pose, for counting by perception where finger
    /// closure cannot tell (see [`crate::perception::Placement`]). `None`: this robot cannot
    /// look there, and finger closure alone counts.
    fn look_at_placement(&mut self, _at: Point2<f64>) -> Result<Option<Observation>, RobotError> {
        Ok(None)
    }

    /// The workspace that the guard enforces.
    fn workspace(&self) -> Workspace;

    /// Largest gripper opening, metres (inner finger distance).
    fn max_opening(&self) -> f64;

    /// Robot time spent so far, seconds (simulated, or wall time on a real robot).
    fn elapsed(&self) -> f64;

    /// Ground truth for scoring, where the backend has it (the simulator does, a real robot
    /// does not). Never given to perception or to strategies.
    fn ground_truth(&self) -> Option<&dyn GroundTruth> {
        None
    }
}

/// What a simulated backend knows about its items, for scoring grasps by Table I.
pub trait GroundTruth {
    /// Items in the scene at the start.
    fn item_count(&self) -> usize;
    /// The items that show in these pixels of the last observation (indices into its image),
    /// each covering at least `min_fraction` of them.
    fn items_in_pixels(&self, pixels: &[u32], min_fraction: f64) -> BTreeSet<u32>;
    /// Items delivered to the arrangement area by the last grasp-and-place.
    fn last_grasp_placed(&self) -> BTreeSet<u32>;
    /// Items lost so far (Table I, vii).
    fn lost_items(&self) -> BTreeSet<u32>;
}
