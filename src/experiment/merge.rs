//! `pile eval merge`: the shards of one evaluation (see `shard`) put back into the episode
//! list of an unsharded run, after checking that they belong together: one evaluation, every
//! shard exactly once, and each shard's `results.json` holding exactly its slice.

use std::path::{Path, PathBuf};

use super::error::ExperimentError;
use super::eval::Results;
use super::shard::{Evaluation, Manifest};

/// The shards' episodes in the order of an unsharded run.
#[derive(Debug)]
pub struct Merged {
    /// The evaluation they are shards of.
    pub evaluation: Evaluation,
    /// Every episode, in plan order.
    pub results: Results,
    /// The shard directory each episode came from (its trace and arrangement are there).
    pub sources: Vec<PathBuf>,
}

/// The results file in a shard's (and a whole run's) output directory.
pub const RESULTS: &str = "results.json";

fn refuse(dir: &Path, problem: String) -> ExperimentError {
    ExperimentError::Shard {
        dir: dir.to_path_buf(),
        problem,
    }
}

/// Reads and checks the shards in `dirs` (any order) and merges their episodes.
pub fn merge(dirs: &[PathBuf]) -> Result<Merged, ExperimentError> {
    let Some(first_dir) = dirs.first() else {
        return Err(ExperimentError::BadOption(
            "no shard directories given".into(),
        ));
    };
    let manifests: Vec<Manifest> = dirs
        .iter()
        .map(|d| Manifest::load(d))
        .collect::<Result<_, _>>()?;
    let first = &manifests[0];
    check_names(first_dir, &first.evaluation)?;
    let count = first.shard.count;
    let mut by_index: Vec<Option<usize>> = vec![None; count];
    for (i, (dir, m)) in dirs.iter().zip(&manifests).enumerate() {
        if let Some(field) = m.evaluation.difference(&first.evaluation) {
            return Err(refuse(
                dir,
                format!(
                    "a shard of another evaluation than {}: the {field} differ",
                    first_dir.display()
                ),
            ));
        }
        if m.shard.count != count {
            return Err(refuse(
                dir,
                format!(
                    "shard {} of a {}-way split, but {} is shard {} of a {count}-way split",
                    m.shard,
                    m.shard.count,
                    first_dir.display(),
                    first.shard
                ),
            ));
        }
        let slot = &mut by_index[m.shard.index - 1];
        if let Some(other) = *slot {
            return Err(refuse(
                dir,
                format!(
                    "shard {} again: {} is shard {} too",
                    m.shard,
                    dirs[other].display(),
                    m.shard
                ),
            ));
        }
        *slot = Some(i);
    }
    let missing: Vec<String> = (1..=count)
        .filter(|k| by_index[k - 1].is_none())
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(refuse(
            first_dir,
            format!(
                "shard{} {} of this evaluation {} missing (given: {})",
                if missing.len() == 1 { "" } else { "s" },
                missing.join(", "),
                if missing.len() == 1 { "is" } else { "are" },
                given(dirs, &manifests)
            ),
        ));
    }
    let evaluation = first.evaluation.clone();
    let plan = evaluation.plan();
    // Each shard's episodes, checked against its slice of the plan.
    let mut slices = Vec::with_capacity(count);
    for slot in &by_index {
        let i = slot.expect("every shard is present");
        let (dir, m) = (&dirs[i], &manifests[i]);
        let path = dir.join(RESULTS);
        let results = Results::load(&path)?;
        let expected: Vec<_> = m.shard.slice(plan.clone());
        if results.episodes.len() != expected.len() || m.episodes != expected.len() {
            return Err(ExperimentError::BadFile {
                path,
                problem: format!(
                    "holds {} episodes; shard {} of this evaluation has {}",
                    results.episodes.len(),
                    m.shard,
                    expected.len()
                ),
            });
        }
        for (n, (e, want)) in results.episodes.iter().zip(&expected).enumerate() {
            if (e.strategy.as_str(), e.scene.as_str(), e.seed) != *want {
                return Err(ExperimentError::BadFile {
                    path,
                    problem: format!(
                        "episode {} is {} on {} seed {}, but shard {} has {} on {} seed {} there",
                        n + 1,
                        e.strategy,
                        e.scene,
                        e.seed,
                        m.shard,
                        want.0,
                        want.1,
                        want.2
                    ),
                });
            }
        }
        slices.push((dir.clone(), results.episodes.into_iter()));
    }
    // Round-robin back: episode i of the plan is the next one of shard i % N.
    let mut episodes = Vec::with_capacity(plan.len());
    let mut sources = Vec::with_capacity(plan.len());
    for i in 0..plan.len() {
        let (dir, slice) = &mut slices[i % count];
        episodes.push(slice.next().expect("slice lengths were checked"));
        sources.push(dir.clone());
    }
    Ok(Merged {
        evaluation,
        results: Results { episodes },
        sources,
    })
}

fn given(dirs: &[PathBuf], manifests: &[Manifest]) -> String {
    dirs.iter()
        .zip(manifests)
        .map(|(d, m)| format!("{} = {}", d.display(), m.shard))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Strategy and scene names become file names of traces and arrangements: a manifest whose
/// names would lead out of the directory (or are empty) is refused.
fn check_names(dir: &Path, evaluation: &Evaluation) -> Result<(), ExperimentError> {
    let names = evaluation.strategies.iter().chain(&evaluation.scenes);
    for name in names {
        let bad = name.is_empty()
            || name == ".."
            || name.contains(|c: char| c == '/' || c == '\\' || c.is_control());
        if bad {
            return Err(ExperimentError::BadFile {
                path: dir.join(super::shard::MANIFEST),
                problem: format!("`{name}` is not a strategy or scene name"),
            });
        }
    }
    if evaluation.seeds.is_empty() {
        return Err(ExperimentError::BadFile {
            path: dir.join(super::shard::MANIFEST),
            problem: "no seeds".into(),
        });
    }
    Ok(())
}
