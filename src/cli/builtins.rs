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
    let text = if args.json {
        let listing = pile::builtins::listing_json();
        format!(
            "{}\n",
            serde_json::to_string_pretty(&listing).expect("json")
        )
    } else {
        pile::builtins::listing_text()
    };
    // A closed pipe (`pile builtins | head`) is not an error worth a panic.
    let _ = std::io::Write::write_all(&mut std::io::stdout(), text.as_bytes());
    ExitCode::SUCCESS
}
