//! Training the likelihood model (paper Sec. V-D/E) on the population the loop meets: push
//! sequences on the largest unit of small single-item and multi-item piles (the paper's
//! procedure) and on the smallest units inside dropped heaps of 6-12 items (the adaptive
//! strategy's choice), every push labelled by ground truth (see [`sequences`]); histograms
//! per motion class; an outlier floor on a single push's ratio chosen on held-out validation
//! heaps (see [`validation`]); and ROC curves of the cumulative-ratio classifier for 1 to N
//! pushes (Fig. 7) on the validation and the training sequences.
//!
//! A sequence ends when its pushes are done, at the first topology change (split, merge,
//! vanished target): as in the paper, pushes after a split are not training data, or at a
//! push without a ground-truth label. A push that moved nothing gives no evidence and is not
//! counted. Validation sequences never enter the histograms.
//!
//! [`sequences`]: super::sequences
//! [`validation`]: super::validation

use std::path::PathBuf;

use rayon::prelude::*;

use super::error::ExperimentError;
use super::sequences::{Pick, RecordOptions, mix, record_drop};
pub use super::sequences::{PushSample, Sequence, SequenceEnd};
pub use super::validation::{Curve, FloorScore, curves};
use crate::perception::LikelihoodModel;
use crate::perception::likelihood::{TrainingPush, TrainingRecord};
use crate::robot::sim::Scene;

/// The training piles shipped in `scenes/`: four single-item and four multi-item piles,
/// pushed on their largest unit.
pub const TRAINING_SCENES: [&str; 8] = [
    "scenes/train_single_1.toml",
    "scenes/train_single_2.toml",
    "scenes/train_single_3.toml",
    "scenes/train_single_4.toml",
    "scenes/train_multi_1.toml",
    "scenes/train_multi_2.toml",
    "scenes/train_multi_3.toml",
    "scenes/train_multi_4.toml",
];

/// The training heaps shipped in `scenes/`, pushed smallest unit first.
pub const TRAINING_HEAPS: [&str; 6] = [
    "scenes/train_heap_1.toml",
    "scenes/train_heap_2.toml",
    "scenes/train_heap_3.toml",
    "scenes/train_heap_4.toml",
    "scenes/train_heap_5.toml",
    "scenes/train_heap_6.toml",
];

/// The validation heaps shipped in `scenes/`: recorded like the training heaps, never fitted.
pub const VALIDATION_HEAPS: [&str; 3] = [
    "scenes/val_heap_1.toml",
    "scenes/val_heap_2.toml",
    "scenes/val_heap_3.toml",
];

/// How to train.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Training pile scene files, pushed on their largest unit.
    pub scenes: Vec<PathBuf>,
    /// Training heap scene files, pushed smallest unit first.
    pub heaps: Vec<PathBuf>,
    /// Validation heap scene files: recorded like the heaps, left out of the fit; the floor
    /// is chosen and the ROC curves drawn on them.
    pub validation: Vec<PathBuf>,
    /// Seed of everything: pile drops, push counts, RANSAC.
    pub seed: u64,
    /// Push sequences per training pile, each on a pile dropped with its own seed.
    pub repeats: u32,
    /// Drops per heap (training and validation), each giving several sequences.
    pub heap_repeats: u32,
    /// How the sequences are recorded (pushes per sequence, per heap drop, per target).
    pub record: RecordOptions,
    /// Histogram bin edges over the match fraction, increasing from 0 to 1.
    pub edges: Vec<f64>,
    /// Translation (metres) separating small from large motions.
    pub small_motion_max: f64,
    /// Laplace smoothing added to every histogram bin.
    pub smoothing: f64,
    /// Single-push ratios are clamped to this range; the lower end is used when there are no
    /// validation scenes to choose a floor on.
    pub ratio_clamp: (f64, f64),
    /// Candidate floors of a single push's ratio, chosen on the validation sequences.
    pub floors: Vec<f64>,
    /// A motion class with fewer pushes than this of either label is left uninformative
    /// (ratio 1), see [`LikelihoodModel::uninformative_below`].
    pub min_per_label: usize,
    /// The decision threshold r marked on the ROC curves (the paper: 6).
    pub threshold: f64,
    /// ROC curves for 1 to this many pushes (the paper: 5).
    pub roc_pushes: usize,
    /// Parallel drops.
    pub jobs: usize,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            scenes: TRAINING_SCENES.iter().map(PathBuf::from).collect(),
            heaps: TRAINING_HEAPS.iter().map(PathBuf::from).collect(),
            validation: VALIDATION_HEAPS.iter().map(PathBuf::from).collect(),
            seed: 2012,
            repeats: 8,
            heap_repeats: 4,
            record: RecordOptions::default(),
            // Tenths, and finer above 0.9 where single items and rigidly moving piles differ.
            edges: vec![
                0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.98, 1.0,
            ],
            small_motion_max: 0.01,
            smoothing: 1.0,
            ratio_clamp: (0.05, 20.0),
            floors: vec![0.2, 0.3, 0.5],
            min_per_label: 10,
            threshold: 6.0,
            roc_pushes: 5,
            jobs: 1,
        }
    }
}

