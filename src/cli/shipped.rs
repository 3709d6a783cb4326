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

/// `args` with each pattern the shell left unexpanded (`strategies/*.pile` typed outside the
/// repository) matched against the source tree; other arguments as they are.
pub fn expand(args: &[PathBuf]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for arg in args {
        let text = arg.to_string_lossy();
        let pattern = arg.file_name().map(|n| n.to_string_lossy().into_owned());
        match pattern {
            Some(p) if !arg.exists() && !arg.is_absolute() && text.contains(['*', '?']) => {
                let dir = Path::new(SOURCE_TREE).join(arg.parent().unwrap_or(Path::new("")));
                let mut found: Vec<PathBuf> = std::fs::read_dir(&dir)
                    .into_iter()
                    .flatten()
                    .flatten()
                    .map(|e| e.path())
                    .filter(|f| {
                        f.file_name()
                            .is_some_and(|n| wildcard(&p, &n.to_string_lossy()))
                    })
                    .collect();
                found.sort();
                if found.is_empty() {
                    out.push(arg.clone());
                }
                out.extend(found);
            }
            _ => out.push(arg.clone()),
        }
    }
    out
}

/// Whether `name` matches the shell pattern `pattern` (`*` and `?` only).
fn wildcard(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    // matches[j]: pattern[..i] matches name[..j]
    let mut matches = vec![false; n.len() + 1];
    matches[0] = true;
    for &c in &p {
        let mut next = vec![false; n.len() + 1];
        for j in 0..=n.len() {
            next[j] = match c {
                '*' => matches[j] || (j > 0 && next[j - 1]),
                '?' => j > 0 && matches[j - 1],
                c => j > 0 && matches[j - 1] && n[j - 1] == c,
            };
        }
        matches = next;
    }
    matches[n.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards() {
        assert!(wildcard("*.pile", "adaptive.pile"));
        assert!(wildcard("fig8?.toml", "fig8a.toml"));
        assert!(!wildcard("fig8?.toml", "fig8.toml"));
        assert!(!wildcard("*.pile", "adaptive.toml"));
    }

    #[test]
    fn an_unexpanded_pattern_is_matched_in_the_source_tree() {
        let found = expand(&[PathBuf::from("scenes/fig8?.toml")]);
        assert_eq!(found.len(), 4, "{found:?}");
    }
}
