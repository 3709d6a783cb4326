//! The interpreter over checked programs: values, the decision context, limits, run-time
//! and run-time errors (param overrides are checked by `check::parse_overrides`).

mod afresh;
mod context;
mod error;
mod explain;
mod expr;
mod interp;
mod value;

pub use context::{ContextSnapshot, DecisionContext, HistorySnapshot, LastSnapshot, UnitSnapshot};
pub use error::{RuntimeError, RuntimeErrorKind};
pub use explain::{Candidate, ClauseKind, ClauseRecord, Explanation, Part, Shown};
pub use interp::{Interpreter, Limits};
pub use value::{Action, Decision, Direction, GraspAction, PushAction, UnitId, Value};
