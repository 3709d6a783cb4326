//! Wall time per stage of the loop (an observer), for `pile run`'s report, `pile eval`'s
//! results and `pile bench`.
//!
//! Wall time depends on the machine and its load: it is never part of a trace, and the
//! outputs that carry it keep it in its own `timings` object, apart from the deterministic
//! fields.

use std::fmt;
use std::time::Duration;

use super::observer::{Observer, Stage};

/// Every stage whose wall time is reported, in cycle order.
pub const STAGES: [Stage; 6] = [
    Stage::Observe,
    Stage::Segment,
    Stage::Decide,
    Stage::Push,
    Stage::Grasp,
    Stage::Evaluate,
];

impl Stage {
    /// The stage's name in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Observe => "observe",
            Stage::Segment => "segment",
            Stage::Decide => "decide",
            Stage::Push => "push",
            Stage::Grasp => "grasp",
            Stage::Evaluate => "evaluate",
        }
    }

    fn index(self) -> usize {
        STAGES
            .iter()
            .position(|s| *s == self)
            .expect("every stage is listed")
    }
}

/// Accumulated wall time and number of calls per stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    total: [Duration; STAGES.len()],
    calls: [u32; STAGES.len()],
}

impl Timings {
    /// Total wall time of `stage`.
    pub fn total(&self, stage: Stage) -> Duration {
        self.total[stage.index()]
    }

    /// How often `stage` ran.
    pub fn calls(&self, stage: Stage) -> u32 {
        self.calls[stage.index()]
    }

    /// The totals in seconds, as the JSON outputs carry them.
    pub fn seconds(&self) -> StageSeconds {
        let s = |stage| self.total(stage).as_secs_f64();
        StageSeconds {
            observe: s(Stage::Observe),
            segment: s(Stage::Segment),
            decide: s(Stage::Decide),
            push: s(Stage::Push),
            grasp: s(Stage::Grasp),
            evaluate: s(Stage::Evaluate),
        }
    }
}

/// Wall-clock seconds spent in each stage of an episode (totals over its cycles): the
/// `timings` object of `pile run --json` and of every episode in `results.json`. These
/// figures depend on the machine and its load; no other field does.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageSeconds {
    /// `Robot::observe` (the simulator renders here).
    pub observe: f64,
    /// Segmentation.
    pub segment: f64,
    /// Strategy decisions.
    pub decide: f64,
    /// Pushes (the simulator's physics here).
    pub push: f64,
    /// Grasps and placing (the simulator's physics here).
    pub grasp: f64,
    /// Evaluation of pushes.
    pub evaluate: f64,
}

impl fmt::Display for Timings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = STAGES
            .iter()
            .map(|&s| {
                let ms = self.total(s).as_secs_f64() * 1e3;
                match self.calls(s) {
                    0 => format!("{} -", s.name()),
                    n => format!(
                        "{} {ms:.0} ms ({:.1} ms x {n})",
                        s.name(),
                        ms / f64::from(n)
                    ),
                }
            })
            .collect();
        f.write_str(&parts.join(", "))
    }
}

impl Observer for Timings {
    fn stage(&mut self, stage: Stage, wall: Duration) {
        let i = stage.index();
        self.total[i] += wall;
        self.calls[i] += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stages_add_up_and_serialize_as_seconds() {
        let mut t = Timings::default();
        t.stage(Stage::Push, Duration::from_millis(20));
        t.stage(Stage::Push, Duration::from_millis(30));
        t.stage(Stage::Grasp, Duration::from_millis(5));
        assert_eq!(t.total(Stage::Push), Duration::from_millis(50));
        assert_eq!(t.calls(Stage::Push), 2);
        assert_eq!(t.calls(Stage::Observe), 0);
        let json = serde_json::to_value(t.seconds()).unwrap();
        assert_eq!(json["push"], 0.05);
        assert_eq!(json["grasp"], 0.005);
        assert!(t.to_string().contains("push 50 ms (25.0 ms x 2)"), "{t}");
    }
}
