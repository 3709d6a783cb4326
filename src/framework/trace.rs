//! The trace of an episode: one typed event per stage of the interaction loop, written as
//! JSON lines (flushed as it goes, so a crash loses nothing completed) and as readable text.
//!
//! Sinks are observers ([`Observer::event`]): the loop records events and never reads them
//! back. The JSON form is versioned ([`FORMAT`], in the `start` event) and described field by
//! field in `docs/trace.md`.

use std::fmt::Write as _;
use std::io::{self, Write};

use serde::{Deserialize, Serialize};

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

/// Readable text, one line per event (flushed after every event); with `explain`, the
/// decisions' explanations too.
pub struct Text<W: Write> {
    out: W,
    explain: bool,
}

impl<W: Write> Text<W> {
    /// Writes to `out`.
    pub fn new(out: W) -> Text<W> {
        Text {
            out,
            explain: false,
        }
    }

    /// Writes every decision's explanation too (`--explain`).
    pub fn explained(mut self) -> Text<W> {
        self.explain = true;
        self
    }
}

impl<W: Write> Observer for Text<W> {
    fn event(&mut self, event: &Event) -> io::Result<()> {
        let text = if self.explain {
            render_explained(event)
        } else {
            render(event)
        };
        self.out.write_all(text.as_bytes())?;
        self.out.flush()
    }
}

/// The readable form of one event with a decision's explanation: a line per clause and per
/// part of its condition (`pile run --explain`); other events as [`render`] has them.
pub fn render_explained(event: &Event) -> String {
    match event {
        Event::Decide {
            cycle, explanation, ..
        } => {
            let mut s = format!("{cycle:>4} decide\n");
            for line in explanation.lines("          ") {
                s.push_str(&line);
                s.push('\n');
            }
            s
        }
        other => render(other),
    }
}

/// The readable form of one event (ends in a newline). A `decide` event is shown only by
/// [`render_explained`]: the `target` and `act` lines say what it decided.
pub fn render(event: &Event) -> String {
    let mut s = String::new();
    match event {
        Event::Decide { .. } => return s,
        Event::Reload {
            cycle,
            strategy,
            source,
            ..
        } => {
            let _ = write!(
                s,
                "{cycle:>4} reload    strategy {strategy} from {} (hash {}): used from this cycle on",
                source.file, source.hash
            );
        }
        Event::Start {
            strategy,
            scene,
            seed,
            params,
            perception,
            ..
        } => {
            let _ = write!(
                s,
                "start     strategy {strategy} on {scene}, seed {seed}, perception {perception}"
            );
            if !params.is_empty() {
                let _ = write!(s, " ({})", params.join(", "));
            }
        }
        Event::Observe { cycle, time, units } => {
            let list: Vec<String> = units
                .iter()
                .map(|u| {
                    format!(
                        "{}: {:.1} cm2 {:.1} cm",
                        u.id,
                        u.area * 1e4,
                        u.height * 100.0
                    )
                })
                .collect();
            let _ = write!(
                s,
                "{cycle:>4} observe   t={time:.1}s, {} units [{}]",
                units.len(),
                list.join("; ")
            );
        }
        Event::Target {
            cycle,
            unit,
            reason,
            ..
        } => {
            let _ = match reason {
                TargetReason::Kept { pushes, ratio } => write!(
                    s,
                    "{cycle:>4} target    unit {unit} kept: {pushes} pushes, ratio {ratio:.2}"
                ),
                TargetReason::Selected { area, units } => write!(
                    s,
                    "{cycle:>4} target    unit {unit} selected: {:.1} cm2 of {units} units",
                    area * 1e4
                ),
            };
        }
        Event::Act {
            cycle,
            confident,
            act,
        } => {
            let why = if *confident {
                "confident"
            } else {
                "not confident"
            };
            let _ = write!(s, "{cycle:>4} act       {why}: ");
            let _ = match act {
                ActRow::Push(p) => write!(
                    s,
                    "push from ({:.3}, {:.3}) m toward {:.0} deg, {:.1} cm (target moves {:.1} cm) at {:.1} cm{}",
                    p.start[0],
                    p.start[1],
                    p.direction_deg,
                    p.length * 100.0,
                    p.motion * 100.0,
                    p.height * 100.0,
                    if p.boxed_in {
                        "; boxed in: from the freest side"
                    } else {
                        ""
                    }
                ),
                ActRow::Grasp(g) => write!(
                    s,
                    "grasp at ({:.3}, {:.3}) m, closing along {:.0} deg, opening {:.1} cm (unit {:.1} cm wide)",
                    g.center[0],
                    g.center[1],
                    g.yaw_deg,
                    g.opening * 100.0,
                    g.width * 100.0
                ),
                ActRow::Skip { unit, reason } => write!(
                    s,
                    "skip {reason}; unit {unit} is left out until the scene changes"
                ),
            };
        }
        Event::Evaluate {
            cycle,
            evaluation: e,
        } => {
            let _ = write!(s, "{cycle:>4} evaluate  {}", e.topology);
            if let (Some(t), Some(r), Some(m)) = (e.translation, e.rotation_deg, e.match_fraction) {
                let _ = write!(
                    s,
                    "; best of {} moved {:.1} cm, {r:.1} deg, match {m:.2}",
                    e.candidates,
                    t * 100.0
                );
            }
            let _ = write!(
                s,
                "; {} motion; ratio {:.2}, cumulative {:.2}",
                e.motion, e.ratio, e.cumulative_ratio
            );
        }
        Event::Grasp {
            cycle,
            counted,
            placement,
            final_opening,
            truth,
        } => {
            let verdict = if *placement {
                "fingers closed: counted at its slot"
            } else if *counted {
                "counted"
            } else {
                "fingers closed: not counted"
            };
            let _ = write!(
                s,
                "{cycle:>4} grasp     {verdict} (opening {:.1} cm)",
                final_opening * 100.0
            );
            if let Some(t) = truth {
                let _ = write!(s, "; truth: {}", t.outcome.label());
            }
        }
        Event::Lost { cycle, items } => {
            let _ = write!(s, "{cycle:>4} lost      items {items:?}");
        }
        Event::Error { cycle, message, .. } => {
            let _ = write!(s, "{cycle:>4} error     {}", message.trim_end());
        }
        Event::End { summary: m } => {
            let _ = write!(
                s,
                "end       {}: counted {}/{} items, {} grasps, {} pushes, {:.0} s robot time",
                m.end, m.counted, m.items, m.grasp_attempts, m.pushes, m.robot_seconds
            );
        }
    }
    s.push('\n');
    s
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

    #[test]
    fn text_is_one_line_per_event() {
        let line = render(&Event::Act {
            cycle: 12,
            confident: false,
            act: ActRow::Push(PushRow {
                start: [0.1, -0.2],
                contact: [0.11, -0.2],
                direction_deg: 90.0,
                length: 0.04,
                motion: 0.03,
                height: 0.02,
                boxed_in: false,
            }),
        });
        assert_eq!(
            line,
            "  12 act       not confident: push from (0.100, -0.200) m toward 90 deg, 4.0 cm (target moves 3.0 cm) at 2.0 cm\n"
        );
    }
}
