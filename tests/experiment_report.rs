//! Reports of an evaluation from a small fixed results file: Table II (snapshot), the CSV,
//! the JSON round trip, and the error for a malformed file.

use std::path::Path;

use pile::experiment::Results;
use pile::experiment::report::{self, Cell, Spread};

fn small() -> Results {
    Results::load(Path::new("tests/data/results_small.json")).expect("the fixed results load")
}

/// The value of `label`'s row in `column` (0 = first value column) of a markdown table.
fn cell(table: &str, label: &str, column: usize) -> String {
    let row = table
        .lines()
        .find(|l| l.split('|').nth(2).map(str::trim) == Some(label))
        .unwrap_or_else(|| panic!("no row {label}"));
    row.split('|').nth(3 + column).unwrap().trim().to_string()
}

#[test]
fn table2_has_the_papers_rows_one_column_per_strategy_and_scene_and_totals() {
    let results = small();
    let table = report::table2(&results);
    insta::assert_snapshot!(table);
    let header = table.lines().next().unwrap();
    for col in [
        "grasp_only<br>pile_a",
        "grasp_only<br>pile_b",
        "grasp_only<br>total",
        "adaptive<br>pile_a",
        "adaptive<br>total",
    ] {
        assert!(header.contains(col), "{header}");
    }
    // grasp_only on pile_a: 8 attempts over 2 seeds, 5 single grasps, 1 lucky, 1 multiple,
    // 1 empty multiple.
    assert_eq!(cell(&table, "Grasp attempts", 0), "4");
    assert_eq!(cell(&table, "Success (i) Single grasp", 0), "2.5");
    assert_eq!(cell(&table, "(iv) Multiple grasp", 0), "0.5");
    assert_eq!(cell(&table, "(Single+Lucky)/Attempts", 0), ".75");
    assert_eq!(cell(&table, "Perturbation pushes", 0), "-");
    // adaptive total (column 5): 12 of 14 items counted; one seed ended at the cycle limit.
    assert_eq!(cell(&table, "Count accuracy", 5), ".86");
    assert_eq!(cell(&table, "Actual number in pile", 5), "7");
    assert_eq!(cell(&table, "Ended by the strategy", 5), "3/4");
    assert_eq!(cell(&table, "(vii) Lost items", 5), "0.5");
    // Pushes per counted, pooled: (18 + 21 + 12 + 40) / 12.
    assert_eq!(
        cell(&table, "Pushes/Counted", 5),
        format!("{:.1}", 91.0 / 12.0)
    );
}

#[test]
fn cells_sum_their_episodes() {
    let results = small();
    let c = Cell::of(results.cell("adaptive", "pile_b"));
    assert_eq!((c.episodes, c.items, c.counted, c.attempts), (2, 6, 5, 5));
    assert_eq!((c.pushes, c.done, c.lost), (52, 1, 0));
    assert_eq!(c.robot_seconds, 1300.0);
}

#[test]
fn csv_has_one_row_per_episode_with_the_summary_keys() {
    let results = small();
    let csv = report::csv(&results);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + results.episodes.len());
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(&header[..3], ["strategy", "scene", "seed"]);
    for row in &lines[1..] {
        assert_eq!(row.split(',').count(), header.len(), "{row}");
    }
    let seed2 = lines[6].split(',').collect::<Vec<_>>();
    assert_eq!(&seed2[..5], ["adaptive", "pile_a", "2", "4", "3"]);
    insta::assert_snapshot!(csv);
}

#[test]
fn json_round_trips_with_the_issue_keys() {
    let results = small();
    let text = report::json(&results);
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let first = &value["episodes"][0];
    for key in ["strategy", "scene", "seed", "summary", "grasps"] {
        assert!(first.get(key).is_some(), "missing {key}");
    }
    assert_eq!(first["grasps"][0]["outcome"], "empty_multiple");
    let back: Results = serde_json::from_str(&text).unwrap();
    assert_eq!(back, results);
}

#[test]
fn spread_over_seeds() {
    let s = Spread::of(&[0.5, 1.0, 0.75]).unwrap();
    assert_eq!((s.mean, s.min, s.max, s.n), (0.75, 0.5, 1.0, 3));
    assert!(Spread::of(&[]).is_none());
    let results = small();
    let rates = report::spreads(&results, |e| Some(e.summary.single_rate));
    assert_eq!(rates.len(), 4);
    let (strategy, scene, spread) = &rates[2];
    assert_eq!((strategy.as_str(), scene.as_str()), ("adaptive", "pile_a"));
    assert_eq!(spread.unwrap().max, 1.0);
}

#[test]
fn a_malformed_results_file_is_named_in_the_error() {
    let dir = std::env::temp_dir().join(format!("pile-results-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("results.json");
    std::fs::write(&path, r#"{"episodes": [{"strategy": "x"}]}"#).unwrap();
    let e = Results::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("results.json") && e.contains("missing field"),
        "{e}"
    );
    let e = Results::load(&dir.join("absent.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("absent.json"), "{e}");
}
