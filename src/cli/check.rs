//! `pile check FILE... [--format json]`: one "ok" line per strategy, or every diagnostic.

use std::path::PathBuf;
use std::process::ExitCode;

use pile::check;

use super::output::{render, resolver};
use super::shipped;

/// Output format.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Readable text and drawn diagnostics.
    Text,
    /// One JSON array with a record per file.
    Json,
}

/// `pile check`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// Strategy files (`.pile`).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

pub fn run(args: &Args) -> ExitCode {
    let mut failed = false;
    let mut json = Vec::new();
    for path in &args.files {
        let name = path.display().to_string();
        let found = match shipped::strategy(path) {
            Ok(found) => found,
            Err(e) => {
                let e = format!("error: {e}");
                failed = true;
                match args.format {
                    Format::Text => eprintln!("{e}"),
                    Format::Json => {
                        json.push(serde_json::json!({"file": name, "ok": false, "error": e}))
                    }
                }
                continue;
            }
        };
        let resolver = resolver(&found.path);
        match (
            check::check_file(&found.name, &found.text, &resolver),
            args.format,
        ) {
            (Ok(program), Format::Text) => {
                for s in &program.strategies {
                    println!("ok: {} ({})", s.name, program.sources.location(s.span));
                }
                if program.strategies.is_empty() {
                    println!("ok: {name} (no strategies)");
                }
            }
            (Ok(program), Format::Json) => {
                let names: Vec<&str> = program.strategies.iter().map(|s| s.name.as_str()).collect();
                json.push(serde_json::json!({"file": name, "ok": true, "strategies": names, "diagnostics": []}));
            }
            (Err(d), Format::Text) => {
                failed = true;
                eprint!("{}", render(&d));
                eprintln!(
                    "{name}: {} error{}",
                    d.items.len(),
                    if d.items.len() == 1 { "" } else { "s" }
                );
            }
            (Err(d), Format::Json) => {
                failed = true;
                json.push(serde_json::json!({"file": name, "ok": false, "strategies": [], "diagnostics": d.to_json()}));
            }
        }
    }
    if args.format == Format::Json {
        println!("{}", serde_json::to_string_pretty(&json).expect("json"));
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
