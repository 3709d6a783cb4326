//! `pile run FILE --scene F`: a strategy on a simulated pile or a ROS 2 robot, end to end,
//! with its trace, pictures and summary.

use std::io;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use pile::experiment::Scoring;
use pile::framework::trace::{render as render_event, render_explained};
use pile::framework::{
    DEFAULT_MAX_CYCLES, EpisodeOptions, Event, JsonLines, Observer, Observers, StrategySource,
    Timings, run_episode_watched,
};
use pile::robot::Robot;
use pile::robot::ros2::{Ros2Config, Ros2Robot};
use pile::robot::sim::{Scene, SimRobot};
use pile::vocab::EndReason;

use super::output::{downscale, exit, fail, interpreter, load};
use super::pictures::Pictures;
use super::record;

/// Which robot `pile run` drives.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RobotKind {
    /// The simulator, in this process (needs `--scene`).
    Sim,
    /// A ROS 2 robot (a PR2 by default; `--robot-config` for others and `pile serve-sim`).
    Ros2,
}

/// `pile run`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The strategy file.
    pub file: PathBuf,
    /// The strategy's name (default: the file's only strategy).
    #[arg(long)]
    pub strategy: Option<String>,
    /// The scene file (TOML); with `--robot ros2`, optional: the scene being served (its name
    /// and workspace).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The robot: the simulator in this process, or a ROS 2 robot.
    #[arg(long, value_enum, default_value_t = RobotKind::Sim)]
    pub robot: RobotKind,
    /// Robot configuration (TOML): topics, actions, timeouts, workspace, camera pose.
    #[arg(long)]
    pub robot_config: Option<PathBuf>,
    /// Seed of the pile and of every random choice (default: the scene's; with `--robot ros2`
    /// and no scene, 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override a param: `--set ratio=4.0`.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Write the trace as JSON lines to this file.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Write a picture of every decision and of the final scene here.
    #[arg(long)]
    pub images: Option<PathBuf>,
    /// Write the episode as one self-contained HTML page: the settled pile, a timeline of
    /// cycles (pictures, captions, evidence), the ratio plot and the summary.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
    /// Explain every decision in the readable trace: each clause and each part of its
    /// condition with its value, and what `select` compared.
    #[arg(long, conflicts_with = "quiet")]
    pub explain: bool,
    /// Read the strategy file again before every decision: a version that checks clean is
    /// used from then on (a `reload` event), one that does not is reported and ignored.
    #[arg(long)]
    pub watch: bool,
    /// A progress bar instead of the readable trace.
    #[arg(long)]
    pub quiet: bool,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Most interaction cycles.
    #[arg(long, default_value_t = DEFAULT_MAX_CYCLES)]
    pub max_cycles: u32,
    /// Camera resolution divisor (1: 640 x 480, 2: 320 x 240, 4: 160 x 120).
    #[arg(long)]
    pub downscale: Option<u32>,
    /// The likelihood model (TOML, as `pile train` writes it; default: the shipped one).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Record the episode as an MCAP file in the rosbag2 layout (images, camera info, pose,
    /// trace, markers), for Foxglove, `ros2 bag` and `rosbags`.
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
}

/// The robot of one run.
enum Backend {
    Sim(Box<SimRobot>),
    Ros2(Box<Ros2Robot>),
}

impl Backend {
    fn robot(&mut self) -> &mut dyn Robot {
        match self {
            Backend::Sim(r) => r.as_mut(),
            Backend::Ros2(r) => r.as_mut(),
        }
    }
}

/// A scene file with `--seed` and `--downscale` applied.
pub fn scene(path: &Path, seed: Option<u64>, scale: Option<u32>) -> Result<Scene, ExitCode> {
    let found = super::shipped::scene(path);
    let mut scene = Scene::load(&found).map_err(|e| {
        if found.exists() {
            fail(&e)
        } else {
            let names = super::shipped::scene_names();
            fail(&format!("{e} (the shipped scenes, by name: {names})"))
        }
    })?;
    if let Some(seed) = seed {
        scene.seed = seed;
    }
    if let Some(d) = downscale(scale)? {
        scene.camera.downscale = d;
    }
    Ok(scene)
}

