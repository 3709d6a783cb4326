//! Tutorial 1: embed the interpreter. Check a strategy from Rust, implement
//! `DecisionContext` over your own scene type, and ask for decisions.
//!
//! Run: `cargo run --example t01_decide`
//!
//! Expected output:
//! ```text
//! cycle 1: target 2 (new), test: Push(PushAction { unit: UnitId(2), max_length: 0.04, direction: Away, height: 0.02, min_length: 0.015, angle: 0.0 })
//! cycle 2: target 2 (kept), test: Push(PushAction { unit: UnitId(2), max_length: 0.04, direction: Away, height: 0.02, min_length: 0.015, angle: 0.0 })
//! cycle 3: target 2 (kept), complete: Grasp(GraspAction { unit: UnitId(2), opening: 0.09 })
//! cycle 4: target 1 (new), test: Push(PushAction { unit: UnitId(1), max_length: 0.04, direction: Away, height: 0.02, min_length: 0.015, angle: 0.0 })
//! cycle 5: target 1 (kept), test: Push(PushAction { unit: UnitId(1), max_length: 0.04, direction: Away, height: 0.02, min_length: 0.015, angle: 0.0 })
//! cycle 6: target 1 (kept), complete: Grasp(GraspAction { unit: UnitId(1), opening: 0.09 })
//! cycle 7: done
//! ```

use pile::builtins::{HistoryAttr, LastAttr, UnitAttr};
use pile::eval::{Decision, DecisionContext, Interpreter, UnitId, Value};

/// A toy scene: footprint areas in cm², per-target pushes and ratio, the last action.
struct Toy {
    areas: Vec<(u32, f64)>,
    target: Option<u32>,
    pushes: u32,
    ratio: f64,
    last_push: bool,
}

impl DecisionContext for Toy {
    fn units(&self) -> Vec<UnitId> {
        self.areas.iter().map(|(id, _)| UnitId(*id)).collect()
    }
    fn unit_field(&self, unit: UnitId, attr: UnitAttr) -> Option<f64> {
        let tracked = self.target == Some(unit.0);
        match attr {
            UnitAttr::Area => self
                .areas
                .iter()
                .find(|(id, _)| *id == unit.0)
                .map(|(_, a)| a * 1e-4),
            UnitAttr::Pushes => Some(if tracked { f64::from(self.pushes) } else { 0.0 }),
            UnitAttr::Ratio => Some(if tracked { self.ratio } else { 1.0 }),
            // This toy never gives up on a unit.
            UnitAttr::GivenUp => Some(0.0),
            _ => None,
        }
    }
    fn last_target(&self) -> Option<UnitId> {
        self.target.map(UnitId)
    }
    fn last(&self, attr: LastAttr) -> Option<Value> {
        let symbol = |name| Value::Symbol(pile::builtins::symbol(name).unwrap());
        Some(match attr {
            LastAttr::Action => symbol(if self.last_push { "push" } else { "none" }),
            LastAttr::Topology => symbol(if self.target.is_some() {
                "matched"
            } else {
                "reset"
            }),
            LastAttr::Matched => Value::Bool(self.target.is_some()),
            LastAttr::Removed | LastAttr::Counted => Value::Bool(false),
            _ => return None,
        })
    }
    fn history(&self, _: HistoryAttr) -> Option<f64> {
        None // this toy keeps no episode counts; `adaptive` reads none
    }
}

/// The tutorial's episode, one line per cycle.
pub fn run() -> Vec<String> {
    let mut lines = Vec::new();
    let program = pile::check::check_source("adaptive.pile", pile::strategies::ADAPTIVE)
        .expect("the shipped strategy checks");
    let interp = Interpreter::new(&program, "adaptive").expect("strategy `adaptive`");

    let mut toy = Toy {
        areas: vec![(1, 80.0), (2, 25.0)],
        target: None,
        pushes: 0,
        ratio: 1.0,
        last_push: false,
    };
    for cycle in 1.. {
        match interp.decide(&toy).expect("decision") {
            Decision::Done => {
                lines.push(format!("cycle {cycle}: done"));
                break;
            }
            Decision::Act {
                target,
                kept,
                confident,
                action,
            } => {
                let how = if kept { "kept" } else { "new" };
                let kind = if confident { "complete" } else { "test" };
                lines.push(format!(
                    "cycle {cycle}: target {} ({how}), {kind}: {action:?}",
                    target.0
                ));
                if confident {
                    // The grasp lifted the unit: it leaves the table.
                    toy.areas.retain(|(id, _)| *id != target.0);
                    toy.target = None;
                    toy.pushes = 0;
                    toy.ratio = 1.0;
                    toy.last_push = false;
                } else {
                    // Each push moved it rigidly: strong evidence of a single item.
                    toy.target = Some(target.0);
                    toy.pushes += 1;
                    toy.ratio *= 3.0;
                    toy.last_push = true;
                }
            }
        }
    }
    lines
}

fn main() {
    for line in run() {
        println!("{line}");
    }
}
