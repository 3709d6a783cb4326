//! `pile eval --shard K/N` and `pile eval merge`, run as a user runs them: real episodes in
//! the simulator, and the merged report compared byte for byte with one unsharded run.
//!
//! Wall clock: `results.json` and `results.csv` carry each episode's measured wall time
//! (`wall_seconds`, and the per-stage `timings` beside it), which differs between any two
//! runs. The comparison blanks exactly those fields (see `WALL_CLOCK`) and is byte for byte
//! on everything else; the merged wall-clock fields are checked to be the shards' own.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

use pile::experiment::Results;

/// The per-episode fields that hold wall-clock measurements: JSON keys, and CSV columns
/// named so (or starting with `timings`, `wall_`).
const WALL_CLOCK: [&str; 2] = ["wall_seconds", "timings"];

mod common;
use common::{ok, pile};

/// The error of a run that must fail with `code`: its stderr, which never shows a panic.
fn refused(o: &Output, code: i32) -> String {
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(code), "stderr: {e}");
    assert!(!e.contains("panicked"), "{e}");
    e
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-shard-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `pile eval` of `strategies` x 2 small scenes x `seeds`, short episodes, with `extra`.
fn eval(strategies: &[&str], seeds: &str, extra: &[&str], out: &Path) -> String {
    let mut args = vec!["eval", "--strategies"];
    args.extend(strategies);
    args.extend([
        "--scenes",
        "tests/scenes/green_box.toml",
        "scenes/demo.toml",
        "--seeds",
        seeds,
        "--max-cycles",
        "3",
        "--downscale",
        "4",
    ]);
    args.extend(extra);
    args.extend(["--out", out.to_str().unwrap()]);
    ok(&pile(&args))
}

fn merge(shards: &[&Path], out: &Path) -> Output {
    let mut args = vec!["eval", "merge"];
    args.extend(shards.iter().map(|p| p.to_str().unwrap()));
    args.extend(["--out", out.to_str().unwrap()]);
    pile(&args)
}

/// Every file below `dir`, by its path relative to `dir`.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut all = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                todo.push(path);
            } else {
                let rel = path.strip_prefix(dir).unwrap().to_path_buf();
                all.insert(rel, std::fs::read(&path).unwrap());
            }
        }
    }
    all
}

/// Pretty-printed JSON with the value of every `WALL_CLOCK` key (one line, or an object or
/// array over several lines) replaced by `_`, and how many were replaced.
fn blank_json(text: &str) -> (String, usize) {
    let (mut out, mut blanked, mut depth) = (String::new(), 0, 0i32);
    for line in text.lines() {
        if depth > 0 {
            depth += brackets(line);
            continue;
        }
        let trimmed = line.trim_start();
        let key = WALL_CLOCK
            .iter()
            .find(|k| trimmed.starts_with(&format!("\"{k}\": ")));
        match key {
            Some(k) => {
                let indent = &line[..line.len() - trimmed.len()];
                out.push_str(&format!("{indent}\"{k}\": _\n"));
                blanked += 1;
                depth = brackets(trimmed);
            }
            None => {
                out.push_str(line.trim_end_matches(','));
                out.push('\n');
            }
        }
    }
    (out, blanked)
}

fn brackets(line: &str) -> i32 {
    line.chars()
        .map(|c| match c {
            '{' | '[' => 1,
            '}' | ']' => -1,
            _ => 0,
        })
        .sum()
}

/// CSV with the wall-clock columns blanked, and how many columns those are.
fn blank_csv(text: &str) -> (String, usize) {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let wall: Vec<usize> = (0..header.len())
        .filter(|&i| {
            let h = header[i];
            WALL_CLOCK.contains(&h) || h.starts_with("timings") || h.starts_with("wall_")
        })
        .collect();
    let mut out = header.join(",") + "\n";
    for line in lines {
        let mut fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), header.len(), "{line}");
        for &i in &wall {
            fields[i] = "_";
        }
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    (out, wall.len())
}

fn text(bytes: &[u8]) -> &str {
    std::str::from_utf8(bytes).unwrap()
}

const TWO: [&str; 2] = ["strategies/grasp_only.pile", "strategies/adaptive.pile"];

