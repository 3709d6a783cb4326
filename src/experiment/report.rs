//! Reports of an evaluation: Table II as markdown (the paper's rows, one column per strategy
//! and scene, plus a total per strategy), every episode as CSV and as JSON.

use super::Outcome;
use super::eval::{EpisodeRecord, Results};
use crate::vocab::EndReason;

/// Sums over the episodes of one table column.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Cell {
    /// Episodes summed.
    pub episodes: u32,
    /// Episodes the strategy ended itself (`done`).
    pub done: u32,
    /// Items in the piles.
    pub items: u32,
    /// Items counted.
    pub counted: u32,
    /// Grasp attempts.
    pub attempts: u32,
    /// Pushes.
    pub pushes: u32,
    /// Grasps per Table I class, in `Outcome::ALL` order.
    pub outcomes: [u32; 6],
    /// Lost items.
    pub lost: u32,
    /// Robot time, seconds.
    pub robot_seconds: f64,
}

impl Cell {
    /// The sums of `episodes`.
    pub fn of<'a>(episodes: impl IntoIterator<Item = &'a EpisodeRecord>) -> Cell {
        let mut c = Cell::default();
        for e in episodes {
            if e.error.is_some() {
                continue;
            }
            let s = &e.summary;
            c.episodes += 1;
            c.done += u32::from(s.end == EndReason::Done);
            c.items += s.items;
            c.counted += s.counted;
            c.attempts += s.grasp_attempts;
            c.pushes += s.pushes;
            for (slot, o) in c.outcomes.iter_mut().zip(Outcome::ALL) {
                *slot += s.outcomes.get(o);
            }
            c.lost += s.outcomes.lost;
            c.robot_seconds += s.robot_seconds;
        }
        c
    }

    fn outcome(&self, o: Outcome) -> u32 {
        let k = Outcome::ALL.iter().position(|&x| x == o).expect("a class");
        self.outcomes[k]
    }

    fn rate(a: f64, b: f64) -> Option<f64> {
        (b > 0.0).then(|| a / b)
    }
}

/// The rows of Table II: group, label, and the value of a column.
struct Row {
    group: &'static str,
    label: &'static str,
    value: fn(&Column) -> String,
}

/// One table column: its sums, and per-episode means of its counts.
struct Column {
    cell: Cell,
    /// Sums divided by this give the per-episode means shown for counts.
    per: f64,
}

impl Column {
    fn mean(&self, x: u32) -> String {
        let m = f64::from(x) / self.per;
        if (m - m.round()).abs() < 1e-9 {
            format!("{}", m.round())
        } else {
            format!("{m:.1}")
        }
    }

    fn count_or_dash(&self, x: u32) -> String {
        if x == 0 { "-".into() } else { self.mean(x) }
    }
}

fn fraction(x: Option<f64>) -> String {
    match x {
        None => "-".into(),
        Some(v) => {
            let s = format!("{v:.2}");
            s.strip_prefix('0').map(str::to_string).unwrap_or(s)
        }
    }
}

fn one_decimal(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.1}"))
}

