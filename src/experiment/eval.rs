//! Evaluation (paper Sec. VI): every strategy on every scene and seed, in parallel, each
//! episode scored by ground truth; the results feed Table II, the CSV and JSON files and the
//! figures (see `report` and `plots`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::error::ExperimentError;
use super::{GraspRecord, Scoring, Summary};
use crate::eval::Interpreter;
use crate::framework::{
    EpisodeOptions, JsonLines, Observer, Observers, StageSeconds, Timings, run_episode,
};
use crate::perception::LikelihoodModel;
use crate::robot::sim::{Scene, SimRobot};

/// What to run.
#[derive(Debug, Clone)]
pub struct EvalOptions {
    /// Scene files.
    pub scenes: Vec<PathBuf>,
    /// Seeds; each scene is dropped and each episode run with each of them.
    pub seeds: Vec<u64>,
    /// Episodes run at once.
    pub jobs: usize,
    /// Most cycles per episode.
    pub max_cycles: u32,
    /// Camera downscale (1 = 640 x 480), or the scene's own.
    pub downscale: Option<u32>,
    /// The likelihood model (default: the shipped `models/likelihood.toml`).
    pub model: Option<LikelihoodModel>,
    /// Where to write each episode's JSON-lines trace and final arrangement picture
    /// (`traces/` and `arrangements/` below it); `None` keeps nothing but the results.
    pub out: Option<PathBuf>,
    /// Only this slice of the episode list (`pile eval --shard K/N`; see `shard`).
    pub shard: Option<super::shard::Shard>,
    /// Also write each episode's HTML report into `reports/` below `out`
    /// (`pile eval --reports`; see [`crate::report`]). Reports change no result.
    pub reports: bool,
}

/// One episode's scored result, as `results.json` holds it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeRecord {
    /// Strategy name.
    pub strategy: String,
    /// Scene name.
    pub scene: String,
    /// Seed of the pile drop and of the episode.
    pub seed: u64,
    /// The Table II rows, with the keys of `pile run --json`.
    pub summary: Summary,
    /// Every grasp with its Table I class.
    pub grasps: Vec<GraspRecord>,
    /// The scene's item names, indexed by the item ids of `grasps` (the drop order, which
    /// the seed shuffles), so that a grasp's items can be named.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub items: Vec<String>,
    /// Wall time of the episode, seconds (not part of any table: it depends on the machine).
    #[serde(default)]
    pub wall_seconds: f64,
    /// Wall-clock seconds per stage of the loop (observe, segment, decide, push, grasp,
    /// evaluate), summed over the episode: like `wall_seconds`, machine-dependent and the
    /// only other field that differs between two runs of the same episode.
    #[serde(default)]
    pub timings: StageSeconds,
    /// Why the episode failed (an error or a panic), when it did: its summary is then empty,
    /// with `end = "failed"`, and the tables leave it out of their sums and list it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl EpisodeRecord {
    /// The record of an episode that failed with `error` before it could be scored.
    pub fn failed(strategy: &str, scene: &str, seed: u64, error: String) -> EpisodeRecord {
        EpisodeRecord {
            strategy: strategy.to_string(),
            scene: scene.to_string(),
            seed,
            summary: Summary {
                end: crate::vocab::EndReason::Failed,
                ..Summary::default()
            },
            grasps: Vec::new(),
            items: Vec::new(),
            wall_seconds: 0.0,
            timings: StageSeconds::default(),
            error: Some(error),
        }
    }
}

/// The message of a caught panic.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let text = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into());
    format!("panicked: {text}")
}

/// Every episode of an evaluation, in strategy, scene, seed order.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Results {
    /// The episodes.
    pub episodes: Vec<EpisodeRecord>,
}

impl Results {
    /// Reads a `results.json`.
    pub fn load(path: &Path) -> Result<Results, ExperimentError> {
        let text = std::fs::read_to_string(path).map_err(|e| ExperimentError::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| ExperimentError::BadFile {
            path: path.to_path_buf(),
            problem: e.to_string(),
        })
    }

