//! Training the likelihood model (paper Sec. V-D/E): push sequences of 5-12 pushes on
//! single-item and multi-item training piles, the best transform's match fraction of every
//! push labelled by ground truth, histograms per motion class, and ROC curves of the
//! cumulative-ratio classifier for 1 to N pushes (Fig. 7).
//!
//! A sequence pushes the pile's largest spatial unit with the planner every strategy uses
//! (the clearance rule, up to 4 cm). It ends when its pushes are done, or at the first
//! topology change (split, merge, vanished target): as in the paper, pushes after a split are
//! not training data. A push that moved nothing gives no evidence and is not counted.

use std::path::PathBuf;

use rayon::prelude::*;

use super::error::ExperimentError;
use super::roc::{Roc, RocPoint, Scored};
use crate::eval::PushAction;
use crate::framework::{Perceived, StageError, cycle};
use crate::perception::likelihood::{TrainingPush, TrainingRecord};
use crate::perception::{EvaluateParams, LikelihoodModel, SegmentParams, Topology};
use crate::planning::PushPlanner;
use crate::robot::sim::{Scene, SimRobot};
use crate::robot::{GroundTruth, Robot};
use crate::vocab::{Direction, PerceptionKind};

/// The training piles shipped in `scenes/`: four single-item and four multi-item piles.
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

/// How to train.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Training pile scene files.
    pub scenes: Vec<PathBuf>,
    /// Seed of everything: pile drops, push counts, RANSAC.
    pub seed: u64,
    /// Push sequences per scene, each on a pile dropped with its own seed.
    pub repeats: u32,
    /// Pushes per sequence, drawn uniformly from this range (the paper: 5-12).
    pub pushes: (u32, u32),
    /// Histogram bin edges over the match fraction, increasing from 0 to 1.
    pub edges: Vec<f64>,
    /// Translation (metres) separating small from large motions.
    pub small_motion_max: f64,
    /// Laplace smoothing added to every histogram bin.
    pub smoothing: f64,
    /// Single-push ratios are clamped to this range.
    pub ratio_clamp: (f64, f64),
    /// A motion class with fewer pushes than this of either label is left uninformative
    /// (ratio 1), see [`LikelihoodModel::uninformative_below`].
    pub min_per_label: usize,
    /// The decision threshold r marked on the ROC curves (the paper: 6).
    pub threshold: f64,
    /// ROC curves for 1 to this many pushes (the paper: 5).
    pub roc_pushes: usize,
    /// Longest push, metres (the strategies' 4 cm).
    pub max_push: f64,
    /// Camera downscale (1 = 640 x 480, as the test piles are run).
    pub downscale: Option<u32>,
    /// Parallel sequences.
    pub jobs: usize,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            scenes: TRAINING_SCENES.iter().map(PathBuf::from).collect(),
            seed: 2012,
            repeats: 8,
            pushes: (5, 12),
            // Tenths, and finer above 0.9 where single items and rigidly moving piles differ.
            edges: vec![
                0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.98, 1.0,
            ],
            small_motion_max: 0.01,
            smoothing: 1.0,
            ratio_clamp: (0.05, 20.0),
            min_per_label: 10,
            threshold: 6.0,
            roc_pushes: 5,
            max_push: 0.04,
            downscale: None,
            jobs: 1,
        }
    }
}

/// Why a sequence ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "detail")]
pub enum SequenceEnd {
    /// All planned pushes were made.
    Complete,
    /// The target split, merged or vanished after this many pushes; the rest is discarded.
    TopologyChange(String),
    /// The planner or the robot could not push (the message says why).
    Stopped(String),
}

/// One recorded push: what the evaluation saw.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PushSample {
    /// Translation of the target's centroid under the best transform, metres.
    pub translation: f64,
    /// Rotation of the best transform, degrees.
    pub rotation_deg: f64,
    /// Best dense match fraction.
    pub match_fraction: f64,
}

/// One push sequence on one training pile.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sequence {
    /// Scene name.
    pub scene: String,
    /// Seed the pile was dropped with.
    pub seed: u64,
    /// Items in the pushed unit at the start (ground truth).
    pub items: usize,
    /// Pushes planned.
    pub planned: u32,
    /// Pushes made (including those without evidence).
    pub made: u32,
    /// Pushes that moved nothing (no evidence).
    pub unmoved: u32,
    /// Pushes with evidence, in order.
    pub samples: Vec<PushSample>,
    /// Why it ended.
    pub end: SequenceEnd,
}

impl Sequence {
    /// A single-item sequence (the positive class).
    pub fn single(&self) -> bool {
        self.items == 1
    }

    /// The sequence's pushes as labelled training data.
    pub fn training_pushes(&self) -> impl Iterator<Item = TrainingPush> + '_ {
        self.samples.iter().map(|s| TrainingPush {
            translation: s.translation,
            match_fraction: s.match_fraction,
            single: self.single(),
        })
    }

    /// Cumulative ratio over the first `k` pushes with evidence, if it had that many.
    pub fn cumulative_ratio(&self, model: &LikelihoodModel, k: usize) -> Option<f64> {
        (self.samples.len() >= k).then(|| {
            self.samples[..k]
                .iter()
                .map(|s| model.ratio_of(s.translation, s.match_fraction))
                .product()
        })
    }
}

