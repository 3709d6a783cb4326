//! Errors of the perception module.

use std::path::PathBuf;

/// Everything that can go wrong while reading or perceiving an observation.
///
/// Degenerate but well-formed input (an empty cloud, a black image, a target without
/// features) is not an error: it yields "no evidence" instead.
#[derive(Debug, thiserror::Error)]
pub enum PerceptionError {
    /// A file could not be opened or read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A file was read but its content is malformed or inconsistent.
    #[error("{path}: {problem}")]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        problem: String,
    },
    /// An observation whose buffers disagree with its intrinsics.
    #[error("inconsistent observation: {0}")]
    BadObservation(String),
    /// No table plane could be found or used.
    #[error("no table plane: {0}")]
    NoTable(String),
    /// A target that the before scene does not contain.
    #[error("no spatial unit with id {0} in the before scene")]
    NoSuchUnit(u32),
    /// A likelihood model that cannot be used.
    #[error("likelihood model: {0}")]
    BadModel(String),
    /// OpenCV failed on input that passed our checks.
    #[error("OpenCV: {0}")]
    OpenCv(String),
}

impl From<opencv::Error> for PerceptionError {
    fn from(e: opencv::Error) -> Self {
        PerceptionError::OpenCv(e.to_string())
    }
}

impl PerceptionError {
    /// A [`PerceptionError::BadFile`] for `path`.
    pub fn bad_file(path: impl Into<PathBuf>, problem: impl Into<String>) -> Self {
        PerceptionError::BadFile {
            path: path.into(),
            problem: problem.into(),
        }
    }
}
