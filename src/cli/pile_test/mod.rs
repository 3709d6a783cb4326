//! `pile test [PATH...]`: graded tests of strategies, from `*.test.toml` files: decisions on
//! hand-written contexts, trace snapshots of simulated episodes (stored beside the test,
//! written with `--accept`, a change shown as the cycles that changed) and summary bounds.
//! One line per test and a summary, like `cargo test`; `--format json` for graders.
//! Exit code 0 when every test passed, 1 when one failed, 2 when no test could be found or
//! a test file is malformed.

mod expect;
mod snapshot;
mod spec;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use pile::check::{self, ModuleResolver, Program};
use pile::eval::{ContextSnapshot, Interpreter};
use pile::experiment::Scoring;
use pile::framework::{EpisodeOptions, MemorySink, Observers, run_episode};
use pile::robot::sim::{Scene, SimRobot};
use serde::Serialize;

use super::output::{USAGE, libs, render};
use super::shipped;
use spec::{Context, DecideTest, RunTest, TestFile, beside, snapshot_path};

/// Output format.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A line per test, then the failures and a summary line.
    Text,
    /// One JSON object with every test's result.
    Json,
}

/// `pile test`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// Test files (`*.test.toml`), or directories searched for them (default: `.`).
    paths: Vec<PathBuf>,
    /// Write trace snapshots that are missing or changed (and pass those tests).
    #[arg(long)]
    accept: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// How a test ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
enum Status {
    Passed,
    Failed,
    /// A snapshot was written with `--accept`.
    Accepted,
}

/// One test's result.
#[derive(Debug, Serialize)]
struct Outcome {
    file: String,
    test: String,
    kind: &'static str,
    status: Status,
    /// Why it failed (or what `--accept` wrote).
    messages: Vec<String>,
}

/// The whole report (`--format json`).
#[derive(Serialize)]
struct Report {
    passed: usize,
    failed: usize,
    accepted: usize,
    /// Test files that could not be read or parsed.
    errors: Vec<String>,
    tests: Vec<Outcome>,
}

