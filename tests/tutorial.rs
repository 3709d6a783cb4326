//! The course in docs/tutorial/ works as its pages say: every `$ pile ...` command in a
//! ```console block of a page, run by the real binary from that page's directory, prints
//! what the page shows; and every lesson's graders (`pile test`) fail on the starting
//! files and pass once the lesson's solution (docs/tutorial/solutions/) is laid over them.
//!
//! Expected output: stdout, then stderr, line by line, trailing spaces ignored. A line that
//! is just `...` stands for any number of lines; `...` inside a line for any text.

mod common;

use std::path::{Path, PathBuf};

const COURSE: &str = "docs/tutorial";

/// The lesson directories, `tNN-name`, in order.
fn lessons() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(COURSE)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.is_dir()
                && p.file_name().unwrap().to_string_lossy().starts_with('t')
                && p.file_name().unwrap().to_string_lossy().as_bytes()[1].is_ascii_digit()
        })
        .collect();
    dirs.sort();
    dirs
}

/// One shown command: its arguments after `pile`, and the lines the page expects.
struct Shown {
    line: usize,
    args: Vec<String>,
    expected: Vec<String>,
}

/// The `$ pile ...` commands of the ```console blocks of a page.
fn shown_commands(page: &Path) -> Vec<Shown> {
    let text = std::fs::read_to_string(page).unwrap();
    let mut out: Vec<Shown> = Vec::new();
    let mut in_console = false;
    for (i, line) in text.lines().enumerate() {
        let fence = line.trim_start().strip_prefix("```");
        match (in_console, fence) {
            (false, Some(tag)) => in_console = tag.trim() == "console",
            (false, None) => {}
            (true, Some(_)) => in_console = false,
            (true, None) => {
                if let Some(command) = line.strip_prefix("$ ") {
                    let args: Vec<String> = command.split_whitespace().map(String::from).collect();
                    assert_eq!(
                        args.first().map(String::as_str),
                        Some("pile"),
                        "{}:{}: a console command must be `$ pile ...`",
                        page.display(),
                        i + 1
                    );
                    assert!(
                        !command.contains(['"', '\'', '|', '>', '<', '&', ';', '*']),
                        "{}:{}: no shell syntax in a checked command",
                        page.display(),
                        i + 1
                    );
                    out.push(Shown {
                        line: i + 1,
                        args: args[1..].to_vec(),
                        expected: Vec::new(),
                    });
                } else {
                    let shown = out.last_mut().unwrap_or_else(|| {
                        panic!("{}:{}: output before a command", page.display(), i + 1)
                    });
                    shown.expected.push(line.trim_end().to_string());
                }
            }
        }
    }
    out
}

/// Whether one actual line matches one expected line, where `...` stands for any text.
fn line_matches(expected: &str, actual: &str) -> bool {
    let parts: Vec<&str> = expected.split("...").collect();
    if parts.len() == 1 {
        return expected == actual;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !actual.starts_with(first)
        || !actual.ends_with(last)
        || actual.len() < first.len() + last.len()
    {
        return false;
    }
    let mut rest = &actual[first.len()..actual.len() - last.len()];
    for part in &parts[1..parts.len() - 1] {
        match rest.find(part) {
            Some(at) => rest = &rest[at + part.len()..],
            None => return false,
        }
    }
    true
}

/// Whether the actual lines match the expected ones (a `...` line: any lines, even none).
fn lines_match(expected: &[String], actual: &[&str]) -> bool {
    match expected.split_first() {
        None => actual.is_empty(),
        Some((e, rest)) if e == "..." => {
            (0..=actual.len()).any(|skip| lines_match(rest, &actual[skip..]))
        }
        Some((e, rest)) => {
            !actual.is_empty() && line_matches(e, actual[0]) && lines_match(rest, &actual[1..])
        }
    }
}

/// Runs every console command of `page` from the page's directory and compares its output.
fn check_page(page: &Path) -> usize {
    let dir = page.parent().unwrap();
    let shown = shown_commands(page);
    for s in &shown {
        let args: Vec<&str> = s.args.iter().map(String::as_str).collect();
        let o = common::pile_in(dir, &args, &[]);
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        let actual: Vec<&str> = text.lines().map(str::trim_end).collect();
        assert!(
            lines_match(&s.expected, &actual),
            "{}:{}: `pile {}` (in {}) printed\n{}\nwhere the page shows\n{}",
            page.display(),
            s.line,
            s.args.join(" "),
            dir.display(),
            text,
            s.expected.join("\n")
        );
    }
    shown.len()
}

/// Copies the files of `from` into `to`, recursively (over what is there).
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_tree(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

/// `pile test --format json` in `dir`: the exit code and the report.
fn grade(dir: &Path) -> (Option<i32>, serde_json::Value) {
    let o = common::pile_in(dir, &["test", "--format", "json"], &[]);
    let report = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "pile test in {}: not JSON ({e}):\n{}\n{}",
            dir.display(),
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    });
    (o.status.code(), report)
}

