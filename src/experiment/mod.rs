//! Experiments: scoring grasps by the paper's Table I and episodes by its Table II, training
//! the likelihood model (Sec. V-D/E, Fig. 7), and evaluating strategies on test piles
//! (Sec. VI) with their reports and figures.

mod error;
pub mod eval;
pub mod merge;
mod outcome;
pub mod plots;
pub mod report;
pub mod roc;
mod score;
pub mod sequences;
pub mod shard;
pub mod train;
mod train_output;
pub mod validation;

pub use error::ExperimentError;
pub use eval::{EpisodeRecord, EvalOptions, Results};
pub use outcome::{GraspRecord, Outcome, OutcomeCounts, Summary, summarise};
pub use score::Scoring;
pub use train::{TrainOptions, Training};

/// Every scene loaded before any work starts, so that a bad file fails at once.
fn load_scenes(
    paths: &[std::path::PathBuf],
) -> Result<Vec<crate::robot::sim::Scene>, ExperimentError> {
    paths
        .iter()
        .map(crate::robot::sim::Scene::load)
        .map(|r| r.map_err(ExperimentError::from))
        .collect()
}

/// A pool of `jobs` worker threads (at least one) for episodes or push sequences.
fn pool(jobs: usize) -> Result<rayon::ThreadPool, ExperimentError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| ExperimentError::BadOption(format!("thread pool: {e}")))
}
