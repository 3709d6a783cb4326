//! `pile serve-sim --scene F`: the simulator served as a ROS 2 robot, for `pile run --robot
//! ros2` in another process.

use std::io;
use std::path::PathBuf;
use std::process::ExitCode;

use pile::robot::ros2::{Ros2Config, ServeOptions, ServeStop, SimServer};
use pile::robot::sim::SimRobot;

use pile::recording::{Compression, McapRecorder, Topics};

use super::output::{exit, fail};
use super::record;
use super::run::scene;

/// `pile serve-sim`'s arguments.
#[derive(clap::Args)]
pub struct Args {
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
    /// Record every served frame as an MCAP file (rosbag2 layout).
    #[arg(long, value_name = "FILE.mcap")]
    record: Option<PathBuf>,
}

/// Builds the scene, prints one `serve-sim: ready` line, serves until a limit.
pub fn run(args: &Args) -> ExitCode {
    exit(try_run(args))
}

fn try_run(args: &Args) -> Result<ExitCode, ExitCode> {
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
    let mut recording = match &args.record {
        Some(path) => Some(
            McapRecorder::create(
                path,
                &Topics::from_config(&options.names),
                Compression::default(),
            )
            .map_err(|e| fail(&e))?,
        ),
        None => None,
    };
    let server = SimServer::new(sim, options).map_err(|e| fail(&e))?;
    println!(
        "serve-sim: ready: scene {name} (seed {seed}, {items} items, {} x {}) on ROS domain {}: {listing}",
        k.width,
        k.height,
        server.domain()
    );
    let _ = io::Write::flush(&mut io::stdout());
    let report = match &mut recording {
        Some(r) => server.run_observed(&mut |t, obs| r.observation(t, obs, None)),
        None => server.run(),
    };
    if let Some(r) = recording {
        // Finished even when serving failed: the frames so far are kept.
        record::finish(r, None)?;
    }
    let report = report.map_err(|e| fail(&e))?;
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
