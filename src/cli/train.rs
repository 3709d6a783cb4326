//! `pile train --out MODEL`: the paper's training procedure (Sec. V-D/E, Fig. 7) on simulated
//! training piles: push sequences, the likelihood model, ROC curves and histograms.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use pile::experiment::plots;
use pile::experiment::{ExperimentError, TrainOptions, train};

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

pub fn run(args: &Args) -> ExitCode {
    match try_run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

fn try_run(args: &Args) -> Result<(), ExperimentError> {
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
