//! The pile interaction framework (Fig. 3): the loop that binds a strategy to perception,
//! planning and a robot, and the trace it leaves.

pub mod trace;

pub use trace::{Event, JsonLines, MemorySink, Text, TraceSink};
