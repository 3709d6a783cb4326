//! The `pile` command line: one file per command, each with its clap `Args` and a
//! `run(&Args) -> ExitCode`; what they share (diagnostics, exit codes, progress bars, files)
//! is in [`output`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod bench;
mod builtins;
mod check;
mod compare;
mod decide;
mod demo;
mod doc;
mod eval;
mod eval_merge;
mod eval_report;
mod lsp;
mod output;
mod perceive;
mod pictures;
mod pile_test;
mod record;
mod render;
mod replay;
mod run;
mod serve_sim;
mod shipped;
mod train;
mod watch;

/// Interactive singulation of objects from a pile: strategies, checks and runs.
#[derive(Parser)]
#[command(name = "pile", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// A library directory that `use` searches for modules (`course.roomy` is
    /// DIR/course/roomy.pile), after the strategy file's own directory and before `PILE_LIB`.
    /// May be repeated.
    #[arg(long = "lib", value_name = "DIR", global = true)]
    lib: Vec<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Check strategy files: one "ok" line per strategy, or every diagnostic.
    Check(check::Args),
    /// List every query, function, action, symbol and perception module.
    Builtins(builtins::Args),
    /// A module's definitions with their signatures and doc comments (`pile doc std.targets`,
    /// `pile doc course.roomy --lib DIR`); without a module, every module `use` finds.
    Doc(doc::Args),
    /// Build a scene's pile in the simulator and write rgb.png, depth.png and instances.png.
    Render(render::Args),
    /// Run a strategy on a simulated pile or a ROS 2 robot: the interaction loop, with its
    /// trace and summary.
    Run(run::Args),
    /// Serve a simulated pile as a ROS 2 robot, for `pile run --robot ros2` in another process.
    ServeSim(serve_sim::Args),
    /// The adaptive strategy on scenes/demo.toml, with pictures in out/demo.
    Demo(demo::Args),
    /// The spatial units of one observation (PCD, PCL grabber xml, or TOML frame).
    Perceive(perceive::Args),
    /// The evidence of a motion between two observations of one camera.
    Compare(compare::Args),
    /// Fit the likelihood model from push sequences on simulated training piles (Fig. 7).
    Train(train::Args),
    /// Every strategy on every scene and seed: Table II, results files and figures.
    Eval(eval::Args),
    /// Run graded tests (`*.test.toml`): decisions on contexts, trace snapshots, summary
    /// bounds; `--accept` writes the snapshots.
    Test(pile_test::Args),
    /// The language server for editors: LSP on stdin and stdout (diagnostics, hover,
    /// completion, go to definition).
    Lsp(lsp::Args),
    /// Evaluate one decision of a strategy on a context snapshot (JSON).
    Decide(decide::Args),
    /// Decide every cycle of a trace again (its strategy, or another): the decisions that
    /// differ, and why.
    Replay(replay::Args),
    /// The standard benchmark: per-stage wall-time medians on the shipped scenes and the
    /// real clouds.
    Bench(bench::Args),
}

/// Parses the command line and runs the command.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    output::set_libs(cli.lib);
    match cli.command {
        Command::Check(a) => check::run(&a),
        Command::Builtins(a) => builtins::run(&a),
        Command::Doc(a) => doc::run(&a),
        Command::Render(a) => render::run(&a),
        Command::Run(a) => run::run(&a),
        Command::ServeSim(a) => serve_sim::run(&a),
        Command::Demo(a) => demo::run(&a),
        Command::Perceive(a) => perceive::run(&a),
        Command::Compare(a) => compare::run(&a),
        Command::Train(a) => train::run(&a),
        Command::Eval(a) => eval::run(&a),
        Command::Decide(a) => decide::run(&a),
        Command::Test(a) => pile_test::run(&a),
        Command::Replay(a) => replay::run(&a),
        Command::Lsp(a) => lsp::run(&a),
        Command::Bench(a) => bench::run(&a),
    }
}
