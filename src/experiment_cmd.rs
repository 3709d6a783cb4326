//! `pile train` and `pile eval`: the paper's training procedure (Sec. V-D/E, Fig. 7) and its
//! strategy comparison (Sec. VI, Table II, Fig. 8) on simulated piles.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use pile::check::Program;
use pile::eval::Interpreter;
use pile::experiment::plots::{self, Bars};
use pile::experiment::{self, EvalOptions, ExperimentError, TrainOptions, report, train};
use pile::perception::LikelihoodModel;

use super::load;

/// `pile train`'s arguments.
#[derive(clap::Args)]
pub(super) struct TrainArgs {
    /// Training pile scenes (default: the four single-item and four multi-item piles in
    /// scenes/train_*.toml).
    #[arg(long, num_args = 1..)]
    scenes: Vec<PathBuf>,
    /// Seed of the pile drops, push counts and RANSAC.
    #[arg(long, default_value_t = TrainOptions::default().seed)]
    seed: u64,
    /// Push sequences per scene, each on its own drop of the pile.
    #[arg(long, default_value_t = TrainOptions::default().repeats)]
    repeats: u32,
    /// A motion class with fewer pushes than this of either label is left uninformative.
    #[arg(long, default_value_t = TrainOptions::default().min_per_label)]
    min_per_label: usize,
    /// The decision threshold r to mark on the ROC curves.
    #[arg(long, default_value_t = TrainOptions::default().threshold)]
    threshold: f64,
    /// Camera downscale (1 = 640 x 480).
    #[arg(long)]
    downscale: Option<u32>,
    /// Sequences recorded at once (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Where to write the model (TOML).
    #[arg(long)]
    out: PathBuf,
    /// Write roc.png/.svg, histograms.png/.svg and sequences.json here.
    #[arg(long)]
    plots: Option<PathBuf>,
}

/// `pile eval`'s arguments.
#[derive(clap::Args)]
pub(super) struct EvalArgs {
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
    #[arg(long, default_value_t = 200)]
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

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn fail(e: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::FAILURE
}

fn bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{bar:30}} {{pos}}/{{len}} {what} [{{elapsed}}, eta {{eta}}] {{msg}}"
        ))
        .expect("template"),
    );
    bar
}

/// The command line as typed, for the model file's record.
fn command_line() -> String {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .map(|a| {
            if a.contains(|c: char| c.is_whitespace() || c == '"') {
                format!("'{a}'")
            } else {
                a
            }
        })
        .collect();
    format!("pile {}", args.join(" "))
}

fn write(path: &Path, text: &str) -> Result<(), ExperimentError> {
    Ok(pile::output::write_atomic(path, text.as_bytes(), &[])?)
}

pub(super) fn train(args: &TrainArgs) -> ExitCode {
    match try_train(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

fn try_train(args: &TrainArgs) -> Result<(), ExperimentError> {
    let mut options = TrainOptions {
        seed: args.seed,
        repeats: args.repeats,
        threshold: args.threshold,
        min_per_label: args.min_per_label,
        downscale: args.downscale,
        jobs: args.jobs.unwrap_or_else(cores),
        ..TrainOptions::default()
    };
    if !args.scenes.is_empty() {
        options.scenes = args.scenes.clone();
    }
    if let Some(d) = args.downscale
        && ![1, 2, 4].contains(&d)
    {
        return Err(ExperimentError::BadOption(
            "--downscale must be 1, 2 or 4".into(),
        ));
    }
    let started = Instant::now();
    let total = options.scenes.len() as u64 * u64::from(options.repeats);
    let progress = bar(total, "sequences");
    let training = train::train(&options, &|s| {
        progress.inc(1);
        progress.set_message(format!(
            "{} seed {}: {} items, {} pushes with evidence",
            s.scene,
            s.seed,
            s.items,
            s.samples.len()
        ));
    });
    progress.finish_and_clear();
    let training = training?;
    write(&args.out, &training.model_file(&command_line()))?;
    println!(
        "{}: {} sequences, {} pushes with evidence, in {:.1} s",
        args.out.display(),
        training.sequences.len(),
        training
            .sequences
            .iter()
            .map(|s| s.samples.len())
            .sum::<usize>(),
        started.elapsed().as_secs_f64()
    );
    for c in &training.curves {
        println!(
            "  {} push{}: {:>2} sequences  AUC {:.3}  at r = {}: TPR {:.2} FPR {:.2}",
            c.pushes,
            if c.pushes == 1 { " " } else { "es" },
            c.examples.len(),
            c.auc,
            options.threshold,
            c.at_threshold.true_positive_rate,
            c.at_threshold.false_positive_rate
        );
    }
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
        let mut written = Vec::new();
        written.extend(plots::roc_curves(
            &training.curves,
            options.threshold,
            &dir.join("roc"),
        )?);
        written.extend(plots::histograms(&training.model, &dir.join("histograms"))?);
        let seq = dir.join("sequences.json");
        write(&seq, &training.sequences_json())?;
        written.push(seq);
        for p in written {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

pub(super) fn eval(args: &EvalArgs) -> ExitCode {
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
    match try_eval(&interpreters, &options, &args.out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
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
    write(&out.join("table2.md"), &document)?;
    write(&out.join("results.csv"), &report::csv(&results))?;
    write(&out.join("results.json"), &report::json(&results))?;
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
        &out.join("singulation"),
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
        &out.join("pushes_per_item"),
    )?;
    plots::arrangement_grid(
        &out.join("arrangements"),
        &strategies,
        &scenes,
        options.seeds[0],
        &out.join("fig8.png"),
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
            report: out.join("table2.md").display().to_string(),
        });
    }
    Ok(())
}
