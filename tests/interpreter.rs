//! The interpreter against a hand-written `DecisionContext`, as the interaction loop will
//! implement it: values beyond what JSON can carry, wrong kinds, short-circuiting.

mod common;

use pile::builtins::{HistoryAttr, LastAttr, UnitAttr};
use pile::eval::{
    ClauseKind, Decision, DecisionContext, Explanation, Interpreter, RuntimeErrorKind, Shown,
    UnitId, Value,
};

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

#[test]
fn an_explanation_names_every_part_and_what_select_compared() {
    let text = "strategy s {
        param enough = 2
        let tested = target.pushes >= enough
        done when scene.units.empty
        select max_by(scene.units, u -> u.clearance)
        confident when tested and target.ratio > 6.0 or { let r = target.ratio; r > 100.0 }
        complete grasp(target)
        test push(target)
    }";
    let program = common::program("s.pile", text);
    let interp = Interpreter::new(&program, "s").unwrap();
    // Unit 1 stands alone: its clearance is infinite, written "inf" in JSON.
    let ctx = pile::eval::ContextSnapshot::from_json(
        r#"{"units": [{"id": 1, "clearance": "inf", "pushes": 3, "ratio": 3.62},
                      {"id": 2, "clearance": 0.01}]}"#,
    )
    .unwrap();
    let (decision, why) = interp.decide_explained(&ctx).unwrap();
    assert_eq!(decision, interp.decide(&ctx).unwrap());
    assert_eq!(why.decided_by(), Some(ClauseKind::Test));
    let lines = why.lines("");
    assert_eq!(
        lines,
        [
            "done when: false",
            "  scene.units.empty: false",
            "select: unit 1 of [1: inf, 2: 0.01]",
            // Chosen by `select`, unit 1 starts afresh: its 3 pushes and ratio 3.62 are
            // for `select` only (`a_dropped_target_chosen_again_starts_afresh_...`).
            "confident when: false",
            "  target.pushes >= enough: false (0 vs 2)",
            "  r > 100.0: false (1 vs 100)",
            "test: push unit 1 (max 0.04, away, height 0.02)",
        ],
        "{lines:#?}"
    );
    // Typed in the trace: the infinite key survives JSON, and so does every other value.
    let json = serde_json::to_string(&why).unwrap();
    assert!(json.contains(r#"{"unit":1,"key":"inf"}"#), "{json}");
    let back: Explanation = serde_json::from_str(&json).unwrap();
    assert_eq!(back, why);
    let part = &why.clauses[2].parts[1];
    assert_eq!(part.sides, Some([Shown::Number(1.0), Shown::Number(100.0)]));
}

/// One unit, the last target, with a memory of `pushes` pushes and a ratio of 100.
struct Remembered {
    pushes: f64,
}

impl DecisionContext for Remembered {
    fn units(&self) -> Vec<UnitId> {
        vec![UnitId(0)]
    }
    fn unit_field(&self, _: UnitId, attr: UnitAttr) -> Option<f64> {
        match attr {
            UnitAttr::Area => Some(0.002),
            UnitAttr::Pushes => Some(self.pushes),
            UnitAttr::Ratio => Some(100.0),
            UnitAttr::GivenUp => Some(0.0),
            _ => None,
        }
    }
    fn last_target(&self) -> Option<UnitId> {
        Some(UnitId(0))
    }
    fn last(&self, _: LastAttr) -> Option<Value> {
        None
    }
    fn history(&self, _: HistoryAttr) -> Option<f64> {
        Some(0.0)
    }
}

/// `(kept, confident)` of a strategy that keeps its target for at most 10 pushes, with this
/// `confident` condition, on [`Remembered`].
fn kept_and_confident(confident: &str, pushes: f64) -> (bool, bool) {
    let program = common::program(
        "s.pile",
        &format!(
            "strategy s {{
                incomplete when scene.units.count > 0
                keep target when target.pushes <= 10
                select min_by(scene.units, u -> u.area)
                confident when {confident}
                complete grasp(target)
                test push(target)
            }}"
        ),
    );
    let interp = Interpreter::new(&program, "s").unwrap();
    match interp.decide(&Remembered { pushes }).unwrap() {
        Decision::Act {
            kept, confident, ..
        } => (kept, confident),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_dropped_target_chosen_again_starts_afresh_in_the_same_decision() {
    // Sec. VI-A: kept for at most 10 pushes; "for a new target, grasp attempts are only
    // considered after two pushes".
    let either = "(target.pushes >= 2 and target.ratio > 6) or target.given_up";
    // Kept: its pushes and ratio count.
    assert_eq!(kept_and_confident(either, 5.0), (true, true));
    // Dropped after 11 pushes and chosen again (the only unit): no pushes, ratio 1, but
    // given up, which the last clause reads.
    assert_eq!(kept_and_confident(either, 11.0), (false, true));
    assert_eq!(
        kept_and_confident("target.pushes >= 2 and target.ratio > 6", 11.0),
        (false, false),
        "a fresh target is pushed first"
    );
}

/// The unit the paper's adaptive strategy selects in a context where the last target, the
/// smallest unit (1), was pushed 11 times: the keep clause drops it.
fn selected_after_a_drop(units: &str) -> (UnitId, bool) {
    let program = common::program(
        "s.pile",
        "use std.targets.smallest_open
        strategy s {
            incomplete when scene.units.count > 0
            keep target when target.pushes <= 10
            select smallest_open(scene.units)
            confident when target.given_up
            complete grasp(target)
            test push(target)
        }",
    );
    let interp = Interpreter::new(&program, "s").unwrap();
    let ctx = pile::eval::ContextSnapshot::from_json(&format!(
        r#"{{"units": {units}, "last_target": 1}}"#
    ))
    .unwrap();
    match interp.decide(&ctx).unwrap() {
        Decision::Act {
            target,
            kept,
            confident,
            ..
        } => {
            assert!(!kept);
            (target, confident)
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn select_passes_over_the_target_the_keep_clause_just_dropped() {
    // Sec. VI-A: dropped after more than 10 pushes, a rolling ball (unit 1) was selected again
    // at once, as the smallest unit not yet given up, for 90 cycles of a test pile.
    let ball = r#"{"id": 1, "area": 0.0018, "pushes": 11, "ratio": 0.03}"#;
    let heap = r#"{"id": 2, "area": 0.011}"#;
    assert_eq!(
        selected_after_a_drop(&format!("[{ball}, {heap}]")),
        (UnitId(2), false),
        "the heap, open, is chosen"
    );
    // Both given up once before: the ball now twice, the heap once, so the heap's turn.
    let ball = r#"{"id": 1, "area": 0.0018, "pushes": 11, "drops": 1}"#;
    let heap = r#"{"id": 2, "area": 0.011, "drops": 1}"#;
    assert_eq!(
        selected_after_a_drop(&format!("[{ball}, {heap}]")),
        (UnitId(2), true)
    );
    // A snapshot that says only `given_up` has dropped it once.
    let heap = r#"{"id": 2, "area": 0.011, "given_up": true}"#;
    assert_eq!(
        selected_after_a_drop(&format!("[{ball}, {heap}]")),
        (UnitId(2), true)
    );
    // The heap dropped more often than the ball, counting this drop: the ball again.
    let heap = r#"{"id": 2, "area": 0.011, "drops": 3}"#;
    assert_eq!(
        selected_after_a_drop(&format!("[{ball}, {heap}]")),
        (UnitId(1), true)
    );
}
