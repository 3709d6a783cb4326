//! The interaction loop end to end on the simulator: complete traces of the shipped
//! strategies (snapshots), run-time failures, a student's strategy, the CLI.

mod common;

use std::process::Command;

use pile::eval::Interpreter;
use pile::experiment::Scoring;
use pile::framework::trace::ActRow;
use pile::framework::{EpisodeOptions, Event, MemorySink, Observers, run_episode, trace};
use pile::perception::Source;
use pile::robot::sim::{Scene, SimRobot};
use pile::vocab::EndReason;

/// The demo pile at 640 x 480: the resolution the shipped likelihood model was trained at
/// (match fractions run lower at 320 x 240, and the adaptive strategy would rarely be
/// confident).
fn demo(seed: u64) -> SimRobot {
    let mut scene = Scene::load("scenes/demo.toml").unwrap();
    scene.seed = seed;
    SimRobot::new(scene).unwrap()
}

/// The episode with its events and its scored grasps.
fn episode(
    file: &str,
    seed: u64,
    max_cycles: u32,
) -> (Vec<Event>, pile::framework::EpisodeResult, Scoring) {
    let text = std::fs::read_to_string(file).unwrap();
    let program = common::program(file, &text);
    let interp = Interpreter::new(&program, &program.strategies[0].name).unwrap();
    let mut options = EpisodeOptions::for_strategy(&interp, seed);
    options.max_cycles = max_cycles;
    let mut robot = demo(seed);
    let (mut sink, mut scoring) = (MemorySink::default(), Scoring::default());
    let mut observers = Observers::new(vec![&mut scoring, &mut sink]);
    let result = run_episode(&interp, &mut robot, &options, "demo", &mut observers).unwrap();
    drop(observers);
    (sink.events, result, scoring)
}

/// The first strategy of `file`, seed 1, for at most `max_cycles` on `robot`.
fn shipped_on(
    file: &str,
    robot: &mut SimRobot,
    max_cycles: u32,
    scene: &str,
) -> (MemorySink, pile::framework::EpisodeResult) {
    let program = common::program(file, &std::fs::read_to_string(file).unwrap());
    let interp = Interpreter::new(&program, &program.strategies[0].name).unwrap();
    let mut options = EpisodeOptions::for_strategy(&interp, 1);
    options.max_cycles = max_cycles;
    let mut sink = MemorySink::default();
    let result = run_episode(&interp, robot, &options, scene, &mut sink).unwrap();
    (sink, result)
}

fn text(events: &[Event]) -> String {
    events.iter().map(trace::render).collect()
}

#[test]
fn traces_of_the_shipped_strategies() {
    for (file, cycles) in [
        ("strategies/grasp_only.pile", 12),
        ("strategies/fixed.pile", 30),
        ("strategies/adaptive.pile", 40),
        ("strategies/shape_based.pile", 40),
    ] {
        let (events, result, scoring) = episode(file, 1, cycles);
        let s = &result.summary;
        // Every grasp is scored, counts add up, and the trace ends with the summary.
        assert_eq!(s.grasp_attempts as usize, scoring.grasps.len(), "{file}");
        let o = &s.outcomes;
        assert_eq!(
            o.single + o.lucky + o.cluttered + o.multiple + o.empty_single + o.empty_multiple,
            s.grasp_attempts
        );
        assert!(
            s.counted <= s.grasp_attempts && s.items == 5,
            "{file}: {s:?}"
        );
        assert!(matches!(events.last(), Some(Event::End { .. })), "{file}");
        assert_ne!(s.end, EndReason::Error, "{file}:\n{}", text(&events));
        if file.contains("grasp_only") {
            assert_eq!(s.pushes, 0, "grasping only never pushes");
        }
        let name = file
            .trim_start_matches("strategies/")
            .trim_end_matches(".pile");
        insta::assert_snapshot!(format!("trace_{name}"), text(&events));
        replay_reproduces(file, &events);
        // The trace says which module's motion each evaluation rests on.
        let sources: Vec<Option<Source>> = events
            .iter()
            .filter_map(|e| match e {
                Event::Evaluate { evaluation, .. } => {
                    assert_eq!(
                        evaluation.source.is_some(),
                        evaluation.match_fraction.is_some(),
                        "{file}: {evaluation:?}"
                    );
                    evaluation.match_fraction.map(|_| evaluation.source)
                }
                _ => None,
            })
            .collect();
        if name == "adaptive" {
            assert!(sources.contains(&Some(Source::Sparse)), "{sources:?}");
            assert!(sources.contains(&Some(Source::Refined)), "{sources:?}");
        }
        if name == "shape_based" {
            assert!(!sources.contains(&Some(Source::Sparse)), "{sources:?}");
        }
        if name == "adaptive" {
            // The explanations of the first cycles, one line per clause and per part.
            let early: String = events
                .iter()
                .take_while(|e| !matches!(e, Event::Observe { cycle: 7, .. }))
                .map(trace::render_explained)
                .collect();
            insta::assert_snapshot!("trace_adaptive_explained", early);
        }
    }
}