    /// Strategy names in first-seen order.
    pub fn strategies(&self) -> Vec<&str> {
        first_seen(self.episodes.iter().map(|e| e.strategy.as_str()))
    }

    /// Scene names in first-seen order.
    pub fn scenes(&self) -> Vec<&str> {
        first_seen(self.episodes.iter().map(|e| e.scene.as_str()))
    }

    /// The scored episodes of one strategy on one scene (failed ones left out).
    pub fn cell<'a>(
        &'a self,
        strategy: &'a str,
        scene: &'a str,
    ) -> impl Iterator<Item = &'a EpisodeRecord> + 'a {
        self.episodes
            .iter()
            .filter(move |e| e.strategy == strategy && e.scene == scene && e.error.is_none())
    }

    /// The episodes that failed.
    pub fn failed(&self) -> impl Iterator<Item = &EpisodeRecord> {
        self.episodes.iter().filter(|e| e.error.is_some())
    }
}

fn first_seen<'a>(names: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut seen: Vec<&str> = Vec::new();
    for n in names {
        if !seen.contains(&n) {
            seen.push(n);
        }
    }
    seen
}

/// Parses a seed range: `A..B` (inclusive, like the CLI's `--seeds 1..5`) or one seed.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, String> {
    let bad = || format!("`{text}` is not a seed range: write A..B (inclusive) or one seed");
    let number = |s: &str| s.trim().parse::<u64>().map_err(|_| bad());
    match text.split_once("..") {
        Some((a, b)) => {
            let b = b.strip_prefix('=').unwrap_or(b);
            let (a, b) = (number(a)?, number(b)?);
            if a > b {
                return Err(format!("`{text}`: the first seed is above the last"));
            }
            if b - a >= 10_000 {
                return Err(format!("`{text}`: more than 10000 seeds"));
            }
            Ok((a..=b).collect())
        }
        None => Ok(vec![number(text)?]),
    }
}

/// Runs every strategy on every scene and seed. `progress` is called after each episode
/// (from worker threads, in completion order); the results come back in plan order. An
/// episode that fails (an error or a panic) is recorded as failed, with its error, and the
/// others still run.
pub fn run_all(
    strategies: &[Interpreter<'_>],
    options: &EvalOptions,
    progress: &(dyn Fn(&EpisodeRecord) + Sync),
) -> Result<Results, ExperimentError> {
    let mut names: Vec<&str> = Vec::new();
    for s in strategies {
        let name = s.strategy().name.as_str();
        if names.contains(&name) {
            return Err(ExperimentError::BadOption(format!(
                "two strategies are named `{name}`: each column of the table needs its own name"
            )));
        }
        names.push(name);
    }
    if options.seeds.is_empty() {
        return Err(ExperimentError::BadOption("no seeds given".into()));
    }
    if let Some(d) = options.downscale
        && ![1, 2, 4].contains(&d)
    {
        return Err(ExperimentError::BadOption(format!(
            "downscale must be 1, 2 or 4, not {d}"
        )));
    }
    let scenes = super::load_scenes(&options.scenes)?;
    if let Some(out) = &options.out {
        let reports = options.reports.then_some("reports");
        for dir in ["traces", "arrangements"].into_iter().chain(reports) {
            let d = out.join(dir);
            std::fs::create_dir_all(&d).map_err(|e| ExperimentError::io(&d, e))?;
        }
    }
    let mut plan = Vec::new();
    for s in strategies {
        for scene in &scenes {
            for &seed in &options.seeds {
                plan.push((s, scene, seed));
            }
        }
    }
    if let Some(shard) = options.shard {
        plan = shard.slice(plan);
    }
    let pool = super::pool(options.jobs)?;
    let episodes = pool.install(|| {
        plan.par_iter()
            .map(|&(interp, scene, seed)| {
                let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run_one(interp, scene, seed, options)
                }));
                let failed = |error| {
                    EpisodeRecord::failed(&interp.strategy().name, &scene.name, seed, error)
                };
                let record = match run {
                    Ok(Ok(record)) => record,
                    Ok(Err(e)) => failed(e.to_string()),
                    Err(payload) => failed(panic_message(&*payload)),
                };
                progress(&record);
                record
            })
            .collect::<Vec<_>>()
    });
    Ok(Results { episodes })
}

