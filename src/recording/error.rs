//! Errors of recordings: each names the file and what is wrong with it.

use std::path::PathBuf;

use miette::Diagnostic;

/// Everything that can go wrong while writing or reading a recording.
#[derive(Debug, thiserror::Error, Diagnostic)]
pub enum RecordingError {
    /// The file could not be created, opened or read.
    #[error("{path}: {source}")]
    #[diagnostic(code(pile::recording::io))]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file ends before the MCAP records it began (a run that was killed, a partial copy).
    #[error("{path}: truncated MCAP file: {problem} (after {messages} complete messages)")]
    #[diagnostic(
        code(pile::recording::truncated),
        help(
            "the recording was cut short; a file that `pile run --record` finished ends with \
             the MCAP footer and magic"
        )
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// What the MCAP reader found.
        problem: String,
        /// Messages read before the end.
        messages: u64,
    },
    /// The file is not MCAP, or its records are malformed.
    #[error("{path}: not a readable MCAP file: {problem}")]
    #[diagnostic(code(pile::recording::not_mcap))]
    NotMcap {
        /// The file.
        path: PathBuf,
        /// What the MCAP reader found.
        problem: String,
    },
    /// A topic the frames need is not in the file.
    #[error("{path}: no {role} topic `{topic}` (the file has: {available})")]
    #[diagnostic(
        code(pile::recording::missing_topic),
        help(
            "name the topic with --color-topic, --depth-topic or --camera-info-topic, or give the robot configuration (--robot-config) whose names the recording uses"
        )
    )]
    MissingTopic {
        /// The file.
        path: PathBuf,
        /// `colour`, `depth` or `camera info`.
        role: &'static str,
        /// The topic looked for.
        topic: String,
        /// The topics present, with their types.
        available: String,
    },
    /// The frames have no camera info at all.
    #[error(
        "{path}: no camera info: topic `{topic}` has no messages before or after frame {frame}"
    )]
    #[diagnostic(
        code(pile::recording::missing_camera_info),
        help(
            "perception needs the intrinsics (`sensor_msgs/msg/CameraInfo`, `k`) of the colour camera"
        )
    )]
    MissingCameraInfo {
        /// The file.
        path: PathBuf,
        /// The camera info topic.
        topic: String,
        /// The frame asked for.
        frame: usize,
    },
    /// A topic carries another message type or encoding than pile reads.
    #[error("{path}: topic `{topic}` is `{found}`, expected {expected}")]
    #[diagnostic(code(pile::recording::wrong_type))]
    WrongType {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Its schema name and message encoding.
        found: String,
        /// What pile reads there.
        expected: String,
    },
    /// An image in an encoding pile does not read.
    #[error(
        "{path}: topic `{topic}`, message {index}: image encoding `{encoding}`, expected {expected}"
    )]
    #[diagnostic(
        code(pile::recording::bad_encoding),
        help(
            "colour images must be rgb8 or bgr8; depth images 32FC1 (metres) or 16UC1 (millimetres)"
        )
    )]
    BadEncoding {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Index of the message on its topic, from 0.
        index: usize,
        /// The encoding found.
        encoding: String,
        /// The encodings accepted.
        expected: &'static str,
    },
    /// A message that does not decode, or disagrees with the camera info.
    #[error("{path}: topic `{topic}`, message {index}: {problem}")]
    #[diagnostic(code(pile::recording::bad_message))]
    BadMessage {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Index of the message on its topic, from 0.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// The frame asked for is not in the file.
    #[error("{path}: no frame {frame}: the recording has {frames} frames (0..{frames})")]
    #[diagnostic(code(pile::recording::no_such_frame))]
    NoSuchFrame {
        /// The file.
        path: PathBuf,
        /// The frame asked for.
        frame: usize,
        /// Frames in the file.
        frames: usize,
    },
    /// A colour image without a depth image close enough in time.
    #[error(
        "{path}: frame {frame} (colour stamp {stamp:.6} s) has no depth image within {tolerance:.3} s"
    )]
    #[diagnostic(code(pile::recording::no_depth))]
    NoDepth {
        /// The file.
        path: PathBuf,
        /// The frame.
        frame: usize,
        /// Stamp of its colour image, seconds.
        stamp: f64,
        /// Largest stamp difference accepted, seconds.
        tolerance: f64,
    },
    /// Writing the recording failed.
    #[error("{path}: cannot write the recording: {problem}")]
    #[diagnostic(code(pile::recording::write))]
    Write {
        /// The file.
        path: PathBuf,
        /// What failed.
        problem: String,
    },
    /// Perception failed on the frames read.
    #[error(transparent)]
    #[diagnostic(code(pile::recording::perception))]
    Perception(#[from] crate::perception::PerceptionError),
}
