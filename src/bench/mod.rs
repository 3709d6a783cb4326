//! `pile bench`: the standard benchmark. Real runs of the real stages: per scene, the pile
//! is dropped and settled once per seed, rendered a few times, and a fixed strategy runs a
//! few cycles on it, every stage call timed ([`StageSamples`]); then segmentation on the
//! real clouds when they are present. The report holds per-stage medians, never a fixed
//! number; what it means on a loaded machine is said in docs/performance.md.

mod report;
pub mod samples;

use std::path::{Path, PathBuf};
use std::time::Instant;

pub use report::{BenchReport, CloudBench, EpisodeBench, Figure, RealBench, SceneBench};
pub use samples::{Measure, Samples, StageSamples};

use crate::eval::Interpreter;
use crate::experiment::ExperimentError;
use crate::framework::{EpisodeOptions, run_episode};
use crate::perception::{SegmentParams, load_observation, segment};
use crate::robot::sim::{Scene, SimRobot};

/// The real clouds segmented when the real data is present (below its `pcl/`).
pub const REAL_CLOUDS: [&str; 2] = [
    "milk_cartoon_all_small_clorox.pcd",
    "table_scene_mug_stereo_textured.pcd",
];

/// What to run.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Scene files.
    pub scenes: Vec<PathBuf>,
    /// Seeds 1..=repeats per scene (one settle and one episode each), renders per seed, and
    /// segmentations per real cloud.
    pub repeats: u32,
    /// Cycles of each episode.
    pub cycles: u32,
    /// Camera downscale (1 = 640 x 480), or the scene's own.
    pub downscale: Option<u32>,
    /// The real data directory, or why there is none (reported so).
    pub real_data: Result<PathBuf, String>,
}

/// Runs the benchmark with the strategy `interp`; `progress` hears what is being measured.
pub fn run(
    interp: &Interpreter<'_>,
    options: &BenchOptions,
    progress: &dyn Fn(&str),
) -> Result<BenchReport, ExperimentError> {
    if options.repeats == 0 || options.cycles == 0 {
        return Err(ExperimentError::BadOption(
            "--repeats and --cycles must be at least 1".into(),
        ));
    }
    if let Some(d) = options.downscale
        && ![1, 2, 4].contains(&d)
    {
        return Err(ExperimentError::BadOption(format!(
            "downscale must be 1, 2 or 4, not {d}"
        )));
    }
    let scenes = options
        .scenes
        .iter()
        .map(|p| Scene::load(p).map_err(ExperimentError::from))
        .collect::<Result<Vec<_>, _>>()?;
    let load_before = report::load_average();
    let mut out = Vec::new();
    for scene in scenes {
        progress(&format!("scene {}", scene.name));
        out.push(bench_scene(interp, scene, options)?);
    }
    let real = match &options.real_data {
        Ok(dir) => {
            progress("real clouds");
            bench_real(dir, options.repeats)?
        }
        Err(why) => RealBench::absent(why),
    };
    Ok(BenchReport {
        strategy: interp.strategy().name.clone(),
        threads: rayon::current_num_threads(),
        opencv_threads: opencv::core::get_num_threads().unwrap_or(0),
        repeats: options.repeats,
        cycles: options.cycles,
        load: [load_before, report::load_average()],
        scenes: out,
        real,
    })
}

/// One scene: settle, render and a short episode per seed.
fn bench_scene(
    interp: &Interpreter<'_>,
    mut scene: Scene,
    options: &BenchOptions,
) -> Result<SceneBench, ExperimentError> {
    if let Some(d) = options.downscale {
        scene.camera.downscale = d;
    }
    let mut settle = Samples::default();
    let mut render = Samples::default();
    let mut watch = StageSamples::default();
    let mut episodes = Vec::new();
    let (mut size, mut items) = ((0, 0), 0);
    for seed in 1..=u64::from(options.repeats) {
        let mut seeded = scene.clone();
        seeded.seed = seed;
        let mut robot = settle.time(|| SimRobot::new(seeded))?;
        items = robot.world().items.len();
        for _ in 0..options.repeats {
            // A whole frame: the loop's observe reuses the previous frame's rays.
            robot.world_mut().render_cache = Default::default();
            let (obs, _) = render.time(|| robot.world_mut().render_with_truth());
            size = (obs.intrinsics.width, obs.intrinsics.height);
        }
        let mut episode = EpisodeOptions::for_strategy(interp, seed);
        episode.max_cycles = options.cycles;
        watch.next_episode();
        let start = Instant::now();
        let result = run_episode(interp, &mut robot, &episode, &scene.name, &mut watch)
            .map_err(|e| ExperimentError::io("(trace)", e))?;
        episodes.push(EpisodeBench {
            seed,
            cycles: result.summary.cycles,
            end: result.summary.end.to_string(),
            wall_ms: start.elapsed().as_secs_f64() * 1e3,
        });
    }
    let figures = Measure::all()
        .into_iter()
        .map(|m| {
            let samples = match m {
                Measure::Settle => &settle,
                Measure::Render => &render,
                Measure::Stage(s) => watch.stage(s),
                Measure::Cycle => &watch.cycles,
            };
            Figure::of(m.name(), samples)
        })
        .collect();
    Ok(SceneBench {
        scene: scene.name.clone(),
        items,
        width: size.0,
        height: size.1,
        figures,
        episodes,
    })
}

/// Segmentation of each real cloud, `repeats` times (the loop's parameters, no workspace).
fn bench_real(dir: &Path, repeats: u32) -> Result<RealBench, ExperimentError> {
    let params = SegmentParams::default();
    let mut clouds = Vec::new();
    for name in REAL_CLOUDS {
        let path = dir.join("pcl").join(name);
        if !path.is_file() {
            clouds.push(CloudBench::missing(name, &path));
            continue;
        }
        let bad = |problem: String| ExperimentError::BadFile {
            path: path.clone(),
            problem,
        };
        let obs = load_observation(&path).map_err(|e| bad(e.to_string()))?;
        let mut samples = Samples::default();
        let mut units = 0;
        for _ in 0..repeats {
            let scene = samples
                .time(|| segment(&obs, &params))
                .map_err(|e| bad(e.to_string()))?;
            units = scene.units.len();
        }
        clouds.push(CloudBench {
            cloud: name.to_string(),
            width: obs.intrinsics.width,
            height: obs.intrinsics.height,
            units: Some(units),
            segment: Figure::of("segment", &samples),
            missing: None,
        });
    }
    Ok(RealBench {
        dir: Some(dir.display().to_string()),
        absent: None,
        clouds,
    })
}
