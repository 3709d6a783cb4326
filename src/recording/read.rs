//! Frames of any rosbag2 MCAP file: the N-th colour image (`sensor_msgs/msg/Image`, `rgb8` or
//! `bgr8`) with the depth image nearest in stamp (`32FC1` metres or `16UC1` millimetres,
//! within a tolerance), the camera info in force (the latest before it, else the first after)
//! and, if the file has one, the latest camera pose (`geometry_msgs/msg/PoseStamped`), as an
//! [`Observation`].
//!
//! The file is streamed once, in file order; memory holds the frames asked for and the last
//! few depth images, never the whole file. Frames count from 0 in the order of the colour
//! images; in a recording of `pile run`, frame N is the observation cycle N + 1 decided on.

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::Topics;
use super::error::RecordingError;
use super::msgs::{self, CAMERA_INFO, CameraInfo, Header, IMAGE, Image, POSE_STAMPED, PoseStamped};
use crate::observation::Observation;
use crate::robot::ros2::image::{decode_depth, decode_rgb, intrinsics, isometry};

/// How frames are found in a recording.
#[derive(Debug, Clone)]
pub struct ReadOptions {
    /// Topic names.
    pub topics: Topics,
    /// Largest difference between the stamps of a colour and its depth image, seconds.
    pub pair_tolerance: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            topics: Topics::default(),
            pair_tolerance: 0.04,
        }
    }
}

/// Only the header of a stamped message (CDR is read in order, so the rest is skipped).
#[derive(Deserialize)]
struct Stamped {
    header: Header,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Role {
    Color,
    Depth,
    Info,
    Pose,
}

struct Pending {
    frame: usize,
    color: Image,
    color_index: usize,
    stamp: f64,
    depth: Option<(f64, usize, Vec<u8>)>,
    depth_done: bool,
    info: Option<(usize, CameraInfo)>,
    pose: Option<(usize, PoseStamped)>,
}

/// The `.mcap` file of `path`: the file itself, or the only `.mcap` file of a rosbag2
/// directory.
pub fn mcap_file(path: &Path) -> Result<PathBuf, RecordingError> {
    if !path.is_dir() {
        return Ok(path.to_path_buf());
    }
    let io = |source| RecordingError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut found: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(io)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    found.sort();
    match found.as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(RecordingError::NotMcap {
            path: path.to_path_buf(),
            problem: "a directory without an .mcap file".into(),
        }),
        _ => Err(RecordingError::NotMcap {
            path: path.to_path_buf(),
            problem: format!(
                "a split bag of {} .mcap files: give one of them",
                found.len()
            ),
        }),
    }
}

