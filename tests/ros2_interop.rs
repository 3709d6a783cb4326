//! Interoperability with a DDS implementation not written in Rust: Cyclone DDS (the PyPI
//! wheel `cyclonedds`, installed by `scripts/setup-ros2.sh`) publishes sensor_msgs-shaped
//! Image and CameraInfo under ROS 2 topic and type names, and the backend receives and
//! decodes them; frames stamped in the past are a stale-image error.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use nalgebra::{Isometry3, Point2, Vector2};
use pile::robot::PushCommand;
use pile::robot::ros2::{Ros2Config, Ros2Error, Ros2Robot};

/// Kills the publisher when the test is done with it.
struct Publisher(Child);

impl Drop for Publisher {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn domain(offset: u32) -> u16 {
    (100 + (std::process::id() + offset) % 120) as u16
}

fn publish(domain: u16, prefix: &str, age: f64) -> Publisher {
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let probe = Command::new(&python)
        .args(["-c", "import cyclonedds"])
        .status();
    assert!(
        probe.is_ok_and(|s| s.success()),
        "Python's cyclonedds is missing: run scripts/setup-ros2.sh"
    );
    let child = Command::new(python)
        .arg("tests/ros2/publish_frames.py")
        .args([
            domain.to_string(),
            prefix.to_string(),
            age.to_string(),
            "40".into(),
        ])
        .stdout(Stdio::null())
        .spawn()
        .expect("start the cyclonedds publisher");
    Publisher(child)
}

fn config(domain: u16, prefix: &str) -> Ros2Config {
    Ros2Config {
        domain_id: Some(domain),
        color_topic: format!("/{prefix}/color"),
        depth_topic: format!("/{prefix}/depth"),
        camera_info_topic: format!("/{prefix}/camera_info"),
        camera_pose_topic: None,
        camera_pose: Some(Isometry3::translation(0.0, 0.0, 1.0)),
        ..Ros2Config::pr2()
    }
}

#[test]
fn cyclonedds_frames_are_received_and_decoded() {
    let domain = domain(0);
    let _publisher = publish(domain, "interop", 0.0);
    let mut cfg = config(domain, "interop");
    cfg.image_timeout = Duration::from_secs(30);
    let mut robot = Ros2Robot::connect(cfg).unwrap();
    let t = Instant::now();
    let obs = robot.try_observe().unwrap();
    eprintln!("first cyclonedds frame after {:?}", t.elapsed());
    let i = obs.intrinsics;
    assert_eq!(
        (i.width, i.height, i.fx, i.fy, i.cx, i.cy),
        (64, 48, 52.5, 52.5, 31.5, 23.5)
    );
    for v in 0..48u32 {
        for u in 0..64u32 {
            let k = obs.index(u, v);
            assert_eq!(obs.rgb[k], [u as u8, v as u8, 200], "({u}, {v})");
            let d = obs.depth[k];
            if u == v {
                assert!(d.is_nan(), "({u}, {v}): {d}");
            } else {
                assert_eq!(d, (0.5 + 0.01 * f64::from(u)) as f32, "({u}, {v})");
            }
        }
    }
    assert_eq!(obs.camera_pose, Some(Isometry3::translation(0.0, 0.0, 1.0)));
    // Streaming camera: the stamp is the publisher's clock, seconds since the epoch.
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap();
    assert!((now.as_secs_f64() - obs.stamp).abs() < 5.0);
    // A second frame is a newer one.
    let again = robot.try_observe().unwrap();
    assert!(again.stamp >= obs.stamp);
}

#[test]
fn stale_cyclonedds_frames_are_a_typed_error_and_end_the_episode() {
    let domain = domain(1);
    let _publisher = publish(domain, "stale", 30.0);
    let mut cfg = config(domain, "stale");
    cfg.image_timeout = Duration::from_secs(8);
    cfg.connect_timeout = Duration::from_secs(1);
    let mut robot = Ros2Robot::connect(cfg).unwrap();
    let err = robot.try_observe().unwrap_err();
    let Ros2Error::StaleImage { age, max_age } = err else {
        panic!("{err}")
    };
    assert!((25.0..40.0).contains(&age), "{age}");
    assert_eq!(max_age, 2.0);
    let push = PushCommand {
        start: Point2::new(0.0, 0.0),
        direction: Vector2::new(1.0, 0.0),
        length: 0.02,
        height: 0.01,
    };
    let err = robot.try_push(&push).unwrap_err();
    assert!(matches!(err, Ros2Error::AfterFailure(_)), "{err}");
}
