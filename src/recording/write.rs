//! [`McapRecorder`]: an episode as an MCAP file in the rosbag2 layout (profile `ros2`, CDR
//! messages, `ros2msg` schemas, per-channel `offered_qos_profiles`, and the `rosbag2` metadata
//! record with `ROS_DISTRO` and the bag's `serialized_metadata`), stamped with robot time.
//!
//! Writing never stops the episode: the first failure is kept, nothing is written after it,
//! and [`McapRecorder::finish`] reports it.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::Serialize;

use super::error::RecordingError;
use super::markers;
use super::metadata::{self, QOS};
use super::msgs::{
    self, CAMERA_INFO, Header, IMAGE, MARKER_ARRAY, POSE_STAMPED, PoseStamped, STRING, StdString,
    TF_MESSAGE, TfMessage, Time, Transform, TransformStamped,
};
use super::{MARKERS_TOPIC, ROS_DISTRO, TF_TOPIC, TRACE_TOPIC, Topics};
use crate::framework::{Event, Observer, Perceived, Planned};
use crate::observation::Observation;
use crate::perception::{SceneState, UnitId};
use crate::robot::ros2::image::{camera_info, depth_image, pose, rgb_image};
use crate::robot::ros2::{CAMERA_FRAME, TABLE_FRAME};

/// Chunk compression of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// Zstandard (every MCAP reader, Foxglove and rosbag2 read it).
    #[default]
    Zstd,
    /// LZ4: faster, larger.
    Lz4,
    /// None: what `ros2 bag record -s mcap` writes by default.
    None,
}

impl std::str::FromStr for Compression {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "zstd" => Ok(Compression::Zstd),
            "lz4" => Ok(Compression::Lz4),
            "none" => Ok(Compression::None),
            _ => Err(format!("compression `{s}`: give zstd, lz4 or none")),
        }
    }
}

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingStats {
    /// The file.
    pub path: PathBuf,
    /// Its size, bytes.
    pub bytes: u64,
    /// Messages written.
    pub messages: u64,
    /// Observations (colour + depth + camera info each).
    pub frames: u64,
    /// Wall time spent encoding and writing, including `finish`.
    pub write_time: Duration,
}

struct Channel {
    id: u16,
    topic: String,
    type_name: &'static str,
    count: u64,
}

/// Writes an episode to an MCAP file as it runs: every observation (colour, depth, camera
/// info, the camera pose as `PoseStamped` and on `/tf`), every trace event as JSON on
/// `/pile/trace` (`std_msgs/msg/String`), and per observation and decision a `MarkerArray` of
/// the units, the target and the planned push or grasp on `/pile/markers`.
///
/// It is an [`Observer`] (trace events, observations and decisions), so the
/// loop feeds it directly; [`McapRecorder::finish`] writes the summary and the metadata.
pub struct McapRecorder {
    path: PathBuf,
    writer: Option<mcap::Writer<BufWriter<File>>>,
    channels: Vec<Channel>,
    /// Latest robot time written, nanoseconds (log times never go back).
    clock: u64,
    first: Option<u64>,
    sequence: u32,
    frames: u64,
    error: Option<RecordingError>,
    write_time: Duration,
}

const COLOR: usize = 0;
const DEPTH: usize = 1;
const INFO: usize = 2;
const TF: usize = 3;
const TRACE: usize = 4;
const MARKERS: usize = 5;
const POSE: usize = 6;

fn nanos(seconds: f64) -> u64 {
    if seconds.is_finite() && seconds > 0.0 {
        (seconds * 1e9).round() as u64
    } else {
        0
    }
}

