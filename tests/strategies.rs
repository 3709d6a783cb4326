//! The shipped strategies check clean and decide as the paper's Sec. VI-A defines them, on
//! hand-built decision contexts.

mod common;

use pile::builtins::PerceptionKind;
use pile::eval::{
    Action, ContextSnapshot, Decision, Interpreter, LastSnapshot, UnitId, UnitSnapshot,
};

fn unit(id: u32, area_cm2: f64, pushes: u32, ratio: f64) -> UnitSnapshot {
    UnitSnapshot {
        id,
        area: Some(area_cm2 * 1e-4),
        height: Some(0.04),
        width: Some(0.05),
        length: Some(0.08),
        clearance: Some(0.02),
        pushes,
        ratio: Some(ratio),
        // A convex unit of one height: what a perceived single item shows.
        neck: Some(0.1),
        step: Some(0.0),
        ..UnitSnapshot::default()
    }
}

fn last(action: &str, topology: &str) -> LastSnapshot {
    let topology = pile::vocab::Topology::from_name(topology).expect("a topology");
    LastSnapshot {
        action: pile::vocab::ActionKind::from_name(action).expect("an action"),
        topology,
        matched: topology == pile::vocab::Topology::Matched,
        ..LastSnapshot::default()
    }
}

fn decide(text: &str, name: &str, ctx: &ContextSnapshot) -> Decision {
    let program = common::program(name, text);
    Interpreter::new(&program, name)
        .unwrap()
        .decide(ctx)
        .unwrap()
}

fn act(decision: Decision) -> (UnitId, bool, bool, Action) {
    match decision {
        Decision::Act {
            target,
            kept,
            confident,
            action,
        } => (target, kept, confident, action),
        Decision::Done => panic!("expected an action, got done"),
    }
}

/// The pile: unit 1 is the target being tested; unit 2 is smaller.
fn tested(pushes: u32, ratio: f64, last: LastSnapshot) -> ContextSnapshot {
    ContextSnapshot {
        units: vec![unit(1, 60.0, pushes, ratio), unit(2, 20.0, 0, 1.0)],
        last_target: Some(1),
        last,
        ..ContextSnapshot::default()
    }
}

#[test]
fn shipped_strategies_check_clean() {
    for (file, text) in pile::strategies::ALL {
        let program = common::program(file, text);
        assert_eq!(program.strategies.len(), 1, "{file}");
        // The files in strategies/ are the embedded ones.
        assert_eq!(&std::fs::read_to_string(file).unwrap(), text);
    }
}

#[test]
fn adaptive_is_not_confident_after_one_push_even_with_a_high_ratio() {
    let ctx = tested(1, 20.0, last("push", "matched"));
    let (target, kept, confident, action) =
        act(decide(pile::strategies::ADAPTIVE, "adaptive", &ctx));
    assert_eq!((target, kept, confident), (UnitId(1), true, false));
    let Action::Push(push) = action else {
        panic!("expected a push, got {action:?}")
    };
    assert_eq!(push.unit, UnitId(1));
    assert!((push.max_length - 0.04).abs() < 1e-12, "push max is 4 cm");
}

#[test]
fn adaptive_is_confident_after_two_pushes_with_ratio_above_six() {
    let ctx = tested(2, 7.0, last("push", "matched"));
    let (target, _, confident, action) = act(decide(pile::strategies::ADAPTIVE, "adaptive", &ctx));
    assert_eq!((target, confident), (UnitId(1), true));
    assert!(matches!(action, Action::Grasp(g) if g.unit == UnitId(1)));
}

#[test]
fn adaptive_needs_the_ratio_above_the_threshold() {
    for ratio in [6.0, 5.9, 0.3] {
        let ctx = tested(4, ratio, last("push", "matched"));
        let (_, _, confident, _) = act(decide(pile::strategies::ADAPTIVE, "adaptive", &ctx));
        assert!(!confident, "ratio {ratio} is not above r = 6");
    }
}

#[test]
fn adaptive_pushes_again_after_a_failed_grasp() {
    // The grasp closed on nothing; the target is still there and still likely single.
    let mut failed = last("grasp", "matched");
    failed.counted = false;
    let ctx = tested(3, 9.0, failed);
    let (target, kept, confident, action) =
        act(decide(pile::strategies::ADAPTIVE, "adaptive", &ctx));
    assert_eq!((target, kept, confident), (UnitId(1), true, false));
    assert!(matches!(action, Action::Push(_)));
}

#[test]
fn the_threshold_is_a_param() {
    let program = common::program("adaptive.pile", pile::strategies::ADAPTIVE);
    let interp = Interpreter::new(&program, "adaptive").unwrap();
    let params = pile::check::parse_overrides(interp.strategy(), &["ratio=4.0".into()]).unwrap();
    let interp = interp.with_params(params);
    let ctx = tested(2, 5.0, last("push", "matched"));
    let (_, _, confident, _) = act(interp.decide(&ctx).unwrap());
    assert!(confident, "ratio 5 is above r = 4");
}

