//! What every action of a simulated episode did to the items, from its trace: the episode's
//! pushes and grasps are replayed on the simulator (the same scene and seed give the same
//! pile and, command for command, the same physics), and each prints the items that moved
//! more than 3 mm and how far, in cm. A push also prints its start, direction, length and
//! fingertip height, and whether the fingertips touched an item.
//!
//! It is how the wasted pushes of docs/results.md ("This round") were found: pushes that
//! passed over low items, and joint pushes that slid one item back and forth.
//!
//! `cargo run --release --example replay_truth -- TRACE.jsonl [SCENE.toml] [LAST_CYCLE]`
//!
//! The trace is `pile run --trace` or a trace of `pile eval`. The scene defaults to
//! `scenes/NAME.toml` for the trace's scene name; the seed is the trace's. A replay that
//! stops agreeing with the trace (a grasp placing other items than it recorded) is an error.
use std::path::PathBuf;

use nalgebra::{Point2, Point3, Vector2};
use pile::robot::sim::{ItemState, ItemTruth, SimRobot};
use pile::robot::{GraspCommand, PushCommand, Robot};
use serde_json::Value;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(trace) = args.first() else {
        return Err("usage: replay_truth TRACE.jsonl [SCENE.toml] [LAST_CYCLE]".into());
    };
    let text =
        std::fs::read_to_string(trace).map_err(|e| format!("cannot read trace {trace}: {e}"))?;
    let events: Vec<(usize, Value)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            serde_json::from_str(l)
                .map(|v| (i + 1, v))
                .map_err(|e| format!("{trace}:{}: not a trace event: {e}", i + 1))
        })
        .collect::<Result<_, _>>()?;
    let start = match events.first() {
        Some((_, e)) if e["event"] == "start" => e,
        _ => return Err(format!("{trace}: the first line is not the trace's start event").into()),
    };
    let field = |line: usize, e: &Value, key: &str| -> Result<f64, String> {
        e[key]
            .as_f64()
            .ok_or_else(|| format!("{trace}:{line}: `{key}` is missing or not a number"))
    };
    let pair = |line: usize, e: &Value, key: &str| -> Result<[f64; 2], String> {
        match (e[key][0].as_f64(), e[key][1].as_f64()) {
            (Some(x), Some(y)) => Ok([x, y]),
            _ => Err(format!("{trace}:{line}: `{key}` is not a pair of numbers")),
        }
    };
    let name = start["scene"]
        .as_str()
        .ok_or_else(|| format!("{trace}:1: the start event names no scene"))?;
    let seed = start["seed"]
        .as_u64()
        .ok_or_else(|| format!("{trace}:1: the start event has no seed"))?;
    let scene = args.get(1).map_or_else(
        || PathBuf::from(format!("scenes/{name}.toml")),
        PathBuf::from,
    );
    let last: u64 = match args.get(2) {
        Some(c) => c
            .parse()
            .map_err(|_| format!("LAST_CYCLE must be a whole number, not `{c}`"))?,
        None => u64::MAX,
    };
    let mut robot = SimRobot::from_file(&scene, Some(seed))?;
    println!("{name}, seed {seed}: {}", scene.display());
    for (line, e) in &events {
        // Only pushes and grasps move anything (a `skip` act is a push the planner had none for).
        if e["event"] != "act" || !(e["action"] == "push" || e["action"] == "grasp") {
            continue;
        }
        let cycle = e["cycle"]
            .as_u64()
            .ok_or_else(|| format!("{trace}:{line}: an act event without its cycle"))?;
        if cycle > last {
            break;
        }
        let before = robot.items();
        let what = if e["action"] == "push" {
            let [x, y] = pair(*line, e, "start")?;
            let degrees = field(*line, e, "direction_deg")?;
            let (length, height) = (field(*line, e, "length")?, field(*line, e, "height")?);
            let d = degrees.to_radians();
            let report = robot.push(&PushCommand {
                start: Point2::new(x, y),
                direction: Vector2::new(d.cos(), d.sin()),
                length,
                height,
            })?;
            format!(
                "push from ({x:.3}, {y:.3}) toward {degrees:.0} deg, {:.1} cm at {:.1} cm{}",
                length * 100.0,
                height * 100.0,
                if report.contact {
                    ""
                } else {
                    ", touching nothing"
                }
            )
        } else {
            let [x, y] = pair(*line, e, "center")?;
            robot.grasp_and_place(&GraspCommand {
                center: Point3::new(x, y, field(*line, e, "height")?),
                yaw: field(*line, e, "yaw_deg")?.to_radians(),
                opening: field(*line, e, "opening")?,
            })?;
            let ids = |items: &[pile::robot::sim::ItemId]| -> Vec<u64> {
                items.iter().map(|id| u64::from(id.0)).collect()
            };
            let (lifted, placed) = robot
                .last_grasp()
                .map_or_else(Default::default, |g| (ids(&g.lifted), ids(&g.placed)));
            let recorded = grasp_after(&events, *line);
            if recorded.as_ref().is_some_and(|r| *r != placed) {
                return Err(format!(
                    "{trace}:{line}: the replay placed items {placed:?} where the trace's grasp \
                     placed {recorded:?}: the scene, seed or pile differ from the run's",
                    recorded = recorded.unwrap_or_default()
                )
                .into());
            }
            format!("grasp at ({x:.3}, {y:.3}), lifting {lifted:?}, placing {placed:?}")
        };
        println!("{cycle:4} {what}: {}", moved(&before, &robot.items()));
    }
    Ok(())
}

/// The items the trace's grasp event after line `line` says were placed in the arrangement
/// area (its `grasped_items`).
fn grasp_after(events: &[(usize, Value)], line: usize) -> Option<Vec<u64>> {
    let (_, e) = events
        .iter()
        .find(|(l, e)| *l > line && e["event"] == "grasp")?;
    e["truth"]["grasped_items"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_u64).collect())
}

/// The items in the pile before that moved more than 3 mm on the table, with how far (cm).
fn moved(before: &[ItemTruth], after: &[ItemTruth]) -> String {
    let moved: Vec<String> = before
        .iter()
        .zip(after)
        .filter(|(b, _)| b.state == ItemState::InPile)
        .filter_map(|(b, a)| {
            let d = (a.position[0] - b.position[0]).hypot(a.position[1] - b.position[1]);
            (d > 0.003).then(|| format!("{} {:.1}", b.name, d * 100.0))
        })
        .collect();
    if moved.is_empty() {
        "no item moved".into()
    } else {
        moved.join(", ")
    }
}
