//! `pile render --scene F`: a scene's pile built in the simulator, as rgb.png, depth.png and
//! instances.png.

use std::path::PathBuf;
use std::process::ExitCode;

use super::output::print_or_fail;

/// `pile render`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (TOML).
    #[arg(long)]
    scene: PathBuf,
    /// Seed (default: the scene's own).
    #[arg(long)]
    seed: Option<u64>,
    /// Output directory.
    #[arg(long, default_value = "out/render")]
    out: PathBuf,
}

pub fn run(args: &Args) -> ExitCode {
    print_or_fail(
        pile::robot::sim::render_command(&super::shipped::scene(&args.scene), args.seed, &args.out)
            .map(|report| report.to_string()),
    )
}