/// What training produced.
#[derive(Debug, Clone)]
pub struct Training {
    /// Every training sequence (piles, then heaps), in scene, drop and rank order.
    pub sequences: Vec<Sequence>,
    /// Every validation sequence, in the same order.
    pub validation: Vec<Sequence>,
    /// The fitted model, its floor chosen on the validation sequences.
    pub model: LikelihoodModel,
    /// ROC curves for 1 to `roc_pushes` pushes on the training sequences.
    pub curves: Vec<Curve>,
    /// The same on the validation sequences (Fig. 7).
    pub validation_curves: Vec<Curve>,
    /// Every candidate floor with its validation scores; empty without validation scenes.
    pub floors: Vec<FloorScore>,
    /// Motion classes left uninformative for lack of data on one label.
    pub uninformative: Vec<String>,
    /// The options used.
    pub options: TrainOptions,
}

/// A loaded scene and the file it came from.
type NamedScene = (Scene, String);

/// One drop to record: scene index, repeat, how to pick, validation or not.
#[derive(Debug, Clone, Copy)]
struct Job {
    scene: usize,
    repeat: u32,
    pick: Pick,
    validation: bool,
}

/// Records every sequence, fits the model, chooses its floor and computes the curves.
/// `progress` is called once per finished drop with its sequences (from worker threads).
pub fn train(
    options: &TrainOptions,
    progress: &(dyn Fn(&[Sequence]) + Sync),
) -> Result<Training, ExperimentError> {
    if options.scenes.is_empty() && options.heaps.is_empty() {
        return Err(ExperimentError::NoTrainingData(
            "no training scenes given".into(),
        ));
    }
    let (lo, hi) = options.record.pushes;
    if lo == 0 || lo > hi {
        return Err(ExperimentError::BadOption(format!(
            "pushes per sequence must be a range 1 <= min <= max, not {lo}..{hi}"
        )));
    }
    if let Some(f) = options.floors.iter().find(|f| !(**f > 0.0 && **f <= 1.0)) {
        return Err(ExperimentError::BadOption(format!(
            "a floor must be in (0, 1], not {f}"
        )));
    }
    let (jobs, scenes) = plan_jobs(options)?;
    let pool = super::pool(options.jobs)?;
    let drops = pool.install(|| {
        jobs.par_iter()
            .map(|job| {
                // A scene's seed depends on its file, not on its place among the others, so
                // that changing the validation scenes leaves the training drops alone.
                let seed = mix(
                    options.seed,
                    name_hash(&scenes[job.scene].1) << 16 | u64::from(job.repeat),
                );
                let s = record_drop(&scenes[job.scene].0, seed, job.pick, &options.record)?;
                progress(&s);
                Ok((job.validation, s))
            })
            .collect::<Result<Vec<(bool, Vec<Sequence>)>, ExperimentError>>()
    })?;
    let mut sequences = Vec::new();
    let mut validation = Vec::new();
    for (is_validation, s) in drops {
        if is_validation {
            validation.extend(s);
        } else {
            sequences.extend(s);
        }
    }
    let pushes = training_pushes(&sequences);
    let singles = pushes.iter().filter(|p| p.single).count();
    if singles == 0 || singles == pushes.len() {
        return Err(ExperimentError::NoTrainingData(format!(
            "{} labelled pushes with evidence, {singles} of them on single items: training \
             needs both single-item and multi-item piles",
            pushes.len()
        )));
    }
    let mut model = LikelihoodModel::fit_edges(
        &pushes,
        options.small_motion_max,
        &options.edges,
        options.smoothing,
        options.ratio_clamp,
    )?;
    // Every drop is rendered at the scenes' 640 x 480 divided by the downscale.
    let d = options.record.downscale.unwrap_or(1).max(1);
    model.resolution = Some([640 / d, 480 / d]);
    let uninformative = model.uninformative_below(&pushes, options.min_per_label);
    let floors = match super::validation::choose_floor(
        &model,
        &options.floors,
        &validation,
        options.roc_pushes,
        options.threshold,
    ) {
        Some((scores, best)) if !validation.is_empty() => {
            model.ratio_min = scores[best].floor;
            scores
        }
        _ => Vec::new(),
    };
    let curves = curves(&sequences, &model, options.roc_pushes, options.threshold);
    let validation_curves =
        super::validation::curves(&validation, &model, options.roc_pushes, options.threshold);
    let validation_pushes = training_pushes(&validation);
    let paths = |p: &[PathBuf]| p.iter().map(|p| p.display().to_string()).collect();
    model.training = Some(TrainingRecord {
        command: String::new(),
        seed: options.seed,
        scenes: paths(&options.scenes),
        heaps: paths(&options.heaps),
        validation: paths(&options.validation),
        sequences: sequences.len() as u32,
        pushes: pushes.len() as u32,
        single_pushes: singles as u32,
        validation_sequences: validation.len() as u32,
        validation_pushes: validation_pushes.len() as u32,
        validation_single_pushes: validation_pushes.iter().filter(|p| p.single).count() as u32,
        threshold: options.threshold,
        auc: curves.iter().map(|c| round(c.auc, 4)).collect(),
        validation_auc: validation_curves.iter().map(|c| round(c.auc, 4)).collect(),
        floors: floors.iter().map(|f| f.floor).collect(),
        floor_mean_auc: floors.iter().map(|f| round(f.mean_auc, 4)).collect(),
    });
    let uninformative = uninformative
        .iter()
        .map(|c| format!("{c:?}").to_lowercase())
        .collect();
    Ok(Training {
        sequences,
        validation,
        model,
        curves,
        validation_curves,
        floors,
        uninformative,
        options: options.clone(),
    })
}

