//! The files `pile` ships, found from any directory: the strategies are embedded in the
//! binary; scenes (with their meshes), examples and models are read from the source tree
//! the binary was built from. So `pile run strategies/adaptive.pile --scene scenes/demo.toml`
//! and `pile run adaptive --scene demo` work outside the repository too.
//!
//! Order: a bare name (`adaptive`, `demo`) is a shipped one first; a path is the file when it
//! exists, else the shipped file at that path; otherwise an error that says what there is.

use std::path::{Path, PathBuf};

/// The source tree the binary was built from.
const SOURCE_TREE: &str = env!("CARGO_MANIFEST_DIR");

/// A strategy file's name and text.
pub struct StrategyText {
    /// The file (as found), for the module search and messages.
    pub path: PathBuf,
    /// The name diagnostics show.
    pub name: String,
    /// The source.
    pub text: String,
}

/// Whether `arg` is a bare name (no directory, no extension).
fn bare(arg: &Path) -> Option<&str> {
    let s = arg.to_str()?;
    let name = !s.is_empty() && !s.contains(['/', '\\', '.']);
    name.then_some(s)
}

/// The embedded strategy a name or shipped path means (`adaptive`, `strategies/adaptive.pile`).
fn embedded(arg: &Path) -> Option<(&'static str, &'static str)> {
    let wanted = match bare(arg) {
        Some(name) => format!("strategies/{name}.pile"),
        None => arg.to_str()?.trim_start_matches("./").to_string(),
    };
    pile::strategies::ALL
        .iter()
        .find(|(file, _)| *file == wanted)
        .copied()
}

/// The names of the shipped strategies, for messages.
fn strategy_names() -> String {
    let names: Vec<&str> = pile::strategies::ALL
        .iter()
        .map(|(f, _)| {
            f.trim_start_matches("strategies/")
                .trim_end_matches(".pile")
        })
        .collect();
    names.join(", ")
}

/// A strategy argument: a shipped strategy by name, a file, or a shipped one by its path.
pub fn strategy(arg: &Path) -> Result<StrategyText, String> {
    let builtin = |(file, text): (&str, &str)| StrategyText {
        path: PathBuf::from(file),
        name: file.to_string(),
        text: text.to_string(),
    };
    // A bare name, or a shipped path with no such file here: the embedded strategy (the
    // names and text the docs show, whichever directory this is).
    if (bare(arg).is_some() || !arg.exists())
        && let Some(found) = embedded(arg)
    {
        return Ok(builtin(found));
    }
    let path = file(arg);
    match std::fs::read_to_string(&path) {
        Ok(text) => Ok(StrategyText {
            name: path.display().to_string(),
            path,
            text,
        }),
        Err(e) => Err(format!(
            "cannot read {}: {e} (the shipped strategies, by name: {})",
            arg.display(),
            strategy_names()
        )),
    }
}

/// A scene argument: a shipped scene by name (`demo`, `fig8a`), else [`file`].
pub fn scene(arg: &Path) -> PathBuf {
    if let Some(name) = bare(arg) {
        let shipped = Path::new(SOURCE_TREE)
            .join("scenes")
            .join(format!("{name}.toml"));
        if !arg.exists() && shipped.is_file() {
            return shipped;
        }
    }
    file(arg)
}

/// The names of the shipped scenes (`scenes/*.toml` of the source tree), for messages.
pub fn scene_names() -> String {
    let dir = Path::new(SOURCE_TREE).join("scenes");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            if p.extension()? != "toml" {
                return None;
            }
            Some(p.file_stem()?.to_string_lossy().into_owned())
        })
        .collect();
    names.sort();
    names.join(", ")
}

/// An input file: `arg` when it exists (or is absolute), else the source tree's file at that
/// relative path when there is one (`scenes/demo.toml`, `examples/contexts/two_units.json`),
/// else `arg`, so that the error names what was typed.
pub fn file(arg: &Path) -> PathBuf {
    if arg.exists() || arg.is_absolute() {
        return arg.to_path_buf();
    }
    let shipped = Path::new(SOURCE_TREE).join(arg);
    if shipped.exists() {
        shipped
    } else {
        arg.to_path_buf()
    }
}