/// The ROC curve of the cumulative ratio after a number of pushes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Curve {
    /// Pushes accumulated.
    pub pushes: usize,
    /// Every sequence with at least that many pushes, scored.
    pub examples: Vec<Scored>,
    /// The curve.
    pub roc: Roc,
    /// Its area.
    pub auc: f64,
    /// The rates at the chosen threshold.
    pub at_threshold: RocPoint,
}

/// What training produced.
#[derive(Debug, Clone)]
pub struct Training {
    /// Every sequence, in scene and repeat order.
    pub sequences: Vec<Sequence>,
    /// The fitted model.
    pub model: LikelihoodModel,
    /// ROC curves for 1 to `roc_pushes` pushes.
    pub curves: Vec<Curve>,
    /// Motion classes left uninformative for lack of data on one label.
    pub uninformative: Vec<String>,
    /// The options used.
    pub options: TrainOptions,
}

/// Records every sequence, fits the model and computes the curves. `progress` is called
/// once per finished sequence (from worker threads).
pub fn train(
    options: &TrainOptions,
    progress: &(dyn Fn(&Sequence) + Sync),
) -> Result<Training, ExperimentError> {
    if options.scenes.is_empty() {
        return Err(ExperimentError::NoTrainingData(
            "no training scenes given".into(),
        ));
    }
    let (lo, hi) = options.pushes;
    if lo == 0 || lo > hi {
        return Err(ExperimentError::BadOption(format!(
            "pushes per sequence must be a range 1 <= min <= max, not {lo}..{hi}"
        )));
    }
    let scenes = super::load_scenes(&options.scenes)?;
    let jobs: Vec<(usize, &Scene, u32)> = scenes
        .iter()
        .enumerate()
        .flat_map(|(i, s)| (0..options.repeats).map(move |r| (i, s, r)))
        .collect();
    let pool = super::pool(options.jobs)?;
    let sequences = pool.install(|| {
        jobs.par_iter()
            .map(|&(i, scene, r)| {
                let seed = mix(options.seed, (i as u64) << 16 | u64::from(r));
                let s = record_sequence(scene, seed, options)?;
                progress(&s);
                Ok(s)
            })
            .collect::<Result<Vec<Sequence>, ExperimentError>>()
    })?;
    let pushes: Vec<TrainingPush> = sequences.iter().flat_map(|s| s.training_pushes()).collect();
    let singles = pushes.iter().filter(|p| p.single).count();
    if singles == 0 || singles == pushes.len() {
        return Err(ExperimentError::NoTrainingData(format!(
            "{} pushes with evidence, {singles} of them on single items: training needs both \
             single-item and multi-item piles",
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
    let uninformative = model.uninformative_below(&pushes, options.min_per_label);
    let curves = curves(&sequences, &model, options.roc_pushes, options.threshold);
    model.training = Some(TrainingRecord {
        command: String::new(),
        seed: options.seed,
        scenes: options
            .scenes
            .iter()
            .map(|p| p.display().to_string())
            .collect(),
        sequences: sequences.len() as u32,
        pushes: pushes.len() as u32,
        single_pushes: singles as u32,
        threshold: options.threshold,
        auc: curves.iter().map(|c| round(c.auc, 4)).collect(),
    });
    let uninformative = uninformative
        .iter()
        .map(|c| format!("{c:?}").to_lowercase())
        .collect();
    Ok(Training {
        sequences,
        model,
        curves,
        uninformative,
        options: options.clone(),
    })
}

/// ROC curves of the cumulative ratio after 1 to `max_pushes` pushes.
pub fn curves(
    sequences: &[Sequence],
    model: &LikelihoodModel,
    max_pushes: usize,
    threshold: f64,
) -> Vec<Curve> {
    (1..=max_pushes)
        .map(|k| {
            let examples: Vec<Scored> = sequences
                .iter()
                .filter_map(|s| {
                    s.cumulative_ratio(model, k).map(|score| Scored {
                        score,
                        positive: s.single(),
                    })
                })
                .collect();
            let roc = Roc::new(&examples);
            Curve {
                pushes: k,
                auc: roc.auc(),
                at_threshold: Roc::at(&examples, threshold),
                roc,
                examples,
            }
        })
        .collect()
}

impl Training {
    /// The model file: a header saying how it was made, then the model with its record.
    pub fn model_file(&self, command: &str) -> String {
        let mut model = self.model.clone();
        if let Some(t) = &mut model.training {
            t.command = command.to_string();
        }
        let singles = self.sequences.iter().filter(|s| s.single()).count();
        let pushes: usize = self.sequences.iter().map(|s| s.samples.len()).sum();
        let unmoved: u32 = self.sequences.iter().map(|s| s.unmoved).sum();
        let cut = self
            .sequences
            .iter()
            .filter(|s| matches!(s.end, SequenceEnd::TopologyChange(_)))
            .count();
        let o = &self.options;
        let mut head = vec![
            "Likelihood model of pile's perception (paper Sec. V-D), fitted from simulated pushes by".into(),
            format!("  {command}"),
            String::new(),
            format!(
                "Push sequences of {}-{} pushes (the strategies' planner, up to {:.0} cm) on the \
                 pushed pile's largest unit,",
                o.pushes.0,
                o.pushes.1,
                o.max_push * 100.0
            ),
            format!(
                "{} per training scene, each pile dropped with its own seed: {} sequences, {singles} \
                 on single items.",
                o.repeats,
                self.sequences.len()
            ),
            format!(
                "{pushes} pushes gave evidence; {unmoved} moved nothing (no evidence) and {cut} \
                 sequences ended at a topology change (later pushes discarded)."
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
            "ROC of \"cumulative ratio > {}\" on these sequences (Fig. 7):",
            o.threshold
        ));
        for c in &self.curves {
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

    /// Every sequence as JSON, for a closer look.
    pub fn sequences_json(&self) -> String {
        serde_json::to_string_pretty(&self.sequences).expect("sequences serialise")
    }
}

/// Records one push sequence on `scene` dropped with `seed`, through the loop's own stages
/// (observe, plan, act, evaluate): only the choice of target and of the push differ.
pub fn record_sequence(
    scene: &Scene,
    seed: u64,
    options: &TrainOptions,
) -> Result<Sequence, ExperimentError> {
    let mut scene = scene.clone();
    scene.seed = seed;
    if let Some(d) = options.downscale {
        scene.camera.downscale = d;
    }
    let name = scene.name.clone();
    let mut robot = SimRobot::new(scene)?;
    let (lo, hi) = options.pushes;
    let planned = lo + (mix(seed, 1) % u64::from(hi - lo + 1)) as u32;
    let segment_params = SegmentParams::default();
    let mut evaluate_params = EvaluateParams::default();
    evaluate_params.rigid.seed = seed;
    evaluate_params.shape.seed = seed;
    let planner = PushPlanner::default();
    let mut sequence = Sequence {
        scene: name,
        seed,
        items: 0,
        planned,
        made: 0,
        unmoved: 0,
        samples: Vec::new(),
        end: SequenceEnd::Complete,
    };
    let mut now = observe(&mut robot, &segment_params)?;
    let Some(mut target) = now
        .scene
        .units
        .iter()
        .max_by_key(|u| u.point_count())
        .map(|u| u.id)
    else {
        sequence.end = SequenceEnd::Stopped("the pile shows no spatial unit".into());
        return Ok(sequence);
    };
    let pixels = &now.scene.unit(target).expect("a unit").cloud.pixels;
    sequence.items = robot.items_in_pixels(pixels, 0.05).len();
    let workspace = robot.workspace();
    let action = PushAction {
        unit: target,
        max_length: options.max_push,
        direction: Direction::Away,
        height: 0.02,
    };
    for k in 0..planned {
        let seed = mix(seed, u64::from(k) + 2);
        let plan = match cycle::plan_push(&planner, &now.scene, target, &action, &workspace, seed) {
            Ok(plan) => plan,
            Err(e) => {
                sequence.end = SequenceEnd::Stopped(e.to_string());
                break;
            }
        };
        if let Err(e) = cycle::push(&mut robot, &plan, &mut ()) {
            sequence.end = SequenceEnd::Stopped(e.to_string());
            break;
        }
        sequence.made += 1;
        let after = observe(&mut robot, &segment_params)?;
        let evidence = cycle::evaluate_push(
            &now,
            &after,
            target,
            PerceptionKind::Sparse,
            &evaluate_params,
            &mut (),
        )?;
        match &evidence.topology {
            Topology::Matched { after } => {
                if let (Some(best), Some(t)) = (evidence.best(), evidence.translation()) {
                    sequence.samples.push(PushSample {
                        translation: t,
                        rotation_deg: evidence.rotation_deg().unwrap_or(0.0),
                        match_fraction: best.match_fraction,
                    });
                }
                target = *after;
            }
            Topology::Unmoved { after } => {
                sequence.unmoved += 1;
                target = *after;
            }
            other => {
                sequence.end =
                    SequenceEnd::TopologyChange(format!("{} after push {}", other.symbol(), k + 1));
                break;
            }
        }
        now = after;
    }
    Ok(sequence)
}

fn observe(robot: &mut SimRobot, params: &SegmentParams) -> Result<Perceived, ExperimentError> {
    cycle::observe(robot, params, &mut ()).map_err(|e| match e {
        StageError::Robot(e) => e.into(),
        StageError::Perception(e) => e.into(),
        StageError::Plan(e) => ExperimentError::BadOption(e.to_string()),
    })
}

/// A well-mixed seed from a base and an index (SplitMix64's finaliser).
fn mix(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    (x * f).round() / f
}