/// One episode: the scene dropped with `seed`, the strategy run on it to the end.
pub fn run_one(
    interp: &Interpreter<'_>,
    scene: &Scene,
    seed: u64,
    options: &EvalOptions,
) -> Result<EpisodeRecord, ExperimentError> {
    let start = Instant::now();
    let mut scene = scene.clone();
    scene.seed = seed;
    if let Some(d) = options.downscale {
        scene.camera.downscale = d;
    }
    let scene_name = scene.name.clone();
    let strategy = interp.strategy().name.clone();
    let mut robot = SimRobot::new(scene)?;
    let mut episode = EpisodeOptions::for_strategy(interp, seed);
    episode.max_cycles = options.max_cycles;
    if let Some(m) = &options.model {
        episode.model = m.clone();
    }
    let stem = format!("{strategy}-{scene_name}-{seed}");
    let mut scoring = Scoring::default();
    let mut timings = Timings::default();
    let mut report =
        (options.reports && options.out.is_some()).then(crate::report::Report::default);
    let mut watch = Watch {
        scoring: &mut scoring,
        timings: &mut timings,
        report: report.as_mut(),
    };
    let result = match &options.out {
        Some(out) => {
            let path = out.join("traces").join(format!("{stem}.jsonl"));
            let file = crate::output::AtomicFile::create(&path, &[])?;
            let mut sink = JsonLines::new(file);
            let result = run(
                interp,
                &mut robot,
                &episode,
                &scene_name,
                &mut watch,
                &mut sink,
            )
            .map_err(|e| ExperimentError::io(&path, e))?;
            sink.into_inner().commit()?;
            result
        }
        None => run(
            interp,
            &mut robot,
            &episode,
            &scene_name,
            &mut watch,
            &mut (),
        )
        .map_err(|e| ExperimentError::io("(trace)", e))?,
    };
    if let Some(out) = &options.out {
        let path = out.join("arrangements").join(format!("{stem}.png"));
        let arrangement = robot.render_arrangement();
        crate::output::save_png(&path, &arrangement, &[])?;
        if let Some(report) = &report {
            let name = crate::report::index::file_name(&strategy, &scene_name, seed);
            report.write(&out.join("reports").join(name), Some(&arrangement), &[])?;
        }
    }
    Ok(EpisodeRecord {
        strategy,
        scene: scene_name,
        seed,
        summary: result.summary,
        grasps: scoring.grasps,
        items: robot.world().items.iter().map(|i| i.name.clone()).collect(),
        wall_seconds: start.elapsed().as_secs_f64(),
        timings: timings.seconds(),
        error: None,
    })
}

/// The observers of every episode: scoring, the wall time per stage, and the report.
struct Watch<'a> {
    scoring: &'a mut Scoring,
    timings: &'a mut Timings,
    report: Option<&'a mut crate::report::Report>,
}

fn run(
    interp: &Interpreter<'_>,
    robot: &mut SimRobot,
    options: &EpisodeOptions,
    scene: &str,
    watch: &mut Watch<'_>,
    sink: &mut dyn Observer,
) -> std::io::Result<crate::framework::EpisodeResult> {
    // Scoring first: the trace sink then sees the grasps' truth and the lost items.
    let mut observers = Observers::new(vec![&mut *watch.scoring, &mut *watch.timings, sink]);
    if let Some(report) = watch.report.as_deref_mut() {
        observers = observers.with(report);
    }
    run_episode(interp, robot, options, scene, &mut observers)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_ranges_are_inclusive_and_checked() {
        assert_eq!(parse_seeds("1..5").unwrap(), vec![1, 2, 3, 4, 5]);
        assert_eq!(parse_seeds("3..=4").unwrap(), vec![3, 4]);
        assert_eq!(parse_seeds("7").unwrap(), vec![7]);
        assert!(parse_seeds("5..1").unwrap_err().contains("above"));
        assert!(parse_seeds("a..b").unwrap_err().contains("A..B"));
        assert!(parse_seeds("0..20000").is_err());
    }
}
