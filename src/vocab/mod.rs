//! The vocabulary at the bottom of the crate: typed ids, the language's types, and the
//! symbols that travel from a strategy's clauses through the loop into the trace.
//!
//! Nothing here depends on any other module of pile, so the builtin registry, the checker,
//! the interpreter, perception, the loop and the experiments can all share it.

mod ids;
mod outcome;
mod symbols;
pub mod types;

pub use ids::UnitId;
pub use outcome::Outcome;
pub use symbols::{ActionKind, Direction, EndReason, Motion, PerceptionKind, Symbol, Topology};
pub use types::{Family, Type};
