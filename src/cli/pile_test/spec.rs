//! The test file format (`*.test.toml`): which strategy, then `[[decide]]` tests on
//! hand-written contexts and `[[run]]` tests on simulated scenes. See docs/language.md.

use std::path::{Path, PathBuf};

use serde::Deserialize;

/// One test file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestFile {
    /// The strategy file, relative to the test file (or a shipped strategy's name).
    pub strategy: String,
    /// The strategy's name in that file (default: its only one).
    #[serde(default)]
    pub name: Option<String>,
    /// Library directories for `use`, relative to the test file (as `--lib`).
    #[serde(default)]
    pub lib: Vec<String>,
    /// `--set` overrides for every test of the file (`["ratio=4.0"]`).
    #[serde(default)]
    pub set: Vec<String>,
    /// Decisions on contexts.
    #[serde(default)]
    pub decide: Vec<DecideTest>,
    /// Episodes on simulated scenes.
    #[serde(default)]
    pub run: Vec<RunTest>,
}

/// A context: a JSON file (relative to the test file) or written inline.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum Context {
    /// A context file in `pile decide`'s JSON format.
    File(String),
    /// The same fields as a TOML table.
    Inline(toml::Table),
}

/// `[[decide]]`: one decision, compared key by key.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecideTest {
    /// Shown in the report.
    pub name: String,
    /// The context.
    pub context: Context,
    /// More `--set` overrides.
    #[serde(default)]
    pub set: Vec<String>,
    /// Keys of `pile decide`'s JSON (`decision`, `target`, `action.kind`, ...) and the
    /// values or bounds (`"< 0.05"`) they must have.
    pub expect: toml::Table,
}

/// `[[run]]`: one episode, its trace snapshot and summary bounds.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunTest {
    /// Shown in the report; also names the snapshot file.
    pub name: String,
    /// A scene file relative to the test file, or a shipped scene's name (`demo`).
    pub scene: String,
    /// Seed (default: the scene's).
    pub seed: Option<u64>,
    /// Most interaction cycles.
    #[serde(default = "default_cycles")]
    pub max_cycles: u32,
    /// Camera resolution divisor (1, 2 or 4).
    pub downscale: Option<u32>,
    /// More `--set` overrides.
    #[serde(default)]
    pub set: Vec<String>,
    /// Keep a trace snapshot (default true).
    #[serde(default = "yes")]
    pub snapshot: bool,
    /// Keys of the summary (`counted`, `pushes`, `outcomes.single`, `end`, ...) and the
    /// values or bounds (`">= 4"`) they must have.
    #[serde(default)]
    pub expect: toml::Table,
}

fn default_cycles() -> u32 {
    20
}

fn yes() -> bool {
    true
}

impl TestFile {
    /// Reads and parses a test file; the error names the file and the problem.
    pub fn load(path: &Path) -> Result<TestFile, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let file: TestFile = toml::from_str(&text)
            .map_err(|e| format!("{}: {}", path.display(), e.to_string().trim_end()))?;
        if file.decide.is_empty() && file.run.is_empty() {
            return Err(format!(
                "{}: no tests (add a [[decide]] or a [[run]] table)",
                path.display()
            ));
        }
        let mut names: Vec<&str> = file.decide.iter().map(|t| t.name.as_str()).collect();
        names.extend(file.run.iter().map(|t| t.name.as_str()));
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(format!("{}: two tests are called \"{n}\"", path.display()));
            }
        }
        Ok(file)
    }
}

/// `rel` relative to the directory of the test file `file`.
pub fn beside(file: &Path, rel: &str) -> PathBuf {
    file.parent().unwrap_or(Path::new("")).join(rel)
}

/// The snapshot file of run test `name` of test file `file`: `STEM.NAME.trace` beside it
/// (`roomy_first.test.toml`, test `demo seed 1` -> `roomy_first.demo_seed_1.trace`).
pub fn snapshot_path(file: &Path, name: &str) -> PathBuf {
    let stem = file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = stem.trim_end_matches(".toml").trim_end_matches(".test");
    let slug: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    beside(file, &format!("{stem}.{slug}.trace"))
}
