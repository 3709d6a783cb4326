//! The pile interaction framework (Fig. 3): the loop that binds a strategy to perception,
//! planning and a robot, and the trace it leaves.
//!
//! One cycle, stage by stage ([`cycle`]): observe → decide → plan → act → evaluate → update
//! ([`state::LoopState`]); [`run_episode`] sequences them. Everything that watches is an
//! [`Observer`]: the trace sinks ([`trace`]), pictures, [`Timings`], and scoring from ground
//! truth (in `experiment`, which this module never imports).

mod context;
pub mod cycle;
mod episode;
pub mod geometry;
pub mod interrupt;
pub mod memory;
mod observer;
mod options;
pub mod pictures;
pub mod reload;
pub mod replay;
pub mod state;
mod summary;
mod timing;
pub mod trace;

pub use context::LoopContext;
pub use cycle::{Perceived, Planned, StageError};
pub use episode::{
    DEFAULT_MAX_CYCLES, EpisodeOptions, EpisodeResult, run_episode, run_episode_watched,
};
pub use observer::{Observer, Observers, Stage};
pub use options::evaluate_params;
pub use reload::{Reload, Reloader, StrategySource};
pub use summary::{OutcomeCounts, Summary};
pub use timing::{STAGES, StageSeconds, Timings};

/// An episode's Table II rows as text.
pub fn summary_table(s: &Summary) -> String {
    let per = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.1}"));
    let o = &s.outcomes;
    // Without ground truth (a real robot) the pile's size is unknown.
    let (items, accuracy) = if s.items == 0 && s.counted > 0 {
        ("unknown (no ground truth)".to_string(), "-".to_string())
    } else {
        (s.items.to_string(), format!("{:.2}", s.count_accuracy))
    };
    [
        format!("items in pile          {items}"),
        format!("items counted          {}", s.counted),
        format!("count accuracy         {accuracy}"),
        format!("grasp attempts         {}", s.grasp_attempts),
        format!("pushes                 {}", s.pushes),
        format!("(i) single             {}", o.single),
        format!("(ii) lucky             {}", o.lucky),
        format!("(iii) cluttered        {}", o.cluttered),
        format!("(iv) multiple          {}", o.multiple),
        format!("(v) empty single       {}", o.empty_single),
        format!("(vi) empty multiple    {}", o.empty_multiple),
        format!("(vii) lost items       {}", o.lost),
        format!("single / attempts      {:.2}", s.single_rate),
        format!("(single+lucky) / att.  {:.2}", s.single_or_lucky_rate),
        format!("grasps / counted       {}", per(s.grasps_per_counted)),
        format!("pushes / counted       {}", per(s.pushes_per_counted)),
        format!(
            "minutes / counted      {}",
            per(s.seconds_per_counted.map(|x| x / 60.0))
        ),
        format!("ended                  {} after {} cycles", s.end, s.cycles),
    ]
    .join("\n")
}
pub use trace::{Event, JsonLines, MemorySink, Text};