const ROWS: &[Row] = &[
    Row {
        group: "Item counts",
        label: "Actual number in pile",
        value: |c| c.mean(c.cell.items),
    },
    Row {
        group: "",
        label: "Items counted by robot",
        value: |c| c.mean(c.cell.counted),
    },
    Row {
        group: "",
        label: "Count accuracy",
        value: |c| fraction(Cell::rate(c.cell.counted.into(), c.cell.items.into())),
    },
    Row {
        group: "Action counts",
        label: "Grasp attempts",
        value: |c| c.mean(c.cell.attempts),
    },
    Row {
        group: "",
        label: "Perturbation pushes",
        value: |c| c.count_or_dash(c.cell.pushes),
    },
    Row {
        group: "Grasp attempt outcomes",
        label: "Success (i) Single grasp",
        value: |c| c.count_or_dash(c.cell.outcome(Outcome::Single)),
    },
    Row {
        group: "",
        label: "(ii) Lucky grasp",
        value: |c| c.count_or_dash(c.cell.outcome(Outcome::Lucky)),
    },
    Row {
        group: "",
        label: "Errors (iii) Cluttered grasp",
        value: |c| c.count_or_dash(c.cell.outcome(Outcome::Cluttered)),
    },
    Row {
        group: "",
        label: "(iv) Multiple grasp",
        value: |c| c.count_or_dash(c.cell.outcome(Outcome::Multiple)),
    },
    Row {
        group: "",
        label: "(v) Empty single",
        value: |c| c.count_or_dash(c.cell.outcome(Outcome::EmptySingle)),
    },
    Row {
        group: "",
        label: "(vi) Empty multiple",
        value: |c| c.count_or_dash(c.cell.outcome(Outcome::EmptyMultiple)),
    },
    Row {
        group: "",
        label: "(vii) Lost items",
        value: |c| c.count_or_dash(c.cell.lost),
    },
    Row {
        group: "Singulation rate",
        label: "Single grasps/Attempts",
        value: |c| {
            fraction(Cell::rate(
                c.cell.outcome(Outcome::Single).into(),
                c.cell.attempts.into(),
            ))
        },
    },
    Row {
        group: "",
        label: "(Single+Lucky)/Attempts",
        value: |c| {
            let ok = c.cell.outcome(Outcome::Single) + c.cell.outcome(Outcome::Lucky);
            fraction(Cell::rate(ok.into(), c.cell.attempts.into()))
        },
    },
    Row {
        group: "Action efficiency",
        label: "Grasp attempts/Counted",
        value: |c| one_decimal(Cell::rate(c.cell.attempts.into(), c.cell.counted.into())),
    },
    Row {
        group: "",
        label: "Pushes/Counted",
        value: |c| {
            if c.cell.pushes == 0 {
                "-".into()
            } else {
                one_decimal(Cell::rate(c.cell.pushes.into(), c.cell.counted.into()))
            }
        },
    },
    Row {
        group: "",
        label: "Time[minutes]/Counted",
        value: |c| {
            one_decimal(Cell::rate(
                c.cell.robot_seconds / 60.0,
                c.cell.counted.into(),
            ))
        },
    },
    Row {
        group: "Episodes",
        label: "Seeds (episodes)",
        value: |c| c.cell.episodes.to_string(),
    },
    Row {
        group: "",
        label: "Ended by the strategy",
        value: |c| format!("{}/{}", c.cell.done, c.cell.episodes),
    },
];