/// The robot `args` asks for, the loop's seed and the scene name for the trace.
fn backend(args: &Args) -> Result<(Backend, u64, String), ExitCode> {
    match args.robot {
        RobotKind::Sim => {
            let Some(path) = &args.scene else {
                return Err(fail(&"--robot sim needs --scene FILE"));
            };
            let scene = scene(path, args.seed, args.downscale)?;
            let (seed, name) = (scene.seed, scene.name.clone());
            let robot = SimRobot::new(scene).map_err(|e| fail(&e))?;
            Ok((Backend::Sim(Box::new(robot)), seed, name))
        }
        RobotKind::Ros2 => {
            if args.downscale.is_some() {
                return Err(fail(
                    &"--downscale is the simulator's camera; with --robot ros2 give it to `pile serve-sim`",
                ));
            }
            let mut config = match &args.robot_config {
                Some(path) => Ros2Config::load(path).map_err(|e| fail(&e))?,
                None => Ros2Config::pr2(),
            };
            // The scene being served, if named: its name, seed and workspace (serve-sim guards
            // the scene's workspace, so the loop must crop and plan in the same one).
            let (seed, name) = match &args.scene {
                Some(path) => {
                    let scene = scene(path, args.seed, None)?;
                    config.workspace = scene.workspace;
                    (scene.seed, scene.name)
                }
                None => (args.seed.unwrap_or(0), "ros2".to_string()),
            };
            let robot = Ros2Robot::connect(config).map_err(|e| fail(&e))?;
            Ok((Backend::Ros2(Box::new(robot)), seed, name))
        }
    }
}

/// Prints the readable trace, or a progress bar with `--quiet`, and keeps the JSON lines.
struct Console {
    text: bool,
    explain: bool,
    to_stderr: bool,
    bar: Option<indicatif::ProgressBar>,
    jsonl: Option<JsonLines<pile::output::AtomicFile>>,
    /// The message of the error that ended the episode.
    error: Option<String>,
}

impl Observer for Console {
    fn event(&mut self, event: &Event) -> io::Result<()> {
        if let Some(j) = &mut self.jsonl {
            j.event(event)?;
        }
        if let Event::Error { message, .. } = event {
            self.error = Some(message.trim_end().to_string());
        }
        if self.text {
            let line = if self.explain {
                render_explained(event)
            } else {
                render_event(event)
            };
            if self.to_stderr {
                eprint!("{line}");
            } else {
                print!("{line}");
            }
        }
        if let Some(bar) = &self.bar {
            match event {
                Event::Observe { cycle, units, .. } => {
                    bar.set_position(u64::from(*cycle));
                    bar.set_message(format!("{} units", units.len()));
                }
                Event::End { .. } => bar.finish_and_clear(),
                _ => {}
            }
        }
        Ok(())
    }
}

/// `pile run --json`: the summary's deterministic keys, then the wall-clock seconds per
/// stage in their own object (they alone differ between two runs of one episode).
#[derive(serde::Serialize)]
struct RunJson<'a> {
    #[serde(flatten)]
    summary: &'a pile::framework::Summary,
    timings: pile::framework::StageSeconds,
}

pub fn run(args: &Args) -> ExitCode {
    exit(try_run(args))
}

