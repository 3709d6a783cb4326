//! `pile bench [--json] [--repeats N]`: the standard benchmark, per-stage medians on the
//! shipped scenes and the real clouds (see `pile::bench` and docs/performance.md).

use std::path::PathBuf;
use std::process::ExitCode;

use pile::bench::BenchOptions;

use super::output::{downscale, exit, fail, interpreter, load};

/// `pile bench`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// Print the figures as one JSON object on stdout.
    #[arg(long)]
    json: bool,
    /// Seeds per scene (one settle and one episode each); also renders per seed and
    /// segmentations per real cloud.
    #[arg(long, default_value_t = 3)]
    repeats: u32,
    /// Cycles of each episode.
    #[arg(long, default_value_t = 6)]
    cycles: u32,
    /// Scene files (default: scenes/demo.toml and scenes/fig8a.toml).
    #[arg(long = "scene", value_name = "FILE")]
    scenes: Vec<PathBuf>,
    /// The strategy file of the episodes.
    #[arg(long, default_value = "strategies/adaptive.pile")]
    strategy: PathBuf,
    /// Override a param of the strategy: `--set ratio=4.0`.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Camera resolution divisor (1: 640 x 480, 2: 320 x 240, 4: 160 x 120).
    #[arg(long)]
    downscale: Option<u32>,
    /// Worker threads of the renderer and of OpenCV (default: every core); `--threads 1`
    /// with `taskset -c 0` measures one core.
    #[arg(long)]
    threads: Option<usize>,
    /// Leave out the real clouds even when they are present.
    #[arg(long)]
    no_real: bool,
}

pub fn run(args: &Args) -> ExitCode {
    exit(try_run(args))
}

fn try_run(args: &Args) -> Result<ExitCode, ExitCode> {
    if let Some(n) = args.threads {
        if n == 0 {
            return Err(fail(&"--threads must be at least 1"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| fail(&format!("thread pool: {e}")))?;
        let threads = i32::try_from(n).unwrap_or(i32::MAX);
        opencv::core::set_num_threads(threads)
            .map_err(|e| fail(&format!("OpenCV threads: {e}")))?;
    }
    let program = load(&args.strategy)?;
    let interp = interpreter(&program, &args.strategy, None, &args.set)?;
    let scenes: Vec<PathBuf> = if args.scenes.is_empty() {
        vec!["scenes/demo.toml".into(), "scenes/fig8a.toml".into()]
    } else {
        args.scenes.clone()
    };
    let scenes = scenes.iter().map(|s| super::shipped::scene(s)).collect();
    let options = BenchOptions {
        scenes,
        repeats: args.repeats,
        cycles: args.cycles,
        downscale: downscale(args.downscale)?,
        real_data: if args.no_real {
            Err("left out (--no-real)".into())
        } else {
            pile::perception::real_data_dir().ok_or_else(|| {
                "no real data: set PILE_REAL_DATA or put it in ../shared/data".to_string()
            })
        },
    };
    let quiet = args.json;
    let report = pile::bench::run(&interp, &options, &|what| {
        if !quiet {
            eprintln!("measuring {what}...");
        }
    })
    .map_err(|e| fail(&e))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report).expect("json"));
    } else {
        print!("{}", report.table());
    }
    Ok(ExitCode::SUCCESS)
}
