//! `pile replay TRACE [OTHER.pile] [--set ...]`: every decision of a trace made again on its
//! recorded context; only those that differ are printed (cycle, old, new, why). With no other
//! strategy the trace's own (the `start` file and any `reload`s, with their params) decides,
//! and every decision must come out as recorded.

use std::path::PathBuf;
use std::process::ExitCode;

use pile::check::Program;
use pile::eval::{ClauseRecord, Decision, Explanation, Interpreter, Shown};
use pile::framework::replay::{Recorded, Redecided, replay};

use super::output::{USAGE, exit, fail, interpreter, load, read, render};

/// `pile replay`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The trace (JSON lines, as `pile run --trace` writes it).
    trace: PathBuf,
    /// Another strategy file to decide instead (what-if).
    other: Option<PathBuf>,
    /// The other file's strategy (default: its only one).
    #[arg(long)]
    strategy: Option<String>,
    /// Override a param: `--set ratio=4.0` (of the other strategy, or the recorded ones).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
}

pub fn run(args: &Args) -> ExitCode {
    exit(try_run(args))
}

fn try_run(args: &Args) -> Result<ExitCode, ExitCode> {
    let text = read(&args.trace).map_err(|e| {
        eprintln!("{e}");
        ExitCode::from(USAGE)
    })?;
    let recorded = Recorded::read(&text).map_err(|e| {
        eprintln!("error: {}: {e}", args.trace.display());
        ExitCode::from(USAGE)
    })?;
    let programs: Vec<Program> = match &args.other {
        Some(path) => vec![load(path)?],
        None => recorded
            .strategies
            .iter()
            .map(|s| {
                s.program(super::output::libs()).map_err(|d| {
                    eprint!("{}", render(&d));
                    fail(&format!(
                        "{}: the recorded strategy {} does not check",
                        args.trace.display(),
                        s.source.file
                    ))
                })
            })
            .collect::<Result<_, _>>()?,
    };
    let interps = match &args.other {
        Some(path) => vec![interpreter(
            &programs[0],
            path,
            args.strategy.as_deref(),
            &args.set,
        )?],
        None => recorded_interpreters(&recorded, &programs, &args.set, args)?,
    };
    let redecided = replay(&recorded, &interps);
    let differ: Vec<&Redecided> = redecided.iter().filter(|r| r.differs()).collect();
    let out: String = differ.iter().map(|r| difference(r)).collect();
    // A closed pipe (`| head`) is not an error of the replay.
    let _ = std::io::Write::write_all(&mut std::io::stdout().lock(), out.as_bytes());
    eprintln!("{} of {} decisions differ", differ.len(), redecided.len());
    Ok(ExitCode::SUCCESS)
}

/// The recorded strategies with their recorded params, then `--set`.
fn recorded_interpreters<'p>(
    recorded: &Recorded,
    programs: &'p [Program],
    set: &[String],
    args: &Args,
) -> Result<Vec<Interpreter<'p>>, ExitCode> {
    recorded
        .strategies
        .iter()
        .zip(programs)
        .map(|(s, program)| {
            let path = PathBuf::from(&s.source.file);
            let interp = interpreter(program, &path, Some(&s.strategy), set)?;
            let mut params = s
                .param_values(interp.strategy())
                .map_err(|e| fail(&format!("{}: {e}", args.trace.display())))?;
            // `--set` wins over what was recorded.
            let overridden = pile::check::parse_overrides(interp.strategy(), set).map_err(|d| {
                eprint!("{}", render(&d));
                ExitCode::from(USAGE)
            })?;
            for text in set {
                let name = text.split('=').next().unwrap_or("").trim();
                if let Some(i) = interp.strategy().params.iter().position(|p| p.name == name) {
                    params[i] = overridden[i];
                }
            }
            Ok(interp.with_params(params))
        })
        .collect()
}

/// One decision in words.
fn decision(d: &Decision) -> String {
    match d {
        Decision::Done => "done".into(),
        Decision::Act {
            kept,
            confident,
            action,
            ..
        } => format!(
            "{} ({}, {})",
            Shown::Action(*action),
            if *kept { "kept" } else { "selected" },
            if *confident {
                "confident"
            } else {
                "not confident"
            }
        ),
    }
}

/// A differing decision: cycle, old, new, and the new explanation with what changed marked.
fn difference(r: &Redecided) -> String {
    let old = &r.recorded;
    let mut s = format!("cycle {}: {}\n", old.cycle, decision(&old.decision));
    match &r.new {
        Err(e) => s.push_str(&format!("      -> error: {e}\n")),
        Ok((new, why)) => {
            s.push_str(&format!("      -> {}\n", decision(new)));
            s.push_str("   why:\n");
            for line in changed(why, &old.explanation) {
                s.push_str(&line);
                s.push('\n');
            }
        }
    }
    s
}

/// The new explanation's lines, each clause whose value changed marked with the old one.
fn changed(new: &Explanation, old: &Explanation) -> Vec<String> {
    let before = |c: &ClauseRecord| old.clauses.iter().find(|o| o.clause == c.clause);
    let mut out = Vec::new();
    for c in &new.clauses {
        let one = Explanation {
            clauses: vec![c.clone()],
        };
        let mut lines = one.lines("      ");
        match before(c) {
            Some(o) if o.value != c.value => lines[0].push_str(&format!(" (was {})", o.value)),
            None => lines[0].push_str(" (not evaluated before)"),
            _ => {}
        }
        out.extend(lines);
    }
    out
}