#[test]
fn merged_shards_give_the_report_of_one_unsharded_run_byte_for_byte() {
    let root = scratch("same");
    // The unsharded run is made in `eval` and moved aside, so that the merge writes to the
    // same --out (Table II names it in the command that made it).
    let out = root.join("eval");
    eval(&TWO, "1..2", &["--jobs", "2"], &out);
    let unsharded = root.join("unsharded");
    std::fs::rename(&out, &unsharded).unwrap();
    let shards: Vec<PathBuf> = (1..=3).map(|k| root.join(format!("shard-{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        let shard = format!("{}/3", k + 1);
        let said = eval(&TWO, "1..2", &["--shard", &shard, "--jobs", "1"], dir);
        assert!(said.contains(&format!("shard {shard}")), "{said}");
        assert!(
            !dir.join("table2.md").exists(),
            "a shard writes no partial table"
        );
    }
    // Round-robin: shard K has episodes K, K+3, ... of the canonical list.
    let whole = Results::load(&unsharded.join("results.json")).unwrap();
    assert_eq!(whole.episodes.len(), 8);
    let key = |e: &pile::experiment::EpisodeRecord| (e.strategy.clone(), e.scene.clone(), e.seed);
    let mut parts = Vec::new();
    for (k, dir) in shards.iter().enumerate() {
        let part = Results::load(&dir.join("results.json")).unwrap();
        let expected: Vec<_> = whole.episodes.iter().skip(k).step_by(3).map(key).collect();
        assert_eq!(part.episodes.iter().map(key).collect::<Vec<_>>(), expected);
        parts.push(part);
    }
    // Shards given in any order.
    let said = ok(&merge(&[&shards[2], &shards[0], &shards[1]], &out));
    assert!(said.contains("8 episodes from 3 shards"), "{said}");

    let (a, b) = (files(&unsharded), files(&out));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    let names: Vec<String> = a.keys().map(|p| p.display().to_string()).collect();
    for wanted in [
        "table2.md",
        "results.json",
        "results.csv",
        "fig8.png",
        "singulation.png",
        "singulation.svg",
        "pushes_per_item.png",
        "pushes_per_item.svg",
        "traces/adaptive-demo-2.jsonl",
        "arrangements/grasp_only-green_box-1.png",
    ] {
        assert!(names.iter().any(|n| n == wanted), "{wanted} in {names:?}");
    }
    for (path, bytes) in &a {
        let merged = &b[path];
        match path.to_str().unwrap() {
            "results.json" => {
                let (x, n) = blank_json(text(bytes));
                let (y, m) = blank_json(text(merged));
                // Each of the 8 episodes has its `wall_seconds` and its `timings`.
                assert_eq!((n, m), (16, 16), "two wall-clock fields per episode");
                assert!(x == y, "results.json differs beyond the wall clock");
            }
            "results.csv" => {
                let (x, n) = blank_csv(text(bytes));
                let (y, _) = blank_csv(text(merged));
                assert!(n >= 1);
                assert!(x == y, "results.csv differs beyond the wall clock");
            }
            _ => assert!(bytes == merged, "{} differs", path.display()),
        }
    }
    // The merged wall-clock fields are the shards' own measurements.
    let merged = Results::load(&out.join("results.json")).unwrap();
    for (i, e) in merged.episodes.iter().enumerate() {
        let from = &parts[i % 3].episodes[i / 3];
        assert_eq!(key(e), key(from));
        assert_eq!(e.wall_seconds.to_bits(), from.wall_seconds.to_bits());
    }
    let table = std::fs::read_to_string(out.join("table2.md")).unwrap();
    assert!(
        table.contains("--seeds 1..2 --max-cycles 3 --downscale 4 --out "),
        "{table}"
    );
    assert!(!out.join("shard.json").exists());
}

#[test]
fn shard_flags_are_checked_and_name_the_flag() {
    let root = scratch("flags");
    for bad in ["0/2", "3/2", "1/0", "0/0", "two", "1/2/3", "1/99999"] {
        let o = pile(&[
            "eval",
            "--strategies",
            "strategies/grasp_only.pile",
            "--scenes",
            "scenes/demo.toml",
            "--shard",
            bad,
            "--out",
            root.to_str().unwrap(),
        ]);
        let e = refused(&o, 2);
        assert!(e.contains("--shard") && e.contains(bad), "{bad}: {e}");
    }
    assert!(
        std::fs::read_dir(&root).unwrap().next().is_none(),
        "no output"
    );
}

#[test]
fn merge_refuses_shards_that_do_not_make_one_evaluation() {
    let root = scratch("refuse");
    let one = ["strategies/grasp_only.pile"];
    let shard = |name: &str, extra: &[&str]| {
        let dir = root.join(name);
        eval(&one, "1..2", extra, &dir);
        dir
    };
    let a1 = shard("a1", &["--shard", "1/2"]);
    let a2 = shard("a2", &["--shard", "2/2"]);
    let out = root.join("merged");
    let said = |o: Output| refused(&o, 1);

    // The two together merge; then each fault alone is refused, naming the directory.
    ok(&merge(&[&a1, &a2], &out));
    let e = said(merge(&[&a1], &out));
    assert!(e.contains("shard 2/2") && e.contains("missing"), "{e}");
    let e = said(merge(&[&a1, &a2, &a1], &out));
    assert!(e.contains("shard 1/2 again") && e.contains("a1"), "{e}");
    let other = root.join("b2");
    eval(&one, "1..3", &["--shard", "2/2"], &other);
    let e = said(merge(&[&a1, &other], &out));
    assert!(
        e.contains("b2") && e.contains("another evaluation") && e.contains("seeds"),
        "{e}"
    );
    // The shipped model given by its path: the same model, but another command.
    let model = shard(
        "c2",
        &["--shard", "2/2", "--model", "models/likelihood.toml"],
    );
    let e = said(merge(&[&a1, &model], &out));
    assert!(e.contains("c2") && e.contains("--model differ"), "{e}");
    let split = shard("d3", &["--shard", "2/3"]);
    let e = said(merge(&[&a1, &split], &out));
    assert!(e.contains("d3") && e.contains("3-way"), "{e}");
    // An input that changed between shards: same path, other bytes.
    let strategy = root.join("g.pile");
    let original = std::fs::read_to_string(one[0]).unwrap();
    std::fs::write(&strategy, &original).unwrap();
    let g = [strategy.to_str().unwrap()];
    eval(&g, "1..2", &["--shard", "1/2"], &root.join("g1"));
    std::fs::write(&strategy, original + "\n# edited\n").unwrap();
    eval(&g, "1..2", &["--shard", "2/2"], &root.join("g2"));
    let e = said(merge(&[&root.join("g1"), &root.join("g2")], &out));
    assert!(
        e.contains("g2") && e.contains("strategy files differ"),
        "{e}"
    );

    // Damaged files: each named, never a panic.
    let copy = |name: &str| {
        let dir = root.join(name);
        for sub in ["", "traces", "arrangements"] {
            std::fs::create_dir_all(dir.join(sub)).unwrap();
        }
        for (rel, bytes) in files(&a2) {
            std::fs::write(dir.join(rel), bytes).unwrap();
        }
        dir
    };
    let cut = copy("cut");
    let results = cut.join("results.json");
    let full = std::fs::read(&results).unwrap();
    std::fs::write(&results, &full[..full.len() / 2]).unwrap();
    let e = said(merge(&[&a1, &cut], &out));
    assert!(e.contains("cut/results.json"), "{e}");
    let wrong = copy("wrong");
    let text = std::fs::read_to_string(wrong.join("results.json")).unwrap();
    let moved = text.replacen("\"seed\": 2", "\"seed\": 7", 1);
    assert_ne!(text, moved);
    std::fs::write(wrong.join("results.json"), moved).unwrap();
    let e = said(merge(&[&a1, &wrong], &out));
    assert!(
        e.contains("wrong/results.json") && e.contains("seed 7"),
        "{e}"
    );
    let manifest = copy("manifest");
    std::fs::write(manifest.join("shard.json"), "{\"shard\": \"2/2\"}").unwrap();
    let e = said(merge(&[&a1, &manifest], &out));
    assert!(
        e.contains("manifest/shard.json") && e.contains("missing field"),
        "{e}"
    );
    let no_trace = copy("no_trace");
    std::fs::remove_file(no_trace.join("traces/grasp_only-green_box-2.jsonl")).unwrap();
    let e = said(merge(&[&a1, &no_trace], &out));
    assert!(
        e.contains("no_trace/traces/grasp_only-green_box-2.jsonl"),
        "{e}"
    );
    let evil = copy("evil");
    let text = std::fs::read_to_string(evil.join("shard.json")).unwrap();
    let escaping = text.replacen("\"green_box\"", "\"../green_box\"", 1);
    assert_ne!(text, escaping);
    std::fs::write(evil.join("shard.json"), escaping).unwrap();
    let e = said(merge(&[&evil, &a1], &out));
    assert!(
        e.contains("evil/shard.json") && e.contains("`../green_box`"),
        "{e}"
    );
    // A whole run's directory is no shard; a shard cannot be the merge's output.
    let e = said(merge(&[&a1, &out], &root.join("again")));
    assert!(e.contains("merged") && e.contains("--shard K/N"), "{e}");
    let e = said(merge(&[&a1, &a2], &a1));
    assert!(e.contains("a1") && e.contains("--out"), "{e}");
}
