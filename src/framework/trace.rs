//! The trace of an episode: one typed event per stage of the interaction loop, written as
//! JSON lines (flushed as it goes, so a crash loses nothing completed) and as readable text.
//!
//! Sinks are observers ([`Observer::event`]): the loop records events and never reads them
//! back. The JSON form is versioned ([`FORMAT`], in the `start` event) and described field by
//! field in `docs/trace.md`.

use std::io::{self, Write};

use serde::{Deserialize, Serialize};

mod text;
pub use text::{Text, render, render_explained};

use super::observer::Observer;
use super::reload::StrategySource;
use super::summary::Summary;
use crate::eval::{ContextSnapshot, Decision, Explanation};
use crate::vocab::{Motion, Outcome, PerceptionKind, Topology, UnitId};

/// The version of the JSON-lines trace format, recorded in every `start` event. Version 3:
/// the strategy's source in `start`, a `decide` event per decision (its context, decision and
/// explanation), `reload` events. Version 2: typed plans and target reasons, symbols as
/// enums, ground truth of a grasp in `truth`.
pub const FORMAT: u32 = 3;

/// A unit as the trace shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitRow {
    /// Unit id.
    pub id: UnitId,
    /// Cloud points.
    pub points: u32,
    /// Footprint area, m².
    pub area: f64,
    /// Height above the table, m.
    pub height: f64,
    /// Centroid on the table plane, m.
    pub x: f64,
    /// Centroid on the table plane, m.
    pub y: f64,
}

/// Why the target of a cycle is the one it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "by", rename_all = "snake_case")]
pub enum TargetReason {
    /// `keep target when` held: the last target, with its evidence so far.
    Kept {
        /// Pushes on it since it became the target.
        pushes: u32,
        /// Its cumulative likelihood ratio.
        ratio: f64,
    },
    /// `select` chose it.
    Selected {
        /// Its footprint area, m².
        area: f64,
        /// Units the strategy chose from.
        units: u32,
    },
}

/// A push as planned (table frame, metres and degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PushRow {
    /// Where the fingertips start, m.
    pub start: [f64; 2],
    /// The boundary point the push goes through, m.
    pub contact: [f64; 2],
    /// Direction of motion, degrees from the table's +x axis.
    pub direction_deg: f64,
    /// Fingertip travel, m.
    pub length: f64,
    /// Planned motion of the target, m.
    pub motion: f64,
    /// Fingertip height above the table, m.
    pub height: f64,
    /// No contact had room behind it: the push comes from the freest side.
    pub boxed_in: bool,
}

/// A grasp as commanded (table frame, metres and degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraspRow {
    /// Grasp centre on the table plane, m.
    pub center: [f64; 2],
    /// Fingertip height at the bottom of the descent, m.
    pub height: f64,
    /// Closing direction, degrees from the table's +x axis.
    pub yaw_deg: f64,
    /// Opening before the descent (capped by the gripper), m.
    pub opening: f64,
    /// The unit's footprint extent along the closing direction, m.
    pub width: f64,
}

/// What the loop does in a cycle, with its plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "action", rename_all = "snake_case")]
pub enum ActRow {
    /// A push.
    Push(PushRow),
    /// A grasp.
    Grasp(GraspRow),
    /// No push of the target stays in the workspace: it is left out until the scene changes.
    Skip {
        /// The unit left out.
        unit: UnitId,
        /// The planner's reason.
        reason: String,
    },
}

/// What perception said about the last push.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaluationRow {
    /// What the push did to the target's unit.
    pub topology: Topology,
    /// The target's unit in the new observation, when matched.
    pub matched_unit: Option<UnitId>,
    /// Translation of the best transform, m.
    pub translation: Option<f64>,
    /// Rotation of the best transform, degrees.
    pub rotation_deg: Option<f64>,
    /// Dense match fraction of the best transform.
    pub match_fraction: Option<f64>,
    /// Candidate transforms evaluated.
    pub candidates: u32,
    /// Where the best transform came from (`sparse`, `shape`, `refined`); absent in traces
    /// written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<crate::perception::Source>,
    /// The target was one ball before and after, matched by its shape alone.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub round: bool,
    /// Motion class of the best transform.
    pub motion: Motion,
    /// This push's likelihood ratio.
    pub ratio: f64,
    /// The target's cumulative ratio after it.
    pub cumulative_ratio: f64,
}

/// A grasp judged by ground truth (simulation only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspTruth {
    /// Table I class.
    pub outcome: Outcome,
    /// Items in the target unit.
    pub target_items: Vec<u32>,
    /// Items delivered to the arrangement area.
    pub grasped_items: Vec<u32>,
}

