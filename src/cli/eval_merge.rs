//! `pile eval merge DIR... --out DIR`: the shards of one `pile eval --shard K/N` evaluation
//! put together into the report of one unsharded run (Table II, results files, figures,
//! traces and arrangements, and their HTML reports when they wrote them).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use pile::experiment::ExperimentError;
use pile::experiment::merge::{self, Merged};
use pile::experiment::shard::{MANIFEST, episode_files};

use super::eval_report::{JSON, TABLE2, failures, report_files, write_report};
use super::output::fail;

/// `pile eval merge`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The shards' output directories (`--out` of each `pile eval --shard K/N`), any order.
    #[arg(num_args = 1.., required = true, value_name = "DIR")]
    shards: Vec<PathBuf>,
    /// Output directory of the merged report (not one of the shards).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &Args) -> ExitCode {
    match try_merge(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

fn try_merge(args: &Args) -> Result<(), ExperimentError> {
    let out = &args.out;
    for dir in &args.shards {
        if same_dir(dir, out) {
            return Err(ExperimentError::Shard {
                dir: dir.clone(),
                problem: "is the merge's --out too: merge into another directory".into(),
            });
        }
    }
    let merged = merge::merge(&args.shards)?;
    // Before anything is written: no output may replace one of the shards' files.
    let inputs: Vec<PathBuf> = args
        .shards
        .iter()
        .flat_map(|d| [d.join(JSON), d.join(MANIFEST)])
        .collect();
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    for path in report_files(out) {
        pile::output::check_target(&path, &inputs)?;
    }
    copy_episode_files(&merged, out)?;
    copy_reports(&merged, out)?;
    // A merged directory is a whole evaluation, not a shard.
    let manifest = out.join(MANIFEST);
    if manifest.exists() {
        std::fs::remove_file(&manifest).map_err(|e| ExperimentError::io(&manifest, e))?;
    }
    let table = write_report(&merged.results, &merged.evaluation, out)?;
    println!("{table}");
    println!(
        "{} episodes from {} shards; results in {}",
        merged.results.episodes.len(),
        args.shards.len(),
        out.display()
    );
    failures(&merged.results, &out.join(TABLE2))
}

/// Each episode's trace and arrangement, copied from its shard. A scored episode has both;
/// a failed one may have neither.
fn copy_episode_files(merged: &Merged, out: &Path) -> Result<(), ExperimentError> {
    for (e, dir) in merged.results.episodes.iter().zip(&merged.sources) {
        let from = episode_files(dir, &e.strategy, &e.scene, e.seed);
        let to = episode_files(out, &e.strategy, &e.scene, e.seed);
        for (from, to) in from.iter().zip(&to) {
            let bytes = match std::fs::read(from) {
                Ok(b) => b,
                Err(err) if err.kind() == std::io::ErrorKind::NotFound && e.error.is_some() => {
                    continue;
                }
                Err(err) => {
                    return Err(ExperimentError::BadFile {
                        path: from.clone(),
                        problem: format!("the shard's episode file cannot be read: {err}"),
                    });
                }
            };
            pile::output::write_atomic(to, &bytes, &[from])?;
        }
    }
    Ok(())
}

/// The episodes' HTML reports (`pile eval --shard K/N --reports`), copied from their shards,
/// and an index of the whole evaluation; nothing when no shard wrote reports.
fn copy_reports(merged: &Merged, out: &Path) -> Result<(), ExperimentError> {
    let mut any = false;
    for (e, dir) in merged.results.episodes.iter().zip(&merged.sources) {
        let name = pile::report::index::file_name(&e.strategy, &e.scene, e.seed);
        let from = dir.join("reports").join(&name);
        match std::fs::read(&from) {
            Ok(bytes) => {
                pile::output::write_atomic(&out.join("reports").join(name), &bytes, &[&from])?;
                any = true;
            }
            Err(err) if err.kind() == std::io::ErrorKind::NotFound => {}
            Err(err) => return Err(ExperimentError::io(&from, err)),
        }
    }
    if any {
        let index = pile::report::index::html(&merged.results.episodes);
        pile::output::write_atomic(
            &out.join("reports").join("index.html"),
            index.as_bytes(),
            &[],
        )?;
    }
    Ok(())
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}
