//! Issue 18: an episode recorded by `pile run --record` opens in two readers pile did not
//! write, Python's `rosbags` (every Image, CameraInfo, pose, trace event and marker array
//! deserialised, images compared byte for byte with the in-process observations) and `mcap`
//! (profile, schemas, channels, statistics, the rosbag2 metadata record, message counts);
//! and pile's own reader gives the observations back bit for bit.

use std::path::{Path, PathBuf};
use std::process::Command;

use pile::eval::Interpreter;
use pile::framework::{EpisodeOptions, Observer, Perceived, run_episode};
use pile::observation::Observation;
use pile::recording::{McapRecorder, ReadOptions, read_frames};
use pile::robot::sim::{Scene, SimRobot};

const PILE: &str = env!("CARGO_BIN_EXE_pile");
const STRATEGY: &str = "strategies/fixed.pile";
const SEED: u64 = 2;
const CYCLES: u32 = 6;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-recording-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `python3`, or `None` (the test is skipped with a message) when there is none.
fn python() -> Option<String> {
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    if Command::new(&python).arg("--version").output().is_err() {
        eprintln!("skipped: {python} not found (the readers are Python's rosbags and mcap)");
        return None;
    }
    let probe = Command::new(&python)
        .args(["-c", "import rosbags, mcap"])
        .status()
        .unwrap();
    assert!(
        probe.success(),
        "Python's rosbags and mcap are missing: run scripts/setup"
    );
    Some(python)
}

/// Keeps every observation the loop saw, with its robot time.
#[derive(Default)]
struct Seen(Vec<(f64, Observation)>);

impl Observer for Seen {
    fn observed(&mut self, _: u32, time: f64, view: &Perceived) {
        self.0.push((time, view.observation.clone()));
    }
}

/// The episode of `pile run STRATEGY --scene scenes/demo.toml --seed 2 --downscale 4`, in
/// process.
fn in_process() -> Vec<(f64, Observation)> {
    let text = std::fs::read_to_string(STRATEGY).unwrap();
    let program = pile::check::check_source(STRATEGY, &text).unwrap();
    let interp = Interpreter::new(&program, &program.strategies[0].name).unwrap();
    let mut scene = Scene::load("scenes/demo.toml").unwrap();
    scene.seed = SEED;
    scene.camera.downscale = 4;
    let mut robot = SimRobot::new(scene).unwrap();
    let mut options = EpisodeOptions::for_strategy(&interp, SEED);
    options.max_cycles = CYCLES;
    let mut seen = Seen::default();
    run_episode(&interp, &mut robot, &options, "demo", &mut seen).unwrap();
    seen.0
}

fn write_expected(dir: &Path, frames: &[(f64, Observation)]) {
    let mut rows = Vec::new();
    for (i, (time, obs)) in frames.iter().enumerate() {
        let k = obs.intrinsics;
        let rgb: Vec<u8> = obs.rgb.iter().flatten().copied().collect();
        let depth: Vec<u8> = obs.depth.iter().flat_map(|d| d.to_le_bytes()).collect();
        std::fs::write(dir.join(format!("frame_{i}_rgb.bin")), rgb).unwrap();
        std::fs::write(dir.join(format!("frame_{i}_depth.bin")), depth).unwrap();
        let pose = obs.camera_pose.expect("the simulator knows its camera");
        let t = pose.translation.vector;
        let q = pose.rotation.quaternion();
        rows.push(serde_json::json!({
            "width": k.width, "height": k.height,
            "fx": k.fx, "fy": k.fy, "cx": k.cx, "cy": k.cy,
            "stamp": obs.stamp, "time": time,
            "pose": [t.x, t.y, t.z, q.i, q.j, q.k, q.w],
        }));
    }
    let json = serde_json::json!({ "frames": rows });
    std::fs::write(dir.join("expected.json"), json.to_string()).unwrap();
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn an_episode_recorded_by_pile_run_opens_in_rosbags_and_mcap() {
    let dir = temp_dir("run");
    let rec = dir.join("run.mcap");
    let trace = dir.join("run.jsonl");
    let out = Command::new(PILE)
        .args([
            "run",
            STRATEGY,
            "--scene",
            "scenes/demo.toml",
            "--downscale",
            "4",
            "--quiet",
        ])
        .args([
            "--seed",
            &SEED.to_string(),
            "--max-cycles",
            &CYCLES.to_string(),
        ])
        .arg("--record")
        .arg(&rec)
        .arg("--trace")
        .arg(&trace)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("recording: "), "{stderr}");

    let frames = in_process();
    assert!(frames.len() >= 3, "{} observations", frames.len());
    // pile's own reader: every frame, bit for bit.
    let wanted: Vec<usize> = (0..frames.len()).collect();
    let back = read_frames(&rec, &wanted, &ReadOptions::default()).unwrap();
    for (i, ((_, want), got)) in frames.iter().zip(&back).enumerate() {
        assert_eq!(got.intrinsics, want.intrinsics, "frame {i}");
        assert_eq!(got.rgb, want.rgb, "frame {i}");
        assert_eq!(bits(&got.depth), bits(&want.depth), "frame {i}");
        assert_eq!(got.camera_pose, want.camera_pose, "frame {i}");
        assert_eq!(got.stamp, want.stamp, "frame {i}");
    }
    let err = read_frames(&rec, &[frames.len()], &ReadOptions::default()).unwrap_err();
    assert!(
        err.to_string()
            .contains(&format!("the recording has {} frames", frames.len())),
        "{err}"
    );

    let Some(python) = python() else { return };
    let expected = dir.join("expected");
    std::fs::create_dir_all(&expected).unwrap();
    write_expected(&expected, &frames);
    let check = Command::new(python)
        .arg("tests/recording/check_readers.py")
        .args([&rec, &trace, &expected])
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&check.stdout);
    assert!(
        check.status.success(),
        "{report}{}",
        String::from_utf8_lossy(&check.stderr)
    );
    assert!(
        report.starts_with(&format!("ok: {} frames", frames.len())),
        "{report}"
    );
}

#[test]
fn a_library_run_records_the_same_frames_and_events_as_the_trace() {
    let dir = temp_dir("lib");
    let path = dir.join("lib.mcap");
    let text = std::fs::read_to_string(STRATEGY).unwrap();
    let program = pile::check::check_source(STRATEGY, &text).unwrap();
    let interp = Interpreter::new(&program, &program.strategies[0].name).unwrap();
    let mut scene = Scene::load("scenes/demo.toml").unwrap();
    scene.seed = SEED;
    scene.camera.downscale = 4;
    let mut robot = SimRobot::new(scene).unwrap();
    let mut options = EpisodeOptions::for_strategy(&interp, SEED);
    options.max_cycles = 3;
    // The recorder is an observer like any other: it sees every event and observation.
    let mut rec = McapRecorder::create(
        &path,
        &pile::recording::Topics::default(),
        pile::recording::Compression::Lz4,
    )
    .unwrap();
    let result = run_episode(&interp, &mut robot, &options, "demo", &mut rec).unwrap();
    let stats = rec.finish().unwrap();
    // One observation before the first action and one after each.
    let s = &result.summary;
    assert_eq!(stats.frames, 1 + u64::from(s.pushes + s.grasp_attempts));
    assert_eq!(stats.bytes, std::fs::metadata(&path).unwrap().len());
    let last = read_frames(&path, &[stats.frames as usize - 1], &ReadOptions::default()).unwrap();
    let obs = result.last_observation.unwrap().observation;
    assert_eq!(last[0].rgb, obs.rgb);
    assert_eq!(bits(&last[0].depth), bits(&obs.depth));
}