#[test]
fn every_console_command_of_the_course_prints_what_its_page_shows() {
    let mut pages = vec![PathBuf::from(COURSE).join("README.md")];
    pages.extend(lessons().iter().map(|l| l.join("README.md")));
    let mut commands = 0;
    for page in &pages {
        let n = check_page(page);
        assert!(
            n > 0 || page.ends_with("tutorial/README.md"),
            "{}: no commands",
            page.display()
        );
        commands += n;
    }
    assert!(commands >= 12, "only {commands} commands checked");
}

#[test]
fn graders_fail_on_the_starting_files_and_pass_on_the_solutions() {
    let lessons = lessons();
    assert!(lessons.len() >= 6, "{} lessons", lessons.len());
    for lesson in &lessons {
        let name = lesson.file_name().unwrap().to_string_lossy().into_owned();
        let solution = Path::new(COURSE).join("solutions").join(&name);
        assert!(
            solution.is_dir(),
            "{name}: no solution in {}",
            solution.display()
        );

        let start = common::scratch(&format!("tutorial-start-{name}"));
        copy_tree(lesson, &start);
        let (code, report) = grade(&start);
        assert_ne!(
            code,
            Some(0),
            "{name}: the graders pass on the starting files: {report}"
        );
        let failed =
            report["failed"].as_u64().unwrap() + report["errors"].as_array().unwrap().len() as u64;
        assert!(
            failed > 0,
            "{name}: nothing failed on the starting files: {report}"
        );

        let solved = common::scratch(&format!("tutorial-solved-{name}"));
        copy_tree(lesson, &solved);
        copy_tree(&solution, &solved);
        let (code, report) = grade(&solved);
        assert_eq!(
            code,
            Some(0),
            "{name}: the graders fail on the solution: {report}"
        );
        assert_eq!(report["failed"], 0, "{name}: {report}");
        assert_eq!(report["errors"], serde_json::json!([]), "{name}: {report}");
        assert!(report["passed"].as_u64().unwrap() >= 1, "{name}: {report}");

        let _ = std::fs::remove_dir_all(&start);
        let _ = std::fs::remove_dir_all(&solved);
    }
}

/// The ```pile and ```pile-error blocks of a page, by tag.
fn pile_blocks(page: &Path) -> Vec<(String, String)> {
    let mut out = common::fenced_blocks(page);
    out.retain(|(tag, _)| tag == "pile" || tag == "pile-error");
    out
}

#[test]
fn the_strategies_shown_on_the_pages_check_as_their_tags_say() {
    for lesson in lessons() {
        let page = lesson.join("README.md");
        for (i, (tag, body)) in pile_blocks(&page).iter().enumerate() {
            let name = format!("{} block {i}", page.display());
            if tag == "pile" {
                common::program(&name, body);
            } else {
                assert!(
                    pile::check::check_source(&name, body).is_err(),
                    "{name} should fail:\n{body}"
                );
            }
        }
    }
}

#[test]
fn the_output_patterns_match_as_documented() {
    let lines = |s: &str| s.lines().map(String::from).collect::<Vec<_>>();
    assert!(lines_match(&lines("a\n...\nd"), &["a", "b", "c", "d"]));
    assert!(lines_match(&lines("a\n...\nd"), &["a", "d"]));
    assert!(!lines_match(&lines("a\n...\nd"), &["a", "b"]));
    assert!(line_matches("finished in ...s", "finished in 0.41s"));
    assert!(!line_matches("finished in ...s", "finished in 0.41"));
    assert!(line_matches("x ... ok", "x ... ok"));
    assert!(!line_matches("x ... ok", "x ... FAILED"));
    assert!(!lines_match(&lines("a"), &["a", "b"]));
}
