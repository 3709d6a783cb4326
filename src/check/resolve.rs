//! Where `use` finds a module: the stdlib first, then `.pile` files under search roots.
//!
//! A module path `course.roomy` names the file `course/roomy.pile` under one of the roots:
//! the directory of the strategy file being checked, each `--lib DIR`, then each directory
//! of the `PILE_LIB` environment variable (split like `PATH`). The first root that holds the
//! file wins. `std.*` is the stdlib's alone. [`ModuleResolver`] is the one entry point: the
//! checker, `pile doc` and the language server all resolve through it.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::stdlib;

/// The environment variable of extra library directories.
pub const LIB_ENV: &str = "PILE_LIB";

/// Why a directory is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RootKind {
    /// The directory of the strategy file.
    StrategyDir,
    /// A `--lib DIR` argument.
    Lib,
    /// A directory of `PILE_LIB`.
    Env,
}

/// One directory modules are looked for in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Root {
    /// The directory (as given; relative to the working directory when relative).
    pub dir: PathBuf,
    /// Why it is searched.
    pub kind: RootKind,
}

impl Root {
    fn describe(&self) -> String {
        let dir = if self.dir.as_os_str().is_empty() {
            ".".to_string()
        } else {
            self.dir.display().to_string()
        };
        match self.kind {
            RootKind::StrategyDir => format!("{dir} (the file's directory)"),
            RootKind::Lib => format!("{dir} (--lib)"),
            RootKind::Env => format!("{dir} ({LIB_ENV})"),
        }
    }
}

/// A resolved module: its text and where it came from.
#[derive(Debug, Clone)]
pub struct ModuleSource {
    /// The module path (`course.roomy`).
    pub path: String,
    /// The name diagnostics show (`examples/course/roomy.pile`, `std/targets.pile`).
    pub file_name: String,
    /// The file on disk; `None` for a stdlib module (embedded in the binary).
    pub file: Option<PathBuf>,
    /// The source.
    pub text: Arc<str>,
}

/// Why a module path did not resolve.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ResolveError {
    /// No root holds the file (and it is no stdlib module).
    NotFound,
    /// The file exists but cannot be read.
    Unreadable {
        /// The file.
        file: PathBuf,
        /// The system's message.
        message: String,
    },
}

/// Finds modules for `use`: the stdlib, then the search roots in order.
///
/// ```
/// use pile::check::ModuleResolver;
/// let resolver = ModuleResolver::stdlib_only();
/// let m = resolver.resolve("std.targets").unwrap();
/// assert_eq!(m.file_name, "std/targets.pile");
/// assert!(resolver.resolve("course.roomy").is_err());
/// ```
#[derive(Debug, Clone, Default)]
pub struct ModuleResolver {
    roots: Vec<Root>,
    /// The strategy file being checked, so that a module that is this very file is known.
    main: Option<PathBuf>,
}

impl ModuleResolver {
    /// Only the stdlib: no directory is searched.
    pub fn stdlib_only() -> ModuleResolver {
        ModuleResolver::default()
    }

    /// The roots of a strategy file: its own directory, each of `libs`, then `PILE_LIB`.
    pub fn for_file(file: &Path, libs: &[PathBuf]) -> ModuleResolver {
        let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
        ModuleResolver {
            main: Some(file.to_path_buf()),
            ..ModuleResolver::for_dir(&dir, libs)
        }
    }

    /// `dir` (as a strategy's directory), each of `libs`, then `PILE_LIB`.
    pub fn for_dir(dir: &Path, libs: &[PathBuf]) -> ModuleResolver {
        let mut resolver = ModuleResolver {
            roots: vec![Root {
                dir: dir.to_path_buf(),
                kind: RootKind::StrategyDir,
            }],
            main: None,
        };
        resolver.add_libs(libs);
        resolver.add_env();
        resolver
    }

    /// No strategy directory: each of `libs`, then `PILE_LIB` (for `pile doc`).
    pub fn for_libs(libs: &[PathBuf]) -> ModuleResolver {
        let mut resolver = ModuleResolver::default();
        resolver.add_libs(libs);
        resolver.add_env();
        resolver
    }

    /// Exactly these roots, searched in order (the environment is not read).
    pub fn with_roots(roots: Vec<Root>) -> ModuleResolver {
        ModuleResolver { roots, main: None }
    }

