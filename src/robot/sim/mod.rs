//! The simulated tabletop: rapier3d physics, a ray-cast RGB-D camera and a PR2-like gripper.
//!
//! A [`Scene`] file describes the pile; [`pile::build`] drops and settles it in a
//! [`SimWorld`]; [`SimRobot`] drives the world through the [`Robot`](crate::robot::Robot)
//! trait and keeps the ground truth (item states, grasp outcomes) for scoring.

pub mod assets;
pub mod camera;
mod error;
pub mod gripper;
pub mod material;
pub mod mesh;
pub mod noise;
pub mod pile;
mod render_cmd;
mod robot;
pub mod scene;
mod scene_reader;
mod time;
pub mod truth;
pub mod world;

pub use camera::Camera;
pub use error::SimError;
pub use render_cmd::{RenderReport, render_command};
pub use robot::SimRobot;
pub use scene::Scene;
pub use time::{ActionTimes, RobotClock};
pub use truth::{GraspTruth, InstanceImage, ItemId, ItemState, ItemTruth, LostReason};
pub use world::SimWorld;

impl SimWorld {
    /// Loads a scene file and builds its settled pile.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<SimWorld, SimError> {
        let scene = Scene::load(path)?;
        Ok(pile::build(&scene)?.0)
    }

    /// Renders one frame: the observation perception gets.
    pub fn render(&mut self) -> crate::observation::Observation {
        self.render_with_truth().0
    }

    /// Renders one frame with its instance-id image (ground truth, for evaluation only).
    /// Each call is a new frame with fresh sensor noise; the sequence is seeded.
    pub fn render_with_truth(&mut self) -> (crate::observation::Observation, InstanceImage) {
        let out = camera::render(self, self.frame);
        self.frame += 1;
        out
    }
}
