//! `pile eval --strategies F.. --scenes F.. --out DIR`: every strategy on every scene and
//! seed (paper Sec. VI): Table II, results files, figures and traces.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use pile::check::Program;
use pile::eval::Interpreter;
use pile::experiment::shard::{Evaluation, MANIFEST, Manifest, Shard};
use pile::experiment::{self, EvalOptions, ExperimentError, report};
use pile::framework::DEFAULT_MAX_CYCLES;
use pile::perception::LikelihoodModel;

use super::eval_report::{JSON, TABLE2, failures, report_files, write_report};
use super::output::{bar, cores, fail, load, write};

/// `pile eval`'s arguments.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    /// Strategy files; every strategy in them is one set of columns.
    #[arg(long, num_args = 1.., required = true)]
    strategies: Vec<PathBuf>,
    /// Scene files.
    #[arg(long, num_args = 1.., required = true)]
    scenes: Vec<PathBuf>,
    /// Seeds, inclusive: `1..5`, or one seed.
    #[arg(long, default_value = "1..5")]
    seeds: String,
    /// Episodes run at once (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Most interaction cycles per episode.
    #[arg(long, default_value_t = DEFAULT_MAX_CYCLES)]
    max_cycles: u32,
    /// Camera downscale (1 = 640 x 480).
    #[arg(long)]
    downscale: Option<u32>,
    /// The likelihood model (TOML, as `pile train` writes it; default: the shipped one).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Run only the K-th of N disjoint slices of the episode list (round-robin: episodes
    /// K, K+N, K+2N, ... from 1); `--out` then gets that slice's results.json, traces and
    /// arrangements and a shard.json, for `pile eval merge`.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    shard: Option<Shard>,
    /// Also write every episode's HTML report (as `pile run --report`) into `OUT/reports/`,
    /// with `OUT/reports/index.html` linking them.
    #[arg(long)]
    reports: bool,
    /// Output directory: table2.md, results.csv, results.json, figures, traces.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Put the shards of one `pile eval --shard K/N` evaluation together: the same report
    /// as one unsharded run.
    Merge(super::eval_merge::Args),
}

pub fn run(args: &Args) -> ExitCode {
    if let Some(Command::Merge(merge)) = &args.command {
        return super::eval_merge::run(merge);
    }
    let Some(out) = &args.out else {
        return super::output::usage(&"--out is required");
    };
    let seeds = match experiment::eval::parse_seeds(&args.seeds) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: --seeds: {e}");
            return ExitCode::from(2);
        }
    };
    let mut programs: Vec<(PathBuf, Program)> = Vec::new();
    // Patterns and shipped paths typed outside the repository name the source tree's files.
    let scenes = super::shipped::expand(&args.scenes);
    let strategies: Vec<PathBuf> = super::shipped::expand(&args.strategies)
        .iter()
        .map(|p| super::shipped::file(p))
        .collect();
    for file in &strategies {
        match load(file) {
            Ok(p) => programs.push((file.clone(), p)),
            Err(code) => return code,
        }
    }
    let interpreters: Vec<Interpreter<'_>> = programs
        .iter()
        .flat_map(|(_, p)| {
            p.strategies
                .iter()
                .filter_map(|s| Interpreter::new(p, &s.name))
        })
        .collect();
    if interpreters.is_empty() {
        eprintln!("error: the strategy files hold no strategy");
        return ExitCode::from(2);
    }
    let model = match &args.model {
        Some(path) => match LikelihoodModel::load(path) {
            Ok(m) => Some(m),
            Err(e) => return fail(&e),
        },
        None => None,
    };
    let options = EvalOptions {
        model,
        scenes: scenes.iter().map(|s| super::shipped::scene(s)).collect(),
        seeds,
        jobs: args.jobs.unwrap_or_else(cores),
        max_cycles: args.max_cycles,
        downscale: args.downscale,
        out: Some(out.clone()),
        shard: args.shard,
        reports: args.reports,
    };
    let names: Vec<&str> = interpreters
        .iter()
        .map(|i| i.strategy().name.as_str())
        .collect();
    let evaluation = match Evaluation::new(&strategies, &names, &options, args.model.as_deref()) {
        Ok(e) => e,
        Err(e) => return fail(&e),
    };
    // Before any episode runs: no output of the evaluation may replace one of its inputs.
    let mut inputs: Vec<&Path> = strategies.iter().map(PathBuf::as_path).collect();
    inputs.extend(options.scenes.iter().map(PathBuf::as_path));
    inputs.extend(args.model.as_deref());
    let outputs = match args.shard {
        Some(_) => vec![out.join(JSON), out.join(MANIFEST)],
        None => report_files(out),
    };
    for path in outputs {
        if let Err(e) = pile::output::check_target(&path, &inputs) {
            return fail(&ExperimentError::from(e));
        }
    }
    match try_eval(&interpreters, &options, &evaluation, out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

fn try_eval(
    interpreters: &[Interpreter<'_>],
    options: &EvalOptions,
    evaluation: &Evaluation,
    out: &Path,
) -> Result<(), ExperimentError> {
    pile::framework::interrupt::install()
        .map_err(|e| ExperimentError::BadOption(format!("signal handlers: {e}")))?;
    // A directory holds a shard.json only when one shard run wrote all of it: not after an
    // unsharded run, nor while a shard runs (an earlier one's manifest would vouch for
    // results being replaced).
    let manifest_path = out.join(MANIFEST);
    if manifest_path.exists() {
        std::fs::remove_file(&manifest_path).map_err(|e| ExperimentError::io(&manifest_path, e))?;
    }
    let started = Instant::now();
    let total = match options.shard {
        Some(shard) => Manifest::new(evaluation.clone(), shard).episodes,
        None => evaluation.plan().len(),
    } as u64;
    let progress = bar(total, "episodes");
    let results = experiment::eval::run_all(interpreters, options, &|e| {
        progress.inc(1);
        progress.set_message(format!(
            "{} {} seed {}: {}/{} counted",
            e.strategy, e.scene, e.seed, e.summary.counted, e.summary.items
        ));
    });
    progress.finish_and_clear();
    let results = results?;
    if options.reports {
        // The episodes of this run (of this shard, with --shard), each linked to its report.
        let path = out.join("reports").join("index.html");
        pile::output::write_atomic(
            &path,
            pile::report::index::html(&results.episodes).as_bytes(),
            &[],
        )?;
    }
    // An empty shard's sum is -0.0, which would print as "-0.0 s".
    let wall: f64 = 0.0 + results.episodes.iter().map(|e| e.wall_seconds).sum::<f64>();
    let timing = format!(
        "{} episodes in {:.1} s wall ({:.1} s per episode on one core)",
        results.episodes.len(),
        started.elapsed().as_secs_f64(),
        wall / results.episodes.len().max(1) as f64,
    );
    match options.shard {
        Some(shard) => {
            // The slice's results, then the manifest: a directory with a manifest is whole.
            write(&out.join(JSON), &report::json(&results))?;
            let manifest = Manifest::new(evaluation.clone(), shard);
            write(&manifest_path, &manifest.to_json())?;
            println!(
                "shard {shard}: {timing}; results in {}; put the shards together with \
                 `pile eval merge DIR... --out DIR`",
                out.display()
            );
            failures(&results, &out.join(JSON))
        }
        None => {
            let table = write_report(&results, evaluation, out)?;
            println!("{table}");
            println!("{timing}; results in {}", out.display());
            failures(&results, &out.join(TABLE2))
        }
    }
}
