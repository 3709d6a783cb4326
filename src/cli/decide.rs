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
    let text = read(&super::shipped::file(&args.context)).map_err(|e| {
        eprintln!("{e}");
        ExitCode::from(USAGE)
    })?;
    let ctx = ContextSnapshot::from_json(&text).map_err(|e| {
        eprintln!("error: {}: {e}", args.context.display());
        ExitCode::from(USAGE)
    })?;
    match interp.decide(&ctx) {
        Ok(decision) => {
            println!("{}", serde_json::to_string(&decision).expect("json"));
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            eprint!("{}", render(&e.located(&program.sources).into()));
            Err(ExitCode::FAILURE)
        }
    }
}
