//! Issue 17, item 5: the documented commands work as written from any directory: shipped
//! strategies from the binary, shipped scenes and examples from the source tree, and clear
//! errors for names that are neither.

mod common;

use common::{pile_in, scratch};

fn text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn documented_commands_work_outside_the_repository() {
    let dir = scratch("paths-docs");
    let o = pile_in(&dir, &["check", "strategies/adaptive.pile"], &[]);
    assert_eq!(text(&o), "ok: adaptive (strategies/adaptive.pile:9:10)\n");
    let o = pile_in(
        &dir,
        &[
            "decide",
            "examples/strategies/largest_first.pile",
            "--context",
            "examples/contexts/two_units.json",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).starts_with(r#"{"decision":"act","target":1"#),
        "{}",
        text(&o)
    );
    let o = pile_in(
        &dir,
        &[
            "compare",
            "examples/frames/before.toml",
            "examples/frames/after.toml",
            "--target",
            "2",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).starts_with("topology: matched"), "{}", text(&o));
    // A shipped strategy and scene by name, and by their documented paths.
    for (strategy, scene) in [
        ("adaptive", "demo"),
        ("strategies/fixed.pile", "scenes/demo.toml"),
    ] {
        let o = pile_in(
            &dir,
            &[
                "run",
                strategy,
                "--scene",
                scene,
                "--max-cycles",
                "1",
                "--downscale",
                "4",
                "--json",
            ],
            &[],
        );
        assert!(o.status.success(), "{strategy}: {}", text(&o));
        assert!(
            String::from_utf8_lossy(&o.stdout).contains(r#""items":5"#),
            "{}",
            text(&o)
        );
    }
}

#[test]
fn unknown_names_say_what_is_shipped() {
    let dir = scratch("paths-unknown");
    let o = pile_in(&dir, &["run", "adaptiv", "--scene", "demo"], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o)
            .contains("the shipped strategies, by name: grasp_only, fixed, adaptive, shape_based, split_then_confirm, split_or_test"),
        "{}",
        text(&o)
    );
    let o = pile_in(&dir, &["run", "adaptive", "--scene", "dmeo"], &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).contains("the shipped scenes, by name: demo, fig8a"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_file_of_your_own_wins_over_the_shipped_one() {
    let dir = scratch("paths-own");
    std::fs::create_dir_all(dir.join("strategies")).unwrap();
    std::fs::write(
        dir.join("strategies/adaptive.pile"),
        "strategy mine {\n incomplete when scene.units.count > 0\n select min_by(scene.units, u -> u.area)\n confident when true\n complete grasp(target)\n}\n",
    )
    .unwrap();
    let o = pile_in(&dir, &["check", "strategies/adaptive.pile"], &[]);
    assert!(text(&o).starts_with("ok: mine"), "{}", text(&o));
}

#[test]
fn eval_patterns_the_shell_left_alone_match_the_shipped_files() {
    let dir = scratch("paths-eval");
    // What bash passes for `strategies/grasp_*.pile` where nothing matches: the pattern.
    let o = pile_in(
        &dir,
        &[
            "eval",
            "--strategies",
            "strategies/grasp_*.pile",
            "--scenes",
            "scenes/dem?.toml",
            "--seeds",
            "1",
            "--max-cycles",
            "1",
            "--downscale",
            "4",
            "--jobs",
            "1",
            "--out",
            "out",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let results = std::fs::read_to_string(dir.join("out/results.json")).unwrap();
    assert!(results.contains("grasp_only"), "{results}");
}