/// Table II as a markdown table: the paper's rows, one column per strategy and scene and a
/// total per strategy. Counts are means per episode over the seeds; rates are pooled over
/// every grasp (or item) of the column; the total is one run of every scene (the sum of the
/// scene means), with rates pooled over all of them.
pub fn table2(results: &Results) -> String {
    let mut header = vec!["".to_string(), "".to_string()];
    let mut columns: Vec<Column> = Vec::new();
    for strategy in results.strategies() {
        let mut total = Cell::default();
        let mut total_per = 0.0;
        for scene in results.scenes() {
            let cell = Cell::of(results.cell(strategy, scene));
            if cell.episodes == 0 {
                continue;
            }
            header.push(format!("{strategy}<br>{scene}"));
            let per = f64::from(cell.episodes);
            total_per = f64::max(total_per, per);
            total = sum_cells(&total, &cell);
            columns.push(Column { cell, per });
        }
        header.push(format!("{strategy}<br>total"));
        columns.push(Column {
            cell: total,
            per: total_per.max(1.0),
        });
    }
    let mut out = String::new();
    out.push_str(&format!("| {} |\n", header.join(" | ")));
    out.push_str(&format!(
        "|{}\n",
        header
            .iter()
            .enumerate()
            .map(|(i, _)| if i < 2 { "---|" } else { "---:|" })
            .collect::<String>()
    ));
    for row in ROWS {
        let mut cells = vec![row.group.to_string(), row.label.to_string()];
        cells.extend(columns.iter().map(|c| (row.value)(c)));
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    let failed: Vec<&EpisodeRecord> = results.failed().collect();
    if !failed.is_empty() {
        out.push_str(&format!(
            "\n**{} failed episode(s)**, left out of the table above:\n\n",
            failed.len()
        ));
        for e in failed {
            let error = e.error.as_deref().unwrap_or_default().replace('\n', " ");
            out.push_str(&format!(
                "- {} on {}, seed {}: {error}\n",
                e.strategy, e.scene, e.seed
            ));
        }
    }
    out
}

fn sum_cells(a: &Cell, b: &Cell) -> Cell {
    let mut c = *a;
    c.episodes += b.episodes;
    c.done += b.done;
    c.items += b.items;
    c.counted += b.counted;
    c.attempts += b.attempts;
    c.pushes += b.pushes;
    for (x, y) in c.outcomes.iter_mut().zip(b.outcomes) {
        *x += y;
    }
    c.lost += b.lost;
    c.robot_seconds += b.robot_seconds;
    c
}

/// Every episode as a CSV row (header first), with the summary's keys flattened.
pub fn csv(results: &Results) -> String {
    let mut out = String::from(
        "strategy,scene,seed,items,counted,count_accuracy,grasp_attempts,pushes,single,lucky,\
         cluttered,multiple,empty_single,empty_multiple,lost,single_rate,single_or_lucky_rate,\
         grasps_per_counted,pushes_per_counted,seconds_per_counted,robot_seconds,cycles,end,\
         wall_seconds\n",
    );
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.4}"));
    for e in &results.episodes {
        let s = &e.summary;
        let o = &s.outcomes;
        let fields = [
            quote(&e.strategy),
            quote(&e.scene),
            e.seed.to_string(),
            s.items.to_string(),
            s.counted.to_string(),
            format!("{:.4}", s.count_accuracy),
            s.grasp_attempts.to_string(),
            s.pushes.to_string(),
            o.single.to_string(),
            o.lucky.to_string(),
            o.cluttered.to_string(),
            o.multiple.to_string(),
            o.empty_single.to_string(),
            o.empty_multiple.to_string(),
            o.lost.to_string(),
            format!("{:.4}", s.single_rate),
            format!("{:.4}", s.single_or_lucky_rate),
            opt(s.grasps_per_counted),
            opt(s.pushes_per_counted),
            opt(s.seconds_per_counted),
            format!("{:.2}", s.robot_seconds),
            s.cycles.to_string(),
            quote(s.end.name()),
            format!("{:.2}", e.wall_seconds),
        ];
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// RFC 4180 quoting where a field needs it.
fn quote(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// `results.json`: `{"episodes": [{"strategy", "scene", "seed", "summary", "grasps", ...}]}`.
pub fn json(results: &Results) -> String {
    serde_json::to_string_pretty(results).expect("results serialise")
}

/// Mean, lowest and highest of per-episode values (the spread over seeds in the figures).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Lowest.
    pub min: f64,
    /// Highest.
    pub max: f64,
    /// Values averaged.
    pub n: usize,
}

impl Spread {
    /// The spread of `values` (NaN-free); `None` for no values.
    pub fn of(values: &[f64]) -> Option<Spread> {
        if values.is_empty() {
            return None;
        }
        let n = values.len();
        Some(Spread {
            mean: values.iter().sum::<f64>() / n as f64,
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            n,
        })
    }
}

/// Per strategy and scene, the spread over seeds of a per-episode value (episodes where it
/// is undefined are left out).
pub fn spreads(
    results: &Results,
    value: impl Fn(&EpisodeRecord) -> Option<f64>,
) -> Vec<(String, String, Option<Spread>)> {
    let mut out = Vec::new();
    for strategy in results.strategies() {
        for scene in results.scenes() {
            let values: Vec<f64> = results.cell(strategy, scene).filter_map(&value).collect();
            out.push((strategy.to_string(), scene.to_string(), Spread::of(&values)));
        }
    }
    out
}
