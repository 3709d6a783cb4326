//! Wall-time samples of every call of every stage (an observer), and their medians.

use std::time::{Duration, Instant};

use crate::framework::{Observer, Perceived, STAGES, Stage};
use crate::robot::Robot;

/// What is measured: the loop's stages, the whole cycle, and the benchmark's own
/// measurements outside the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Dropping and settling the pile (`SimRobot::new`).
    Settle,
    /// One 640 x 480 (or downscaled) RGB-D render of the settled pile, every ray cast (no
    /// previous frame to reuse), outside the loop.
    Render,
    /// A stage of the loop.
    Stage(Stage),
    /// One whole interaction cycle: decide, plan, act, observe, segment, evaluate.
    Cycle,
}

impl Measure {
    /// Every measure, in table order.
    pub fn all() -> Vec<Measure> {
        let mut all = vec![Measure::Settle, Measure::Render];
        all.extend(STAGES.iter().map(|&s| Measure::Stage(s)));
        all.push(Measure::Cycle);
        all
    }

    /// Its name in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Settle => "settle",
            Measure::Render => "render",
            Measure::Stage(s) => s.name(),
            Measure::Cycle => "cycle",
        }
    }

    /// What it covers, for the table's legend.
    pub fn meaning(self) -> &'static str {
        match self {
            Measure::Settle => "drop and settle the pile (once per seed)",
            Measure::Render => "one whole RGB-D frame of the settled pile, outside the loop",
            Measure::Stage(Stage::Observe) => {
                "Robot::observe in the loop (render + noise; recasts what moved)"
            }
            Measure::Stage(Stage::Segment) => "plane + clusters + units of one frame",
            Measure::Stage(Stage::Decide) => "the strategy's decision",
            Measure::Stage(Stage::Push) => "one push: physics from approach to retreat",
            Measure::Stage(Stage::Grasp) => "one grasp and place: physics",
            Measure::Stage(Stage::Evaluate) => "evaluation of one push (flow, RANSAC, dense)",
            Measure::Cycle => "decide + plan + act + observe + segment + evaluate",
        }
    }
}

/// Samples of one measure.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Samples(pub Vec<Duration>);

impl Samples {
    /// Times `f` and keeps the sample.
    pub fn time<T>(&mut self, f: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let out = f();
        self.0.push(t.elapsed());
        out
    }

    /// The median (the mean of the two middle samples for an even count), or `None`.
    pub fn median(&self) -> Option<Duration> {
        let mut v = self.0.clone();
        v.sort();
        let n = v.len();
        match n {
            0 => None,
            _ if n % 2 == 1 => Some(v[n / 2]),
            _ => Some((v[n / 2 - 1] + v[n / 2]) / 2),
        }
    }

    /// The smallest and largest sample, or `None`.
    pub fn range(&self) -> Option<(Duration, Duration)> {
        Some((*self.0.iter().min()?, *self.0.iter().max()?))
    }
}

/// Watches episodes: a sample per stage call and per whole cycle.
#[derive(Debug, Default)]
pub struct StageSamples {
    /// Samples per stage, in the order of [`STAGES`].
    pub stages: [Samples; STAGES.len()],
    /// Whole cycles.
    pub cycles: Samples,
    /// The end of the last cycle (or of the first observation).
    mark: Option<Instant>,
}

impl StageSamples {
    /// The samples of `stage`.
    pub fn stage(&self, stage: Stage) -> &Samples {
        let i = STAGES.iter().position(|s| *s == stage).expect("listed");
        &self.stages[i]
    }

    /// Starts a new episode (the cycle clock waits for its first observation).
    pub fn next_episode(&mut self) {
        self.mark = None;
    }
}

impl Observer for StageSamples {
    fn observed(&mut self, _cycle: u32, _time: f64, _view: &Perceived) {
        // The first observation of an episode starts the first cycle; later ones are part
        // of the cycle that moved the robot.
        self.mark.get_or_insert_with(Instant::now);
    }

    fn acted(&mut self, _cycle: u32, _robot: &dyn Robot) -> Vec<crate::framework::Event> {
        let now = Instant::now();
        if let Some(start) = self.mark.replace(now) {
            self.cycles.0.push(now - start);
        }
        Vec::new()
    }

    fn stage(&mut self, stage: Stage, wall: Duration) {
        let i = STAGES.iter().position(|s| *s == stage).expect("listed");
        self.stages[i].0.push(wall);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_of_odd_even_and_empty_sample_sets() {
        let ms = |v: &[u64]| Samples(v.iter().map(|&m| Duration::from_millis(m)).collect());
        assert_eq!(ms(&[5, 1, 3]).median(), Some(Duration::from_millis(3)));
        assert_eq!(
            ms(&[4, 1, 3, 2]).median(),
            Some(Duration::from_micros(2500))
        );
        assert_eq!(ms(&[]).median(), None);
        assert_eq!(
            ms(&[4, 1, 9]).range(),
            Some((Duration::from_millis(1), Duration::from_millis(9)))
        );
    }
}