/// The trace as JSON lines, read back and every decision made again by the recorded strategy
/// on the recorded context: the same decisions with the same explanations.
fn replay_reproduces(file: &str, events: &[Event]) {
    let jsonl: String = events
        .iter()
        .map(|e| serde_json::to_string(e).unwrap() + "\n")
        .collect();
    let back: Vec<Event> = jsonl
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(back, events, "{file}: the JSON lines read back");
    let recorded = pile::framework::replay::Recorded::read(&jsonl).unwrap();
    let cycles = events
        .iter()
        .filter(|e| matches!(e, Event::Decide { .. }))
        .count();
    assert!(cycles > 0 && recorded.decisions.len() == cycles, "{file}");
    let programs: Vec<_> = recorded
        .strategies
        .iter()
        .map(|s| s.program(&[]).unwrap())
        .collect();
    let interps: Vec<Interpreter> = recorded
        .strategies
        .iter()
        .zip(&programs)
        .map(|(s, p)| {
            let interp = Interpreter::new(p, &s.strategy).unwrap();
            let params = s.param_values(interp.strategy()).unwrap();
            interp.with_params(params)
        })
        .collect();
    for r in pile::framework::replay::replay(&recorded, &interps) {
        let (decision, why) = r.new.as_ref().unwrap();
        assert_eq!(
            decision, &r.recorded.decision,
            "{file} cycle {}",
            r.recorded.cycle
        );
        assert_eq!(
            why, &r.recorded.explanation,
            "{file} cycle {}",
            r.recorded.cycle
        );
        assert!(!r.differs());
    }
}

