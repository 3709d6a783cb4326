//! `pile train --out MODEL`: the paper's training procedure (Sec. V-D/E, Fig. 7) on simulated
//! training piles: push sequences, the likelihood model, ROC curves and histograms.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use pile::experiment::{ExperimentError, TrainOptions, train};
use pile::perception::likelihood::check_edges;

use super::output::{bar, command_line, cores, fail, write};

/// `pile train`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// Training pile scenes (default: the four single-item and four multi-item piles in
    /// scenes/train_*.toml).
    #[arg(long, num_args = 1..)]
    scenes: Vec<PathBuf>,
    /// Seed of the pile drops, push counts and RANSAC.
    #[arg(long, default_value_t = TrainOptions::default().seed)]
    seed: u64,
    /// Training heaps, pushed smallest unit first (default: scenes/train_heap_*.toml).
    #[arg(long, num_args = 1..)]
    heaps: Vec<PathBuf>,
    /// Validation heaps, recorded like the heaps and never fitted: the floor is chosen and
    /// Fig. 7 drawn on them (default: scenes/val_heap_*.toml).
    #[arg(long, num_args = 1..)]
    validation: Vec<PathBuf>,
    /// Train without heaps (only --scenes).
    #[arg(long)]
    no_heaps: bool,
    /// Push sequences per scene, each on its own drop of the pile.
    #[arg(long, default_value_t = TrainOptions::default().repeats)]
    repeats: u32,
    /// Drops per heap (training and validation).
    #[arg(long, default_value_t = TrainOptions::default().heap_repeats)]
    heap_repeats: u32,
    /// Pushes per heap drop, over all its sequences.
    #[arg(long, default_value_t = TrainOptions::default().record.heap_pushes)]
    heap_pushes: u32,
    /// Candidate floors of a single push's ratio, chosen on the validation sequences.
    #[arg(long, num_args = 1.., default_values_t = TrainOptions::default().floors)]
    floors: Vec<f64>,
    /// Histogram bin edges over the match fraction: increasing, from 0 to 1.
    #[arg(long, num_args = 2.., default_values_t = TrainOptions::default().edges)]
    edges: Vec<f64>,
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

pub fn run(args: &Args) -> ExitCode {
    match try_run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

fn try_run(args: &Args) -> Result<(), ExperimentError> {
    let defaults = TrainOptions::default();
    let mut options = TrainOptions {
        seed: args.seed,
        repeats: args.repeats,
        heap_repeats: args.heap_repeats,
        threshold: args.threshold,
        min_per_label: args.min_per_label,
        floors: args.floors.clone(),
        edges: args.edges.clone(),
        jobs: args.jobs.unwrap_or_else(cores),
        ..defaults
    };
    // Checked before any push is recorded, by the model's own rule, and from 0 to 1.
    let ends = (args.edges.first(), args.edges.last()) == (Some(&0.0), Some(&1.0));
    let why = check_edges(&args.edges)
        .err()
        .or((!ends).then_some("the first must be 0 and the last 1"));
    if let Some(why) = why {
        return Err(ExperimentError::BadOption(format!(
            "--edges must increase from 0 to 1, got {:?}: {why}",
            args.edges
        )));
    }
    options.record.downscale = args.downscale;
    options.record.heap_pushes = args.heap_pushes;
    if !args.scenes.is_empty() {
        options.scenes = args.scenes.clone();
    }
    if !args.heaps.is_empty() {
        options.heaps = args.heaps.clone();
    }
    if args.no_heaps {
        options.heaps.clear();
    }
    if !args.validation.is_empty() {
        options.validation = args.validation.clone();
    }
    // The shipped defaults and relative paths work from any directory.
    for list in [
        &mut options.scenes,
        &mut options.heaps,
        &mut options.validation,
    ] {
        for path in list.iter_mut() {
            *path = super::shipped::scene(path);
        }
    }
    if let Some(d) = args.downscale
        && ![1, 2, 4].contains(&d)
    {
        return Err(ExperimentError::BadOption(
            "--downscale must be 1, 2 or 4".into(),
        ));
    }
    let started = Instant::now();
    let total = (options.scenes.len() as u64) * u64::from(options.repeats)
        + ((options.heaps.len() + options.validation.len()) as u64)
            * u64::from(options.heap_repeats);
    let progress = bar(total, "drops");
    let training = train::train(&options, &|s| {
        progress.inc(1);
        if let Some(first) = s.first() {
            progress.set_message(format!(
                "{} seed {}: {} sequences, {} pushes with evidence",
                first.scene,
                first.seed,
                s.len(),
                s.iter().map(|s| s.samples.len()).sum::<usize>()
            ));
        }
    });
    progress.finish_and_clear();
    let training = training?;
    write(&args.out, &training.model_file(&command_line()))?;
    println!(
        "{}: {} training and {} validation sequences, in {:.1} s",
        args.out.display(),
        training.sequences.len(),
        training.validation.len(),
        started.elapsed().as_secs_f64()
    );
    print!("{}", training.summary());
    if let Some(dir) = &args.plots {
        for p in training.write_plots(dir)? {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}
