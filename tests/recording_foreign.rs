//! Issue 18: recordings pile did not write. Python's `rosbags` writes a synthetic rosbag2 (a
//! table seen from above with two boxes, `bgr8` colour, `16UC1` depth, another robot's topic
//! names, no camera pose) and `pile perceive` / `pile compare` read it; the same bag with a
//! colour encoding pile does not read, or without camera info, is a clear error.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const PILE: &str = env!("CARGO_BIN_EXE_pile");
const TOPICS: [&str; 6] = [
    "--color-topic",
    "/camera/color/image_raw",
    "--depth-topic",
    "/camera/depth/image_raw",
    "--camera-info-topic",
    "/camera/color/camera_info",
];

/// `python3`, or `None` (the test is skipped with a message) when there is none.
fn python() -> Option<String> {
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    if Command::new(&python).arg("--version").output().is_err() {
        eprintln!("skipped: {python} not found (the bags are written by Python's rosbags)");
        return None;
    }
    let probe = Command::new(&python)
        .args(["-c", "import rosbags, numpy"])
        .status()
        .unwrap();
    assert!(
        probe.success(),
        "Python's rosbags is missing: run scripts/setup"
    );
    Some(python)
}

/// A bag written by `tests/recording/write_rosbag.py` with `args`; its directory.
fn bag(python: &str, name: &str, args: &[&str]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-rosbag-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(python)
        .arg("tests/recording/write_rosbag.py")
        .arg(&dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir
}

fn pile(args: &[&str], path: &Path) -> Output {
    Command::new(PILE)
        .arg(args[0])
        .arg(path)
        .args(&args[1..])
        .args(TOPICS)
        .output()
        .unwrap()
}

#[test]
fn pile_perceive_reads_a_bag_written_by_rosbags() {
    let Some(python) = python() else { return };
    let dir = bag(&python, "ok", &[]);
    // The rosbag2 directory and its .mcap file both work.
    let file = pile::recording::mcap_file(&dir).unwrap();
    for input in [&dir, &file] {
        let out = pile(&["perceive", "--json", "--frame", "0"], input);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{stderr}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let units = v["units"].as_array().unwrap();
        assert_eq!(units.len(), 2, "{v}");
        for u in units {
            // Boxes 8 cm tall, seen from 0.7 m above the table.
            let h = u["height"].as_f64().unwrap();
            assert!((h - 0.08).abs() < 0.01, "{u}");
        }
    }
    // Frame 1 has the first box (unit 0) moved 6 px.
    let out = pile(
        &[
            "compare", "--before", "0", "--after", "1", "--target", "0", "--json",
        ],
        &file,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["topology"], "matched", "{v}");
    let moved = v["tracked_motion_px"].as_f64().unwrap();
    assert!((moved - 6.0).abs() < 1.5, "{v}");
    // Without the topic names, the error lists what the file has.
    let out = Command::new(PILE)
        .arg("perceive")
        .arg(&file)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("no colour topic `/head_mount_kinect/rgb/image_rect_color`")
            && stderr.contains("/camera/color/image_raw (sensor_msgs/msg/Image)")
            && stderr.contains("help: name the topic with --color-topic"),
        "{stderr}"
    );
    // A frame past the end.
    let out = pile(&["perceive", "--frame", "2"], &file);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("no frame 2: the recording has 2 frames"),
        "{stderr}"
    );
}

#[test]
fn a_wrong_encoding_and_a_missing_camera_info_are_clear_errors() {
    let Some(python) = python() else { return };
    let dir = bag(&python, "mono", &["--color-encoding", "mono8"]);
    let out = pile(&["perceive"], &dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("topic `/camera/color/image_raw`, message 0: image encoding `mono8`, expected rgb8 or bgr8")
            && !stderr.contains("panicked"),
        "{stderr}"
    );
    let dir = bag(&python, "noinfo", &["--no-camera-info"]);
    let out = pile(&["perceive"], &dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("no camera info: topic `/camera/color/camera_info`")
            && stderr.contains(".mcap")
            && !stderr.contains("panicked"),
        "{stderr}"
    );
}
