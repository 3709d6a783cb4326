//! What `--record` and the commands that read recordings share: the recorder of a run, its
//! closing report, and the camera topics of a recording (the robot configuration's names,
//! each overridable).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use pile::recording::{Compression, McapRecorder, ReadOptions, RecordingStats, Topics};
use pile::robot::ros2::Ros2Config;

use super::output::fail;

/// The recording of `--record PATH` under the camera topics of `config` (else the PR2's).
pub fn recorder(path: &Path, config: Option<&Path>) -> Result<McapRecorder, ExitCode> {
    let topics = match config {
        Some(c) => Topics::from_config(&Ros2Config::load(c).map_err(|e| fail(&e))?),
        None => Topics::default(),
    };
    McapRecorder::create(path, &topics, Compression::default()).map_err(|e| fail(&e))
}

/// Closes the recording and prints its size and its write cost per cycle (per frame without
/// `cycles`).
pub fn finish(recorder: McapRecorder, cycles: Option<u32>) -> Result<(), ExitCode> {
    let stats: RecordingStats = recorder.finish().map_err(|e| fail(&e))?;
    let (per, what) = match cycles {
        Some(c) => (f64::from(c.max(1)), "cycle"),
        None => (stats.frames.max(1) as f64, "frame"),
    };
    eprintln!(
        "recording: {} ({:.1} MB, {} messages, {} frames; writing took {:.1} ms per {what})",
        stats.path.display(),
        stats.bytes as f64 / 1e6,
        stats.messages,
        stats.frames,
        stats.write_time.as_secs_f64() * 1e3 / per
    );
    Ok(())
}

/// The camera topics of a recording: the robot configuration's names, each overridable.
#[derive(clap::Args)]
pub struct TopicArgs {
    /// Robot configuration (TOML) whose topic names the recording uses (default: the PR2's).
    #[arg(long)]
    robot_config: Option<PathBuf>,
    /// Colour image topic.
    #[arg(long)]
    color_topic: Option<String>,
    /// Depth image topic.
    #[arg(long)]
    depth_topic: Option<String>,
    /// Camera info topic.
    #[arg(long)]
    camera_info_topic: Option<String>,
    /// Camera pose topic (`geometry_msgs/msg/PoseStamped`; "" = none).
    #[arg(long)]
    camera_pose_topic: Option<String>,
}

impl TopicArgs {
    /// How to read the recording.
    pub fn options(&self) -> Result<ReadOptions, String> {
        let config = match &self.robot_config {
            Some(p) => Ros2Config::load(p).map_err(|e| e.to_string())?,
            None => Ros2Config::pr2(),
        };
        let mut topics = Topics::from_config(&config);
        let set = |name: &mut String, value: &Option<String>| {
            if let Some(v) = value {
                *name = v.clone();
            }
        };
        set(&mut topics.color, &self.color_topic);
        set(&mut topics.depth, &self.depth_topic);
        set(&mut topics.camera_info, &self.camera_info_topic);
        if let Some(p) = &self.camera_pose_topic {
            topics.camera_pose = (!p.is_empty()).then(|| p.clone());
        }
        Ok(ReadOptions {
            topics,
            pair_tolerance: config.pair_tolerance.as_secs_f64(),
        })
    }
}

/// Prints a command's output on a recording, or its error with its help.
pub fn print_or_fail(result: Result<String, pile::recording::RecordingError>) -> ExitCode {
    match result {
        Err(e) => {
            eprintln!("error: {e}");
            if let Some(help) = miette::Diagnostic::help(&e) {
                eprintln!("help: {help}");
            }
            ExitCode::FAILURE
        }
        Ok(text) => super::output::print_or_fail::<String>(Ok(text)),
    }
}
