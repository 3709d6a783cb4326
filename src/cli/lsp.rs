//! `pile lsp`: the language server, speaking LSP on stdin and stdout (see `pile::lsp`).

use std::process::ExitCode;

/// `pile lsp`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// Accepted for editors that pass it; stdio is the only transport.
    #[arg(long)]
    stdio: bool,
}

pub fn run(args: &Args) -> ExitCode {
    let _ = args.stdio;
    match pile::lsp::serve_stdio() {
        Ok(code) => ExitCode::from(code as u8),
        Err(e) => {
            eprintln!("pile lsp: {e}");
            ExitCode::FAILURE
        }
    }
}
