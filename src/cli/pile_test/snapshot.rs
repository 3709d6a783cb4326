//! Trace snapshots: the readable trace (`pile run`'s text, numbers rounded for reading) kept
//! in a file beside the test, and the difference between two as the cycles that changed.

use std::fmt::Write as _;

use pile::framework::Event;
use pile::framework::trace::render;
use similar::{ChangeTag, TextDiff};

/// The snapshot text of an episode: a header saying what it is, then one line per event.
pub fn text(title: &str, events: &[Event]) -> String {
    let mut out = format!(
        "# pile test trace snapshot: {title}\n# written by `pile test --accept`; each line is an event of `pile run`'s trace\n"
    );
    for e in events {
        out.push_str(&render(e));
    }
    out
}

/// A block of lines: the header, `start`, one cycle, or `end`.
fn blocks(text: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for line in text.lines() {
        let trimmed = line.trim_start();
        let key = if line.starts_with('#') {
            Some("header".to_string())
        } else if trimmed.starts_with("start ") {
            Some("start".to_string())
        } else if line.starts_with("end ") {
            Some("end".to_string())
        } else {
            let digits: String = trimmed.chars().take_while(char::is_ascii_digit).collect();
            // `{cycle:>4} observe ...`; any other line continues the block before it.
            (!digits.is_empty() && line.len() > 5).then(|| format!("cycle {digits}"))
        };
        match (key, out.last_mut()) {
            (Some(k), Some((last, body))) if *last == k => {
                body.push_str(line);
                body.push('\n');
            }
            (Some(k), _) => out.push((k, format!("{line}\n"))),
            (None, Some((_, body))) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) => out.push(("header".into(), format!("{line}\n"))),
        }
    }
    out
}

/// The difference between the stored snapshot `old` and the new trace `new`, as the blocks
/// (cycles) that changed, each with a line diff (`-` stored, `+` now); `None` when equal.
pub fn diff(old: &str, new: &str) -> Option<String> {
    if old == new {
        return None;
    }
    let (old, new) = (blocks(old), blocks(new));
    let mut keys: Vec<&str> = Vec::new();
    for (k, _) in old.iter().chain(&new) {
        if !keys.contains(&k.as_str()) {
            keys.push(k);
        }
    }
    let find = |list: &[(String, String)], k: &str| {
        list.iter()
            .find(|(key, _)| key == k)
            .map(|(_, b)| b.clone())
            .unwrap_or_default()
    };
    let cycles = keys.iter().filter(|k| k.starts_with("cycle")).count();
    let mut changed = Vec::new();
    let mut out = String::new();
    for k in &keys {
        let (a, b) = (find(&old, k), find(&new, k));
        if a == b {
            continue;
        }
        changed.push(*k);
        let what = match (a.is_empty(), b.is_empty()) {
            (true, _) => "new",
            (_, true) => "gone",
            _ => "changed",
        };
        let _ = writeln!(out, "@@ {k} ({what})");
        for change in TextDiff::from_lines(&a, &b).iter_all_changes() {
            let sign = match change.tag() {
                ChangeTag::Delete => '-',
                ChangeTag::Insert => '+',
                ChangeTag::Equal => ' ',
            };
            let _ = write!(out, "{sign}{change}");
            if change.missing_newline() {
                out.push('\n');
            }
        }
    }
    let n = changed.iter().filter(|k| k.starts_with("cycle")).count();
    let first = changed
        .iter()
        .find(|k| k.starts_with("cycle"))
        .map(|k| format!(", from {k}"))
        .unwrap_or_default();
    Some(format!(
        "{n} of {cycles} cycles changed{first} (- stored snapshot, + this run):\n{out}"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    const OLD: &str = "# h\nstart     strategy s\n   1 observe   a\n   1 act       push 4.0 cm\n   2 observe   b\n   2 act       grasp\nend       counted 1/5\n";

    #[test]
    fn only_the_changed_cycles_are_shown() {
        let new = OLD.replace("push 4.0 cm", "push 3.0 cm");
        let d = diff(OLD, &new).unwrap();
        assert!(d.starts_with("1 of 2 cycles changed, from cycle 1"), "{d}");
        assert!(
            d.contains("-   1 act       push 4.0 cm\n+   1 act       push 3.0 cm\n"),
            "{d}"
        );
        assert!(!d.contains("cycle 2"), "{d}");
        assert!(!d.contains("grasp"), "{d}");
        assert_eq!(diff(OLD, OLD), None);
    }

    #[test]
    fn cycles_that_appear_or_vanish_are_named() {
        let new = OLD.replace("   2 observe   b\n   2 act       grasp\n", "");
        let d = diff(OLD, &new).unwrap();
        assert!(d.contains("@@ cycle 2 (gone)"), "{d}");
    }
}
