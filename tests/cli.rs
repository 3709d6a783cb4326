//! The `pile` binary: exit codes, output formats and messages, run as a user runs it.

use std::path::PathBuf;
use std::process::{Command, Output};

fn pile(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pile"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("run pile")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn check_prints_one_ok_line_per_strategy() {
    let out = pile(&[
        "check",
        "strategies/grasp_only.pile",
        "strategies/fixed.pile",
        "strategies/adaptive.pile",
        "strategies/shape_based.pile",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let lines: Vec<String> = stdout(&out).lines().map(String::from).collect();
    assert_eq!(
        lines,
        [
            "ok: grasp_only (strategies/grasp_only.pile:8:10)",
            "ok: fixed (strategies/fixed.pile:9:10)",
            "ok: adaptive (strategies/adaptive.pile:9:10)",
            "ok: shape_based (strategies/shape_based.pile:8:10)",
        ]
    );
}

#[test]
fn check_reports_every_error_with_its_location_and_exits_1() {
    let out = pile(&["check", "tests/cases/check/every_error_at_once.pile"]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    for location in [
        "every_error_at_once.pile:6:56",
        "every_error_at_once.pile:7:37",
        "every_error_at_once.pile:8:60",
        "every_error_at_once.pile:9:37",
        "every_error_at_once.pile:10:33",
    ] {
        assert!(err.contains(location), "{location} missing from:\n{err}");
    }
    assert!(err.contains("every_error_at_once.pile: 5 errors"), "{err}");
    assert!(stdout(&out).is_empty());
}

#[test]
fn check_json_is_for_tools() {
    let out = pile(&[
        "check",
        "--format",
        "json",
        "tests/cases/check/unknown_name.pile",
        "strategies/fixed.pile",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let bad = &json[0];
    assert_eq!(bad["ok"], false);
    let d = &bad["diagnostics"][0];
    assert_eq!(d["code"], "pile::check::unknown_name");
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(6), Some(58))
    );
    assert_eq!(d["help"], "did you mean `ratio`?");
    assert_eq!(d["labels"][0]["length"], 6);
    assert_eq!(json[1]["ok"], true);
    assert_eq!(json[1]["strategies"][0], "fixed");
}

#[test]
fn check_names_an_unreadable_file() {
    let out = pile(&["check", "no/such/file.pile"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("cannot read no/such/file.pile"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn builtins_lists_the_registry_as_text_and_json() {
    let text = stdout(&pile(&["builtins"]));
    for entry in [
        "scene.units",
        "<unit>.ratio",
        "min_by(units: units, key: unit -> quantity)",
        "push(unit, ...)",
        "perception sparse",
    ] {
        assert!(text.contains(entry), "{entry} missing");
    }
    let out = pile(&["builtins", "--json"]);
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let push = json["actions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["name"] == "push")
        .unwrap();
    let options: Vec<&str> = push["options"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["name"].as_str().unwrap())
        .collect();
    assert_eq!(options, ["max", "direction", "height", "min", "angle"]);
    assert_eq!(
        json["queries"].as_array().unwrap().len(),
        pile::builtins::ATTRS.len()
    );
}

#[test]
fn decide_evaluates_one_cycle_with_overrides() {
    let ctx = temp_file(
        "ctx.json",
        r#"{"units": [{"id": 1, "area": 0.006, "pushes": 2, "ratio": 5.0}, {"id": 2, "area": 0.002}],
            "last_target": 1, "last": {"action": "push", "topology": "matched", "matched": true}}"#,
    );
    let ctx = ctx.to_str().unwrap();
    let out = pile(&["decide", "strategies/adaptive.pile", "--context", ctx]);
    assert!(out.status.success(), "{}", stderr(&out));
    let decision: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(
        (decision["target"].as_u64(), decision["confident"].as_bool()),
        (Some(1), Some(false))
    );
    assert_eq!(decision["action"]["kind"], "push");

    let out = pile(&[
        "decide",
        "strategies/adaptive.pile",
        "--context",
        ctx,
        "--set",
        "ratio=4.0",
    ]);
    let decision: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(decision["action"]["kind"], "grasp");

    // --explain: the decision's line, then a line per clause and per part of its condition.
    let out = pile(&[
        "decide",
        "strategies/adaptive.pile",
        "--context",
        ctx,
        "--explain",
    ]);
    let text = stdout(&out);
    let mut lines = text.lines();
    let decision: serde_json::Value = serde_json::from_str(lines.next().unwrap()).unwrap();
    assert_eq!(decision["action"]["kind"], "push");
    let rest: Vec<&str> = lines.collect();
    assert_eq!(
        rest,
        [
            "incomplete when: true",
            "  scene.units.count > 0: true (2 vs 0)",
            "keep target when: true",
            "  last.matched: true",
            "  not last.removed: true",
            "  target.pushes <= max_pushes: true (2 vs 10)",
            "confident when: false",
            "  target.pushes >= min_pushes: true (2 vs 2)",
            "  last.action == push: true (push vs push)",
            "  target.ratio > ratio: false (5 vs 6)",
            "test: push unit 1 (max 0.04, away, height 0.02)",
        ],
        "{text}"
    );

    let out = pile(&[
        "decide",
        "strategies/adaptive.pile",
        "--context",
        ctx,
        "--set",
        "ratoi=4.0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("did you mean `ratio`?"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn decide_reports_runtime_errors_at_the_expression() {
    let ctx = temp_file("empty.json", r#"{"units": []}"#);
    let out = pile(&[
        "decide",
        "tests/cases/run/empty_selection.pile",
        "--context",
        ctx.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("pile::run::empty_selection"), "{err}");
    assert!(err.contains("empty_selection.pile:3:12"), "{err}");
}

#[test]
fn decide_rejects_a_bad_context_file_by_name() {
    let ctx = temp_file("bad.json", r#"{"units": [{"id": 1, "aera": 0.1}]}"#);
    let out = pile(&[
        "decide",
        "strategies/adaptive.pile",
        "--context",
        ctx.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("bad.json") && err.contains("aera"), "{err}");
}

#[allow(dead_code)]
#[path = "../examples/t01_decide.rs"]
mod t01_decide;

#[test]
fn tutorial_examples_print_their_expected_output() {
    let source = std::fs::read_to_string("examples/t01_decide.rs").unwrap();
    let expected: Vec<&str> = source
        .lines()
        .skip_while(|l| !l.starts_with("//! ```text"))
        .skip(1)
        .take_while(|l| !l.starts_with("//! ```"))
        .map(|l| l.trim_start_matches("//! "))
        .collect();
    assert!(expected.len() >= 3);
    assert_eq!(t01_decide::run(), expected);
}

#[test]
fn render_writes_the_three_images_and_names_a_bad_scene() {
    let dir = std::env::temp_dir().join(format!("pile-cli-render-{}", std::process::id()));
    let out = pile(&[
        "render",
        "--scene",
        "scenes/demo.toml",
        "--seed",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("items"), "{}", stdout(&out));
    for name in ["rgb.png", "depth.png", "instances.png"] {
        assert!(dir.join(name).is_file(), "{name}");
    }
    let bad = temp_file("bad_scene.toml", "seed = 1\n[[item]]\nshape = \"boxx\"\n");
    let out = pile(&[
        "render",
        "--scene",
        bad.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("bad_scene.toml"), "{}", stderr(&out));
}

#[test]
fn perceive_and_compare_on_recorded_data() {
    let Some(data) = pile::perception::real_data_dir() else {
        eprintln!("skipped: no real data (set PILE_REAL_DATA or provide ../shared/data)");
        return;
    };
    let milk = data.join("pcl/milk_cartoon_all_small_clorox.pcd");
    let out = pile(&["perceive", milk.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let units = json["units"].as_array().unwrap();
    assert!(
        units
            .iter()
            .filter(|u| u["points"].as_u64().unwrap() >= 10_000)
            .count()
            >= 3,
        "{json}"
    );
    let out = pile(&[
        "compare",
        milk.to_str().unwrap(),
        milk.to_str().unwrap(),
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert!(
        json.get("topology").is_some() && json.get("likelihood_ratio").is_some(),
        "{json}"
    );
    let out = pile(&["perceive", "no/such.pcd"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("no/such.pcd"), "{}", stderr(&out));
}

/// `pile bench --json` on a tiny configuration: every stage has figures from real calls, the
/// real clouds are measured or said to be absent. Figures are checked for form, not speed.
#[test]
fn bench_json_reports_every_stage_with_figures() {
    let out = pile(&[
        "bench",
        "--json",
        "--repeats",
        "1",
        "--cycles",
        "5",
        "--downscale",
        "4",
        "--scene",
        "scenes/demo.toml",
        // Pushes, then a grasp: every stage runs in five cycles (the heap is too wide to
        // grasp, pushes split it, and a unit split off is pushed and grasped).
        "--set",
        "min_pushes=1",
        "--set",
        "ratio=0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: pile::bench::BenchReport = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report.strategy, "adaptive");
    let [scene] = report.scenes.as_slice() else {
        panic!("one scene: {report:?}")
    };
    assert_eq!((scene.scene.as_str(), scene.items), ("demo", 5));
    assert_eq!((scene.width, scene.height), (160, 120));
    let names: Vec<&str> = scene.figures.iter().map(|f| f.stage.as_str()).collect();
    assert_eq!(
        names,
        [
            "settle", "render", "observe", "segment", "decide", "push", "grasp", "evaluate",
            "cycle"
        ]
    );
    for f in &scene.figures {
        assert!(f.samples > 0, "{f:?}");
        let (lo, mid, hi) = (f.min_ms.unwrap(), f.median_ms.unwrap(), f.max_ms.unwrap());
        assert!(
            lo >= 0.0 && lo <= mid && mid <= hi && hi.is_finite(),
            "{f:?}"
        );
    }
    // Five cycles; one observation more than cycles (the first one), and one more for each
    // grasp whose fingers closed fully (the look at the arrangement slot that counts thin
    // items).
    let samples = |name: &str| {
        scene
            .figures
            .iter()
            .find(|f| f.stage == name)
            .unwrap()
            .samples
    };
    assert_eq!(samples("cycle"), 5);
    assert!(
        (6..=6 + samples("grasp")).contains(&samples("observe")),
        "{:?}",
        scene.figures
    );
    assert_eq!(samples("push") + samples("grasp"), 5);
    assert_eq!(scene.episodes.len(), 1);
    assert_eq!(scene.episodes[0].end, "cycle_limit");
    match pile::perception::real_data_dir() {
        Some(_) => {
            assert!(report.real.absent.is_none());
            assert_eq!(report.real.clouds.len(), 2);
            for c in &report.real.clouds {
                assert!(c.missing.is_some() || c.segment.samples == 1, "{c:?}");
            }
        }
        None => assert!(
            report
                .real
                .absent
                .as_deref()
                .unwrap()
                .contains("no real data")
        ),
    }
}

#[test]
fn bench_refuses_zero_repeats_and_a_missing_scene() {
    let out = pile(&["bench", "--repeats", "0", "--no-real"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least 1"));
    let out = pile(&["bench", "--scene", "scenes/nope.toml", "--no-real"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope.toml"));
    // Leaving the real clouds out is said, not hidden.
    let out = pile(&[
        "bench",
        "--json",
        "--no-real",
        "--repeats",
        "1",
        "--cycles",
        "1",
        "--downscale",
        "4",
        "--scene",
        "scenes/demo.toml",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: pile::bench::BenchReport = serde_json::from_slice(&out.stdout).unwrap();
    assert!(report.real.clouds.is_empty());
    assert!(report.real.absent.unwrap().contains("--no-real"));
}
