//! Where an episode's cycles and pushes went, from its traces: the figures of issue 12's
//! causes in docs/results.md ("Causes 1-5") and of "where the extra pushes go".
//!
//! - Cycles on targets that were dropped without a grasp: every cycle from a target's choice
//!   to the next choice of another target (or the end), when no grasp came in between.
//! - Pushes without a measurable motion: evaluated pushes whose motion class is not `large`
//!   (unmoved, under 1 cm, or a split, merge or vanished target).
//! - Matched pushes whose best match fraction is below 0.95.
//! - Targets by how their turn ended (a grasp and its Table I outcome, a split, merge or
//!   vanished unit, given up after more than ten pushes, dropped for another sooner, or the
//!   episode's end), with the pushes on them.
//!
//! `cargo run --release --example causes -- OUT/traces/adaptive-*.jsonl`
use std::collections::BTreeMap;

mod replay;
use replay::Trace;

/// A target pushed more times than this and then not kept was given up (the paper's
/// strategies' `max_pushes`).
const GIVE_UP_PUSHES: usize = 10;

/// The figures, summed over traces.
#[derive(Default)]
struct Tally {
    cycles: usize,
    dropped_cycles: usize,
    pushes: usize,
    unmeasured: usize,
    matched: usize,
    below: usize,
    /// How a target's turn ended -> (turns, pushes).
    ends: BTreeMap<String, (usize, usize)>,
}

/// A target's turn so far: its cycles and pushes, and whether a grasp came.
#[derive(Default)]
struct Turn {
    cycles: usize,
    pushes: usize,
    grasped: bool,
}

impl Tally {
    fn close(&mut self, turn: Option<Turn>, how: &str) {
        let Some(turn) = turn else { return };
        if !turn.grasped {
            self.dropped_cycles += turn.cycles;
        }
        let end = self.ends.entry(how.to_string()).or_default();
        end.0 += 1;
        end.1 += turn.pushes;
    }

    fn add(&mut self, trace: &Trace) {
        let mut turn: Option<Turn> = None;
        for e in &trace.events {
            match e["event"].as_str().unwrap_or_default() {
                "decide" => self.cycles += 1,
                "target" => {
                    if e["kept"] == false {
                        // Sec. VI-A: a target is kept for at most ten pushes.
                        let how = match &turn {
                            Some(t) if t.pushes > GIVE_UP_PUSHES => "given up",
                            _ => "dropped for another",
                        };
                        self.close(turn.take(), how);
                        turn = Some(Turn::default());
                    }
                    if let Some(t) = &mut turn {
                        t.cycles += 1;
                    }
                }
                "act" if e["action"] == "push" => {
                    self.pushes += 1;
                    if let Some(t) = &mut turn {
                        t.pushes += 1;
                    }
                }
                "evaluate" => {
                    let v = &e["evaluation"];
                    if v["motion"] != "large" {
                        self.unmeasured += 1;
                    }
                    match v["topology"].as_str().unwrap_or_default() {
                        "matched" => {
                            self.matched += 1;
                            if v["match_fraction"].as_f64().is_some_and(|m| m < 0.95) {
                                self.below += 1;
                            }
                        }
                        other @ ("split" | "merged" | "vanished") => {
                            self.close(turn.take(), other);
                        }
                        _ => {}
                    }
                }
                "grasp" => {
                    if let Some(mut t) = turn.take() {
                        t.grasped = true;
                        let outcome = e["truth"]["outcome"].as_str().unwrap_or("unscored");
                        self.close(Some(t), &format!("grasp: {outcome}"));
                    }
                }
                "end" => self.close(turn.take(), "the episode's end"),
                _ => {}
            }
        }
    }
}

fn percent(part: usize, whole: usize) -> f64 {
    100.0 * part as f64 / whole.max(1) as f64
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let paths: Vec<String> = std::env::args().skip(1).collect();
    if paths.is_empty() {
        return Err("usage: causes TRACE.jsonl...".into());
    }
    let mut tally = Tally::default();
    for path in &paths {
        tally.add(&Trace::read(path)?);
    }
    let t = &tally;
    println!("{} traces", paths.len());
    println!(
        "cycles on targets dropped without a grasp: {} of {} ({:.0} %)",
        t.dropped_cycles,
        t.cycles,
        percent(t.dropped_cycles, t.cycles)
    );
    println!(
        "pushes without a measurable motion: {} of {} ({:.0} %)",
        t.unmeasured,
        t.pushes,
        percent(t.unmeasured, t.pushes)
    );
    println!(
        "matched pushes below 0.95: {} of {} ({:.0} %)",
        t.below,
        t.matched,
        percent(t.below, t.matched)
    );
    println!("targets by how their turn ended:");
    for (how, (turns, pushes)) in &t.ends {
        println!(
            "  {how:24} {turns:5} targets {pushes:6} pushes ({:.2} a target)",
            *pushes as f64 / (*turns).max(1) as f64
        );
    }
    Ok(())
}
