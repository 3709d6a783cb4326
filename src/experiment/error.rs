//! Errors of training and evaluation.

use std::path::PathBuf;

/// Everything that can stop `pile train` or `pile eval`. A failure inside one episode is not
/// an error: the episode ends with an `error` event and is reported like any other.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum ExperimentError {
    /// A scene could not be loaded or built (the message names the file).
    #[error(transparent)]
    #[diagnostic(code(pile::experiment::scene))]
    Sim(#[from] crate::robot::sim::SimError),
    /// Perception failed on a training push.
    #[error("perception: {0}")]
    #[diagnostic(code(pile::experiment::perception))]
    Perception(#[from] crate::perception::PerceptionError),
    /// The simulated robot failed to observe.
    #[error("robot: {0}")]
    #[diagnostic(code(pile::experiment::robot))]
    Robot(#[from] crate::robot::RobotError),
    /// Training found nothing to fit.
    #[error("no training data: {0}")]
    #[diagnostic(
        code(pile::experiment::no_training_data),
        help("train on both single-item and multi-item piles (scenes/train_*.toml)")
    )]
    NoTrainingData(String),
    /// An option out of range.
    #[error("{0}")]
    #[diagnostic(code(pile::experiment::option))]
    BadOption(String),

    /// An output file could not be written (the message names it).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Output(#[from] crate::output::OutputError),

    /// Some episodes of an evaluation failed; the others were run and reported.
    #[error(
        "{failed} of {episodes} episodes failed (listed in {report}); the others were run and reported"
    )]
    #[diagnostic(code(pile::experiment::episodes_failed))]
    EpisodesFailed {
        /// Episodes that failed.
        failed: usize,
        /// Episodes in all.
        episodes: usize,
        /// The report that lists them.
        report: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    #[diagnostic(code(pile::experiment::io))]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Shards that `pile eval merge` cannot put together (the message says why).
    #[error("{}: {problem}", dir.display())]
    #[diagnostic(code(pile::experiment::shard))]
    Shard {
        /// The shard directory at fault.
        dir: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// A results file or a plot is malformed.
    #[error("{}: {problem}", path.display())]
    #[diagnostic(code(pile::experiment::file))]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

impl ExperimentError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> ExperimentError {
        ExperimentError::Io {
            path: path.into(),
            source,
        }
    }
}