/// Every drop to record, and the scenes loaded (with their file names) before any work
/// starts, so that a bad file fails at once.
fn plan_jobs(options: &TrainOptions) -> Result<(Vec<Job>, Vec<NamedScene>), ExperimentError> {
    let mut jobs = Vec::new();
    let mut scenes = Vec::new();
    for (paths, pick, validation, repeats) in [
        (&options.scenes, Pick::Largest, false, options.repeats),
        (&options.heaps, Pick::Smallest, false, options.heap_repeats),
        (
            &options.validation,
            Pick::Smallest,
            true,
            options.heap_repeats,
        ),
    ] {
        for (path, scene) in paths.iter().zip(super::load_scenes(paths)?) {
            for repeat in 0..repeats {
                jobs.push(Job {
                    scene: scenes.len(),
                    repeat,
                    pick,
                    validation,
                });
            }
            scenes.push((scene, path.display().to_string()));
        }
    }
    Ok((jobs, scenes))
}

/// The labelled pushes of some sequences.
pub fn training_pushes(sequences: &[Sequence]) -> Vec<TrainingPush> {
    sequences
        .iter()
        .flat_map(|s| &s.samples)
        .map(|s| TrainingPush {
            translation: s.translation,
            match_fraction: s.match_fraction,
            single: s.single,
        })
        .collect()
}

/// FNV-1a of a scene's file name: the scene's part of its drops' seeds.
fn name_hash(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    }) & 0xFFFF_FFFF_FFFF
}

