//! `pile builtins [--json]`: every query, function, action, symbol and perception module.

use std::process::ExitCode;

/// `pile builtins`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> ExitCode {
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&pile::builtins::listing_json()).expect("json")
        );
    } else {
        print!("{}", pile::builtins::listing_text());
    }
    ExitCode::SUCCESS
}
