//! The ROS 2 backend: [`Ros2Robot`] drives a real robot (or `pile serve-sim`) through the
//! [`Robot`](crate::robot::Robot) trait, and [`serve_sim`] serves the simulator as such a robot.
//!
//! Frames arrive as `sensor_msgs/Image` (colour and registered depth) and
//! `sensor_msgs/CameraInfo`; the camera pose in the table frame is a parameter or a
//! `geometry_msgs/PoseStamped` topic. Pushes and grasps are the `pile_msgs` actions `Push` and
//! `GraspAndPlace` (interface package in `ros2/pile_msgs/`). Built on `ros2-client` (RustDDS),
//! so no ROS installation is needed on pile's side; `ROS_DOMAIN_ID` is honoured.
//!
//! ```no_run
//! use pile::robot::Robot;
//! use pile::robot::ros2::{Ros2Config, Ros2Robot};
//!
//! // Against `pile serve-sim`: frames on request, the simulator's names.
//! let mut robot = Ros2Robot::connect(Ros2Config::serve_sim())?;
//! // The interaction loop only needs the trait.
//! let robot: &mut dyn Robot = &mut robot;
//! let frame = robot.observe()?;
//! assert_eq!(frame.rgb.len(), (frame.intrinsics.width * frame.intrinsics.height) as usize);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! | file | concept |
//! |---|---|
//! | `config.rs` | names, QoS, timeouts, camera pose, workspace |
//! | `config_file.rs` | the same from a TOML robot configuration file |
//! | `msgs.rs` | the wire types, laid out as the ROS 2 messages |
//! | `image.rs` | Observation <-> Image / CameraInfo / Pose |
//! | `node.rs` | participant, node and spinner, QoS profiles, bounded waits |
//! | `frames.rs` | collecting one frame from the topics, stale frames |
//! | `calls.rs` | one action goal or service call, every wait bounded |
//! | `robot.rs` | `Ros2Robot`: the Robot trait over topics and actions |
//! | `serve.rs` | `serve_sim`: the simulator as a ROS 2 robot |

mod calls;
mod config;
mod config_file;
mod error;
mod frames;
pub mod image;
pub mod msgs;
mod node;
mod robot;
mod serve;

pub use config::{CAPTURE_SERVICE, Ros2Config, SensorQos, env_domain_id};
pub use error::{CancelOutcome, Ros2Error};
pub use node::{action_client_qos, action_server_qos, latched as latched_qos, service_qos};
pub use robot::Ros2Robot;
pub use serve::{
    CAMERA_FRAME, ServeOptions, ServeReport, ServeStop, SimServer, TABLE_FRAME, serve_sim,
};
