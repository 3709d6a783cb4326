//! `pile run` and `pile demo`: a strategy on a simulated pile, end to end.

use std::fs::File;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use pile::framework::trace::render as render_event;
use pile::framework::{
    EpisodeOptions, Event, JsonLines, Observer, Planned, TraceSink, run_episode,
};
use pile::observation::Observation;
use pile::perception::{self, SceneState};
use pile::robot::sim::{Scene, SimRobot};

use super::{RunArgs, interpreter, load};

/// Prints the readable trace, or a progress bar with `--quiet`, and keeps the JSON lines.
struct Console {
    text: bool,
    to_stderr: bool,
    bar: Option<indicatif::ProgressBar>,
    jsonl: Option<JsonLines<BufWriter<File>>>,
}

impl TraceSink for Console {
    fn record(&mut self, event: &Event) -> io::Result<()> {
        if let Some(j) = &mut self.jsonl {
            j.record(event)?;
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
    let program = load(&args.file)?;
    let interp = interpreter(&program, &args.file, args.strategy.as_deref(), &args.set)?;
    let fail = |e: &dyn std::fmt::Display| {
        eprintln!("error: {e}");
        ExitCode::FAILURE
    };
    let mut scene = Scene::load(&args.scene).map_err(|e| fail(&e))?;
    if let Some(seed) = args.seed {
        scene.seed = seed;
    }
    if let Some(d) = args.downscale {
        if ![1, 2, 4].contains(&d) {
            return Err(fail(&"--downscale must be 1, 2 or 4"));
        }
        scene.camera.downscale = d;
    }
    let seed = scene.seed;
    let name = scene.name.clone();
    let mut robot = SimRobot::new(scene).map_err(|e| fail(&e))?;
    let mut options = EpisodeOptions::for_strategy(&interp, seed);
    options.max_cycles = args.max_cycles;
    let jsonl = match &args.trace {
        Some(path) => {
            create_parent(path).map_err(|e| fail(&e))?;
            let file = File::create(path).map_err(|e| fail(&format!("{}: {e}", path.display())))?;
            Some(JsonLines::new(BufWriter::new(file)))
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
    };
    let mut pictures = match &args.images {
        Some(dir) => {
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
    let result = run_episode(&interp, &mut robot, &options, &name, &mut console, observer)
        .map_err(|e| fail(&format!("writing the trace: {e}")))?;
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
        let path = p.dir.join("arrangement.png");
        if let Err(e) = robot.render_arrangement().save(&path) {
            eprintln!("warning: {}: {e}", path.display());
        }
    }
    let s = &result.summary;
    if args.json {
        println!("{}", serde_json::to_string(s).expect("json"));
    } else {
        println!("\n{}", pile::framework::summary_table(s));
        eprintln!("wall time per stage: {}", result.timings);
    }
    Ok(if s.end == "error" {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn create_parent(path: &Path) -> io::Result<()> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => std::fs::create_dir_all(dir),
        _ => Ok(()),
    }
}
