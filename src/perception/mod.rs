//! Perception (paper Sec. IV-V): RGB-D observations to spatial units, and before/after
//! pairs to evidence that the pushed unit moved as one rigid item.
//!
//! * [`segment()`]: back-projection, table plane (RANSAC or known), workspace crop,
//!   Euclidean clustering into [`SpatialUnit`]s of a [`SceneState`].
//! * [`evaluate()`]: unit matching and topology, sparse Harris + Lucas-Kanade
//!   correspondences, cascaded RANSAC rigid transforms, dense colour-aware match fraction
//!   over the points the after view can see, the shape-based alternative (alone, or when
//!   the sparse module finds nothing), and the likelihood ratio of a single item.
//! * [`Placement::look`]: whether a grasp delivered an item to its arrangement slot, for
//!   counting where finger closure cannot tell.
//!
//! One push of the framework loop (paper Fig. 3):
//!
//! ```no_run
//! use pile::perception::{
//!     Accumulated, EvaluateParams, LikelihoodModel, SegmentParams, Target, View, evaluate,
//!     load_observation, segment,
//! };
//! # fn main() -> Result<(), pile::perception::PerceptionError> {
//! let model = LikelihoodModel::shipped();
//! let before = load_observation("before.toml".as_ref())?;
//! let scene = segment(&before, &SegmentParams::default())?;
//! let target = scene.smallest().expect("a unit").id;
//! // ... the robot pushes the target ...
//! let after = load_observation("after.toml".as_ref())?;
//! let after_scene = segment(&after, &SegmentParams::default())?;
//! let ev = evaluate(
//!     View { observation: &before, scene: &scene },
//!     View { observation: &after, scene: &after_scene },
//!     Target::Unit(target),
//!     &EvaluateParams::default(),
//! )?;
//! let mut ratio = Accumulated::default();
//! if ev.topology.is_reset() {
//!     ratio.reset();
//! } else if let Some((_class, r)) = model.assess(&ev) {
//!     ratio.push(r);
//! }
//! # Ok(()) }
//! ```

pub mod cli;
pub mod cloud;
pub mod cluster;
pub mod crop;
pub mod dense;
pub mod error;
pub mod evaluate;
pub mod features;
pub mod io;
pub mod likelihood;
pub mod matching;
pub mod organised;
pub mod pcd;
pub mod placement;
pub mod plane;
pub mod refine;
pub mod rigid;
pub mod segment;
pub mod shape;
pub mod sphere;
pub mod synth;
pub mod units;
pub mod visibility;

pub use cloud::Cloud;
pub use error::PerceptionError;
pub use evaluate::{
    Candidate, EvaluateParams, Evidence, Module, ShapeFallback, Source, Target, View, evaluate,
};
pub use io::load_observation;
pub use likelihood::{Accumulated, LikelihoodModel, MotionClass};
pub use matching::Topology;
pub use placement::{Placement, PlacementParams};
pub use segment::{PlaneSource, SegmentParams, segment};
pub use units::{SceneState, SpatialUnit, UnitId};

/// Where the real recorded data lives: `$PILE_REAL_DATA`, else `../shared/data` relative to
/// the crate root; `None` when neither exists.
pub fn real_data_dir() -> Option<std::path::PathBuf> {
    let dir = std::env::var_os("PILE_REAL_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    dir.is_dir().then_some(dir)
}
