//! Data-driven tests: every file under `tests/cases/` with its snapshot.
//!
//! - `parse/*.pile`, `check/*.pile`: the diagnostics of checking the file (or its ok lines);
//! - `set/cases.txt`: one `--set` list per line, against `set/strategy.pile`;
//! - `run/*.pile` + `run/*.json`: one decision on a context snapshot, or the run-time error.
//!
//! Regenerate with `INSTA_UPDATE=always cargo test --test cases` and review the diff.

mod common;

use std::path::Path;

use pile::eval::{ContextSnapshot, Interpreter, Limits};

fn relative(path: &Path) -> String {
    let name = path.file_name().unwrap().to_string_lossy();
    let dir = path
        .parent()
        .unwrap()
        .file_name()
        .unwrap()
        .to_string_lossy();
    format!("{dir}/{name}")
}

fn check_output(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    match pile::check::check_source(&relative(path), &text) {
        Ok(program) => program
            .strategies
            .iter()
            .map(|s| format!("ok: {}\n", s.name))
            .collect(),
        Err(d) => common::render_diagnostics(&d),
    }
}

#[test]
fn parse_errors() {
    insta::glob!("cases/parse/*.pile", |path| {
        let out = check_output(path);
        assert!(
            out.contains("pile::syntax::"),
            "{path:?} should be a syntax error:\n{out}"
        );
        insta::assert_snapshot!(out);
    });
}

#[test]
fn check_errors() {
    insta::glob!("cases/check/*.pile", |path| {
        let out = check_output(path);
        let should_pass = path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with("ok_");
        assert_eq!(out.starts_with("ok: "), should_pass, "{path:?}:\n{out}");
        if !should_pass {
            assert!(out.contains("pile::check::"), "{path:?}:\n{out}");
        }
        insta::assert_snapshot!(out);
    });
}

#[test]
fn param_overrides() {
    let text = std::fs::read_to_string("tests/cases/set/strategy.pile").unwrap();
    let program = common::program("set/strategy.pile", &text);
    let strategy = program.strategy("adaptive").unwrap();
    let cases = std::fs::read_to_string("tests/cases/set/cases.txt").unwrap();
    let mut out = String::new();
    for line in cases
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let args: Vec<String> = line.split_whitespace().map(String::from).collect();
        out.push_str(&format!("--set {}\n", args.join(" --set ")));
        match pile::check::parse_overrides(strategy, &args) {
            Ok(values) => out.push_str(&format!("{values:?}\n\n")),
            Err(d) => out.push_str(&common::render_diagnostics(&d)),
        }
    }
    insta::assert_snapshot!(out);
}

#[test]
fn run_cases() {
    insta::glob!("cases/run/*.pile", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        let program = common::program(&relative(path), &text);
        let context = std::fs::read_to_string(path.with_extension("json")).unwrap();
        let ctx: ContextSnapshot = serde_json::from_str(&context).unwrap();
        let steps = text
            .lines()
            .find_map(|l| l.strip_prefix("# max-steps: "))
            .map_or(Limits::default().steps, |s| s.parse().unwrap());
        let strategy = &program.strategies[0].name;
        let interp = Interpreter::new(&program, strategy)
            .unwrap()
            .with_limits(Limits { steps });
        let out = match interp.decide(&ctx) {
            Ok(decision) => serde_json::to_string_pretty(&decision).unwrap(),
            Err(e) => common::render_diagnostics(&e.located(&program.sources).into()),
        };
        insta::assert_snapshot!(out);
    });
}
