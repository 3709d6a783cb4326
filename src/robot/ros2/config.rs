//! What the ROS 2 backend connects to: topic, action and service names, timeouts, the camera
//! pose and the robot's workspace. The defaults fit a PR2 with its head-mounted Kinect.

use std::time::Duration;

use nalgebra::Isometry3;

use crate::robot::Workspace;

/// Options of [`Ros2Robot`](super::Ros2Robot). Every field has a default ([`Ros2Config::default`]).
#[derive(Debug, Clone)]
pub struct Ros2Config {
    /// ROS domain id; `None` reads `ROS_DOMAIN_ID` (0 when unset).
    pub domain_id: Option<u16>,
    /// Node name of the backend.
    pub node_name: String,
    /// Colour image topic (`sensor_msgs/Image`, `rgb8` or `bgr8`).
    pub color_topic: String,
    /// Depth image topic (`sensor_msgs/Image`, `32FC1` metres or `16UC1` millimetres),
    /// registered to the colour camera.
    pub depth_topic: String,
    /// Camera info of the colour camera (`sensor_msgs/CameraInfo`).
    pub camera_info_topic: String,
    /// Push action (`pile_msgs/action/Push`).
    pub push_action: String,
    /// Grasp-and-place action (`pile_msgs/action/GraspAndPlace`).
    pub grasp_action: String,
    /// QoS of the image, depth and camera info subscriptions.
    pub sensor_qos: SensorQos,
    /// A capture service (`pile_msgs/srv/Capture`) to call before each observation, for robots
    /// that publish frames on demand (`pile serve-sim`); `None` for a streaming camera.
    pub capture_service: Option<String>,
    /// Topic of the camera pose in the table frame (`geometry_msgs/PoseStamped`), if any.
    pub camera_pose_topic: Option<String>,
    /// A fixed camera-to-table transform (calibration); overrides `camera_pose_topic`. Without
    /// either, observations carry no pose and perception fits the table plane.
    pub camera_pose: Option<Isometry3<f64>>,
    /// The workspace the guard enforces before any goal is sent.
    pub workspace: Workspace,
    /// Largest gripper opening, metres.
    pub max_opening: f64,
    /// How long to wait for an action server or service to appear.
    pub connect_timeout: Duration,
    /// How long to wait for a complete, fresh frame.
    pub image_timeout: Duration,
    /// Oldest acceptable frame (streaming cameras), measured against this machine's clock.
    pub max_image_age: Duration,
    /// Largest stamp difference between the colour and depth image of one frame.
    pub pair_tolerance: Duration,
    /// How long a push may take, from sending the goal to its result.
    pub push_timeout: Duration,
    /// How long a grasp-and-place may take.
    pub grasp_timeout: Duration,
    /// How long the robot may take to accept or reject a goal: a live action server answers
    /// at once, so a robot that went away is noticed here, not after the whole push timeout.
    pub accept_timeout: Duration,
    /// Once a goal's first feedback arrived, the longest silence before the robot counts as
    /// gone (`pile serve-sim` sends feedback every 0.2 s while it moves). A robot that sends
    /// no feedback at all is bounded by the push and grasp timeouts alone.
    pub feedback_timeout: Duration,
    /// After a goal timed out: how long to wait for the answer to the cancel request that pile
    /// sends before it reports the timeout.
    pub cancel_timeout: Duration,
}

impl Ros2Config {
    /// PR2 head Kinect topic names, `/pile/push` and `/pile/grasp_and_place`.
    pub fn pr2() -> Ros2Config {
        Ros2Config {
            domain_id: None,
            node_name: "pile".into(),
            color_topic: "/head_mount_kinect/rgb/image_rect_color".into(),
            depth_topic: "/head_mount_kinect/depth_registered/image_rect".into(),
            camera_info_topic: "/head_mount_kinect/rgb/camera_info".into(),
            push_action: "/pile/push".into(),
            grasp_action: "/pile/grasp_and_place".into(),
            sensor_qos: SensorQos::SensorData,
            capture_service: None,
            camera_pose_topic: Some("/pile/camera_pose".into()),
            camera_pose: None,
            workspace: Workspace::DEFAULT,
            max_opening: 0.09,
            connect_timeout: Duration::from_secs(10),
            image_timeout: Duration::from_secs(10),
            max_image_age: Duration::from_secs(2),
            pair_tolerance: Duration::from_millis(40),
            push_timeout: Duration::from_secs(60),
            grasp_timeout: Duration::from_secs(120),
            accept_timeout: Duration::from_secs(5),
            feedback_timeout: Duration::from_secs(3),
            cancel_timeout: Duration::from_secs(5),
        }
    }

    /// What `pile serve-sim` serves: the same names plus the capture service.
    pub fn serve_sim() -> Ros2Config {
        Ros2Config {
            capture_service: Some(CAPTURE_SERVICE.into()),
            sensor_qos: SensorQos::Latched,
            ..Ros2Config::pr2()
        }
    }

    /// The domain id in force: the configured one, else `ROS_DOMAIN_ID`, else 0.
    pub fn domain(&self) -> u16 {
        self.domain_id.unwrap_or_else(env_domain_id)
    }
}

impl Default for Ros2Config {
    fn default() -> Self {
        Ros2Config::pr2()
    }
}

/// How the backend subscribes to frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorQos {
    /// Best effort, volatile, last sample: matches every camera driver (ROS 2 sensor data).
    SensorData,
    /// Reliable, transient-local, last sample: no lost fragments, and a frame published just
    /// before the subscription matched still arrives (`pile serve-sim` publishes so).
    Latched,
}

/// The capture service `pile serve-sim` offers.
pub const CAPTURE_SERVICE: &str = "/pile/capture";

/// `ROS_DOMAIN_ID` from the environment, 0 when unset or not a number in 0..=232.
pub fn env_domain_id() -> u16 {
    std::env::var("ROS_DOMAIN_ID")
        .ok()
        .and_then(|v| v.trim().parse::<u16>().ok())
        .filter(|d| *d <= 232)
        .unwrap_or(0)
}
