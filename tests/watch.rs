//! `pile run --watch` end to end: the strategy file rewritten while the episode runs, once
//! with an error (reported, the running strategy carries on) and once clean (used from the
//! next cycle on, a `reload` event in the trace). The test waits on what `pile` prints, never
//! on time.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::mpsc;

use pile::framework::Event;

/// Pushes the smallest unit for ever: the episode runs until the file changes.
const PUSHING: &str = "use std.targets.smallest_footprint
strategy watched {
    perception none
    incomplete when scene.units.count > 0
    select smallest_footprint(scene.units)
    confident when false
    complete grasp(target)
    test push(target, max: 2cm)
}
";

/// Done at once: the episode ends at the first decision this version makes.
const DONE: &str = "use std.targets.smallest_footprint
strategy watched {
    perception none
    done when true
    select smallest_footprint(scene.units)
    confident when true
    complete grasp(target)
}
";

/// Replaces `path` at once (a new file renamed over it), as editors save.
fn rewrite(path: &Path, text: &str) {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

#[test]
fn a_rewritten_strategy_is_checked_and_used_from_the_next_cycle() {
    let dir = std::env::temp_dir().join(format!("pile-watch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("watched.pile");
    std::fs::write(&file, PUSHING).unwrap();
    let trace = dir.join("trace.jsonl");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pile"))
        .args(["run", file.to_str().unwrap(), "--scene", "scenes/demo.toml"])
        .args(["--downscale", "4", "--max-cycles", "1000", "--watch"])
        .args(["--trace", trace.to_str().unwrap()])
        .env("NO_COLOR", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Every line of both streams, in the order they arrive, tagged by stream.
    let (send, lines) = mpsc::channel::<(bool, String)>();
    let out = child.stdout.take().unwrap();
    let err = child.stderr.take().unwrap();
    let send_err = send.clone();
    std::thread::spawn(move || {
        for line in BufReader::new(out).lines().map_while(Result::ok) {
            let _ = send.send((false, line));
        }
    });
    std::thread::spawn(move || {
        for line in BufReader::new(err).lines().map_while(Result::ok) {
            let _ = send_err.send((true, line));
        }
    });
    let mut seen = String::new();
    let mut wait_for = |stderr: bool, needle: &str| {
        loop {
            let Ok((is_err, line)) = lines.recv() else {
                panic!("pile ended before printing {needle:?}; it printed:\n{seen}");
            };
            seen.push_str(&line);
            seen.push('\n');
            if is_err == stderr && line.contains(needle) {
                return;
            }
        }
    };
    wait_for(false, "   2 act ");
    rewrite(
        &file,
        &PUSHING.replace("confident when false", "confident when target.colour > 2"),
    );
    wait_for(true, "changed but it does not check");
    wait_for(false, " act ");
    rewrite(&file, DONE);
    wait_for(false, " reload ");
    let status = child.wait().unwrap();
    // What is left of both streams.
    while let Ok((_, line)) = lines.recv() {
        seen.push_str(&line);
        seen.push('\n');
    }
    assert!(status.success(), "{seen}");
    // The diagnostic named the field and the file; the pushing strategy carried on.
    assert!(seen.contains("colour"), "{seen}");
    assert!(seen.contains("watched.pile"), "{seen}");
    let events: Vec<Event> = std::fs::read_to_string(&trace)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let reloads: Vec<(u32, String)> = events
        .iter()
        .filter_map(|e| match e {
            Event::Reload { cycle, source, .. } => Some((*cycle, source.hash.clone())),
            _ => None,
        })
        .collect();
    assert_eq!(
        reloads.len(),
        1,
        "only the clean version is used: {reloads:?}"
    );
    let (cycle, hash) = &reloads[0];
    assert_eq!(*hash, pile::framework::reload::hash(DONE));
    // The new strategy decides from that cycle on (done at once), the state carried over:
    // the pushes before it are counted in the summary.
    let Some(Event::End { summary }) = events.last() else {
        panic!("the trace ends with `end`")
    };
    assert_eq!(summary.end, pile::vocab::EndReason::Done);
    assert!(
        summary.pushes >= 3 && summary.pushes + 1 == *cycle,
        "{summary:?} {cycle}"
    );
}
