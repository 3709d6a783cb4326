//! Sharded evaluation: `pile eval --shard K/N` runs the K-th of N disjoint slices of the
//! episode list, and its output directory records which evaluation and which slice it is
//! (`shard.json`), so that `pile eval merge` (see `merge`) can put the slices back together
//! and refuse ones that do not belong together.
//!
//! The episode list is the one of an unsharded run: strategy, then scene, then seed. Shard
//! K/N takes the episodes whose index `i` (from 0) has `i % N == K - 1` (round-robin):
//! neighbouring episodes are the same strategy on the same scene and cost about the same, so
//! contiguous blocks would give one shard all the slow scenes, while round-robin spreads
//! every cell over every shard.

use std::path::{Path, PathBuf};

use super::error::ExperimentError;
use super::eval::EvalOptions;
use crate::perception::LikelihoodModel;

/// The file in a shard's output directory that says what the shard is.
pub const MANIFEST: &str = "shard.json";

/// Shard `index` of `count` (1-based: `1/3`, `2/3`, `3/3`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Shard {
    /// Which slice, from 1.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

/// Most shards of one evaluation: far more than any episode list needs, and small enough
/// that a typo (`--shard 1/10000000`) is refused rather than run as empty shards.
pub const MAX_SHARDS: usize = 10_000;