    fn add_libs(&mut self, libs: &[PathBuf]) {
        self.roots.extend(libs.iter().map(|dir| Root {
            dir: dir.clone(),
            kind: RootKind::Lib,
        }));
    }

    fn add_env(&mut self) {
        if let Some(value) = std::env::var_os(LIB_ENV) {
            self.roots.extend(
                std::env::split_paths(&value)
                    .filter(|d| !d.as_os_str().is_empty())
                    .map(|dir| Root {
                        dir,
                        kind: RootKind::Env,
                    }),
            );
        }
    }

    /// The search roots, in order.
    pub fn roots(&self) -> &[Root] {
        &self.roots
    }

    /// The module at `path` (`std.targets`, `course.roomy`).
    pub fn resolve(&self, path: &str) -> Result<ModuleSource, ResolveError> {
        if let Some(m) = stdlib::MODULES.iter().find(|m| m.path == path) {
            return Ok(ModuleSource {
                path: path.to_string(),
                file_name: m.file_name.to_string(),
                file: None,
                text: m.text.into(),
            });
        }
        let segments: Vec<&str> = path.split('.').collect();
        // `std` is the stdlib's; a segment must be a name (no `..`, no separators).
        if segments[0] == "std" || !segments.iter().all(|s| is_name(s)) {
            return Err(ResolveError::NotFound);
        }
        let relative: PathBuf = format!("{}.pile", segments.join("/")).into();
        for root in &self.roots {
            let file = root.dir.join(&relative);
            if !file.is_file() {
                continue;
            }
            return match std::fs::read_to_string(&file) {
                Ok(text) => Ok(ModuleSource {
                    path: path.to_string(),
                    file_name: file.display().to_string(),
                    file: Some(file),
                    text: text.into(),
                }),
                Err(e) => Err(ResolveError::Unreadable {
                    file,
                    message: e.to_string(),
                }),
            };
        }
        Err(ResolveError::NotFound)
    }

    /// Whether `file` is the strategy file this resolver was made for.
    pub fn is_main(&self, file: &Path) -> bool {
        match (&self.main, file.canonicalize()) {
            (Some(main), Ok(file)) => main.canonicalize().is_ok_and(|m| m == file),
            _ => false,
        }
    }

    /// Every module path that resolves: the stdlib's and the `.pile` files under the roots
    /// (a few levels deep), for "did you mean" and completion.
    pub fn available(&self) -> Vec<String> {
        let mut all: Vec<String> = stdlib::MODULES.iter().map(|m| m.path.into()).collect();
        for root in &self.roots {
            let dir = if root.dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                &root.dir
            };
            let mut budget = MAX_VISITED;
            collect(dir, &mut Vec::new(), &mut all, &mut budget);
        }
        all.dedup();
        all
    }

    /// The roots as a sentence, for "searched ..." help.
    pub fn describe_roots(&self) -> String {
        if self.roots.is_empty() {
            return "no directories (only the stdlib)".into();
        }
        let roots: Vec<String> = self.roots.iter().map(Root::describe).collect();
        roots.join(", ")
    }
}

/// Most modules [`ModuleResolver::available`] lists, and how deep it looks.
const MAX_LISTED: usize = 500;
const MAX_DEPTH: usize = 4;
/// Most directory entries looked at per root (a root may be a large tree: help stays quick).
const MAX_VISITED: usize = 20_000;

fn collect(dir: &Path, prefix: &mut Vec<String>, out: &mut Vec<String>, budget: &mut usize) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.flatten().take(*budget).map(|e| e.path()).collect();
    entries.sort();
    for path in entries {
        if out.len() >= MAX_LISTED || *budget == 0 {
            return;
        }
        *budget -= 1;
        let Some(name) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        if path.is_dir() && prefix.len() + 1 < MAX_DEPTH && is_name(name) {
            prefix.push(name.to_string());
            collect(&path, prefix, out, budget);
            prefix.pop();
        } else if path.extension().is_some_and(|e| e == "pile") && is_name(name) {
            let mut module = prefix.clone();
            module.push(name.to_string());
            let module = module.join(".");
            if !module.starts_with("std.") && !out.contains(&module) {
                out.push(module);
            }
        }
    }
}

/// Whether `s` is a name the grammar accepts as a path segment.
fn is_name(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}
