//! The interpreter against a hand-written `DecisionContext`, as the interaction loop will
//! implement it: values beyond what JSON can carry, wrong kinds, short-circuiting.

mod common;

use pile::builtins::{HistoryAttr, LastAttr, UnitAttr};
use pile::eval::{Decision, DecisionContext, Interpreter, RuntimeErrorKind, UnitId, Value};

/// Two units; unit 1 stands alone (infinite clearance). `last` answers `ratio` with a bool,
/// the wrong kind, to check that the interpreter notices.
struct Table;

impl DecisionContext for Table {
    fn units(&self) -> Vec<UnitId> {
        vec![UnitId(1), UnitId(2)]
    }
    fn unit_field(&self, unit: UnitId, attr: UnitAttr) -> Option<f64> {
        match (unit.0, attr) {
            (1, UnitAttr::Clearance) => Some(f64::INFINITY),
            (2, UnitAttr::Clearance) => Some(0.01),
            (u, UnitAttr::Area) => Some(f64::from(u) * 1e-3),
            (_, UnitAttr::Pushes) => Some(0.0),
            _ => None,
        }
    }
    fn last_target(&self) -> Option<UnitId> {
        None
    }
    fn last(&self, attr: LastAttr) -> Option<Value> {
        match attr {
            LastAttr::Ratio => Some(Value::Bool(true)),
            _ => None,
        }
    }
    fn history(&self, _: HistoryAttr) -> Option<f64> {
        Some(0.0)
    }
}

fn strategy(select: &str, confident: &str) -> String {
    format!(
        "strategy s {{
            incomplete when scene.units.count > 0
            select {select}
            confident when {confident}
            complete grasp(target)
            test push(target)
        }}"
    )
}

fn run(select: &str, confident: &str) -> Result<Decision, RuntimeErrorKind> {
    let program = common::program("s.pile", &strategy(select, confident));
    let interp = Interpreter::new(&program, "s").unwrap();
    interp.decide(&Table).map_err(|e| e.kind)
}

#[test]
fn infinite_clearance_compares_but_does_not_subtract() {
    let decision = run("max_by(scene.units, u -> u.clearance)", "true").unwrap();
    assert!(matches!(
        decision,
        Decision::Act {
            target: UnitId(1),
            ..
        }
    ));
    let err = run(
        "max_by(scene.units, u -> u.clearance - u.clearance)",
        "true",
    )
    .unwrap_err();
    assert!(
        matches!(err, RuntimeErrorKind::NotANumber { .. }),
        "{err:?}"
    );
}

#[test]
fn a_context_value_of_the_wrong_kind_is_reported() {
    let err = run("min_by(scene.units, u -> u.area)", "last.ratio > 1.0").unwrap_err();
    assert!(
        matches!(err, RuntimeErrorKind::BadContext { ref field, .. } if field == "last.ratio"),
        "{err:?}"
    );
}

#[test]
fn and_or_short_circuit_past_missing_attributes() {
    // `target.height` is missing, but never read.
    assert!(
        run(
            "min_by(scene.units, u -> u.area)",
            "false and target.height > 1cm"
        )
        .is_ok()
    );
    assert!(
        run(
            "min_by(scene.units, u -> u.area)",
            "true or target.height > 1cm"
        )
        .is_ok()
    );
    let err = run(
        "min_by(scene.units, u -> u.area)",
        "true and target.height > 1cm",
    )
    .unwrap_err();
    assert!(
        matches!(err, RuntimeErrorKind::MissingAttribute { .. }),
        "{err:?}"
    );
}

#[test]
fn filter_any_all_and_ties() {
    // Ties keep the first unit in scene order.
    let d = run("min_by(scene.units, u -> u.pushes)", "true").unwrap();
    assert!(matches!(
        d,
        Decision::Act {
            target: UnitId(1),
            ..
        }
    ));
    let d = run(
        "max_by(filter(scene.units, u -> u.area < 1.5cm2 * 10), u -> u.area)",
        "all(scene.units, u -> u.pushes == 0) and not any(scene.units, u -> u.area > 1m2)",
    )
    .unwrap();
    assert!(
        matches!(
            d,
            Decision::Act {
                target: UnitId(1),
                confident: true,
                ..
            }
        ),
        "{d:?}"
    );
}
