//! `pile test`: test files with decisions on contexts, trace snapshots and summary bounds,
//! run by the real binary on real files, passing and failing.

mod common;

use common::{pile_in, scratch, write_files};

const STRATEGY: &str = "use std.targets.smallest_footprint
strategy s {
    param ratio = 6.0
    incomplete when scene.units.count > 0
    keep target when last.matched and target.pushes <= 10
    select smallest_footprint(scene.units)
    confident when target.pushes >= 2 and target.ratio > ratio
    complete grasp(target)
    test push(target, max: 4cm)
}
";

const CONTEXT: &str = r#"{
  "units": [
    {"id": 1, "area": 0.0060, "height": 0.05, "length": 0.12, "pushes": 2, "ratio": 0.4},
    {"id": 2, "area": 0.0018, "height": 0.03, "length": 0.05}
  ],
  "last_target": 1,
  "last": {"action": "push", "topology": "matched", "matched": true, "ratio": 0.6},
  "history": {"pushes": 2, "cycles": 2}
}"#;

fn out(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn decide_file(expect: &str) -> String {
    format!(
        "strategy = \"s.pile\"\n[[decide]]\nname = \"kept\"\ncontext = \"ctx.json\"\nexpect = {{ {expect} }}\n"
    )
}

#[test]
fn decision_expectations_pass_and_fail_with_the_difference() {
    let dir = scratch("ptest-decide");
    write_files(
        &dir,
        &[
            ("s.pile", STRATEGY),
            ("ctx.json", CONTEXT),
            (
                "ok.test.toml",
                &decide_file(
                    "decision = \"act\", target = 1, kept = true, \"action.kind\" = \"push\", \"action.max_length\" = \"< 0.05\"",
                ),
            ),
        ],
    );
    let o = pile_in(&dir, &["test"], &[]);
    assert!(o.status.success(), "{}", out(&o));
    let text = out(&o);
    assert!(
        text.contains("test ok.test.toml :: kept ... ok\n"),
        "{text}"
    );
    assert!(
        text.contains("test result: ok. 1 passed; 0 failed"),
        "{text}"
    );

    write_files(
        &dir,
        &[(
            "bad.test.toml",
            &decide_file("target = 2, \"action.kind\" = \"grasp\", confidnt = true"),
        )],
    );
    let o = pile_in(&dir, &["test", "bad.test.toml"], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", out(&o));
    let text = out(&o);
    assert!(
        text.contains("test bad.test.toml :: kept ... FAILED"),
        "{text}"
    );
    assert!(text.contains("`target` is 1, expected 2"), "{text}");
    assert!(
        text.contains("`action.kind` is \"push\", expected \"grasp\""),
        "{text}"
    );
    assert!(
        text.contains("no `confidnt` (did you mean `confident`?)"),
        "{text}"
    );
    assert!(
        text.contains("test result: FAILED. 0 passed; 1 failed"),
        "{text}"
    );
}

#[test]
fn inline_contexts_and_set_overrides() {
    let dir = scratch("ptest-inline");
    let test = "strategy = \"s.pile\"
set = [\"ratio=0.1\"]
[[decide]]
name = \"confident at a low threshold\"
expect = { confident = true, \"action.kind\" = \"grasp\" }
[decide.context]
last_target = 1
units = [{ id = 1, area = 0.006, height = 0.05, length = 0.12, pushes = 2, ratio = 0.4 }]
last = { action = \"push\", topology = \"matched\", matched = true, ratio = 0.6 }
[[decide]]
name = \"not with the default\"
set = [\"ratio=6.0\"]
context = \"ctx.json\"
expect = { confident = false }
";
    write_files(
        &dir,
        &[
            ("s.pile", STRATEGY),
            ("ctx.json", CONTEXT),
            ("a.test.toml", test),
        ],
    );
    let o = pile_in(&dir, &["test"], &[]);
    assert!(o.status.success(), "{}", out(&o));
    assert!(out(&o).contains("2 passed; 0 failed"), "{}", out(&o));
}

fn run_test(max_cycles: u32, expect: &str) -> String {
    format!(
        "strategy = \"s.pile\"\n[[run]]\nname = \"demo pile\"\nscene = \"demo\"\nseed = 1\nmax_cycles = {max_cycles}\ndownscale = 2\nexpect = {{ {expect} }}\n"
    )
}

#[test]
fn trace_snapshots_are_written_by_accept_and_a_change_shows_the_cycles_that_changed() {
    let dir = scratch("ptest-snap");
    write_files(
        &dir,
        &[
            ("s.pile", STRATEGY),
            ("t.test.toml", &run_test(3, "items = 5, cycles = \"<= 3\"")),
        ],
    );
    // No snapshot yet: a failure that says how to write one.
    let o = pile_in(&dir, &["test"], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", out(&o));
    assert!(
        out(&o).contains("no snapshot ./t.demo_pile.trace yet"),
        "{}",
        out(&o)
    );
    assert!(out(&o).contains("pile test --accept"), "{}", out(&o));
    // --accept writes it beside the test; then it passes.
    let o = pile_in(&dir, &["test", "--accept"], &[]);
    assert!(o.status.success(), "{}", out(&o));
    assert!(out(&o).contains("demo pile ... accepted"), "{}", out(&o));
    let snap = std::fs::read_to_string(dir.join("t.demo_pile.trace")).unwrap();
    assert!(
        snap.starts_with("# pile test trace snapshot: s.pile on demo, seed 1, at most 3 cycles\n"),
        "{snap}"
    );
    assert!(snap.contains("\n   3 act "), "{snap}");
    assert!(snap.contains("\nend       cycle_limit: counted "), "{snap}");
    // Rounded and readable: no 17-digit floats.
    assert!(!snap.contains("0000000"), "{snap}");
    let o = pile_in(&dir, &["test"], &[]);
    assert!(o.status.success(), "{}", out(&o));
    // The same episode run from another directory gives the same trace.
    let o = pile_in(&std::env::temp_dir(), &["test", dir.to_str().unwrap()], &[]);
    assert!(o.status.success(), "{}", out(&o));

    // Two cycles instead of three: cycles 3 and 4 and the end changed; 1 and 2 are not shown.
    write_files(&dir, &[("t.test.toml", &run_test(2, "items = 5"))]);
    let o = pile_in(&dir, &["test"], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", out(&o));
    let text = out(&o);
    // (the loop observes once more after its last cycle: cycle 3 keeps its observation)
    assert!(
        text.contains("2 of 4 cycles changed, from cycle 3"),
        "{text}"
    );
    assert!(
        text.contains("@@ cycle 3 (changed)\n    3 observe"),
        "{text}"
    );
    assert!(text.contains("@@ cycle 4 (gone)\n-   4 observe"), "{text}");
    assert!(!text.contains("@@ cycle 2"), "{text}");
    assert!(text.contains("@@ end (changed)"), "{text}");
    assert!(!text.contains("@@ cycle 1"), "{text}");
    assert!(!text.contains("   1 observe"), "{text}");
}

#[test]
fn summary_bounds_fail_with_the_value() {
    let dir = scratch("ptest-bounds");
    let test = run_test(2, "counted = \">= 4\", end = \"done\"")
        .replace("seed = 1\n", "seed = 1\nsnapshot = false\n");
    write_files(&dir, &[("s.pile", STRATEGY), ("t.test.toml", &test)]);
    let o = pile_in(&dir, &["test", "--format", "json"], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", out(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["failed"], 1);
    let t = &json["tests"][0];
    assert_eq!(t["status"], "failed");
    assert_eq!(t["kind"], "run");
    let messages: Vec<&str> = t["messages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    assert!(
        messages.contains(&"`counted` is 0, expected >= 4"),
        "{messages:?}"
    );
    assert!(
        messages.contains(&"`end` is \"cycle_limit\", expected \"done\""),
        "{messages:?}"
    );
    assert!(!dir.join("t.demo_pile.trace").exists());
}

#[test]
fn bad_test_files_and_strategies_are_clear_errors() {
    let dir = scratch("ptest-bad");
    write_files(
        &dir,
        &[
            ("s.pile", STRATEGY),
            (
                "typo.test.toml",
                "strategy = \"s.pile\"\n[[decide]]\nname = \"x\"\ncontext = \"ctx.json\"\nexpekt = {}\n",
            ),
        ],
    );
    let o = pile_in(&dir, &["test"], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", out(&o));
    let text = out(&o);
    assert!(text.contains("typo.test.toml"), "{text}");
    assert!(text.contains("expekt"), "{text}");

    // A strategy that does not check fails its tests with the diagnostic.
    write_files(
        &dir,
        &[
            ("typo.test.toml", &decide_file("target = 1")),
            (
                "s.pile",
                &STRATEGY.replace("smallest_footprint(scene", "smalest_footprint(scene"),
            ),
            ("ctx.json", CONTEXT),
        ],
    );
    let o = pile_in(&dir, &["test"], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", out(&o));
    assert!(
        out(&o).contains("did you mean `smallest_footprint`?"),
        "{}",
        out(&o)
    );
    // Nothing to test.
    let empty = scratch("ptest-empty");
    let o = pile_in(&empty, &["test"], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", out(&o));
    assert!(out(&o).contains("no test files"), "{}", out(&o));
}

#[test]
fn the_shipped_example_tests_pass_from_any_directory() {
    let examples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/student");
    let o = pile_in(
        &std::env::temp_dir(),
        &["test", examples.to_str().unwrap()],
        &[],
    );
    assert!(o.status.success(), "{}", out(&o));
    assert!(out(&o).contains("4 passed; 0 failed"), "{}", out(&o));
}
