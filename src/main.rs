//! The `pile` command line.
#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use miette::{GraphicalReportHandler, GraphicalTheme};

use pile::check::{self, Program};
use pile::diagnostic::Diagnostics;
use pile::eval::{ContextSnapshot, Interpreter, Limits};

mod experiment_cmd;
mod run;

/// Interactive singulation of objects from a pile: strategies, checks and runs.
#[derive(Parser)]
#[command(name = "pile", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    Text,
    Json,
}

#[derive(Subcommand)]
enum Command {
    /// Check strategy files: one "ok" line per strategy, or every diagnostic.
    Check {
        /// Strategy files (`.pile`).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// List every query, function, action, symbol and perception module.
    Builtins {
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Build a scene's pile in the simulator and write rgb.png, depth.png and instances.png.
    Render {
        /// The scene file (TOML).
        #[arg(long)]
        scene: PathBuf,
        /// Seed (default: the scene's own).
        #[arg(long)]
        seed: Option<u64>,
        /// Output directory.
        #[arg(long, default_value = "out/render")]
        out: PathBuf,
    },
    /// Run a strategy on a simulated pile or a ROS 2 robot: the interaction loop, with its
    /// trace and summary.
    Run(RunArgs),
    /// Serve a simulated pile as a ROS 2 robot, for `pile run --robot ros2` in another process.
    ServeSim(run::ServeArgs),
    /// The adaptive strategy on scenes/demo.toml, with pictures in out/demo.
    Demo {
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Where the pictures and the trace go.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
    },
    /// The spatial units of one observation (PCD, PCL grabber xml, or TOML frame).
    Perceive {
        /// The observation file.
        input: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Write a picture with each unit coloured.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The evidence of a motion between two observations of one camera.
    Compare {
        /// The observation before.
        before: PathBuf,
        /// The observation after.
        after: PathBuf,
        /// `all` (every valid point is one unit: scene or camera motion) or a unit id of BEFORE.
        #[arg(long, default_value = "all")]
        target: String,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Fit the likelihood model from push sequences on simulated training piles (Fig. 7).
    Train(experiment_cmd::TrainArgs),
    /// Every strategy on every scene and seed: Table II, results files and figures.
    Eval(experiment_cmd::EvalArgs),
    /// Evaluate one decision of a strategy on a context snapshot (JSON).
    Decide {
        /// The strategy file.
        file: PathBuf,
        /// The strategy's name (default: the file's only strategy).
        #[arg(long)]
        strategy: Option<String>,
        /// The context: units, last target, last result, history (JSON).
        #[arg(long)]
        context: PathBuf,
        /// Override a param: `--set ratio=4.0`.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Most expression steps per clause.
        #[arg(long, default_value_t = Limits::default().steps)]
        max_steps: u64,
    },
}

/// `pile run`'s arguments.
#[derive(clap::Args)]
struct RunArgs {
    /// The strategy file.
    file: PathBuf,
    /// The strategy's name (default: the file's only strategy).
    #[arg(long)]
    strategy: Option<String>,
    /// The scene file (TOML); with `--robot ros2`, optional: the scene being served (its name
    /// and workspace).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// The robot: the simulator in this process, or a ROS 2 robot.
    #[arg(long, value_enum, default_value_t = run::RobotKind::Sim)]
    robot: run::RobotKind,
    /// Robot configuration (TOML): topics, actions, timeouts, workspace, camera pose.
    #[arg(long)]
    robot_config: Option<PathBuf>,
    /// Seed of the pile and of every random choice (default: the scene's; with `--robot ros2`
    /// and no scene, 0).
    #[arg(long)]
    seed: Option<u64>,
    /// Override a param: `--set ratio=4.0`.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Write the trace as JSON lines to this file.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Write a picture of every decision and of the final scene here.
    #[arg(long)]
    images: Option<PathBuf>,
    /// A progress bar instead of the readable trace.
    #[arg(long)]
    quiet: bool,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
    /// Most interaction cycles.
    #[arg(long, default_value_t = 200)]
    max_cycles: u32,
    /// Camera resolution divisor (1: 640 x 480, 2: 320 x 240, 4: 160 x 120).
    #[arg(long)]
    downscale: Option<u32>,
    /// The likelihood model (TOML, as `pile train` writes it; default: the shipped one).
    #[arg(long)]
    model: Option<PathBuf>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { files, format } => check_files(&files, format),
        Command::Builtins { json } => {
            let text = if json {
                let listing = pile::builtins::listing_json();
                format!(
                    "{}\n",
                    serde_json::to_string_pretty(&listing).expect("json")
                )
            } else {
                pile::builtins::listing_text()
            };
            // A closed pipe (`pile builtins | head`) is not an error worth a panic.
            let _ = std::io::Write::write_all(&mut std::io::stdout(), text.as_bytes());
            ExitCode::SUCCESS
        }
        Command::Run(args) => run::run(&args),
        Command::Train(args) => experiment_cmd::train(&args),
        Command::Eval(args) => experiment_cmd::eval(&args),
        Command::ServeSim(args) => run::serve_sim(&args),
        Command::Perceive { input, json, out } => report(pile::perception::cli::perceive(
            &input,
            json,
            out.as_deref(),
        )),
        Command::Compare {
            before,
            after,
            target,
            json,
        } => report(
            pile::perception::cli::parse_target(&target)
                .and_then(|t| pile::perception::cli::compare(&before, &after, t, json)),
        ),
        Command::Demo { seed, out } => run::run(&RunArgs {
            file: PathBuf::from("strategies/adaptive.pile"),
            strategy: None,
            scene: Some(PathBuf::from("scenes/demo.toml")),
            robot: run::RobotKind::Sim,
            robot_config: None,
            seed: Some(seed),
            set: Vec::new(),
            trace: Some(out.join("trace.jsonl")),
            images: Some(out),
            quiet: false,
            json: false,
            max_cycles: 200,
            downscale: None,
            model: None,
        }),
        Command::Render { scene, seed, out } => {
            match pile::robot::sim::render_command(&scene, seed, &out) {
                Ok(report) => {
                    print!("{report}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Decide {
            file,
            strategy,
            context,
            set,
            max_steps,
        } => match decide(&file, strategy.as_deref(), &context, &set, max_steps) {
            Ok(()) => ExitCode::SUCCESS,
            Err(code) => code,
        },
    }
}

/// Prints a command's output, or its error naming the file and the problem.
fn report(result: Result<String, pile::perception::PerceptionError>) -> ExitCode {
    match result {
        Ok(text) => {
            print!("{text}");
            if !text.ends_with('\n') {
                println!();
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn render(diagnostics: &Diagnostics) -> String {
    let handler = GraphicalReportHandler::new_themed(if supports_color() {
        GraphicalTheme::unicode()
    } else {
        GraphicalTheme::unicode_nocolor()
    });
    let mut out = String::new();
    for d in &diagnostics.items {
        let _ = handler.render_report(&mut out, d);
    }
    out
}

fn supports_color() -> bool {
    use std::io::IsTerminal;
    std::env::var_os("NO_COLOR").is_none() && std::io::stderr().is_terminal()
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("error: cannot read {}: {e}", path.display()))
}

fn load(path: &Path) -> Result<Program, ExitCode> {
    let text = read(path).map_err(|e| {
        eprintln!("{e}");
        ExitCode::from(2)
    })?;
    check::check_source(&path.display().to_string(), &text).map_err(|d| {
        eprint!("{}", render(&d));
        ExitCode::FAILURE
    })
}

fn check_files(files: &[PathBuf], format: Format) -> ExitCode {
    let mut failed = false;
    let mut json = Vec::new();
    for path in files {
        let name = path.display().to_string();
        let text = match read(path) {
            Ok(text) => text,
            Err(e) => {
                failed = true;
                match format {
                    Format::Text => eprintln!("{e}"),
                    Format::Json => {
                        json.push(serde_json::json!({"file": name, "ok": false, "error": e}))
                    }
                }
                continue;
            }
        };
        match (check::check_source(&name, &text), format) {
            (Ok(program), Format::Text) => {
                for s in &program.strategies {
                    println!("ok: {} ({})", s.name, program.sources.location(s.span));
                }
                if program.strategies.is_empty() {
                    println!("ok: {name} (no strategies)");
                }
            }
            (Ok(program), Format::Json) => {
                let names: Vec<&str> = program.strategies.iter().map(|s| s.name.as_str()).collect();
                json.push(serde_json::json!({"file": name, "ok": true, "strategies": names, "diagnostics": []}));
            }
            (Err(d), Format::Text) => {
                failed = true;
                eprint!("{}", render(&d));
                eprintln!(
                    "{name}: {} error{}",
                    d.items.len(),
                    if d.items.len() == 1 { "" } else { "s" }
                );
            }
            (Err(d), Format::Json) => {
                failed = true;
                json.push(serde_json::json!({"file": name, "ok": false, "strategies": [], "diagnostics": d.to_json()}));
            }
        }
    }
    if format == Format::Json {
        println!("{}", serde_json::to_string_pretty(&json).expect("json"));
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// The strategy `name` (or the file's only one) with `--set` applied.
fn interpreter<'p>(
    program: &'p Program,
    file: &Path,
    strategy: Option<&str>,
    set: &[String],
) -> Result<Interpreter<'p>, ExitCode> {
    let name = match (strategy, program.strategies.as_slice()) {
        (Some(name), _) => name.to_string(),
        (None, [only]) => only.name.clone(),
        (None, all) => {
            let names: Vec<&str> = all.iter().map(|s| s.name.as_str()).collect();
            eprintln!(
                "error: {} has {} strategies ({}); choose one with --strategy",
                file.display(),
                all.len(),
                names.join(", ")
            );
            return Err(ExitCode::from(2));
        }
    };
    let Some(interp) = Interpreter::new(program, &name) else {
        let names = program.strategies.iter().map(|s| s.name.as_str());
        let help = check::did_you_mean(&name, names)
            .map(|h| format!(" ({h})"))
            .unwrap_or_default();
        eprintln!("error: {} has no strategy `{name}`{help}", file.display());
        return Err(ExitCode::from(2));
    };
    let params = pile::eval::parse_overrides(interp.strategy(), set).map_err(|d| {
        eprint!("{}", render(&d));
        ExitCode::from(2)
    })?;
    Ok(interp.with_params(params))
}

fn decide(
    file: &Path,
    strategy: Option<&str>,
    context: &Path,
    set: &[String],
    max_steps: u64,
) -> Result<(), ExitCode> {
    let program = load(file)?;
    let interp =
        interpreter(&program, file, strategy, set)?.with_limits(Limits { steps: max_steps });
    let text = read(context).map_err(|e| {
        eprintln!("{e}");
        ExitCode::from(2)
    })?;
    let ctx = ContextSnapshot::from_json(&text).map_err(|e| {
        eprintln!("error: {}: {e}", context.display());
        ExitCode::from(2)
    })?;
    match interp.decide(&ctx) {
        Ok(decision) => {
            println!("{}", serde_json::to_string(&decision).expect("json"));
            Ok(())
        }
        Err(e) => {
            eprint!("{}", render(&e.located(&program.sources).into()));
            Err(ExitCode::FAILURE)
        }
    }
}
