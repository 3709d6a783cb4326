//! `pile run` and `pile demo`: a strategy on a simulated pile or a ROS 2 robot, end to end;
//! `pile serve-sim`: the simulator served as a ROS 2 robot.

use std::io;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use pile::framework::trace::render as render_event;
use pile::framework::{
    EpisodeOptions, Event, JsonLines, Observer, Planned, TraceSink, run_episode,
};
use pile::observation::Observation;
use pile::perception::{self, SceneState};
use pile::robot::Robot;
use pile::robot::ros2::{Ros2Config, Ros2Robot, ServeOptions, ServeStop, SimServer};
use pile::robot::sim::{Scene, SimRobot};

use super::{RunArgs, interpreter, load};

/// Which robot `pile run` drives.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum RobotKind {
    /// The simulator, in this process (needs `--scene`).
    Sim,
    /// A ROS 2 robot (a PR2 by default; `--robot-config` for others and `pile serve-sim`).
    Ros2,
}

/// `pile serve-sim`'s arguments.
#[derive(clap::Args)]
pub(super) struct ServeArgs {
    /// The scene file (TOML).
    #[arg(long)]
    scene: PathBuf,
    /// Seed of the pile and of the sensor noise (default: the scene's).
    #[arg(long)]
    seed: Option<u64>,
    /// Stop after this many requests (captures and goals).
    #[arg(long)]
    max_requests: Option<u64>,
    /// Stop after this many seconds of wall time.
    #[arg(long)]
    max_seconds: Option<f64>,
    /// Camera resolution divisor (1: 640 x 480, 2: 320 x 240, 4: 160 x 120).
    #[arg(long)]
    downscale: Option<u32>,
    /// Robot configuration (TOML) with the names and domain to serve under (default: the
    /// `serve-sim` preset, domain from ROS_DOMAIN_ID).
    #[arg(long)]
    robot_config: Option<PathBuf>,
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

fn fail(e: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::FAILURE
}

/// A scene file with `--seed` and `--downscale` applied.
fn scene(path: &Path, seed: Option<u64>, downscale: Option<u32>) -> Result<Scene, ExitCode> {
    let mut scene = Scene::load(path).map_err(|e| fail(&e))?;
    if let Some(seed) = seed {
        scene.seed = seed;
    }
    if let Some(d) = downscale {
        if ![1, 2, 4].contains(&d) {
            return Err(fail(&"--downscale must be 1, 2 or 4"));
        }
        scene.camera.downscale = d;
    }
    Ok(scene)
}

/// The robot `args` asks for, the loop's seed and the scene name for the trace.
fn backend(args: &RunArgs) -> Result<(Backend, u64, String), ExitCode> {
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
    to_stderr: bool,
    bar: Option<indicatif::ProgressBar>,
    jsonl: Option<JsonLines<pile::output::AtomicFile>>,
    /// The message of the error that ended the episode.
    error: Option<String>,
}

impl TraceSink for Console {
    fn record(&mut self, event: &Event) -> io::Result<()> {
        if let Some(j) = &mut self.jsonl {
            j.record(event)?;
        }
        if let Event::Error { message, .. } = event {
            self.error = Some(message.trim_end().to_string());
        }
        if self.text {
            let line = render_event(event);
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

/// Writes a picture of every decision: the units tinted, the target in red, the push or
/// grasp drawn.
struct Pictures {
    dir: PathBuf,
    error: Option<String>,
}

impl Observer for Pictures {
    fn decided(
        &mut self,
        cycle: u32,
        obs: &Observation,
        scene: &SceneState,
        target: perception::UnitId,
        plan: &Planned,
    ) {
        let path = self.dir.join(format!("cycle_{cycle:03}.png"));
        if let Err(e) = pile::framework::pictures::decision(obs, scene, target, plan).save(&path) {
            self.error.get_or_insert(format!("{}: {e}", path.display()));
        }
    }
}

pub(super) fn run(args: &RunArgs) -> ExitCode {
    match try_run(args) {
        Ok(code) => code,
        Err(code) => code,
    }
}

fn try_run(args: &RunArgs) -> Result<ExitCode, ExitCode> {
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
        to_stderr: args.json,
        bar,
        jsonl,
        error: None,
    };
    let mut pictures = match &args.images {
        Some(dir) => {
            pile::output::check_target(&dir.join("final.png"), &inputs).map_err(|e| fail(&e))?;
            std::fs::create_dir_all(dir).map_err(|e| fail(&format!("{}: {e}", dir.display())))?;
            Some(Pictures {
                dir: dir.clone(),
                error: None,
            })
        }
        None => None,
    };
    let observer: &mut dyn Observer = match &mut pictures {
        Some(p) => p,
        None => &mut (),
    };
    let result = run_episode(
        &interp,
        backend.robot(),
        &options,
        &name,
        &mut console,
        observer,
    )
    .map_err(|e| fail(&format!("writing the trace: {e}")))?;
    if let Some(jsonl) = console.jsonl.take() {
        jsonl.into_inner().commit().map_err(|e| fail(&e))?;
    }
    if let Some(p) = &pictures {
        if let Some(e) = &p.error {
            eprintln!("warning: pictures: {e}");
        }
        if let Some((obs, scene)) = &result.last_observation {
            let path = p.dir.join("final.png");
            if let Err(e) = pile::framework::pictures::units(obs, scene).save(&path) {
                eprintln!("warning: {}: {e}", path.display());
            }
        }
        if let Backend::Sim(robot) = &mut backend {
            let path = p.dir.join("arrangement.png");
            if let Err(e) = robot.render_arrangement().save(&path) {
                eprintln!("warning: {}: {e}", path.display());
            }
        }
    }
    let s = &result.summary;
    if args.json {
        println!("{}", serde_json::to_string(s).expect("json"));
    } else {
        println!("\n{}", pile::framework::summary_table(s));
        eprintln!("wall time per stage: {}", result.timings);
    }
    if let Some(e) = &console.error
        && !(console.text && console.to_stderr)
    {
        // The failure that ended the episode, also where scripts look for it.
        eprintln!("error: {e}");
    }
    Ok(if s.end == "error" || s.end == "interrupted" {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// `pile serve-sim`: builds the scene, prints one `serve-sim: ready` line, serves until a limit.
pub(super) fn serve_sim(args: &ServeArgs) -> ExitCode {
    match try_serve_sim(args) {
        Ok(code) | Err(code) => code,
    }
}

fn try_serve_sim(args: &ServeArgs) -> Result<ExitCode, ExitCode> {
    let names = match &args.robot_config {
        Some(path) => Ros2Config::load(path).map_err(|e| fail(&e))?,
        None => Ros2Config::serve_sim(),
    };
    let max_duration = match args.max_seconds {
        Some(s) => Some(
            std::time::Duration::try_from_secs_f64(s)
                .ok()
                .filter(|d| !d.is_zero())
                .ok_or_else(|| fail(&format!("--max-seconds {s}: give a positive number")))?,
        ),
        None => None,
    };
    let scene = scene(&args.scene, args.seed, args.downscale)?;
    let (name, seed) = (scene.name.clone(), scene.seed);
    let sim = SimRobot::new(scene).map_err(|e| fail(&e))?;
    let items = sim.items().len();
    let k = sim.world().camera.intrinsics;
    let options = ServeOptions {
        names,
        max_requests: args.max_requests,
        max_duration,
    };
    let n = &options.names;
    let listing = format!(
        "{}, {}, {}; frames on {}",
        n.capture_service
            .as_deref()
            .unwrap_or(pile::robot::ros2::CAPTURE_SERVICE),
        n.push_action,
        n.grasp_action,
        n.color_topic
    );
    let server = SimServer::new(sim, options).map_err(|e| fail(&e))?;
    println!(
        "serve-sim: ready: scene {name} (seed {seed}, {items} items, {} x {}) on ROS domain {}: {listing}",
        k.width,
        k.height,
        server.domain()
    );
    let _ = io::Write::flush(&mut io::stdout());
    let report = server.run().map_err(|e| fail(&e))?;
    let why = match report.stopped {
        ServeStop::MaxRequests => "--max-requests",
        ServeStop::MaxDuration => "--max-seconds",
    };
    println!(
        "serve-sim: stopped after {} requests ({why})",
        report.requests
    );
    Ok(ExitCode::SUCCESS)
}
