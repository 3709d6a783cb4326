//! What every command shares: loading and checking strategy files, rendering diagnostics,
//! errors as exit codes, progress bars and written files.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use miette::{GraphicalReportHandler, GraphicalTheme};

use pile::check::{self, ModuleResolver, Program};
use pile::diagnostic::Diagnostics;
use pile::eval::Interpreter;

use super::shipped;

/// Exit code of a command whose input is wrong (a file that cannot be read, a bad option).
pub const USAGE: u8 = 2;

/// Prints `error: ...` and gives the failure exit code.
pub fn fail(e: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::FAILURE
}

/// Prints `error: ...` and gives the usage exit code.
pub fn usage(e: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(USAGE)
}

/// `Ok` and `Err` alike are the exit code.
pub fn exit(result: Result<ExitCode, ExitCode>) -> ExitCode {
    match result {
        Ok(code) | Err(code) => code,
    }
}

/// Prints a command's text output (with a final newline), or its error.
pub fn print_or_fail<E: std::fmt::Display>(result: Result<String, E>) -> ExitCode {
    match result {
        Ok(text) => {
            print!("{text}");
            if !text.ends_with('\n') {
                println!();
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e),
    }
}

/// Every diagnostic drawn by miette's graphical handler (in colour on a terminal, unless
/// `NO_COLOR` is set).
pub fn render(diagnostics: &Diagnostics) -> String {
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

/// A text file, or a message naming it.
pub fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("error: cannot read {}: {e}", path.display()))
}

/// The `--lib` directories of this run (set once by `main`).
static LIBS: std::sync::OnceLock<Vec<PathBuf>> = std::sync::OnceLock::new();

/// Records the `--lib` directories for every later [`resolver`].
pub fn set_libs(libs: Vec<PathBuf>) {
    let _ = LIBS.set(libs);
}

/// The `--lib` directories.
pub fn libs() -> &'static [PathBuf] {
    LIBS.get().map_or(&[], Vec::as_slice)
}

/// Where the `use`s of the strategy file `path` are found: its directory, `--lib`, `PILE_LIB`.
pub fn resolver(path: &Path) -> ModuleResolver {
    ModuleResolver::for_file(path, libs())
}

/// A strategy file (or a shipped strategy by name), checked with its modules; its
/// diagnostics are printed when it does not check.
pub fn load(path: &Path) -> Result<Program, ExitCode> {
    let found = shipped::strategy(path).map_err(|e| usage(&e))?;
    check::check_file(&found.name, &found.text, &resolver(&found.path)).map_err(|d| {
        eprint!("{}", render(&d));
        ExitCode::FAILURE
    })
}

/// The strategy `name` (or the file's only one) with `--set` applied.
pub fn interpreter<'p>(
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
            return Err(usage(&format!(
                "{} has {} strategies ({}); choose one with --strategy",
                file.display(),
                all.len(),
                names.join(", ")
            )));
        }
    };
    let Some(interp) = Interpreter::new(program, &name) else {
        let names = program.strategies.iter().map(|s| s.name.as_str());
        let help = check::did_you_mean(&name, names)
            .map(|h| format!(" ({h})"))
            .unwrap_or_default();
        return Err(usage(&format!(
            "{} has no strategy `{name}`{help}",
            file.display()
        )));
    };
    let params = check::parse_overrides(interp.strategy(), set).map_err(|d| {
        eprint!("{}", render(&d));
        ExitCode::from(USAGE)
    })?;
    Ok(interp.with_params(params))
}

/// The camera downscale of `--downscale`, checked.
pub fn downscale(d: Option<u32>) -> Result<Option<u32>, ExitCode> {
    match d {
        Some(d) if ![1, 2, 4].contains(&d) => Err(fail(&"--downscale must be 1, 2 or 4")),
        d => Ok(d),
    }
}

/// Every core of this machine.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// A progress bar over `len` things called `what`.
pub fn bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{bar:30}} {{pos}}/{{len}} {what} [{{elapsed}}, eta {{eta}}] {{msg}}"
        ))
        .expect("template"),
    );
    bar
}

/// The command line as typed, for the records that files keep of how they were made.
pub fn command_line() -> String {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .map(|a| {
            if a.contains(|c: char| c.is_whitespace() || c == '"') {
                format!("'{a}'")
            } else {
                a
            }
        })
        .collect();
    format!("pile {}", args.join(" "))
}

/// Writes `text` to `path` whole or not at all, creating its directory.
pub fn write(path: &Path, text: &str) -> Result<(), pile::experiment::ExperimentError> {
    // A temporary file beside it, renamed when complete: a failed write leaves the old file.
    Ok(pile::output::write_atomic(path, text.as_bytes(), &[])?)
}