pub fn run(args: &Args) -> ExitCode {
    let started = Instant::now();
    let paths = if args.paths.is_empty() {
        vec![PathBuf::from(".")]
    } else {
        args.paths.clone()
    };
    let mut files = Vec::new();
    let mut errors = Vec::new();
    for p in &paths {
        if p.is_dir() {
            find(p, &mut files);
        } else if p.is_file() {
            files.push(p.clone());
        } else {
            errors.push(format!("{}: no such file or directory", p.display()));
        }
    }
    let text = args.format == Format::Text;
    if files.is_empty() && errors.is_empty() {
        errors.push(format!(
            "no test files (*.test.toml) under {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let mut tests = Vec::new();
    if text {
        println!(
            "running the tests of {} file{}",
            files.len(),
            plural(files.len())
        );
    }
    for file in &files {
        match TestFile::load(file) {
            Ok(spec) => run_file(file, &spec, args.accept, &mut |o: Outcome| {
                if text {
                    let status = match o.status {
                        Status::Passed => "ok",
                        Status::Failed => "FAILED",
                        Status::Accepted => "accepted",
                    };
                    println!("test {} :: {} ... {status}", o.file, o.test);
                }
                tests.push(o);
            }),
            Err(e) => {
                if text {
                    println!("error {e}");
                }
                errors.push(e);
            }
        }
    }
    let count = |s: Status| tests.iter().filter(|t| t.status == s).count();
    let report = Report {
        passed: count(Status::Passed),
        failed: count(Status::Failed),
        accepted: count(Status::Accepted),
        errors,
        tests,
    };
    if text {
        print_text(&report, started.elapsed().as_secs_f64());
    } else {
        // A closed pipe (`pile test --format json | head`) is not worth a panic.
        let json = serde_json::to_string_pretty(&report).expect("json") + "\n";
        let _ = std::io::Write::write_all(&mut std::io::stdout(), json.as_bytes());
    }
    if !report.errors.is_empty() {
        ExitCode::from(USAGE)
    } else if report.failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

fn print_text(report: &Report, seconds: f64) {
    let failed: Vec<&Outcome> = report
        .tests
        .iter()
        .filter(|t| t.status == Status::Failed)
        .collect();
    if !failed.is_empty() {
        println!("\nfailures:");
        for t in &failed {
            println!("\n---- {} :: {} ----", t.file, t.test);
            for m in &t.messages {
                println!("{}", m.trim_end());
            }
        }
        println!("\nfailures:");
        for t in &failed {
            println!("    {} :: {}", t.file, t.test);
        }
    }
    for t in report.tests.iter().filter(|t| t.status == Status::Accepted) {
        for m in &t.messages {
            println!("accepted {} :: {}: {m}", t.file, t.test);
        }
    }
    for e in &report.errors {
        eprintln!("error: {e}");
    }
    let result = if failed.is_empty() && report.errors.is_empty() {
        "ok"
    } else {
        "FAILED"
    };
    println!(
        "\ntest result: {result}. {} passed; {} failed; {} accepted; {} file error{}; finished in {seconds:.2}s",
        report.passed,
        report.failed,
        report.accepted,
        report.errors.len(),
        plural(report.errors.len())
    );
}

/// Every `*.test.toml` under `dir` (not in hidden directories or `target`), sorted.
fn find(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for path in entries {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if path.is_dir() {
            if !name.starts_with('.') && name != "target" {
                find(&path, out);
            }
        } else if name.ends_with(".test.toml") {
            out.push(path);
        }
    }
}

/// The checked strategy of a test file, or the message why not.
fn program(file: &Path, spec: &TestFile) -> Result<Program, String> {
    let bare = !spec.strategy.contains(['/', '\\', '.']);
    let arg = if bare {
        PathBuf::from(&spec.strategy)
    } else {
        beside(file, &spec.strategy)
    };
    let found = shipped::strategy(&arg)?;
    let mut dirs: Vec<PathBuf> = spec.lib.iter().map(|l| beside(file, l)).collect();
    dirs.extend(libs().iter().cloned());
    let resolver = ModuleResolver::for_file(&found.path, &dirs);
    // Diagnostics name the strategy as the test file does, so snapshots do not depend on
    // the directory `pile test` runs in.
    check::check_file(&spec.strategy, &found.text, &resolver).map_err(|d| render(&d))
}

/// The interpreter of the test file's strategy with the file's and the test's overrides.
fn interpreter<'p>(
    program: &'p Program,
    spec: &TestFile,
    set: &[String],
) -> Result<Interpreter<'p>, String> {
    let name = match (&spec.name, program.strategies.as_slice()) {
        (Some(n), _) => n.clone(),
        (None, [only]) => only.name.clone(),
        (None, all) => {
            let names: Vec<&str> = all.iter().map(|s| s.name.as_str()).collect();
            return Err(format!(
                "{} has {} strategies ({}); choose one with `name = \"...\"`",
                spec.strategy,
                all.len(),
                names.join(", ")
            ));
        }
    };
    let interp = Interpreter::new(program, &name).ok_or_else(|| {
        let help = check::did_you_mean(&name, program.strategies.iter().map(|s| s.name.as_str()));
        format!(
            "{} has no strategy `{name}` {}",
            spec.strategy,
            help.unwrap_or_default()
        )
    })?;
    let all: Vec<String> = spec.set.iter().chain(set).cloned().collect();
    let params = check::parse_overrides(interp.strategy(), &all).map_err(|d| render(&d))?;
    Ok(interp.with_params(params))
}

/// Runs every test of one file, giving each outcome to `report` as it ends.
fn run_file(file: &Path, spec: &TestFile, accept: bool, report: &mut dyn FnMut(Outcome)) {
    let shown = file.strip_prefix(".").unwrap_or(file).display().to_string();
    let program = program(file, spec);
    let outcome = |test: &str, kind, result: Result<Status, Vec<String>>, note: Vec<String>| {
        let (status, messages) = match result {
            Ok(s) => (s, note),
            Err(m) => (Status::Failed, m),
        };
        Outcome {
            file: shown.clone(),
            test: test.to_string(),
            kind,
            status,
            messages,
        }
    };
    for t in &spec.decide {
        let result = match &program {
            Ok(p) => decide(file, p, spec, t),
            Err(e) => Err(vec![e.clone()]),
        };
        report(outcome(&t.name, "decide", result, Vec::new()));
    }
    for t in &spec.run {
        let mut note = Vec::new();
        let result = match &program {
            Ok(p) => episode(file, p, spec, t, accept, &mut note),
            Err(e) => Err(vec![e.clone()]),
        };
        report(outcome(&t.name, "run", result, note));
    }
}

fn decide(
    file: &Path,
    program: &Program,
    spec: &TestFile,
    t: &DecideTest,
) -> Result<Status, Vec<String>> {
    let interp = interpreter(program, spec, &t.set).map_err(|e| vec![e])?;
    let (json, origin) = match &t.context {
        Context::File(rel) => {
            let path = shipped::file(&beside(file, rel));
            let text = std::fs::read_to_string(&path)
                .map_err(|e| vec![format!("cannot read context {}: {e}", path.display())])?;
            (text, path.display().to_string())
        }
        Context::Inline(table) => (
            serde_json::to_string(table).expect("json"),
            "the inline context".into(),
        ),
    };
    let ctx = ContextSnapshot::from_json(&json).map_err(|e| vec![format!("{origin}: {e}")])?;
    let decision = interp
        .decide(&ctx)
        .map_err(|e| vec![render(&e.located(&program.sources).into())])?;
    let value = serde_json::to_value(&decision).expect("json");
    let failures = expect::check("decision", &value, &t.expect);
    if failures.is_empty() {
        Ok(Status::Passed)
    } else {
        let mut messages = failures;
        messages.push(format!("the decision: {value}"));
        Err(messages)
    }
}

fn episode(
    file: &Path,
    program: &Program,
    spec: &TestFile,
    t: &RunTest,
    accept: bool,
    note: &mut Vec<String>,
) -> Result<Status, Vec<String>> {
    let interp = interpreter(program, spec, &t.set).map_err(|e| vec![e])?;
    let bare = !t.scene.contains(['/', '\\', '.']);
    let arg = if bare {
        PathBuf::from(&t.scene)
    } else {
        beside(file, &t.scene)
    };
    let mut scene = Scene::load(shipped::scene(&arg)).map_err(|e| vec![e.to_string()])?;
    if let Some(seed) = t.seed {
        scene.seed = seed;
    }
    match t.downscale {
        Some(d) if ![1, 2, 4].contains(&d) => {
            return Err(vec!["downscale must be 1, 2 or 4".into()]);
        }
        Some(d) => scene.camera.downscale = d,
        None => {}
    }
    let (seed, name) = (scene.seed, scene.name.clone());
    let mut robot = SimRobot::new(scene).map_err(|e| vec![e.to_string()])?;
    let mut options = EpisodeOptions::for_strategy(&interp, seed);
    options.max_cycles = t.max_cycles;
    // Scored as `pile run` scores it: Table I classes, lost items, the pile's item count.
    let (mut sink, mut scoring) = (MemorySink::default(), Scoring::default());
    let mut observers = Observers::new(vec![&mut scoring, &mut sink]);
    let result = run_episode(&interp, &mut robot, &options, &name, &mut observers)
        .map_err(|e| vec![format!("the episode: {e}")])?;
    drop(observers);
    let summary = serde_json::to_value(&result.summary).expect("json");
    let mut failures = expect::check("summary", &summary, &t.expect);
    let mut status = Status::Passed;
    if t.snapshot {
        let title = format!(
            "{} on {}, seed {seed}, at most {} cycles",
            spec.strategy, t.scene, t.max_cycles
        );
        let new = snapshot::text(&title, &sink.events);
        let path = snapshot_path(file, &t.name);
        let old = std::fs::read_to_string(&path).ok();
        let change = match &old {
            Some(old) => snapshot::diff(old, &new),
            None => Some(format!("no snapshot {} yet", path.display())),
        };
        if let Some(change) = change {
            if accept {
                pile::output::write_atomic(&path, new.as_bytes(), &[])
                    .map_err(|e| vec![format!("{}: {e}", path.display())])?;
                note.push(format!("wrote {}", path.display()));
                status = Status::Accepted;
            } else {
                failures.push(format!(
                    "trace snapshot {}: {change}\n(run `pile test --accept` to keep this run's trace)",
                    path.display()
                ));
            }
        }
    }
    if failures.is_empty() {
        Ok(status)
    } else {
        Err(failures)
    }
}
