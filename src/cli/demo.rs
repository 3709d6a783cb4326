//! `pile demo`: the adaptive strategy on scenes/demo.toml, with its pictures, trace and
//! HTML report.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;

/// `pile demo`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Where the pictures, the trace and the report (`report.html`) go.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
}

/// `pile run`'s arguments alone, so that the demo is parsed like any other run.
#[derive(Parser)]
#[command(no_binary_name = true)]
struct AsRun {
    #[command(flatten)]
    run: super::run::Args,
}

pub fn run(args: &Args) -> ExitCode {
    let out = args.out.display().to_string();
    let trace = args.out.join("trace.jsonl").display().to_string();
    let report = args.out.join("report.html").display().to_string();
    let seed = args.seed.to_string();
    // Every other setting is `pile run`'s default.
    let run = AsRun::parse_from([
        "strategies/adaptive.pile",
        "--scene",
        "scenes/demo.toml",
        "--seed",
        &seed,
        "--trace",
        &trace,
        "--images",
        &out,
        "--report",
        &report,
    ]);
    super::run::run(&run.run)
}