/// Reads the frames `wanted` (indices from 0) of the recording at `path`, in the order asked.
pub fn read_frames(
    path: &Path,
    wanted: &[usize],
    options: &ReadOptions,
) -> Result<Vec<Observation>, RecordingError> {
    let file_path = mcap_file(path)?;
    let path = file_path.as_path();
    let file = File::open(path).map_err(|source| RecordingError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let t = &options.topics;
    let roles: BTreeMap<&str, Role> = [
        (t.color.as_str(), Role::Color),
        (t.depth.as_str(), Role::Depth),
        (t.camera_info.as_str(), Role::Info),
    ]
    .into_iter()
    .chain(t.camera_pose.as_deref().map(|p| (p, Role::Pose)))
    .collect();
    let want: BTreeSet<usize> = wanted.iter().copied().collect();
    let mut counts = [0usize; 4];
    let mut seen: BTreeMap<String, String> = BTreeMap::new();
    let mut checked: BTreeSet<u16> = BTreeSet::new();
    let mut recent_depth: VecDeque<(f64, usize, Vec<u8>)> = VecDeque::new();
    let mut latest_info: Option<(usize, CameraInfo)> = None;
    let mut latest_pose: Option<(usize, PoseStamped)> = None;
    let mut pending: Vec<Pending> = Vec::new();
    let bad = |topic: &str, index: usize, problem: String| RecordingError::BadMessage {
        path: path.to_path_buf(),
        topic: topic.to_string(),
        index,
        problem,
    };
    let tol = options.pair_tolerance;
    for (messages, message) in mcap::io::MessageReader::new(BufReader::new(file)).enumerate() {
        let message = message.map_err(|e| stream_error(path, e, messages as u64))?;
        let topic = message.channel.topic.as_str();
        let schema = message
            .channel
            .schema
            .as_ref()
            .map_or("(no schema)", |s| s.name.as_str());
        seen.entry(topic.to_string())
            .or_insert_with(|| schema.to_string());
        let Some(&role) = roles.get(topic) else {
            continue;
        };
        if checked.insert(message.channel.id) {
            let expected = match role {
                Role::Color | Role::Depth => IMAGE,
                Role::Info => CAMERA_INFO,
                Role::Pose => POSE_STAMPED,
            };
            if schema != expected || message.channel.message_encoding != "cdr" {
                return Err(RecordingError::WrongType {
                    path: path.to_path_buf(),
                    topic: topic.to_string(),
                    found: format!("{schema}` in `{}", message.channel.message_encoding),
                    expected: format!("`{expected}` in `cdr`"),
                });
            }
        }
        let index = counts[role as usize];
        counts[role as usize] += 1;
        let data = &message.data;
        match role {
            Role::Color => {
                if !want.contains(&index) {
                    continue;
                }
                let color: Image = msgs::decode(data).map_err(|e| bad(topic, index, e))?;
                if !matches!(color.encoding.as_str(), "rgb8" | "bgr8") {
                    return Err(RecordingError::BadEncoding {
                        path: path.to_path_buf(),
                        topic: topic.to_string(),
                        index,
                        encoding: color.encoding,
                        expected: "rgb8 or bgr8",
                    });
                }
                let stamp = color.header.stamp.seconds();
                let depth = recent_depth
                    .iter()
                    .filter(|d| (d.0 - stamp).abs() <= tol)
                    .min_by(|a, b| (a.0 - stamp).abs().total_cmp(&(b.0 - stamp).abs()))
                    .cloned();
                let depth_done = depth.as_ref().is_some_and(|d| d.0 == stamp)
                    || recent_depth.back().is_some_and(|d| d.0 > stamp + tol);
                pending.push(Pending {
                    frame: index,
                    color,
                    color_index: index,
                    stamp,
                    depth,
                    depth_done,
                    info: latest_info.clone(),
                    pose: latest_pose.clone(),
                });
            }
            Role::Depth => {
                let head: Stamped = msgs::decode(data).map_err(|e| bad(topic, index, e))?;
                let s = head.header.stamp.seconds();
                for p in pending.iter_mut().filter(|p| !p.depth_done) {
                    let diff = (s - p.stamp).abs();
                    if diff <= tol
                        && p.depth
                            .as_ref()
                            .is_none_or(|d| diff < (d.0 - p.stamp).abs())
                    {
                        p.depth = Some((s, index, data.to_vec()));
                    }
                    if s > p.stamp + tol || s == p.stamp {
                        p.depth_done = true;
                    }
                }
                recent_depth.push_back((s, index, data.to_vec()));
                if recent_depth.len() > 4 {
                    recent_depth.pop_front();
                }
            }
            Role::Info => {
                let info: CameraInfo = msgs::decode(data).map_err(|e| bad(topic, index, e))?;
                for p in pending.iter_mut().filter(|p| p.info.is_none()) {
                    p.info = Some((index, info.clone()));
                }
                latest_info = Some((index, info));
            }
            Role::Pose => {
                let pose: PoseStamped = msgs::decode(data).map_err(|e| bad(topic, index, e))?;
                for p in pending.iter_mut().filter(|p| p.pose.is_none()) {
                    p.pose = Some((index, pose.clone()));
                }
                latest_pose = Some((index, pose));
            }
        }
        let all_seen = want.iter().all(|w| *w < counts[Role::Color as usize]);
        // Done when every frame has its depth (an equal stamp, or one past the tolerance) and
        // a camera info; the pose is the latest before the colour image, if any.
        if all_seen && pending.iter().all(|p| p.depth_done && p.info.is_some()) {
            break;
        }
    }
    let frames = counts[Role::Color as usize];
    for (role, topic, name) in [
        (Role::Color, &t.color, "colour"),
        (Role::Depth, &t.depth, "depth"),
    ] {
        if counts[role as usize] == 0 {
            return Err(RecordingError::MissingTopic {
                path: path.to_path_buf(),
                role: name,
                topic: topic.clone(),
                available: available(&seen),
            });
        }
    }
    if let Some(&frame) = want.iter().find(|w| **w >= frames) {
        return Err(RecordingError::NoSuchFrame {
            path: path.to_path_buf(),
            frame,
            frames,
        });
    }
    let mut by_frame = BTreeMap::new();
    for p in pending {
        let frame = p.frame;
        by_frame.insert(frame, assemble(path, options, p)?);
    }
    Ok(wanted.iter().map(|w| by_frame[w].clone()).collect())
}

fn assemble(path: &Path, options: &ReadOptions, p: Pending) -> Result<Observation, RecordingError> {
    let t = &options.topics;
    let bad = |topic: &str, index: usize, problem: String| RecordingError::BadMessage {
        path: path.to_path_buf(),
        topic: topic.to_string(),
        index,
        problem,
    };
    let Some((info_index, info)) = p.info else {
        return Err(RecordingError::MissingCameraInfo {
            path: path.to_path_buf(),
            topic: t.camera_info.clone(),
            frame: p.frame,
        });
    };
    let intr = intrinsics(&info).map_err(|e| bad(&t.camera_info, info_index, e.to_string()))?;
    let rgb =
        decode_rgb(&p.color, &intr).map_err(|e| bad(&t.color, p.color_index, e.to_string()))?;
    let Some((_, depth_index, raw)) = p.depth else {
        return Err(RecordingError::NoDepth {
            path: path.to_path_buf(),
            frame: p.frame,
            stamp: p.stamp,
            tolerance: options.pair_tolerance,
        });
    };
    let depth_img: Image = msgs::decode(&raw).map_err(|e| bad(&t.depth, depth_index, e))?;
    if !matches!(depth_img.encoding.as_str(), "32FC1" | "16UC1" | "mono16") {
        return Err(RecordingError::BadEncoding {
            path: path.to_path_buf(),
            topic: t.depth.clone(),
            index: depth_index,
            encoding: depth_img.encoding,
            expected: "32FC1 or 16UC1",
        });
    }
    let depth =
        decode_depth(&depth_img, &intr).map_err(|e| bad(&t.depth, depth_index, e.to_string()))?;
    let camera_pose = match (p.pose, &t.camera_pose) {
        (Some((index, pose)), Some(topic)) => {
            Some(isometry(&pose.pose).map_err(|e| bad(topic, index, e.to_string()))?)
        }
        _ => None,
    };
    Ok(Observation {
        intrinsics: intr,
        rgb,
        depth,
        camera_pose,
        stamp: p.stamp,
    })
}

fn available(seen: &BTreeMap<String, String>) -> String {
    if seen.is_empty() {
        return "no messages".into();
    }
    seen.iter()
        .map(|(t, s)| format!("{t} ({s})"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// An error of the MCAP stream: a file cut short, or one that is not MCAP.
fn stream_error(path: &Path, e: mcap::McapError, messages: u64) -> RecordingError {
    use mcap::McapError as E;
    let truncated = match &e {
        E::UnexpectedEof | E::UnexpectedEoc | E::BadFooter => true,
        E::Io(io) => io.kind() == std::io::ErrorKind::UnexpectedEof,
        E::BadMagic => messages > 0,
        _ => false,
    };
    if truncated {
        RecordingError::Truncated {
            path: path.to_path_buf(),
            problem: e.to_string(),
            messages,
        }
    } else {
        RecordingError::NotMcap {
            path: path.to_path_buf(),
            problem: e.to_string(),
        }
    }
}
