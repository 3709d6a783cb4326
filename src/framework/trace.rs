//! The trace of an episode: one event per stage of the interaction loop, written as JSON
//! lines (flushed as it goes, so a crash loses nothing completed) and as readable text.
//!
//! Sinks are observers: the loop records events and never reads them back.

use std::fmt::Write as _;
use std::io::{self, Write};

use serde::{Deserialize, Serialize};

use crate::experiment::{Outcome, Summary};

/// A unit as the trace shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitRow {
    /// Unit id.
    pub id: u32,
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

/// What perception said about the last action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaluationRow {
    /// `matched`, `vanished`, `split`, `merged` or `reset`.
    pub topology: String,
    /// The target's unit in the new observation, when matched.
    pub matched_unit: Option<u32>,
    /// Translation of the best transform, m.
    pub translation: Option<f64>,
    /// Rotation of the best transform, degrees.
    pub rotation_deg: Option<f64>,
    /// Dense match fraction of the best transform.
    pub match_fraction: Option<f64>,
    /// Candidate transforms evaluated.
    pub candidates: u32,
    /// `still`, `small` or `large`.
    pub motion: String,
    /// This push's likelihood ratio.
    pub ratio: f64,
    /// The target's cumulative ratio after it.
    pub cumulative_ratio: f64,
}

/// One event of an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// The episode starts.
    Start {
        /// Strategy name.
        strategy: String,
        /// Scene file or robot name.
        scene: String,
        /// Seed.
        seed: u64,
        /// Param values, `name=value`.
        params: Vec<String>,
        /// Perception module.
        perception: String,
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
        unit: u32,
        /// Kept from the last cycle (`keep target when`), else selected.
        kept: bool,
        /// Why, in words.
        why: String,
    },
    /// An action was decided and planned.
    Act {
        /// Cycle.
        cycle: u32,
        /// ConfidentOfSingulation.
        confident: bool,
        /// `push` or `grasp`.
        action: String,
        /// The plan in words: start, direction, length; or centre, yaw, opening.
        plan: String,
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
        /// The fingers did not close fully: an item is counted.
        counted: bool,
        /// Inner finger distance after closing, m.
        final_opening: f64,
        /// Table I class (simulation only).
        outcome: Option<Outcome>,
        /// Items in the target unit (simulation only).
        target_items: Vec<u32>,
        /// Items delivered (simulation only).
        grasped_items: Vec<u32>,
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

/// Where trace events go.
pub trait TraceSink {
    /// Records one event. Implementations write it out before returning.
    fn record(&mut self, event: &Event) -> io::Result<()>;
}

/// Keeps events in memory (for tests and reports).
#[derive(Debug, Default)]
pub struct MemorySink {
    /// Events in order.
    pub events: Vec<Event>,
}

impl TraceSink for MemorySink {
    fn record(&mut self, event: &Event) -> io::Result<()> {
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

impl<W: Write> TraceSink for JsonLines<W> {
    fn record(&mut self, event: &Event) -> io::Result<()> {
        serde_json::to_writer(&mut self.out, event)?;
        self.out.write_all(b"\n")?;
        self.out.flush()
    }
}

/// Readable text, one line per event (flushed after every event).
pub struct Text<W: Write> {
    out: W,
}

impl<W: Write> Text<W> {
    /// Writes to `out`.
    pub fn new(out: W) -> Text<W> {
        Text { out }
    }
}

impl<W: Write> TraceSink for Text<W> {
    fn record(&mut self, event: &Event) -> io::Result<()> {
        self.out.write_all(render(event).as_bytes())?;
        self.out.flush()
    }
}

/// Several sinks at once.
pub struct Fanout<'a> {
    sinks: Vec<&'a mut dyn TraceSink>,
}

impl<'a> Fanout<'a> {
    /// Records into every sink given.
    pub fn new(sinks: Vec<&'a mut dyn TraceSink>) -> Fanout<'a> {
        Fanout { sinks }
    }
}

impl TraceSink for Fanout<'_> {
    fn record(&mut self, event: &Event) -> io::Result<()> {
        for sink in &mut self.sinks {
            sink.record(event)?;
        }
        Ok(())
    }
}

/// The readable form of one event (ends in a newline).
pub fn render(event: &Event) -> String {
    let mut s = String::new();
    match event {
        Event::Start {
            strategy,
            scene,
            seed,
            params,
            perception,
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
            kept,
            why,
        } => {
            let how = if *kept { "kept" } else { "selected" };
            let _ = write!(s, "{cycle:>4} target    unit {unit} {how}: {why}");
        }
        Event::Act {
            cycle,
            confident,
            action,
            plan,
        } => {
            let why = if *confident {
                "confident"
            } else {
                "not confident"
            };
            let _ = write!(s, "{cycle:>4} act       {why}: {action} {plan}");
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
            final_opening,
            outcome,
            ..
        } => {
            let verdict = if *counted {
                "counted"
            } else {
                "fingers closed: not counted"
            };
            let _ = write!(
                s,
                "{cycle:>4} grasp     {verdict} (opening {:.1} cm)",
                final_opening * 100.0
            );
            if let Some(o) = outcome {
                let _ = write!(s, "; truth: {}", o.label());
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
                unit: 3,
                kept: false,
                why: "smallest footprint".into(),
            },
            Event::Lost {
                cycle: 2,
                items: vec![4],
            },
        ];
        let mut sink = JsonLines::new(Vec::new());
        for e in &events {
            sink.record(e).unwrap();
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
    }

    #[test]
    fn text_is_one_line_per_event() {
        let line = render(&Event::Act {
            cycle: 12,
            confident: false,
            action: "push".into(),
            plan: "4.0 cm".into(),
        });
        assert_eq!(line, "  12 act       not confident: push 4.0 cm\n");
    }
}