impl Shard {
    /// Parses `K/N` with `1 <= K <= N <= MAX_SHARDS`; the error says what is wrong.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("`{text}` is not a shard: write K/N, e.g. 1/4 for the first of 4");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let number = |s: &str| s.trim().parse::<usize>().map_err(|_| bad());
        let (index, count) = (number(k)?, number(n)?);
        if count == 0 {
            return Err(format!(
                "`{text}`: the number of shards N must be at least 1"
            ));
        }
        if count > MAX_SHARDS {
            return Err(format!("`{text}`: more than {MAX_SHARDS} shards"));
        }
        if index == 0 || index > count {
            return Err(format!(
                "`{text}`: the shard K must be from 1 to N = {count} (shards are numbered from 1)"
            ));
        }
        Ok(Shard { index, count })
    }

    /// Whether the episode at `position` (from 0) of the full list is in this shard.
    pub fn takes(&self, position: usize) -> bool {
        position % self.count == self.index - 1
    }

    /// This shard's items of the full list, in list order.
    pub fn slice<T>(&self, all: Vec<T>) -> Vec<T> {
        all.into_iter()
            .enumerate()
            .filter(|(i, _)| self.takes(*i))
            .map(|(_, t)| t)
            .collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl serde::Serialize for Shard {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for Shard {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Shard, D::Error> {
        let text = String::deserialize(d)?;
        Shard::parse(&text).map_err(serde::de::Error::custom)
    }
}

/// An input file as given on the command line, with a fingerprint of its bytes.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Input {
    /// The path as given.
    pub path: String,
    /// FNV-1a 64 of the file's bytes, in hex: shards of one evaluation read the same files.
    pub fnv1a64: String,
}

impl Input {
    /// Reads `path` and fingerprints it.
    pub fn read(path: &Path) -> Result<Input, ExperimentError> {
        let bytes = std::fs::read(path).map_err(|e| ExperimentError::io(path, e))?;
        Ok(Input {
            path: path.display().to_string(),
            fnv1a64: fingerprint(&bytes),
        })
    }
}

/// FNV-1a, 64 bits, of `bytes` in hex. Not a defence against forgery: a check that two
/// shards read the same strategy, scene and model files.
pub fn fingerprint(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// What makes an evaluation the same one: its inputs, their names and every option that
/// changes a result. `--jobs` and `--out` do not change a result and are not in it.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evaluation {
    /// The pile version that ran it.
    pub pile: String,
    /// Strategy files, in command-line order.
    pub strategy_files: Vec<Input>,
    /// The strategies in them, in order: the table's columns.
    pub strategies: Vec<String>,
    /// Scene files, in command-line order.
    pub scene_files: Vec<Input>,
    /// The scenes' names, in the same order.
    pub scenes: Vec<String>,
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// `--max-cycles`.
    pub max_cycles: u32,
    /// `--downscale`, if given.
    pub downscale: Option<u32>,
    /// `--model`, if given.
    pub model: Option<Input>,
    /// Fingerprint of the model used (the given one, or the shipped one when none is).
    pub model_fnv1a64: String,
}

impl Evaluation {
    /// The evaluation of `strategies` (the names, in order, of the strategies in
    /// `strategy_files`) on `options`' scenes and seeds; `model_file` is `--model`. Reads
    /// every input to fingerprint it and the scenes for their names.
    pub fn new(
        strategy_files: &[PathBuf],
        strategies: &[&str],
        options: &EvalOptions,
        model_file: Option<&Path>,
    ) -> Result<Evaluation, ExperimentError> {
        let read_all = |files: &[PathBuf]| -> Result<Vec<Input>, ExperimentError> {
            files.iter().map(|f| Input::read(f)).collect()
        };
        let scenes = super::load_scenes(&options.scenes)?;
        let model = match &options.model {
            Some(m) => m.to_toml(),
            None => LikelihoodModel::shipped().to_toml(),
        };
        Ok(Evaluation {
            pile: env!("CARGO_PKG_VERSION").to_string(),
            strategy_files: read_all(strategy_files)?,
            strategies: strategies.iter().map(|s| s.to_string()).collect(),
            scene_files: read_all(&options.scenes)?,
            scenes: scenes.into_iter().map(|s| s.name).collect(),
            seeds: options.seeds.clone(),
            max_cycles: options.max_cycles,
            downscale: options.downscale,
            model: model_file.map(Input::read).transpose()?,
            model_fnv1a64: fingerprint(model.as_bytes()),
        })
    }

    /// Every episode of the evaluation as (strategy, scene, seed), in the canonical order of
    /// an unsharded run.
    pub fn plan(&self) -> Vec<(&str, &str, u64)> {
        let mut plan = Vec::new();
        for s in &self.strategies {
            for scene in &self.scenes {
                for &seed in &self.seeds {
                    plan.push((s.as_str(), scene.as_str(), seed));
                }
            }
        }
        plan
    }

    /// The `pile eval` command line that makes this evaluation's report in `out` in one
    /// run: what Table II says it was made by, for an unsharded run and a merge alike.
    pub fn command(&self, out: &Path) -> String {
        let mut words = vec!["pile".to_string(), "eval".into(), "--strategies".into()];
        words.extend(self.strategy_files.iter().map(|f| quote(&f.path)));
        words.push("--scenes".into());
        words.extend(self.scene_files.iter().map(|f| quote(&f.path)));
        words.push("--seeds".into());
        words.push(match self.seeds.as_slice() {
            [one] => one.to_string(),
            [first, .., last] => format!("{first}..{last}"),
            [] => String::new(),
        });
        if self.max_cycles != crate::framework::DEFAULT_MAX_CYCLES {
            words.extend(["--max-cycles".into(), self.max_cycles.to_string()]);
        }
        if let Some(d) = self.downscale {
            words.extend(["--downscale".into(), d.to_string()]);
        }
        if let Some(m) = &self.model {
            words.extend(["--model".into(), quote(&m.path)]);
        }
        words.extend(["--out".into(), quote(&out.display().to_string())]);
        words.join(" ")
    }

    /// The first difference from `other`, named by its field, or `None` when they agree.
    pub fn difference(&self, other: &Evaluation) -> Option<&'static str> {
        let fields: [(&str, bool); 10] = [
            ("pile version", self.pile == other.pile),
            (
                "strategy files",
                self.strategy_files == other.strategy_files,
            ),
            ("strategies", self.strategies == other.strategies),
            ("scene files", self.scene_files == other.scene_files),
            ("scenes", self.scenes == other.scenes),
            ("seeds", self.seeds == other.seeds),
            ("--max-cycles", self.max_cycles == other.max_cycles),
            ("--downscale", self.downscale == other.downscale),
            ("--model", self.model == other.model),
            ("model", self.model_fnv1a64 == other.model_fnv1a64),
        ];
        fields.iter().find(|(_, same)| !same).map(|(name, _)| *name)
    }
}

