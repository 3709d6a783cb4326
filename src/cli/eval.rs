//! `pile eval --strategies F.. --scenes F.. --out DIR`: every strategy on every scene and
//! seed (paper Sec. VI): Table II, results files, figures and traces.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use pile::check::Program;
use pile::eval::Interpreter;
use pile::experiment::plots::{self, Bars};
use pile::experiment::{self, EvalOptions, ExperimentError, report};
use pile::framework::DEFAULT_MAX_CYCLES;
use pile::perception::LikelihoodModel;

use super::output::{bar, command_line, cores, fail, load, write};

/// `pile eval`'s arguments.
#[derive(clap::Args)]
pub struct Args {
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
    /// Output directory: table2.md, results.csv, results.json, figures, traces.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &Args) -> ExitCode {
    let seeds = match experiment::eval::parse_seeds(&args.seeds) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: --seeds: {e}");
            return ExitCode::from(2);
        }
    };
    let mut programs: Vec<(PathBuf, Program)> = Vec::new();
    for file in &args.strategies {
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
        scenes: args.scenes.clone(),
        seeds,
        jobs: args.jobs.unwrap_or_else(cores),
        max_cycles: args.max_cycles,
        downscale: args.downscale,
        out: Some(args.out.clone()),
    };
    // Before any episode runs: no output of the evaluation may replace one of its inputs.
    let mut inputs: Vec<&Path> = args.strategies.iter().map(PathBuf::as_path).collect();
    inputs.extend(args.scenes.iter().map(PathBuf::as_path));
    inputs.extend(args.model.as_deref());
    for path in report_files(&args.out) {
        if let Err(e) = pile::output::check_target(&path, &inputs) {
            return fail(&ExperimentError::from(e));
        }
    }
    match try_eval(&interpreters, &options, &args.out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

/// The report files `pile eval` writes in `--out` (besides `traces/` and `arrangements/`),
/// named once here for the writing and for the check against the inputs.
const TABLE2: &str = "table2.md";
const CSV: &str = "results.csv";
const JSON: &str = "results.json";
const FIG8: &str = "fig8.png";
/// The bar charts, each written as `.png` and `.svg`.
const SINGULATION: &str = "singulation";
const PUSHES: &str = "pushes_per_item";

fn report_files(out: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = [TABLE2, CSV, JSON, FIG8].map(|f| out.join(f)).into();
    for chart in [SINGULATION, PUSHES] {
        files.extend(["png", "svg"].map(|ext| out.join(chart).with_extension(ext)));
    }
    files
}

fn try_eval(
    interpreters: &[Interpreter<'_>],
    options: &EvalOptions,
    out: &Path,
) -> Result<(), ExperimentError> {
    pile::framework::interrupt::install()
        .map_err(|e| ExperimentError::BadOption(format!("signal handlers: {e}")))?;
    let started = Instant::now();
    let total = (interpreters.len() * options.scenes.len() * options.seeds.len()) as u64;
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
    let table = report::table2(&results);
    let seeds = &options.seeds;
    let document = format!(
        "# Table II, simulated\n\nMade by `{}`.\n\nCounts are means per episode over {} seed{} \
         ({}..{}); rates are pooled over every grasp or item of a column; a strategy's total is \
         one run of every scene. Time is simulated robot time.\n\n{table}",
        command_line(),
        seeds.len(),
        if seeds.len() == 1 { "" } else { "s" },
        seeds[0],
        seeds[seeds.len() - 1],
    );
    write(&out.join(TABLE2), &document)?;
    write(&out.join(CSV), &report::csv(&results))?;
    write(&out.join(JSON), &report::json(&results))?;
    let strategies = results.strategies();
    let scenes = results.scenes();
    let singulation = report::spreads(&results, |e| {
        (e.summary.grasp_attempts > 0).then_some(e.summary.single_rate)
    });
    plots::bar_chart(
        &Bars {
            title: "Singulation rate: single grasps / attempts",
            y_label: "single grasps / attempts",
            strategies: &strategies,
            scenes: &scenes,
            values: &singulation,
        },
        &out.join(SINGULATION),
    )?;
    let pushes = report::spreads(&results, |e| e.summary.pushes_per_counted);
    plots::bar_chart(
        &Bars {
            title: "Pushes per counted item",
            y_label: "pushes / counted",
            strategies: &strategies,
            scenes: &scenes,
            values: &pushes,
        },
        &out.join(PUSHES),
    )?;
    plots::arrangement_grid(
        &out.join("arrangements"),
        &strategies,
        &scenes,
        options.seeds[0],
        &out.join(FIG8),
    )?;
    println!("{table}");
    let wall: f64 = results.episodes.iter().map(|e| e.wall_seconds).sum();
    println!(
        "{} episodes in {:.1} s wall ({:.1} s per episode on one core); results in {}",
        results.episodes.len(),
        started.elapsed().as_secs_f64(),
        wall / results.episodes.len().max(1) as f64,
        out.display()
    );
    let failed = results.failed().count();
    if failed > 0 {
        return Err(ExperimentError::EpisodesFailed {
            failed,
            episodes: results.episodes.len(),
            report: out.join(TABLE2).display().to_string(),
        });
    }
    Ok(())
}
