//! The readable form of the trace: one line per event, and with `--explain` a line per
//! clause and per part of each decision.

use std::fmt::Write as _;
use std::io::{self, Write};

use super::{ActRow, Event, Observer, TargetReason};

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
        Event::GraspRefused {
            cycle,
            unit,
            width,
            max_opening,
        } => {
            let _ = write!(
                s,
                "{cycle:>4} refuse    grasp of unit {unit}: {:.1} cm wide, the gripper opens {:.1} cm; the test action instead",
                width * 100.0,
                max_opening * 100.0
            );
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
            if e.round {
                let _ = write!(s, " (a ball: shape only)");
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
            ..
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
    use super::super::*;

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
