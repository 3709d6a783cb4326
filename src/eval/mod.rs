//! The interpreter over checked programs: values, the decision context, limits, run-time
//! errors and param overrides.

mod context;
mod error;
mod expr;
mod interp;
mod overrides;
mod value;

pub use context::{ContextSnapshot, DecisionContext, HistorySnapshot, LastSnapshot, UnitSnapshot};
pub use error::{RuntimeError, RuntimeErrorKind};
pub use interp::{Interpreter, Limits};
pub use overrides::parse_overrides;
pub use value::{Action, Decision, Direction, GraspAction, PushAction, UnitId, Value};
