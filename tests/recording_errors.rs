//! Issue 18: bad recordings are typed errors naming the file and the problem, never a panic:
//! a file cut short, a file that is not MCAP, corrupted bytes, missing topics and frames.

use std::path::{Path, PathBuf};
use std::process::Command;

use pile::observation::{Intrinsics, Observation};
use pile::recording::{
    Compression, McapRecorder, ReadOptions, RecordingError, Topics, read_frames,
};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-rec-err-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn observation(seed: u8) -> Observation {
    let intrinsics = Intrinsics::KINECT_V1.downscaled(8);
    let n = (intrinsics.width * intrinsics.height) as usize;
    Observation {
        intrinsics,
        rgb: (0..n)
            .map(|i| [i as u8 ^ seed, (i / 80) as u8, seed])
            .collect(),
        depth: (0..n)
            .map(|i| {
                if i % 7 == 0 {
                    f32::NAN
                } else {
                    0.8 + (i % 13) as f32 * 1e-3
                }
            })
            .collect(),
        camera_pose: None,
        stamp: f64::from(seed) * 0.5,
    }
}

/// A recording of three frames, uncompressed so that cutting it cuts inside messages.
fn recording(dir: &Path) -> PathBuf {
    let path = dir.join("three.mcap");
    let mut rec = McapRecorder::create(&path, &Topics::default(), Compression::None).unwrap();
    for i in 0..3u8 {
        rec.observation(f64::from(i) * 0.5, &observation(i), None);
    }
    let stats = rec.finish().unwrap();
    assert_eq!((stats.frames, stats.messages), (3, 9));
    path
}

#[test]
fn frames_round_trip_and_each_bad_file_is_its_own_error() {
    let dir = temp_dir("kinds");
    let path = recording(&dir);
    let frames = read_frames(&path, &[2, 0], &ReadOptions::default()).unwrap();
    assert_eq!(frames[0].rgb, observation(2).rgb);
    assert_eq!(frames[1].stamp, 0.0);
    assert!(frames[1].depth[0].is_nan() && frames[1].depth[1] == observation(0).depth[1]);

    // Cut in the middle of the last frame's colour image.
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 5 / 6]).unwrap();
    match read_frames(&cut, &[2], &ReadOptions::default()) {
        Err(RecordingError::Truncated { path, messages, .. }) => {
            assert_eq!(path, cut);
            assert!((5..9).contains(&messages), "{messages}");
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
    // The frames before the cut are still there.
    assert!(read_frames(&cut, &[0], &ReadOptions::default()).is_ok());

    let text = dir.join("text.mcap");
    std::fs::write(&text, "not a recording\n").unwrap();
    let e = read_frames(&text, &[0], &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, RecordingError::NotMcap { .. }), "{e:?}");
    assert!(
        e.to_string().starts_with(&text.display().to_string()),
        "{e}"
    );

    let e = read_frames(&dir.join("absent.mcap"), &[0], &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, RecordingError::Io { .. }), "{e:?}");

    let mut other = ReadOptions::default();
    other.topics.depth = "/elsewhere/depth".into();
    let e = read_frames(&path, &[0], &other).unwrap_err();
    assert!(
        matches!(&e, RecordingError::MissingTopic { role: "depth", .. }),
        "{e:?}"
    );

    let e = read_frames(&path, &[3], &ReadOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            RecordingError::NoSuchFrame {
                frame: 3,
                frames: 3,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn corrupted_and_cut_files_never_panic() {
    let dir = temp_dir("fuzz");
    let path = recording(&dir);
    let bytes = std::fs::read(&path).unwrap();
    let bad = dir.join("bad.mcap");
    // Every cut at a stride, and single corrupted bytes through the file (seeded positions).
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    for k in 0..60usize {
        let mut b = bytes.clone();
        if k < 30 {
            b.truncate(bytes.len() * k / 30);
        } else {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let at = (state % bytes.len() as u64) as usize;
            b[at] = b[at].wrapping_add(0x55);
        }
        std::fs::write(&bad, &b).unwrap();
        // Either frames or an error; a panic fails the test.
        let _ = read_frames(&bad, &[0, 2], &ReadOptions::default());
    }
}

#[test]
fn pile_perceive_reports_a_truncated_recording() {
    let dir = temp_dir("cli");
    let path = recording(&dir);
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..2000]).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pile"))
        .arg("perceive")
        .arg(&cut)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.starts_with(&format!("error: {}: truncated MCAP file", cut.display()))
            && stderr.contains("help: the recording was cut short"),
        "{stderr}"
    );
}
