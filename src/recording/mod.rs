//! Recordings in the robotics ecosystem's format: MCAP files in the rosbag2 layout.
//!
//! [`McapRecorder`] writes an episode as `pile run --record out.mcap` (and `pile serve-sim
//! --record`) does: per observation `sensor_msgs/msg/Image` colour (`rgb8`) and depth
//! (`32FC1`, metres), `sensor_msgs/msg/CameraInfo`, the camera pose as
//! `geometry_msgs/msg/PoseStamped` and on `/tf`; per cycle the trace events as JSON
//! (`std_msgs/msg/String` on `/pile/trace`) and `visualization_msgs/msg/MarkerArray`s of the
//! units, the target and the planned push or grasp (`/pile/markers`), every message stamped
//! with robot time. Foxglove, `ros2 bag info` / `ros2 bag play`, Python's `rosbags` and
//! `mcap` read it.
//!
//! [`read_frames`] reads observations back from any rosbag2 MCAP file whose topics carry
//! images and camera info, for `pile perceive rec.mcap --frame N` and `pile compare rec.mcap
//! --before N --after M`.
//!
//! ```no_run
//! use pile::recording::{Compression, McapRecorder, ReadOptions, Topics, read_frames};
//! # fn obs() -> pile::observation::Observation { unimplemented!() }
//! let mut rec = McapRecorder::create("out.mcap".as_ref(), &Topics::default(), Compression::Zstd)?;
//! rec.observation(0.0, &obs(), None);
//! let stats = rec.finish()?;
//! let frames = read_frames(&stats.path, &[0], &ReadOptions::default())?;
//! assert_eq!(frames[0].rgb, obs().rgb);
//! # Ok::<(), pile::recording::RecordingError>(())
//! ```
//!
//! | file | concept |
//! |---|---|
//! | `msgs.rs` | `ros2msg` schema texts, the CDR structs ROS 2 messages need, CDR encoding |
//! | `write.rs` | `McapRecorder`: channels, messages, the rosbag2 metadata, statistics |
//! | `markers.rs` | units, target, push and grasp as a `MarkerArray` |
//! | `metadata.rs` | the QoS profiles and the rosbag2 `metadata.yaml` a recording carries |
//! | `read.rs` | frames of a recording: colour, depth paired by stamp, camera info, pose |
//! | `cli.rs` | `pile perceive` and `pile compare` on a recording |
//! | `error.rs` | `RecordingError`: each names the file and the problem |

pub mod cli;
mod error;
pub mod markers;
mod metadata;
pub mod msgs;
mod read;
mod write;

pub use error::RecordingError;
pub use read::{ReadOptions, mcap_file, read_frames};
pub use write::{Compression, McapRecorder, RecordingStats};

use crate::robot::ros2::Ros2Config;

/// Topic of the camera pose as a transform (table -> camera optical frame).
pub const TF_TOPIC: &str = "/tf";
/// Topic of the trace events (JSON in `std_msgs/msg/String`).
pub const TRACE_TOPIC: &str = "/pile/trace";
/// Topic of the scene markers.
pub const MARKERS_TOPIC: &str = "/pile/markers";
/// The ROS 2 distribution whose message definitions a recording uses.
pub const ROS_DISTRO: &str = "jazzy";

/// The camera topics of a recording, written and read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topics {
    /// Colour images.
    pub color: String,
    /// Depth images registered to colour.
    pub depth: String,
    /// Camera info of the colour camera.
    pub camera_info: String,
    /// Camera pose in the table frame (`PoseStamped`), if any.
    pub camera_pose: Option<String>,
}

impl Topics {
    /// The names of a robot configuration (what `pile run --robot ros2` subscribes to).
    pub fn from_config(config: &Ros2Config) -> Topics {
        Topics {
            color: config.color_topic.clone(),
            depth: config.depth_topic.clone(),
            camera_info: config.camera_info_topic.clone(),
            camera_pose: config.camera_pose_topic.clone(),
        }
    }
}

impl Default for Topics {
    /// The PR2 preset's names.
    fn default() -> Self {
        Topics::from_config(&Ros2Config::pr2())
    }
}