fn try_run(args: &Args) -> Result<ExitCode, ExitCode> {
    pile::framework::interrupt::install().map_err(|e| fail(&format!("signal handlers: {e}")))?;
    let program = load(&args.file)?;
    let interp = interpreter(&program, &args.file, args.strategy.as_deref(), &args.set)?;
    let model = match &args.model {
        Some(path) => Some(pile::perception::LikelihoodModel::load(path).map_err(|e| fail(&e))?),
        None => None,
    };
    let (mut backend, seed, name) = backend(args)?;
    let mut options = EpisodeOptions::for_strategy(&interp, seed);
    options.max_cycles = args.max_cycles;
    if let Some(m) = model {
        options.model = m;
    }
    // Outputs are written beside their paths and renamed at the end; never over an input.
    let inputs: Vec<&Path> = [
        Some(args.file.as_path()),
        args.scene.as_deref(),
        args.robot_config.as_deref(),
        args.model.as_deref(),
    ]
    .into_iter()
    .flatten()
    .collect();
    let jsonl = match &args.trace {
        Some(path) => {
            let file = pile::output::AtomicFile::create(path, &inputs).map_err(|e| fail(&e))?;
            Some(JsonLines::new(file))
        }
        None => None,
    };
    let bar = args.quiet.then(|| {
        let bar = indicatif::ProgressBar::new(u64::from(args.max_cycles));
        bar.set_style(
            indicatif::ProgressStyle::with_template("{spinner} cycle {pos} {msg} [{elapsed}]")
                .expect("template"),
        );
        bar
    });
    let mut console = Console {
        text: !args.quiet,
        explain: args.explain,
        to_stderr: args.json,
        bar,
        jsonl,
        error: None,
    };
    let mut pictures = match &args.images {
        Some(dir) => {
            pile::output::check_target(&dir.join("final.png"), &inputs).map_err(|e| fail(&e))?;
            std::fs::create_dir_all(dir).map_err(|e| fail(&format!("{}: {e}", dir.display())))?;
            Some(Pictures::new(dir.clone()))
        }
        None => None,
    };
    let mut report = match &args.report {
        Some(path) => {
            pile::output::check_target(path, &inputs).map_err(|e| fail(&e))?;
            Some(pile::report::Report::default())
        }
        None => None,
    };
    let mut recording = match &args.record {
        Some(path) => Some(record::recorder(path, args.robot_config.as_deref())?),
        None => None,
    };
    let mut scoring = Scoring::default();
    let mut timings = Timings::default();
    let mut observers = Observers::new(vec![&mut scoring, &mut timings, &mut console]);
    if let Some(p) = &mut pictures {
        observers = observers.with(p);
    }
    if let Some(r) = &mut report {
        observers = observers.with(r);
    }
    if let Some(r) = &mut recording {
        observers = observers.with(r);
    }
    let mut watch = args.watch.then(|| super::watch::FileWatch {
        path: args.file.clone(),
        strategy: interp.strategy().name.clone(),
        set: args.set.clone(),
        seen: StrategySource::of(&interp).hash,
        unreadable: false,
    });
    let reloader: &mut dyn pile::framework::Reloader = match &mut watch {
        Some(w) => w,
        None => &mut (),
    };
    let robot = backend.robot();
    let result = run_episode_watched(&interp, robot, &options, &name, &mut observers, reloader)
        .map_err(|e| fail(&format!("writing the trace: {e}")))?;
    drop(observers);
    if let Some(jsonl) = console.jsonl.take() {
        jsonl.into_inner().commit().map_err(|e| fail(&e))?;
    }
    if let Some(p) = &pictures {
        if let Some(e) = &p.error {
            eprintln!("warning: pictures: {e}");
        }
        if let Some(last) = &result.last_observation {
            let path = p.dir.join("final.png");
            let picture = pile::framework::pictures::units(&last.observation, &last.scene);
            let caption = [format!("the final scene: {} units", last.scene.units.len())];
            let picture =
                pile::framework::pictures::annotated(&picture, &last.scene, None, &caption);
            if let Err(e) = pile::output::save_png(&path, &picture, &[]) {
                eprintln!("warning: {}: {e}", path.display());
            }
        }
        if let Backend::Sim(robot) = &mut backend {
            let path = p.dir.join("arrangement.png");
            if let Err(e) = pile::output::save_png(&path, &robot.render_arrangement(), &[]) {
                eprintln!("warning: {}: {e}", path.display());
            }
        }
    }
    if let (Some(r), Some(path)) = (&report, &args.report) {
        let arrangement = match &mut backend {
            Backend::Sim(robot) => Some(robot.render_arrangement()),
            Backend::Ros2(_) => None,
        };
        r.write(path, arrangement.as_ref(), &inputs)
            .map_err(|e| fail(&e))?;
    }
    let s = &result.summary;
    if args.json {
        let json = RunJson {
            summary: s,
            timings: timings.seconds(),
        };
        println!("{}", serde_json::to_string(&json).expect("json"));
    } else {
        println!("\n{}", pile::framework::summary_table(s));
        eprintln!("wall time per stage: {timings}");
    }
    if let Some(e) = &console.error
        && !(console.text && console.to_stderr)
    {
        // The failure that ended the episode, also where scripts look for it.
        eprintln!("error: {e}");
    }
    if let Some(r) = recording {
        record::finish(r, Some(s.cycles))?;
    }
    Ok(
        if matches!(s.end, EndReason::Error | EndReason::Interrupted) {
            ExitCode::FAILURE
        } else {
            ExitCode::SUCCESS
        },
    )
}