/// One event of an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// The episode starts.
    Start {
        /// The trace format version ([`FORMAT`]).
        format: u32,
        /// Strategy name.
        strategy: String,
        /// Scene file or robot name.
        scene: String,
        /// Seed.
        seed: u64,
        /// Param values, `name=value`.
        params: Vec<String>,
        /// Perception module.
        perception: PerceptionKind,
        /// The strategy file (for `pile replay`).
        source: StrategySource,
    },
    /// The strategy file changed, checked clean and runs from this cycle on
    /// (`pile run --watch`).
    Reload {
        /// The first cycle it decides.
        cycle: u32,
        /// Strategy name.
        strategy: String,
        /// Param values, `name=value`.
        params: Vec<String>,
        /// The new file.
        source: StrategySource,
    },
    /// The strategy decided, on this context (everything it can read), for these reasons.
    Decide {
        /// Cycle.
        cycle: u32,
        /// What the strategy read.
        context: Box<ContextSnapshot>,
        /// What it decided.
        decision: Decision,
        /// Why: every clause evaluated, part by part.
        explanation: Explanation,
    },
    /// An observation was segmented.
    Observe {
        /// Cycle number, from 1.
        cycle: u32,
        /// Robot time, s.
        time: f64,
        /// The spatial units.
        units: Vec<UnitRow>,
    },
    /// The target was chosen.
    Target {
        /// Cycle.
        cycle: u32,
        /// Unit id.
        unit: UnitId,
        /// Kept from the last cycle (`keep target when`), else selected.
        kept: bool,
        /// Why.
        reason: TargetReason,
    },
    /// The strategy decided to grasp a unit wider than the gripper opens: the fingers
    /// cannot close around it, so the loop makes the strategy's test action instead, which
    /// follows in this cycle's `act` (at most `EpisodeOptions::max_refusals` times for one
    /// unit).
    GraspRefused {
        /// Cycle.
        cycle: u32,
        /// The unit.
        unit: UnitId,
        /// Its footprint extent along the grasp's closing direction, m.
        width: f64,
        /// Widest the gripper opens, m.
        max_opening: f64,
    },
    /// An action was decided and planned.
    Act {
        /// Cycle.
        cycle: u32,
        /// ConfidentOfSingulation.
        confident: bool,
        /// The action and its plan.
        #[serde(flatten)]
        act: ActRow,
    },
    /// Perception evaluated the last push.
    Evaluate {
        /// Cycle.
        cycle: u32,
        /// The evaluation.
        evaluation: EvaluationRow,
    },
    /// A grasp finished.
    Grasp {
        /// Cycle.
        cycle: u32,
        /// An item is counted: the fingers did not close fully, or the look at the
        /// arrangement slot saw it arrive.
        counted: bool,
        /// Counted by the look at the arrangement slot (the fingers closed fully).
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        placement: bool,
        /// The robot looked at the arrangement slot (the fingers closed fully and it can
        /// look), charged as one more observation of robot time.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        looked: bool,
        /// Inner finger distance after closing, m.
        final_opening: f64,
        /// Ground truth (simulation only).
        truth: Option<GraspTruth>,
    },
    /// Items left the scene without being delivered (simulation only).
    Lost {
        /// Cycle.
        cycle: u32,
        /// Item ids.
        items: Vec<u32>,
    },
    /// The episode stopped on an error.
    Error {
        /// Cycle.
        cycle: u32,
        /// The diagnostic's code.
        code: Option<String>,
        /// The diagnostic, rendered as text.
        message: String,
    },
    /// The episode ended.
    End {
        /// The episode's Table II rows.
        summary: Summary,
    },
}

/// Keeps events in memory (for tests and reports).
#[derive(Debug, Default)]
pub struct MemorySink {
    /// Events in order.
    pub events: Vec<Event>,
}

impl Observer for MemorySink {
    fn event(&mut self, event: &Event) -> io::Result<()> {
        self.events.push(event.clone());
        Ok(())
    }
}

/// One JSON object per line, flushed after every event.
pub struct JsonLines<W: Write> {
    out: W,
}

impl<W: Write> JsonLines<W> {
    /// Writes to `out`.
    pub fn new(out: W) -> JsonLines<W> {
        JsonLines { out }
    }

    /// The writer back, e.g. to commit an [`crate::output::AtomicFile`].
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> Observer for JsonLines<W> {
    fn event(&mut self, event: &Event) -> io::Result<()> {
        serde_json::to_writer(&mut self.out, event)?;
        self.out.write_all(b"\n")?;
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_lines_round_trip_and_flush_per_event() {
        let events = vec![
            Event::Target {
                cycle: 1,
                unit: UnitId(3),
                kept: false,
                reason: TargetReason::Selected {
                    area: 0.003,
                    units: 4,
                },
            },
            Event::Act {
                cycle: 1,
                confident: false,
                act: ActRow::Skip {
                    unit: UnitId(3),
                    reason: "no push".into(),
                },
            },
            Event::Lost {
                cycle: 2,
                items: vec![4],
            },
        ];
        let mut sink = JsonLines::new(Vec::new());
        for e in &events {
            sink.event(e).unwrap();
        }
        let text = String::from_utf8(sink.out).unwrap();
        let back: Vec<Event> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(back, events);
        assert!(
            text.lines()
                .next()
                .unwrap()
                .starts_with(r#"{"event":"target""#)
        );
        assert!(text.contains(r#""action":"skip""#), "{text}");
    }
}
