//! Wire types: serde structs laid out exactly as the ROS 2 messages they stand for, so that
//! their CDR encoding is the one `rosidl` generates (field order is the wire order).
//!
//! `sensor_msgs` and `geometry_msgs` shapes come from the ROS 2 message definitions; the
//! `pile_msgs` ones from `ros2/pile_msgs/` in this repository.

use ros2_client::Message;
use serde::{Deserialize, Serialize};

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// The time nearest to `seconds` (rounded to the nanosecond).
    pub fn from_seconds(seconds: f64) -> Time {
        let ns = (seconds * 1e9).round() as i64;
        Time {
            sec: ns.div_euclid(1_000_000_000) as i32,
            nanosec: ns.rem_euclid(1_000_000_000) as u32,
        }
    }

    /// Seconds as a float.
    pub fn seconds(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Capture time.
    pub stamp: Time,
    /// Coordinate frame of the data.
    pub frame_id: String,
}

/// `sensor_msgs/Image`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Image {
    /// Stamp and optical frame.
    pub header: Header,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// Pixel encoding: `rgb8`, `bgr8`, `32FC1` (metres) or `16UC1` (millimetres) here.
    pub encoding: String,
    /// 1 if multi-byte values are big-endian.
    pub is_bigendian: u8,
    /// Bytes per row.
    pub step: u32,
    /// `step * height` bytes.
    pub data: Vec<u8>,
}
impl Message for Image {}

/// `sensor_msgs/RegionOfInterest`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RegionOfInterest {
    /// Left column.
    pub x_offset: u32,
    /// Top row.
    pub y_offset: u32,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// Whether the region is rectified.
    pub do_rectify: bool,
}

/// `sensor_msgs/CameraInfo`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    /// Stamp and optical frame.
    pub header: Header,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// `plumb_bob` etc.
    pub distortion_model: String,
    /// Distortion coefficients.
    pub d: Vec<f64>,
    /// Intrinsic matrix, row-major: fx 0 cx / 0 fy cy / 0 0 1.
    pub k: [f64; 9],
    /// Rectification rotation.
    pub r: [f64; 9],
    /// Projection matrix, 3 x 4 row-major.
    pub p: [f64; 12],
    /// Horizontal binning.
    pub binning_x: u32,
    /// Vertical binning.
    pub binning_y: u32,
    /// Region of interest.
    pub roi: RegionOfInterest,
}
impl Message for CameraInfo {}

/// `geometry_msgs/Point` (also used for `geometry_msgs/Vector3`, which has the same layout).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// z, metres.
    pub z: f64,
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// i component.
    pub x: f64,
    /// j component.
    pub y: f64,
    /// k component.
    pub z: f64,
    /// Real component.
    pub w: f64,
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Translation.
    pub position: Point,
    /// Rotation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/PoseStamped`: here the camera's optical frame in the table frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp; `frame_id` is the table frame.
    pub header: Header,
    /// Camera-to-table transform.
    pub pose: Pose,
}
impl Message for PoseStamped {}

/// `pile_msgs/action/Push` goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushGoal {
    /// Fingertip start, table frame (z ignored).
    pub start: Point,
    /// Direction in the table plane (z ignored).
    pub direction: Point,
    /// Travel, metres.
    pub length: f64,
    /// Fingertip height, metres.
    pub height: f64,
}
impl Message for PushGoal {}

/// `pile_msgs/action/Push` result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushResult {
    /// False if the push was not carried out.
    pub success: bool,
    /// Why not.
    pub message: String,
    /// Whether the gripper touched anything.
    pub contact: bool,
    /// Robot time taken, seconds.
    pub duration: f64,
}
impl Message for PushResult {}

/// Feedback of both pile actions: fraction done.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// 0..1.
    pub progress: f32,
}
impl Message for Progress {}

/// `pile_msgs/action/GraspAndPlace` goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspGoal {
    /// Grasp centre, table frame.
    pub center: Point,
    /// Closing direction about z, radians.
    pub yaw: f64,
    /// Opening before the descent, metres.
    pub opening: f64,
    /// Arrangement slot, or -1 for the robot's choice.
    pub place_slot: i32,
}
impl Message for GraspGoal {}

/// `pile_msgs/action/GraspAndPlace` result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspResult {
    /// False if the grasp was not carried out.
    pub success: bool,
    /// Why not.
    pub message: String,
    /// Finger signal: true = nothing between the fingers.
    pub fingers_closed_fully: bool,
    /// Finger distance after closing and lifting, metres.
    pub final_opening: f64,
    /// Where the gripper released.
    pub placed_at: Point,
    /// Robot time taken, seconds.
    pub duration: f64,
}
impl Message for GraspResult {}

/// `pile_msgs/srv/Capture` request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaptureRequest {
    /// Request number.
    pub seq: u32,
}
impl Message for CaptureRequest {}

/// `pile_msgs/srv/Capture` response.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaptureResponse {
    /// Stamp of the published frame.
    pub stamp: Time,
}
impl Message for CaptureResponse {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_round_trips_to_the_nanosecond() {
        for s in [0.0, 1.5, 12.345_678_901, 1_765_000_000.25] {
            let t = Time::from_seconds(s);
            assert!(t.nanosec < 1_000_000_000);
            assert!((t.seconds() - s).abs() < 1e-6, "{s} -> {t:?}");
        }
        assert_eq!(
            Time::from_seconds(2.000_000_001),
            Time { sec: 2, nanosec: 1 }
        );
    }
}
