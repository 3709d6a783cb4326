//! Experiments: scoring grasps by the paper's Table I and episodes by its Table II, training
//! the likelihood model (Sec. V-D/E, Fig. 7), and evaluating strategies on test piles
//! (Sec. VI) with their reports and figures.

mod error;
pub mod eval;
mod outcome;
pub mod plots;
pub mod report;
pub mod roc;
pub mod train;

pub use error::ExperimentError;
pub use eval::{EpisodeRecord, EvalOptions, Results};
pub use outcome::{GraspRecord, Outcome, OutcomeCounts, Summary};
pub use train::{TrainOptions, Training};
