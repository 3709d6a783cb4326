//! Errors of the simulator: bad scene files, missing assets, failed renders.

use std::path::PathBuf;

use thiserror::Error;

use crate::robot::RobotError;

/// Everything that can go wrong building or rendering a simulated scene.
#[derive(Debug, Error)]
pub enum SimError {
    /// A scene file has a bad or missing key; names the file, the key path and the problem.
    #[error("{}: `{key}`: {problem}", file.display())]
    Scene {
        /// The scene file.
        file: PathBuf,
        /// Dotted key path, such as `item[2].size` (`(file)` for syntax errors).
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A mesh or texture could not be loaded.
    #[error("asset {}: {problem}", path.display())]
    Asset {
        /// The asset file.
        path: PathBuf,
        /// What went wrong.
        problem: String,
    },
    /// An image could not be encoded.
    #[error("image {}: {problem}", path.display())]
    Image {
        /// The output file.
        path: PathBuf,
        /// What went wrong.
        problem: String,
    },
}

impl From<SimError> for RobotError {
    fn from(e: SimError) -> Self {
        RobotError::Backend(e.to_string())
    }
}
