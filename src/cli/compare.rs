//! `pile compare BEFORE AFTER [--target all|ID]`: the evidence of a motion between two
//! observations of one camera.

use std::path::PathBuf;
use std::process::ExitCode;

use pile::perception::cli::{compare, parse_target};

use super::output::print_or_fail;

/// `pile compare`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The observation before.
    before: PathBuf,
    /// The observation after.
    after: PathBuf,
    /// `all` (every valid point is one unit: scene or camera motion) or a unit id of BEFORE.
    #[arg(long, default_value = "all")]
    target: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> ExitCode {
    print_or_fail(
        parse_target(&args.target).and_then(|t| compare(&args.before, &args.after, t, args.json)),
    )
}
