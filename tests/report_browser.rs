//! Issue 16, item 1: the HTML report of an episode in a real browser. `pile run --report`
//! writes the page of a short seeded episode; headless Chromium (Debian's `chromium`,
//! installed by `scripts/setup`) loads it over the DevTools protocol
//! (`tests/browser/drive_report.py`), steps the timeline with key presses, and the page's
//! state after each step, its console and a screenshot are checked. A page with a broken
//! script shows that the check fails when it should.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{ok, pile};
use serde_json::Value;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The browser, or a failure that says how to install it (CI installs it: scripts/setup).
fn chromium() -> String {
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let found = Command::new(&chromium)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        found,
        "{chromium} is missing: run scripts/setup (apt-get install chromium), or set CHROMIUM"
    );
    chromium
}

/// Loads `page` in headless Chromium, presses → `steps` times then ← once; the driver's
/// JSON (states, console, exceptions, load time) and the screenshot's path.
fn drive(page: &Path, steps: u32) -> (Value, PathBuf) {
    let chromium = chromium();
    let shot = page.with_extension("png");
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let out = Command::new(python)
        .arg("tests/browser/drive_report.py")
        .arg(page)
        .arg(&shot)
        .arg(steps.to_string())
        .env("CHROMIUM", chromium)
        .output()
        .expect("run tests/browser/drive_report.py");
    assert!(
        out.status.success(),
        "the browser driver failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = serde_json::from_slice(&out.stdout).expect("the driver prints JSON");
    (json, shot)
}

/// The report of `strategies/adaptive.pile` on the demo scene, seed 3, 6 cycles.
fn report(dir: &Path) -> PathBuf {
    let page = dir.join("episode.html");
    ok(&pile(&[
        "run",
        "strategies/adaptive.pile",
        "--scene",
        "scenes/demo.toml",
        "--seed",
        "3",
        "--max-cycles",
        "6",
        "--quiet",
        "--report",
        page.to_str().unwrap(),
    ]));
    page
}

/// Errors and warnings the page logged, and its uncaught exceptions.
fn complaints(run: &Value) -> Vec<String> {
    let console = run["console"].as_array().unwrap().iter().filter(|m| {
        let t = m["type"].as_str().unwrap_or("");
        matches!(t, "error" | "warning" | "assert")
    });
    console
        .map(|m| m.to_string())
        .chain(
            run["exceptions"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| e.to_string()),
        )
        .collect()
}

/// Standard deviation of the screenshot's grey levels, and its distinct colours.
fn spread(shot: &Path) -> (f64, usize) {
    let img = image::open(shot)
        .expect("the screenshot is a PNG")
        .to_rgb8();
    let grey: Vec<f64> = img
        .pixels()
        .map(|p| 0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2]))
        .collect();
    let mean = grey.iter().sum::<f64>() / grey.len() as f64;
    let var = grey.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / grey.len() as f64;
    let colours: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    (var.sqrt(), colours.len())
}