#[test]
fn every_strategy_drops_the_target_after_more_than_ten_pushes_a_reset_or_a_removal() {
    for (file, text) in pile::strategies::ALL {
        let program = common::program(file, text);
        let name = &program.strategies[0].name;
        let interp = Interpreter::new(&program, name).unwrap();
        // Still tested after 10 pushes (grasp_only never keeps a target).
        let keeps = !file.contains("grasp_only");
        let ctx = tested(10, 1.0, last("push", "matched"));
        assert_eq!(
            interp.keep_target(&ctx, UnitId(1)).unwrap(),
            keeps,
            "{file}: 10 pushes"
        );
        let ctx = tested(11, 1.0, last("push", "matched"));
        assert!(
            !interp.keep_target(&ctx, UnitId(1)).unwrap(),
            "{file}: 11 pushes"
        );
        let ctx = tested(3, 1.0, last("push", "split"));
        assert!(
            !interp.keep_target(&ctx, UnitId(1)).unwrap(),
            "{file}: reset"
        );
        let mut removed = last("grasp", "vanished");
        removed.removed = true;
        let ctx = tested(3, 1.0, removed);
        assert!(
            !interp.keep_target(&ctx, UnitId(1)).unwrap(),
            "{file}: removed"
        );
        // Dropped: the smallest unit is the new target.
        let ctx = tested(11, 1.0, last("push", "matched"));
        let (target, kept, _, _) = act(interp.decide(&ctx).unwrap());
        assert_eq!((target, kept), (UnitId(2), false), "{file}");
    }
}

#[test]
fn fixed_pushes_twice_then_grasps_then_pushes_once_before_each_retry() {
    let run = |pushes, last_action: &str| {
        let ctx = tested(pushes, 1.0, last(last_action, "matched"));
        let (_, _, confident, action) = act(decide(pile::strategies::FIXED, "fixed", &ctx));
        assert_eq!(confident, matches!(action, Action::Grasp(_)));
        confident
    };
    // A new target (selected afresh: no pushes yet).
    let fresh = ContextSnapshot {
        units: vec![unit(5, 30.0, 0, 1.0)],
        ..ContextSnapshot::default()
    };
    let (target, kept, confident, _) = act(decide(pile::strategies::FIXED, "fixed", &fresh));
    assert_eq!((target, kept, confident), (UnitId(5), false, false));
    assert!(!run(1, "push"), "one push is not enough");
    assert!(run(2, "push"), "two pushes, then the first grasp");
    assert!(!run(2, "grasp"), "the grasp failed: push before retrying");
    assert!(run(3, "push"), "one more push, then the retry");
    assert!(!run(3, "grasp"), "failed again: another push first");
    assert!(run(4, "push"));
}

#[test]
fn fixed_matched_pushes_follow_section_vi_c() {
    // Sec. VI-C: the same strategy with five pushes before the first grasp.
    let program = common::program("fixed.pile", pile::strategies::FIXED);
    let interp = Interpreter::new(&program, "fixed").unwrap();
    let params = pile::check::parse_overrides(interp.strategy(), &["pushes_before_grasp=5".into()]);
    let interp = interp.with_params(params.unwrap());
    let ctx = tested(4, 1.0, last("push", "matched"));
    assert!(!interp.confident(&ctx, UnitId(1)).unwrap());
    let ctx = tested(5, 1.0, last("push", "matched"));
    assert!(interp.confident(&ctx, UnitId(1)).unwrap());
}

#[test]
fn grasp_only_always_grasps_the_smallest_unit() {
    let cases = [
        vec![
            unit(1, 60.0, 0, 1.0),
            unit(2, 20.0, 0, 1.0),
            unit(3, 40.0, 0, 1.0),
        ],
        vec![unit(7, 5.0, 0, 1.0), unit(2, 20.0, 0, 1.0)],
        vec![unit(9, 90.0, 3, 0.1)],
    ];
    for units in cases {
        let smallest = units
            .iter()
            .min_by(|a, b| a.area.partial_cmp(&b.area).unwrap())
            .unwrap()
            .id;
        for (last_target, last) in [
            (None, LastSnapshot::default()),
            (Some(units[0].id), last("grasp", "matched")),
        ] {
            let ctx = ContextSnapshot {
                units: units.clone(),
                last_target,
                last,
                ..ContextSnapshot::default()
            };
            let (target, kept, confident, action) =
                act(decide(pile::strategies::GRASP_ONLY, "grasp_only", &ctx));
            assert_eq!((target, kept, confident), (UnitId(smallest), false, true));
            assert!(matches!(action, Action::Grasp(g) if g.unit == UnitId(smallest)));
        }
    }
}

