//! The report of `pile eval` (Table II, results files, figures), written from the results
//! alone: an unsharded run and `pile eval merge` write it with the same code and give the
//! same bytes.

use std::path::{Path, PathBuf};

use pile::experiment::plots::{self, Bars};
use pile::experiment::shard::Evaluation;
use pile::experiment::{ExperimentError, Results, report};

use super::output::write;

/// The report files `pile eval` writes in `--out` (besides `traces/` and `arrangements/`),
/// named once here for the writing and for the check against the inputs.
pub const TABLE2: &str = "table2.md";
const CSV: &str = "results.csv";
/// `results.json`: every episode (a shard's has its slice only).
pub const JSON: &str = pile::experiment::merge::RESULTS;
const FIG8: &str = "fig8.png";
/// The bar charts, each written as `.png` and `.svg`.
const SINGULATION: &str = "singulation";
const PUSHES: &str = "pushes_per_item";

/// Every report file of an evaluation in `out`.
pub fn report_files(out: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = [TABLE2, CSV, JSON, FIG8].map(|f| out.join(f)).into();
    for chart in [SINGULATION, PUSHES] {
        files.extend(["png", "svg"].map(|ext| out.join(chart).with_extension(ext)));
    }
    files
}

/// Writes Table II, the results files and the figures of `results` (every episode of
/// `evaluation`, in plan order; the arrangements already in `out/arrangements`) and gives
/// the table.
pub fn write_report(
    results: &Results,
    evaluation: &Evaluation,
    out: &Path,
) -> Result<String, ExperimentError> {
    let table = report::table2(results);
    let seeds = &evaluation.seeds;
    let document = format!(
        "# Table II, simulated\n\nMade by `{}`.\n\nCounts are means per episode over {} seed{} \
         ({}..{}); rates are pooled over every grasp or item of a column; a strategy's total is \
         one run of every scene. Time is simulated robot time.\n\n{table}",
        evaluation.command(out),
        seeds.len(),
        if seeds.len() == 1 { "" } else { "s" },
        seeds[0],
        seeds[seeds.len() - 1],
    );
    write(&out.join(TABLE2), &document)?;
    write(&out.join(CSV), &report::csv(results))?;
    write(&out.join(JSON), &report::json(results))?;
    let strategies = results.strategies();
    let scenes = results.scenes();
    let singulation = report::spreads(results, |e| {
        (e.summary.grasp_attempts > 0).then_some(e.summary.single_rate)
    });
    plots::bar_chart(
        &Bars {
            title: "Singulation rate: single grasps / attempts",
            y_label: "single grasps / attempts",
            strategies: &strategies,
            scenes: &scenes,
            values: &singulation,
        },
        &out.join(SINGULATION),
    )?;
    let pushes = report::spreads(results, |e| e.summary.pushes_per_counted);
    plots::bar_chart(
        &Bars {
            title: "Pushes per counted item",
            y_label: "pushes / counted",
            strategies: &strategies,
            scenes: &scenes,
            values: &pushes,
        },
        &out.join(PUSHES),
    )?;
    plots::arrangement_grid(
        &out.join("arrangements"),
        &strategies,
        &scenes,
        seeds[0],
        &out.join(FIG8),
    )?;
    Ok(table)
}

/// Exit status of a written evaluation: an error when some episodes failed.
pub fn failures(results: &Results, what: &Path) -> Result<(), ExperimentError> {
    let failed = results.failed().count();
    if failed > 0 {
        return Err(ExperimentError::EpisodesFailed {
            failed,
            episodes: results.episodes.len(),
            report: what.display().to_string(),
        });
    }
    Ok(())
}