#[test]
fn the_report_steps_through_its_timeline_in_chromium() {
    let dir = scratch("episode");
    let page = report(&dir);
    let html = std::fs::read_to_string(&page).unwrap();
    // Self-contained: nothing is fetched (the SVG namespace is a name, not a fetch).
    for fetch in ["src=\"http", "href=\"http", "url(http", "@import"] {
        assert!(!html.contains(fetch), "the page fetches `{fetch}`");
    }
    let (run, shot) = drive(&page, 3);
    assert!(complaints(&run).is_empty(), "{:#}", run);
    let states = run["states"].as_array().unwrap();
    assert_eq!(states.len(), 5, "{run:#}");
    let field = |k: usize, name: &str| states[k][name].clone();
    // → three times, then ←: cycles 1, 2, 3, 4, 3, and the caption follows.
    let cycles: Vec<&str> = states
        .iter()
        .map(|s| s["cycle"].as_str().unwrap())
        .collect();
    assert_eq!(cycles, ["1", "2", "3", "4", "3"], "{run:#}");
    for (k, s) in states.iter().enumerate() {
        let caption = s["caption"].as_str().unwrap();
        assert!(
            caption.starts_with(&format!("Cycle {} (", cycles[k])),
            "{caption}"
        );
        assert!(
            caption.contains("push unit") || caption.contains("grasp unit"),
            "{caption}"
        );
        // The decision explained clause by clause, from the trace's `decide` event.
        assert!(caption.contains("incomplete when: true"), "{caption}");
        assert!(s["frame_complete"].as_bool().unwrap() && s["frame_width"].as_u64() > Some(0));
        assert!(s["unit_rows"].as_u64() > Some(0), "the legend lists units");
    }
    assert_ne!(field(0, "caption"), field(1, "caption"));
    assert_eq!(field(2, "caption"), field(4, "caption"));
    assert_ne!(
        field(0, "cursor_x"),
        field(1, "cursor_x"),
        "the plot's cursor moves"
    );
    // The parts of the page.
    let s = &states[0];
    for part in ["plot", "threshold", "table1", "table2"] {
        assert_eq!(s[part], Value::Bool(true), "{part} missing: {run:#}");
    }
    assert!(s["series"].as_u64() > Some(0), "no ratio series: {run:#}");
    assert!(
        s["settled"].as_u64() > Some(0),
        "no picture of the settled pile"
    );
    assert!(s["evidence_rows"].as_u64() > Some(0));
    // The screenshot shows a page, not a blank.
    let (sd, colours) = spread(&shot);
    assert!(
        sd > 20.0 && colours > 200,
        "blank screenshot: sd {sd:.1}, {colours} colours"
    );
}

#[test]
fn a_broken_page_fails_the_check() {
    let dir = scratch("broken");
    let page = report(&dir);
    let html = std::fs::read_to_string(&page).unwrap();
    // The timeline's data cut off: its script cannot parse it.
    let broken = html.replacen(r#"id="timeline-data">{"#, r#"id="timeline-data">{,"#, 1);
    assert_ne!(broken, html);
    let page = dir.join("broken.html");
    std::fs::write(&page, broken).unwrap();
    let (run, _) = drive(&page, 1);
    assert!(!complaints(&run).is_empty(), "{run:#}");
    assert_eq!(run["states"][0]["cycle"], Value::Null, "{run:#}");
}

#[test]
fn eval_writes_a_report_per_episode_and_an_index() {
    let dir = scratch("eval");
    ok(&pile(&[
        "eval",
        "--strategies",
        "strategies/adaptive.pile",
        "--scenes",
        "scenes/demo.toml",
        "--seeds",
        "1..2",
        "--max-cycles",
        "2",
        "--jobs",
        "2",
        "--reports",
        "--out",
        dir.to_str().unwrap(),
    ]));
    let index = std::fs::read_to_string(dir.join("reports/index.html")).unwrap();
    for seed in [1, 2] {
        let name = format!("adaptive-demo-{seed}.html");
        assert!(index.contains(&format!(r#"href="{name}""#)), "{index}");
        let page = std::fs::read_to_string(dir.join("reports").join(name)).unwrap();
        assert!(page.contains(r#"id="timeline-data""#));
        assert!(page.contains(&format!("adaptive on demo, seed {seed}")));
    }
    // Sharded: each shard writes its episodes' reports; the merge copies them and indexes all.
    let shards: Vec<PathBuf> = (1..=2).map(|k| dir.join(format!("shard{k}"))).collect();
    for (k, shard) in shards.iter().enumerate() {
        ok(&pile(&[
            "eval",
            "--strategies",
            "strategies/adaptive.pile",
            "--scenes",
            "scenes/demo.toml",
            "--seeds",
            "1..2",
            "--max-cycles",
            "2",
            "--jobs",
            "1",
            "--reports",
            "--shard",
            &format!("{}/2", k + 1),
            "--out",
            shard.to_str().unwrap(),
        ]));
    }
    let merged = dir.join("merged");
    let mut args = vec!["eval", "merge"];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    ok(&pile(&args));
    let index = std::fs::read_to_string(merged.join("reports/index.html")).unwrap();
    for seed in [1, 2] {
        let name = format!("adaptive-demo-{seed}.html");
        assert!(index.contains(&format!(r#"href="{name}""#)), "{index}");
        let page = std::fs::read(merged.join("reports").join(&name)).unwrap();
        let shard = std::fs::read(shards[seed as usize - 1].join("reports").join(&name)).unwrap();
        assert_eq!(page, shard, "{name}");
    }
}