#[test]
fn every_strategy_is_done_when_no_unit_remains() {
    for (file, text) in pile::strategies::ALL {
        let program = common::program(file, text);
        let interp = Interpreter::new(&program, &program.strategies[0].name).unwrap();
        let empty = ContextSnapshot::default();
        assert_eq!(interp.decide(&empty).unwrap(), Decision::Done, "{file}");
    }
}

#[test]
fn perception_modules_follow_the_paper() {
    let module = |text: &str| {
        let program = common::program("s.pile", text);
        let strategy = &program.strategies[0];
        let interp = Interpreter::new(&program, &strategy.name).unwrap();
        (
            strategy.perception.kind,
            interp.perception_option("transforms"),
            interp.perception_option("rotations"),
        )
    };
    assert_eq!(module(pile::strategies::GRASP_ONLY).0, PerceptionKind::None);
    assert_eq!(module(pile::strategies::FIXED).0, PerceptionKind::None);
    assert_eq!(
        module(pile::strategies::ADAPTIVE),
        (PerceptionKind::Sparse, Some(5.0), None)
    );
    assert_eq!(
        module(pile::strategies::SHAPE_BASED),
        (PerceptionKind::Shape, None, Some(20.0))
    );
}

#[test]
fn shape_based_decides_like_adaptive() {
    for (pushes, ratio, action, expected) in [
        (1, 20.0, "push", false),
        (2, 7.0, "push", true),
        (2, 7.0, "grasp", false),
        (5, 3.0, "push", false),
    ] {
        let ctx = tested(pushes, ratio, last(action, "matched"));
        let a = act(decide(pile::strategies::ADAPTIVE, "adaptive", &ctx)).2;
        let s = act(decide(pile::strategies::SHAPE_BASED, "shape_based", &ctx)).2;
        assert_eq!(
            (a, s),
            (expected, expected),
            "{pushes} pushes, ratio {ratio}, last {action}"
        );
    }
}

#[test]
fn split_then_confirm_pushes_along_the_joint_of_a_unit_that_looks_like_two() {
    // Unit 1 has a neck (two items touching); unit 2 looks like one item.
    let ctx = r#"{"units": [
        {"id": 1, "area": 0.003, "neck": 0.7, "step": 0.0, "pushes": 1},
        {"id": 2, "area": 0.004, "neck": 0.1, "step": 0.001, "pushes": 0}],
        "last_target": 1,
        "last": {"action": "push", "matched": true, "topology": "matched"}}"#;
    let ctx: ContextSnapshot = serde_json::from_str(ctx).unwrap();
    let d = decide(
        pile::strategies::SPLIT_THEN_CONFIRM,
        "split_then_confirm",
        &ctx,
    );
    let push = match act(d).3 {
        pile::eval::Action::Push(p) => p,
        other => panic!("a push, got {other:?}"),
    };
    assert_eq!(push.direction, pile::eval::Direction::Joint);
    // A push that splits goes 5-6 cm.
    assert_eq!((push.min_length, push.max_length), (0.05, 0.06));
    let d = decide(pile::strategies::SPLIT_OR_TEST, "split_or_test", &ctx);
    match act(d).3 {
        pile::eval::Action::Push(p) => assert_eq!(p.direction, pile::eval::Direction::Joint),
        other => panic!("a push, got {other:?}"),
    }
}

#[test]
fn split_then_confirm_grasps_a_convex_unit_of_one_height_on_its_shape_once() {
    // A fresh unit that looks like one item is grasped without a push...
    let fresh = ContextSnapshot {
        units: vec![unit(1, 30.0, 0, 1.0)],
        ..ContextSnapshot::default()
    };
    let grasp = |ctx: &ContextSnapshot| {
        let d = decide(
            pile::strategies::SPLIT_THEN_CONFIRM,
            "split_then_confirm",
            ctx,
        );
        matches!(act(d).3, Action::Grasp(_))
    };
    assert!(grasp(&fresh));
    // ...but not after a grasp of it failed (it stays the target), nor once it has been
    // dropped: then it is pushed first.
    let mut grasped = fresh.clone();
    grasped.units[0].grasps = 1;
    grasped.last_target = Some(1);
    grasped.last = last("grasp", "matched");
    assert!(!grasp(&grasped));
    let mut dropped = fresh.clone();
    dropped.units[0].drops = 1;
    assert!(!grasp(&dropped));
    // A unit with a neck is never grasped on its shape.
    let mut necked = fresh;
    necked.units[0].neck = Some(0.4);
    assert!(!grasp(&necked));
}