impl Training {
    /// The model file: a header saying how it was made, then the model with its record.
    pub fn model_file(&self, command: &str) -> String {
        let mut model = self.model.clone();
        if let Some(t) = &mut model.training {
            t.command = command.to_string();
        }
        let o = &self.options;
        let r = &o.record;
        let count = |seqs: &[Sequence], pick: Pick| seqs.iter().filter(|s| s.pick == pick).count();
        let pushes = training_pushes(&self.sequences);
        let singles = pushes.iter().filter(|p| p.single).count();
        let unmoved: u32 = self.sequences.iter().map(|s| s.unmoved).sum();
        let cut = self
            .sequences
            .iter()
            .filter(|s| !matches!(s.end, SequenceEnd::Complete))
            .count();
        let vpushes = training_pushes(&self.validation);
        let mut head = vec![
            "Likelihood model of pile's perception (paper Sec. V-D), fitted from simulated pushes by".into(),
            format!("  {command}"),
            String::new(),
            format!(
                "Training: {} sequences of {}-{} pushes on the largest unit of {} small piles ({} \
                 drops each),",
                count(&self.sequences, Pick::Largest),
                r.pushes.0,
                r.pushes.1,
                o.scenes.len(),
                o.repeats
            ),
            format!(
                "and {} sequences on the smallest unit, then the next smallest, of {} heaps ({} \
                 drops each, {} pushes a drop, {} a target).",
                count(&self.sequences, Pick::Smallest),
                o.heaps.len(),
                o.heap_repeats,
                r.heap_pushes,
                r.target_pushes
            ),
            format!(
                "Pushes of the strategies' planner (up to {:.0} cm), each labelled by ground truth: \
                 single = the unit's pixels show one item and it moved;",
                r.max_push * 100.0
            ),
            "multiple = they show several. A sequence ends at a topology change or a push with another or no label.".into(),
            format!(
                "{} labelled pushes with evidence ({singles} single); {unmoved} moved nothing \
                 (no evidence); {cut} sequences ended early.",
                pushes.len()
            ),
            format!(
                "Histograms: {} bins of the best match fraction (edges below), add-{} smoothing, \
                 small motions = best-transform translation below {:.0} cm.",
                o.edges.len() - 1,
                o.smoothing,
                o.small_motion_max * 100.0
            ),
        ];
        for class in &self.uninformative {
            head.push(format!(
                "[{class}] has fewer than {} pushes of one label: both histograms are the pooled \
                 one (ratio 1, no evidence).",
                o.min_per_label
            ));
        }
        head.push(format!(
            "Validation (never fitted): {} sequences on {} heaps ({} drops each), {} labelled \
             pushes ({} single).",
            self.validation.len(),
            o.validation.len(),
            o.heap_repeats,
            vpushes.len(),
            vpushes.iter().filter(|p| p.single).count()
        ));
        if self.floors.is_empty() {
            head.push(format!(
                "No validation scenes: the floor of a push's ratio is the default {}.",
                model.ratio_min
            ));
        } else {
            head.push(format!(
                "Floor of a push's ratio (ratio_min) chosen on validation: {} (mean AUC over 1-{} \
                 pushes: {}).",
                model.ratio_min,
                o.roc_pushes,
                self.floors
                    .iter()
                    .map(|f| format!("{} -> {:.3}", f.floor, f.mean_auc))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        for (set, curves) in [
            ("validation", &self.validation_curves),
            ("training", &self.curves),
        ] {
            head.push(format!(
                "ROC of \"cumulative ratio > {}\" on the {set} sequences (Fig. 7):",
                o.threshold
            ));
            for c in curves.iter() {
                head.push(format!(
                    "  {} push{}: {} sequences, AUC {:.3}, TPR {:.2}, FPR {:.2}",
                    c.pushes,
                    if c.pushes == 1 { "" } else { "es" },
                    c.examples.len(),
                    c.auc,
                    c.at_threshold.true_positive_rate,
                    c.at_threshold.false_positive_rate
                ));
            }
        }
        let mut text: String = head
            .iter()
            .map(|l| {
                if l.is_empty() {
                    "#\n".to_string()
                } else {
                    format!("# {l}\n")
                }
            })
            .collect();
        text.push('\n');
        text.push_str(&model.to_toml());
        text
    }

    /// Every sequence as JSON (`training` and `validation`), for a closer look.
    pub fn sequences_json(&self) -> String {
        serde_json::to_string_pretty(&serde_json::json!({
            "training": self.sequences,
            "validation": self.validation,
        }))
        .expect("sequences serialise")
    }
}

fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    (x * f).round() / f
}
