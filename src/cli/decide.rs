//! `pile decide FILE --context CTX.json`: one decision of a strategy on a context snapshot.

use std::path::PathBuf;
use std::process::ExitCode;

use pile::eval::{ContextSnapshot, Limits};

use super::output::{USAGE, exit, interpreter, load, read, render};

/// `pile decide`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The strategy file.
    file: PathBuf,
    /// The strategy's name (default: the file's only strategy).
    #[arg(long)]
    strategy: Option<String>,
    /// The context: units, last target, last result, history (JSON).
    #[arg(long)]
    context: PathBuf,
    /// Override a param: `--set ratio=4.0`.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Explain the decision: each clause and each part of its condition with its value,
    /// and what `select` compared (after the decision's JSON line).
    #[arg(long)]
    explain: bool,
    /// Most expression steps per clause.
    #[arg(long, default_value_t = Limits::default().steps)]
    max_steps: u64,
}

pub fn run(args: &Args) -> ExitCode {
    exit(try_run(args))
}

fn try_run(args: &Args) -> Result<ExitCode, ExitCode> {
    let program = load(&args.file)?;
    let interp = interpreter(&program, &args.file, args.strategy.as_deref(), &args.set)?
        .with_limits(Limits {
            steps: args.max_steps,
        });
    let text = read(&args.context).map_err(|e| {
        eprintln!("{e}");
        ExitCode::from(USAGE)
    })?;
    let ctx = ContextSnapshot::from_json(&text).map_err(|e| {
        eprintln!("error: {}: {e}", args.context.display());
        ExitCode::from(USAGE)
    })?;
    let decided = if args.explain {
        interp.decide_explained(&ctx)
    } else {
        interp.decide(&ctx).map(|d| (d, Default::default()))
    };
    match decided {
        Ok((decision, explanation)) => {
            println!("{}", serde_json::to_string(&decision).expect("json"));
            if args.explain {
                for line in explanation.lines("") {
                    println!("{line}");
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            eprint!("{}", render(&e.located(&program.sources).into()));
            Err(ExitCode::FAILURE)
        }
    }
}
