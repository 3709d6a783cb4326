//! `pile perceive INPUT`: the spatial units of one observation (PCD, PCL grabber xml, TOML
//! frame, or a frame of a rosbag2 MCAP recording).

use std::path::PathBuf;
use std::process::ExitCode;

use super::output::{fail, print_or_fail};
use super::record::{self, TopicArgs};

/// `pile perceive`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The observation file, or a recording (`.mcap`, or a rosbag2 directory).
    input: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write a picture with each unit coloured.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The frame of a recording, from 0.
    #[arg(long, default_value_t = 0)]
    frame: usize,
    #[command(flatten)]
    topics: TopicArgs,
}

pub fn run(args: &Args) -> ExitCode {
    let input = super::shipped::file(&args.input);
    if !pile::recording::cli::is_recording(&input) {
        return print_or_fail(pile::perception::cli::perceive(
            &input,
            args.json,
            args.out.as_deref(),
        ));
    }
    match args.topics.options() {
        Ok(o) => record::print_or_fail(pile::recording::cli::perceive(
            &input,
            args.frame,
            &o,
            args.json,
            args.out.as_deref(),
        )),
        Err(e) => fail(&e),
    }
}
