//! `pile compare BEFORE AFTER [--target all|ID]`: the evidence of a motion between two
//! observations of one camera, or between two frames of one recording
//! (`pile compare rec.mcap --before N --after M`).

use std::path::PathBuf;
use std::process::ExitCode;

use pile::perception::cli::{compare, parse_target};

use super::output::{fail, print_or_fail, usage};
use super::record::{self, TopicArgs};
use super::shipped;

/// `pile compare`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The observation before, or a recording.
    before: PathBuf,
    /// The observation after (none for a recording).
    after: Option<PathBuf>,
    /// The frame before, of a recording.
    #[arg(long = "before", id = "before_frame", value_name = "N")]
    before_frame: Option<usize>,
    /// The frame after, of a recording.
    #[arg(long = "after", id = "after_frame", value_name = "M")]
    after_frame: Option<usize>,
    #[command(flatten)]
    topics: TopicArgs,
    /// `all` (every valid point is one unit: scene or camera motion) or a unit id of BEFORE.
    #[arg(long, default_value = "all")]
    target: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> ExitCode {
    let target = match parse_target(&args.target) {
        Ok(t) => t,
        Err(e) => return fail(&e),
    };
    match (&args.after, args.before_frame, args.after_frame) {
        (None, Some(b), Some(a)) => match args.topics.options() {
            Ok(o) => record::print_or_fail(pile::recording::cli::compare(
                &shipped::file(&args.before),
                (b, a),
                target,
                &o,
                args.json,
            )),
            Err(e) => fail(&e),
        },
        (Some(after), None, None) => print_or_fail(compare(
            &shipped::file(&args.before),
            &shipped::file(after),
            target,
            args.json,
        )),
        _ => usage(&"give two observation files, or one recording with --before N --after M"),
    }
}