#[test]
fn replay_prints_only_the_decisions_another_strategy_makes_differently() {
    let dir = std::env::temp_dir().join(format!("pile-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trace_file = dir.join("trace.jsonl");
    let trace_path = trace_file.to_str().unwrap();
    let run = common::pile(&[
        "run",
        "strategies/adaptive.pile",
        "--scene",
        "scenes/demo.toml",
        "--downscale",
        "4",
        "--max-cycles",
        "5",
        "--quiet",
        "--trace",
        trace_path,
    ]);
    common::ok(&run);
    // Its own strategy decides every cycle as recorded: nothing printed.
    let same = common::pile(&["replay", trace_path]);
    assert_eq!(common::ok(&same), "");
    assert!(
        String::from_utf8_lossy(&same.stderr).contains("0 of 5 decisions differ"),
        "{same:?}"
    );
    // Grasping only: the first cycle grasps where adaptive pushed, and says why.
    let other = common::pile(&["replay", trace_path, "strategies/grasp_only.pile"]);
    let text = common::ok(&other);
    assert!(text.starts_with("cycle 1: push unit"), "{text}");
    assert!(text.contains("-> grasp unit"), "{text}");
    assert!(text.contains("confident when: true (was false)"), "{text}");
    // A param makes the adaptive strategy confident sooner: only those cycles are listed.
    let lower = common::pile(&[
        "replay",
        trace_path,
        "--set",
        "min_pushes=0",
        "--set",
        "ratio=0",
    ]);
    let text = common::ok(&lower);
    assert!(text.contains("target.ratio > ratio: true"), "{text}");
    assert!(
        text.contains("cycle 2:") && !text.contains("cycle 1:"),
        "{text}"
    );
    // A trace of another format is refused by name.
    let old = dir.join("old.jsonl");
    std::fs::write(&old, "{\"event\":\"start\",\"format\":2}\n").unwrap();
    let refused = common::pile(&["replay", old.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("old.jsonl: line 1: trace format 2"), "{err}");
}

#[test]
fn the_same_seed_gives_the_same_trace() {
    let (a, ..) = episode("strategies/adaptive.pile", 2, 8);
    let (b, ..) = episode("strategies/adaptive.pile", 2, 8);
    assert_eq!(a, b);
}

#[test]
fn a_clause_that_fails_at_run_time_ends_the_episode_with_a_diagnostic() {
    let dir = std::env::temp_dir().join(format!("pile-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let strategy = dir.join("broken.pile");
    std::fs::write(
        &strategy,
        "use std.targets.smallest_footprint
         strategy broken {
             incomplete when scene.units.count > 0
             keep target when last.matched and target.pushes <= 10
             select smallest_footprint(scene.units)
             confident when target.pushes >= 2 and target.ratio / history.grasps > 6.0
             complete grasp(target)
             test push(target)
         }",
    )
    .unwrap();
    let trace_file = dir.join("trace.jsonl");
    let out = Command::new(env!("CARGO_BIN_EXE_pile"))
        .args([
            "run",
            strategy.to_str().unwrap(),
            "--scene",
            "scenes/demo.toml",
            "--downscale",
            "2",
            "--json",
        ])
        .args(["--trace", trace_file.to_str().unwrap()])
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["end"], "error");
    // The pushes before the failing division are in the trace and in the summary.
    let pushes_before = summary["pushes"].as_u64().unwrap();
    assert!(pushes_before >= 2, "{summary}");
    let events: Vec<Event> = std::fs::read_to_string(&trace_file)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let error = events.iter().find_map(|e| match e {
        Event::Error { code, message, .. } => Some((code.clone(), message.clone())),
        _ => None,
    });
    let (code, message) = error.expect("an error event");
    assert_eq!(code.as_deref(), Some("pile::run::division_by_zero"));
    assert!(message.contains("broken.pile:6:"), "{message}");
    assert!(matches!(events.last(), Some(Event::End { .. })));
    let pushes = events
        .iter()
        .filter(|e| matches!(e, Event::Evaluate { .. }))
        .count();
    assert_eq!(pushes as u64, pushes_before);
}

#[test]
fn a_student_strategy_runs_without_recompiling() {
    let out = Command::new(env!("CARGO_BIN_EXE_pile"))
        .args([
            "run",
            "examples/strategies/largest_first.pile",
            "--scene",
            "scenes/demo.toml",
        ])
        .args([
            "--seed",
            "3",
            "--downscale",
            "2",
            "--max-cycles",
            "6",
            "--json",
            "--quiet",
        ])
        .output()
        .unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["items"], 5);
    assert_eq!(summary["cycles"], 6);
    assert_eq!(summary["end"], "cycle_limit");
    for key in [
        "single",
        "lucky",
        "cluttered",
        "multiple",
        "empty_single",
        "empty_multiple",
        "lost",
    ] {
        assert!(summary["outcomes"][key].is_u64(), "{key}");
    }
}

#[test]
fn run_writes_pictures_of_every_decision_and_the_arrangement() {
    let dir = std::env::temp_dir().join(format!("pile-images-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_pile"))
        .args([
            "run",
            "strategies/grasp_only.pile",
            "--scene",
            "scenes/demo.toml",
            "--downscale",
            "2",
        ])
        .args([
            "--max-cycles",
            "2",
            "--quiet",
            "--images",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in [
        "cycle_001.png",
        "cycle_002.png",
        "final.png",
        "arrangement.png",
    ] {
        assert!(dir.join(name).is_file(), "{name}");
    }
}

/// A red checkered box of `a` and a blue striped box of `b` (sizes in metres) placed at
/// `at_a` and `at_b` on the table, settled.
fn two_boxes(seed: u64, a: [f64; 3], at_a: (f32, f32), b: [f64; 3], at_b: (f32, f32)) -> SimRobot {
    let item = |size: [f64; 3], color: &str, pattern: &str| {
        format!(
            "[[item]]\nshape = \"box\"\nsize = {size:?}\ncolor = {color}\npattern = \"{pattern}\"\n"
        )
    };
    let scene = format!(
        "seed = {seed}\n[pile]\nradius = 0.0\ntumble = false\n{}{}",
        item(a, "[200, 30, 30]", "checker"),
        item(b, "[30, 30, 200]", "stripes")
    );
    let scene = Scene::parse(&scene, std::path::Path::new("two_boxes.toml")).unwrap();
    let mut robot = SimRobot::new(scene).unwrap();
    let w = robot.world_mut();
    w.place(pile::robot::sim::ItemId(0), at_a.0, at_a.1, 0.0);
    w.place(pile::robot::sim::ItemId(1), at_b.0, at_b.1, 0.0);
    assert!(w.settle(2.0));
    robot
}

/// A unit that no push can reach (at the workspace corner) is left out of the decision and
/// the strategy goes on with another; the episode does not end with `no_push`.
#[test]
fn a_unit_no_push_can_reach_is_left_out_and_the_episode_goes_on() {
    // The first box half outside the workspace corner (x <= 0.30, y >= -0.25): only the
    // inner half is seen, and every push of it would start or end outside.
    let mut robot = two_boxes(
        4,
        [0.04, 0.04, 0.04],
        (0.285, -0.24),
        [0.08, 0.06, 0.04],
        (0.0, 0.0),
    );
    let (sink, result) = shipped_on("strategies/fixed.pile", &mut robot, 3, "corner");
    let log = text(&sink.events);
    let skipped = sink.events.iter().any(|e| {
        matches!(
            e,
            Event::Act {
                act: ActRow::Skip { .. },
                ..
            }
        )
    });
    assert!(skipped, "{log}");
    assert_ne!(result.summary.end, EndReason::Error, "{log}");
    assert!(
        result.summary.pushes >= 1,
        "the other unit is pushed: {log}"
    );
}

/// A grasp of a unit wider than the gripper opens is not made: the fingers would land on
/// it. The loop records the refusal and makes the strategy's test push instead, three
/// times, and then grasps as decided; a unit that fits is grasped at once.
#[test]
fn a_grasp_of_a_unit_wider_than_the_gripper_is_refused_and_the_test_push_made() {
    let mut robot = two_boxes(
        5,
        [0.06, 0.04, 0.04],
        (0.15, 0.15),
        [0.14, 0.12, 0.03],
        (0.0, -0.05),
    );
    let file = "eager.pile";
    let text_ = "use std.targets.smallest_footprint\n\
                 strategy eager {\n    perception none\n\
                 \x20   incomplete when scene.units.count > 0\n\
                 \x20   select smallest_footprint(scene.units)\n\
                 \x20   confident when true\n    complete grasp(target)\n\
                 \x20   test push(target, max: 2cm)\n}\n";
    let program = common::program(file, text_);
    let interp = Interpreter::new(&program, "eager").unwrap();
    let mut options = EpisodeOptions::for_strategy(&interp, 1);
    options.max_cycles = 5;
    options.max_refusals = 3;
    let mut sink = MemorySink::default();
    let result = run_episode(&interp, &mut robot, &options, "wide", &mut sink).unwrap();
    let log = text(&sink.events);
    let refused: Vec<(u32, f64)> = sink
        .events
        .iter()
        .filter_map(|e| match e {
            Event::GraspRefused {
                cycle,
                width,
                max_opening,
                ..
            } => {
                assert!(*width > max_opening + 0.005, "{log}");
                Some((*cycle, *width))
            }
            _ => None,
        })
        .collect();
    // The small box first (grasped), then the wide one: pushed three times, then grasped.
    assert_eq!(result.summary.grasp_attempts, 2, "{log}");
    assert!(
        matches!(
            sink.events
                .iter()
                .find(|e| matches!(e, Event::Act { cycle: 5, .. })),
            Some(Event::Act {
                act: ActRow::Grasp(_),
                ..
            })
        ),
        "{log}"
    );
    assert_eq!(
        refused.iter().map(|r| r.0).collect::<Vec<_>>(),
        [2, 3, 4],
        "{log}"
    );
    assert_eq!(result.summary.pushes, 3, "{log}");
    for (cycle, _) in &refused {
        let act = sink.events.iter().find_map(|e| match e {
            Event::Act { cycle: c, act, .. } if c == cycle => Some(act),
            _ => None,
        });
        assert!(matches!(act, Some(ActRow::Push(_))), "cycle {cycle}: {log}");
    }
    assert!(log.contains("refuse    grasp of unit"), "{log}");
}

/// A textured ball alone rolls when pushed and its speckle fails the colour test under any
/// motion, so its evidence never rose above the floor (126 cycles, or the cycle limit, on
/// the design scenes). It is one ball resting on the table before and after each push, so
/// each push is matched by its shape: the paper's adaptive rules grasp and count it after
/// their two pushes.
#[test]
fn a_rolling_ball_alone_is_matched_by_its_shape_and_counted_after_two_pushes() {
    let scene = Scene::load("tests/scenes/ball_alone.toml").unwrap();
    let mut robot = SimRobot::new(scene).unwrap();
    let (sink, result) = shipped_on("strategies/adaptive.pile", &mut robot, 12, "ball_alone");
    let log = text(&sink.events);
    assert!(log.contains("(a ball: shape only)"), "{log}");
    assert_eq!(result.summary.counted, 1, "{log}");
    assert_eq!(result.summary.end, EndReason::Done, "{log}");
    assert!(result.summary.pushes <= 4, "{log}");
}
