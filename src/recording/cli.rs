//! `pile perceive rec.mcap --frame N` and `pile compare rec.mcap --before N --after M`: the
//! commands of `perception::cli` on frames of a recording.

use std::path::Path;

use super::error::RecordingError;
use super::read::{ReadOptions, read_frames};
use crate::perception::Target;
use crate::perception::cli::{compare_observations, perceive_observation};

/// Whether `path` names a recording (an `.mcap` file, or a rosbag2 directory) rather than
/// one of the observation files `perception::io` reads.
pub fn is_recording(path: &Path) -> bool {
    path.is_dir() || path.extension().is_some_and(|e| e == "mcap")
}

/// The spatial units of frame `frame` of the recording at `path`.
pub fn perceive(
    path: &Path,
    frame: usize,
    options: &ReadOptions,
    json: bool,
    overlay_out: Option<&Path>,
) -> Result<String, RecordingError> {
    let obs = read_frames(path, &[frame], options)?.remove(0);
    let name = format!("{} frame {frame}", path.display());
    Ok(perceive_observation(&obs, &name, json, overlay_out)?)
}

/// The evidence of the motion between frames `before` and `after` of the recording at `path`.
pub fn compare(
    path: &Path,
    (before, after): (usize, usize),
    target: Target,
    options: &ReadOptions,
    json: bool,
) -> Result<String, RecordingError> {
    let frames = read_frames(path, &[before, after], options)?;
    Ok(compare_observations(&frames[0], &frames[1], target, json)?)
}