/// A path as a shell word: quoted when it holds a space or a quote.
fn quote(word: &str) -> String {
    if word.is_empty() || word.contains(|c: char| c.is_whitespace() || c == '"' || c == '\'') {
        format!("'{}'", word.replace('\'', r"'\''"))
    } else {
        word.to_string()
    }
}

/// What `shard.json` holds: the evaluation, which slice of it, and how many episodes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Which slice.
    pub shard: Shard,
    /// Episodes in the slice (its `results.json` holds exactly these).
    pub episodes: usize,
    /// The evaluation it is a slice of.
    pub evaluation: Evaluation,
}

impl Manifest {
    /// The manifest of shard `shard` of `evaluation`.
    pub fn new(evaluation: Evaluation, shard: Shard) -> Manifest {
        let episodes = (0..evaluation.plan().len())
            .filter(|&i| shard.takes(i))
            .count();
        Manifest {
            shard,
            episodes,
            evaluation,
        }
    }

    /// As written to `shard.json`.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).expect("manifest serialises");
        text.push('\n');
        text
    }

    /// Reads `dir/shard.json`; a missing or malformed file is an error naming the directory.
    pub fn load(dir: &Path) -> Result<Manifest, ExperimentError> {
        let path = dir.join(MANIFEST);
        let problem = |problem: String| ExperimentError::BadFile {
            path: path.clone(),
            problem,
        };
        let text = std::fs::read_to_string(&path).map_err(|e| {
            problem(if e.kind() == std::io::ErrorKind::NotFound {
                format!(
                    "missing: {} is not the output of `pile eval --shard K/N`",
                    dir.display()
                )
            } else {
                e.to_string()
            })
        })?;
        serde_json::from_str(&text).map_err(|e| problem(format!("not a shard manifest: {e}")))
    }
}

/// The trace and arrangement picture of one episode below an output directory.
pub fn episode_files(out: &Path, strategy: &str, scene: &str, seed: u64) -> [PathBuf; 2] {
    let stem = format!("{strategy}-{scene}-{seed}");
    [
        out.join("traces").join(format!("{stem}.jsonl")),
        out.join("arrangements").join(format!("{stem}.png")),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_are_checked() {
        assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
        assert_eq!(
            Shard::parse(" 1 / 1 ").map(|s| s.to_string()),
            Ok("1/1".into())
        );
        for (text, says) in [
            ("0/3", "from 1 to N = 3"),
            ("4/3", "from 1 to N = 3"),
            ("1/0", "at least 1"),
            ("0/0", "at least 1"),
            ("x", "K/N"),
            ("1/", "K/N"),
            ("-1/3", "K/N"),
            ("1/2/3", "K/N"),
            ("1/100000", "more than"),
        ] {
            let e = Shard::parse(text).unwrap_err();
            assert!(e.contains(says), "{text}: {e}");
        }
    }

    #[test]
    fn round_robin_slices_are_disjoint_and_cover_the_list() {
        for count in 1..7 {
            let mut seen = vec![0; 20];
            for index in 1..=count {
                let shard = Shard { index, count };
                let slice = shard.slice((0..20).collect::<Vec<usize>>());
                assert!(slice.windows(2).all(|w| w[1] - w[0] == count), "{slice:?}");
                for i in slice {
                    seen[i] += 1;
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "{count}: {seen:?}");
        }
    }

    #[test]
    fn fingerprints_are_fnv1a64() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(fingerprint(b""), "cbf29ce484222325");
        assert_eq!(fingerprint(b"a"), "af63dc4c8601ec8c");
        assert_eq!(fingerprint(b"foobar"), "85944171f73967e8");
    }

    #[test]
    fn paths_with_spaces_are_quoted_in_the_command() {
        assert_eq!(quote("a b.pile"), "'a b.pile'");
        assert_eq!(quote("it's"), r"'it'\''s'");
        assert_eq!(quote("plain.toml"), "plain.toml");
    }
}
