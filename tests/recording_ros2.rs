//! Issue 18: `pile serve-sim --record` and `pile run --robot ros2 --record` (two processes over
//! DDS on loopback) write recordings of the same frames, bit for bit.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use pile::recording::{ReadOptions, RecordingError, read_frames};

const PILE: &str = env!("CARGO_BIN_EXE_pile");

/// Kills serve-sim if the test ends before it does.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn serve_sim_and_a_ros2_run_record_the_same_frames() {
    // A domain of its own (other ROS 2 tests use 100-219).
    let domain = (220 + std::process::id() % 12).to_string();
    let dir = std::env::temp_dir().join(format!("pile-recording-ros2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (served, run) = (dir.join("served.mcap"), dir.join("run.mcap"));
    let scene = ["--scene", "scenes/demo.toml", "--seed", "3"];
    // Three cycles of fixed pushing: 4 captures and 3 goals.
    let mut serve = Guard(
        Command::new(PILE)
            .arg("serve-sim")
            .args(scene)
            .args([
                "--downscale",
                "4",
                "--max-requests",
                "7",
                "--max-seconds",
                "120",
            ])
            .arg("--record")
            .arg(&served)
            .env("ROS_DOMAIN_ID", &domain)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let mut lines = BufReader::new(serve.0.stdout.take().unwrap()).lines();
    let ready = lines.next().unwrap().unwrap();
    assert!(ready.starts_with("serve-sim: ready"), "{ready}");
    let out = Command::new(PILE)
        .args(["run", "strategies/fixed.pile", "--robot", "ros2"])
        .args(["--robot-config", "ros2/serve-sim.toml"])
        .args(scene)
        .args(["--max-cycles", "3", "--quiet", "--json", "--record"])
        .arg(&run)
        .env("ROS_DOMAIN_ID", &domain)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let t = Instant::now();
    while serve.0.try_wait().unwrap().is_none() {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "serve-sim did not stop"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    assert!(
        rest.iter().any(|l| l.contains("stopped after 7 requests")),
        "{rest:?}"
    );

    let options = ReadOptions::default();
    let frames = [0, 1, 2, 3];
    let a = read_frames(&served, &frames, &options).unwrap();
    let b = read_frames(&run, &frames, &options).unwrap();
    for (i, (a, b)) in a.iter().zip(&b).enumerate() {
        assert_eq!(a.intrinsics, b.intrinsics, "frame {i}");
        assert_eq!(a.rgb, b.rgb, "frame {i}");
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.depth), bits(&b.depth), "frame {i}");
        assert_eq!(a.camera_pose, b.camera_pose, "frame {i}");
    }
    for path in [&served, &run] {
        let e = read_frames(path, &[4], &options).unwrap_err();
        assert!(
            matches!(e, RecordingError::NoSuchFrame { frames: 4, .. }),
            "{e:?}"
        );
    }
}