impl McapRecorder {
    /// Creates `path` (and its directory) and writes the header, schemas and channels.
    pub fn create(
        path: &Path,
        topics: &Topics,
        compression: Compression,
    ) -> Result<McapRecorder, RecordingError> {
        let io = |source| RecordingError::Io {
            path: path.to_path_buf(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = File::create(path).map_err(io)?;
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("pile/", env!("CARGO_PKG_VERSION")))
            .compression(match compression {
                Compression::Zstd => Some(mcap::Compression::Zstd),
                Compression::Lz4 => Some(mcap::Compression::Lz4),
                Compression::None => None,
            });
        let write = |e: mcap::McapError| RecordingError::Write {
            path: path.to_path_buf(),
            problem: e.to_string(),
        };
        let mut writer = options.create(BufWriter::new(file)).map_err(write)?;
        let mut named = vec![
            (topics.color.clone(), IMAGE),
            (topics.depth.clone(), IMAGE),
            (topics.camera_info.clone(), CAMERA_INFO),
            (TF_TOPIC.to_string(), TF_MESSAGE),
            (TRACE_TOPIC.to_string(), STRING),
            (MARKERS_TOPIC.to_string(), MARKER_ARRAY),
        ];
        if let Some(p) = &topics.camera_pose {
            named.push((p.clone(), POSE_STAMPED));
        }
        let mut schemas = BTreeMap::new();
        let mut channels = Vec::new();
        for (topic, type_name) in named {
            let schema = match schemas.get(type_name) {
                Some(&id) => id,
                None => {
                    let text = msgs::schema_text(type_name).expect("a known type");
                    let id = writer
                        .add_schema(type_name, "ros2msg", text.as_bytes())
                        .map_err(write)?;
                    schemas.insert(type_name, id);
                    id
                }
            };
            let metadata = BTreeMap::from([("offered_qos_profiles".to_string(), QOS.to_string())]);
            let id = writer
                .add_channel(schema, &topic, "cdr", &metadata)
                .map_err(write)?;
            channels.push(Channel {
                id,
                topic,
                type_name,
                count: 0,
            });
        }
        Ok(McapRecorder {
            path: path.to_path_buf(),
            writer: Some(writer),
            channels,
            clock: 0,
            first: None,
            sequence: 0,
            frames: 0,
            error: None,
            write_time: Duration::ZERO,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The first write failure so far, if any.
    pub fn error(&self) -> Option<&RecordingError> {
        self.error.as_ref()
    }

    /// Records one observation at `robot_time` seconds: colour (`rgb8`), depth (`32FC1`
    /// metres, NaN = no return), camera info and, when known, the camera pose; with `scene`,
    /// the units as markers. Headers carry the observation's own stamp.
    pub fn observation(&mut self, robot_time: f64, obs: &Observation, scene: Option<&SceneState>) {
        let t = Instant::now();
        let at = self.tick(robot_time);
        let stamp = Time::from_seconds(obs.stamp);
        // Colour last, as camera drivers publish: a reader that pairs each colour image with
        // the latest camera info and pose finds this frame's.
        self.put(INFO, at, &camera_info(&obs.intrinsics, stamp, CAMERA_FRAME));
        if let Some(cp) = &obs.camera_pose {
            let p = pose(cp);
            let header = Header {
                stamp,
                frame_id: TABLE_FRAME.into(),
            };
            if self.channels.len() > POSE {
                self.put(
                    POSE,
                    at,
                    &PoseStamped {
                        header: header.clone(),
                        pose: p,
                    },
                );
            }
            let tf = TfMessage {
                transforms: vec![TransformStamped {
                    header,
                    child_frame_id: CAMERA_FRAME.into(),
                    transform: Transform {
                        translation: p.position,
                        rotation: p.orientation,
                    },
                }],
            };
            self.put(TF, at, &tf);
        }
        self.put(DEPTH, at, &depth_image(obs, stamp, CAMERA_FRAME));
        self.put(COLOR, at, &rgb_image(obs, stamp, CAMERA_FRAME));
        if let Some(scene) = scene {
            let stamp = Time::from_seconds(robot_time);
            self.put(MARKERS, at, &markers::scene(scene, None, None, stamp));
        }
        self.frames += 1;
        self.write_time += t.elapsed();
    }

    /// Records a decision at `robot_time`: the units, the target and the plan as markers.
    pub fn decision(
        &mut self,
        robot_time: f64,
        scene: &SceneState,
        target: UnitId,
        plan: &Planned,
    ) {
        let t = Instant::now();
        let at = self.tick(robot_time);
        let stamp = Time::from_seconds(robot_time);
        self.put(
            MARKERS,
            at,
            &markers::scene(scene, Some(target), Some(plan), stamp),
        );
        self.write_time += t.elapsed();
    }

    /// Records a trace event as one JSON object (the line `--trace` writes) on `/pile/trace`,
    /// at `robot_time` or, without one, at the latest robot time recorded.
    pub fn trace_event(&mut self, robot_time: Option<f64>, event: &Event) {
        let t = Instant::now();
        let at = match robot_time {
            Some(s) => self.tick(s),
            None => self.clock,
        };
        let data = serde_json::to_string(event).expect("events serialise");
        self.put(TRACE, at, &StdString { data });
        self.write_time += t.elapsed();
    }

    fn tick(&mut self, robot_time: f64) -> u64 {
        self.clock = self.clock.max(nanos(robot_time));
        self.clock
    }

    fn put<T: Serialize>(&mut self, channel: usize, log_time: u64, msg: &T) {
        if self.error.is_some() {
            return;
        }
        let Some(writer) = self.writer.as_mut() else {
            return;
        };
        let c = &mut self.channels[channel];
        let result = msgs::encode(msg).and_then(|data| {
            writer
                .write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: c.id,
                        sequence: self.sequence,
                        log_time,
                        publish_time: log_time,
                    },
                    &data,
                )
                .map_err(|e| e.to_string())
        });
        match result {
            Ok(()) => {
                c.count += 1;
                self.first = Some(self.first.map_or(log_time, |f| f.min(log_time)));
                self.sequence = self.sequence.wrapping_add(1);
            }
            Err(problem) => {
                self.error = Some(RecordingError::Write {
                    path: self.path.clone(),
                    problem: format!("{}: {problem}", c.topic),
                });
            }
        }
    }

    /// Writes the `rosbag2` metadata record and the summary, and closes the file.
    pub fn finish(mut self) -> Result<RecordingStats, RecordingError> {
        let t = Instant::now();
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let write = |e: mcap::McapError| RecordingError::Write {
            path: self.path.clone(),
            problem: e.to_string(),
        };
        let mut writer = self.writer.take().expect("finish is called once");
        let messages: u64 = self.channels.iter().map(|c| c.count).sum();
        let metadata = mcap::records::Metadata {
            name: "rosbag2".into(),
            metadata: BTreeMap::from([
                ("ROS_DISTRO".to_string(), ROS_DISTRO.to_string()),
                (
                    "serialized_metadata".to_string(),
                    self.bag_metadata(messages),
                ),
            ]),
        };
        writer.write_metadata(&metadata).map_err(write)?;
        writer.finish().map_err(write)?;
        drop(writer);
        let bytes = std::fs::metadata(&self.path)
            .map_err(|source| RecordingError::Io {
                path: self.path.clone(),
                source,
            })?
            .len();
        Ok(RecordingStats {
            path: self.path.clone(),
            bytes,
            messages,
            frames: self.frames,
            write_time: self.write_time + t.elapsed(),
        })
    }

    /// The YAML of rosbag2's `metadata.yaml` for this one file.
    fn bag_metadata(&self, messages: u64) -> String {
        let start = self.first.unwrap_or(0);
        let file = self
            .path
            .file_name()
            .map_or_else(String::new, |f| f.to_string_lossy().into_owned());
        let topics: Vec<(&str, &str, u64)> = self
            .channels
            .iter()
            .map(|c| (c.topic.as_str(), c.type_name, c.count))
            .collect();
        metadata::bag_metadata(&file, start, self.clock - start, messages, &topics)
    }
}

impl Observer for McapRecorder {
    fn event(&mut self, event: &Event) -> std::io::Result<()> {
        let time = match event {
            Event::Observe { time, .. } => Some(*time),
            _ => None,
        };
        self.trace_event(time, event);
        Ok(())
    }

    fn decided(&mut self, _cycle: u32, view: &Perceived, target: UnitId, plan: &Planned) {
        let now = self.clock as f64 * 1e-9;
        self.decision(now, &view.scene, target, plan);
    }

    fn observed(&mut self, _cycle: u32, time: f64, view: &Perceived) {
        self.observation(time, &view.observation, Some(&view.scene));
    }
}
