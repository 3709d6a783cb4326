//! Wall time per stage of the loop (an observer), for `pile run`'s report and the benchmarks.

use std::fmt;
use std::time::Duration;

/// Accumulated wall time per stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// `Robot::observe` (the simulator renders here).
    pub observe: Duration,
    /// Segmentation.
    pub segment: Duration,
    /// Evaluation of pushes.
    pub evaluate: Duration,
    /// Strategy decisions.
    pub decide: Duration,
    /// Robot motions (the simulator's physics here).
    pub act: Duration,
}

impl fmt::Display for Timings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        write!(
            f,
            "observe {:.0} ms, segment {:.0} ms, evaluate {:.0} ms, decide {:.1} ms, act (physics) {:.0} ms",
            ms(self.observe),
            ms(self.segment),
            ms(self.evaluate),
            ms(self.decide),
            ms(self.act)
        )
    }
}

impl super::Observer for Timings {
    fn stage(&mut self, stage: super::Stage, wall: Duration) {
        use super::Stage;
        let slot = match stage {
            Stage::Observe => &mut self.observe,
            Stage::Segment => &mut self.segment,
            Stage::Evaluate => &mut self.evaluate,
            Stage::Decide => &mut self.decide,
            Stage::Act => &mut self.act,
        };
        *slot += wall;
    }
}
