//! The simulated tabletop: rapier3d physics, a ray-cast RGB-D camera and a PR2-like gripper.
//!
//! A [`Scene`] file describes the pile; [`pile::build`] drops and settles it in a
//! [`SimWorld`]; [`SimRobot`] drives the world through the [`Robot`](crate::robot::Robot)
//! trait and keeps the ground truth (item states, grasp outcomes) for scoring.
//!
//! Frames: the table frame has its origin on the table top at the workspace centre, z up;
//! the head camera stands behind the table's -x edge. The arrangement area, where grasped
//! items are placed in a grid, lies beside the workspace at negative y.
//!
//! | file | concept |
//! |---|---|
//! | `scene.rs`, `scene_reader.rs` | scene TOML, validated key by key |
//! | `pile.rs` | dropping items into a disc and settling |
//! | `world.rs` | the rapier world, table, items, collision shapes |
//! | `assets.rs`, `mesh.rs`, `material.rs` | OBJ/MTL/texture loading, primitives, surface colour |
//! | `camera.rs`, `noise.rs` | ray-cast RGB-D rendering, Kinect noise model |
//! | `gripper.rs` | the PR2-like gripper bodies and motions |
//! | `robot.rs`, `truth.rs`, `time.rs` | `SimRobot`, ground truth, robot time |
//!
//! ```
//! use nalgebra::{Point2, Vector2};
//! use pile::robot::sim::SimRobot;
//! use pile::robot::{PushCommand, Robot};
//!
//! let mut sim = SimRobot::from_file("scenes/demo.toml", None)?;
//! // The interaction loop only needs the trait.
//! let robot: &mut dyn Robot = &mut sim;
//! let frame = robot.observe()?;
//! assert_eq!(frame.rgb.len(), 640 * 480);
//! let push = PushCommand {
//!     start: Point2::new(-0.12, 0.0),
//!     direction: Vector2::new(1.0, 0.0),
//!     length: 0.1,
//!     height: 0.015,
//! };
//! robot.push(&push)?;
//! assert!(robot.elapsed() > 0.0);
//! // Ground truth is on the concrete type only.
//! assert_eq!(sim.items_in_pile().len() + sim.lost_items().len(), 5);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod assets;
pub mod camera;
mod error;
pub mod gripper;
mod hull;
pub mod material;
pub mod mesh;
pub mod noise;
pub mod pile;
mod render_cmd;
mod robot;
pub mod scene;
mod scene_reader;
mod silhouette;
mod time;
pub mod truth;
pub mod world;

pub use camera::Camera;
pub use error::SimError;
pub use render_cmd::{RenderReport, render_command, write_images};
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
        let mut cache = std::mem::take(&mut self.render_cache);
        let out = camera::render_cached(self, &mut cache, self.frame);
        self.render_cache = cache;
        self.frame += 1;
        out
    }
}
