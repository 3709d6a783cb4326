//! `pile perceive INPUT`: the spatial units of one observation (PCD, PCL grabber xml, or
//! TOML frame).

use std::path::PathBuf;
use std::process::ExitCode;

use super::output::print_or_fail;

/// `pile perceive`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The observation file.
    input: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write a picture with each unit coloured.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: &Args) -> ExitCode {
    print_or_fail(pile::perception::cli::perceive(
        &args.input,
        args.json,
        args.out.as_deref(),
    ))
}
