//! How rigidly the items of a unit moved together in the pushes before it was grasped, for
//! every grasp of several items in simulated traces: could any before/after motion evidence
//! have told the unit from one item?
//!
//! Each trace's pushes and grasps are replayed on the simulator (as `replay_truth` does).
//! For a grasp whose unit held several items (the trace's ground truth: a lucky, multiple,
//! empty multiple or cluttered grasp), each push on that target since it was chosen gets a
//! *rigid residual*: for every pair of the unit's items, how far one item's centre of mass
//! ended from where the other item's motion (rotation and translation) would have carried
//! it, the smaller of the two ways round; the worst pair counts. Two items that moved as one
//! body have a residual of about 0; one that stayed while the other moved, the distance
//! moved.
//!
//! A push is *rigid* below 4 mm: about two pixel spacings of the 640 x 480 camera at the
//! table and below the dense match's 6 mm radius, so no match of the before and after views
//! can see the items part. The summary counts the grasps by what their last two pushes were.
//!
//! `cargo run --release --example comoving -- TRACE.jsonl...` (traces of `pile eval`, whose
//! scenes are `scenes/NAME.toml`; `--verbose` prints every push).
use std::collections::BTreeMap;
use std::path::PathBuf;

use nalgebra::{Point2, Point3, Vector2};
use pile::robot::sim::{ItemId, SimRobot};
use pile::robot::{GraspCommand, PushCommand, Robot};
use serde_json::Value;

/// Below this residual (metres) two items moved as one body for the sensor.
const RIGID: f32 = 0.004;

/// Outcomes of a grasp of a unit of several items.
const SEVERAL: [&str; 4] = ["lucky", "multiple", "empty_multiple", "cluttered"];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let verbose = args.iter().any(|a| a == "--verbose");
    args.retain(|a| a != "--verbose");
    if args.is_empty() {
        return Err("usage: comoving [--verbose] TRACE.jsonl...".into());
    }
    // (outcome, what its last two pushes were) -> grasps
    let mut summary: BTreeMap<(String, &str), usize> = BTreeMap::new();
    for trace in &args {
        for grasp in several_item_grasps(trace)? {
            if verbose {
                println!("{trace}: cycle {} {}", grasp.cycle, grasp.outcome);
                for r in &grasp.residuals {
                    println!("  push: rigid residual {:.1} mm", r * 1000.0);
                }
            }
            let last: Vec<f32> = grasp.residuals.iter().rev().take(2).copied().collect();
            let rigid = last.iter().filter(|&&r| r < RIGID).count();
            let kind = match (rigid, last.len()) {
                (_, 0) => "no push",
                (r, n) if r == n => "every one rigid",
                (0, _) => "none rigid",
                _ => "one rigid",
            };
            *summary.entry((grasp.outcome, kind)).or_default() += 1;
        }
    }
    let total: usize = summary.values().sum();
    println!("grasps of several items: {total}; by their last two pushes (rigid: residual < 4 mm)");
    for ((outcome, kind), n) in &summary {
        println!("  {outcome:15} {kind:16} {n:4}");
    }
    Ok(())
}

/// One grasp of several items and the rigid residuals of the pushes on its target.
struct Grasp {
    cycle: u64,
    outcome: String,
    residuals: Vec<f32>,
}

fn several_item_grasps(trace: &str) -> Result<Vec<Grasp>, String> {
    let text =
        std::fs::read_to_string(trace).map_err(|e| format!("cannot read trace {trace}: {e}"))?;
    let events: Vec<Value> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            serde_json::from_str(l)
                .map_err(|e| format!("{trace}:{}: not a trace event: {e}", i + 1))
        })
        .collect::<Result<_, _>>()?;
    let start = events
        .first()
        .filter(|e| e["event"] == "start")
        .ok_or_else(|| format!("{trace}: the first line is not the trace's start event"))?;
    let (Some(name), Some(seed)) = (start["scene"].as_str(), start["seed"].as_u64()) else {
        return Err(format!("{trace}:1: the start event names no scene or seed"));
    };
    let scene = PathBuf::from(format!("scenes/{name}.toml"));
    let mut robot = SimRobot::from_file(&scene, Some(seed))
        .map_err(|e| format!("{trace}: scene {}: {e}", scene.display()))?;
    let num = |i: usize, v: &Value| {
        v.as_f64()
            .ok_or_else(|| format!("{trace}:{}: a number is missing", i + 1))
    };
    let mut grasps = Vec::new();
    // Item poses before and after each push on the current target.
    let mut pushes = Vec::new();
    for (i, e) in events.iter().enumerate() {
        if e["event"] == "target" && e["kept"] == false {
            pushes.clear();
        }
        if e["event"] != "act" || !(e["action"] == "push" || e["action"] == "grasp") {
            continue;
        }
        let poses = |robot: &SimRobot| {
            (0..robot.items().len())
                .map(|k| robot.world().pose(ItemId(k as u16)))
                .collect::<Vec<_>>()
        };
        let before = poses(&robot);
        if e["action"] == "push" {
            let d = num(i, &e["direction_deg"])?.to_radians();
            robot
                .push(&PushCommand {
                    start: Point2::new(num(i, &e["start"][0])?, num(i, &e["start"][1])?),
                    direction: Vector2::new(d.cos(), d.sin()),
                    length: num(i, &e["length"])?,
                    height: num(i, &e["height"])?,
                })
                .map_err(|e| format!("{trace}:{}: {e}", i + 1))?;
            pushes.push((before, poses(&robot)));
            continue;
        }
        let truth = events[i + 1..]
            .iter()
            .find(|g| g["event"] == "grasp")
            .map(|g| &g["truth"])
            .ok_or_else(|| format!("{trace}:{}: a grasp without its grasp event", i + 1))?;
        let outcome = truth["outcome"].as_str().unwrap_or_default().to_string();
        if SEVERAL.contains(&outcome.as_str()) {
            let items: Vec<usize> = truth["target_items"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .filter_map(Value::as_u64)
                        .map(|k| k as usize)
                        .collect()
                })
                .unwrap_or_default();
            let residuals = pushes
                .iter()
                .map(|(b, a)| rigid_residual(&items, b, a))
                .collect();
            grasps.push(Grasp {
                cycle: e["cycle"].as_u64().unwrap_or_default(),
                outcome,
                residuals,
            });
        }
        robot
            .grasp_and_place(&GraspCommand {
                center: Point3::new(
                    num(i, &e["center"][0])?,
                    num(i, &e["center"][1])?,
                    num(i, &e["height"])?,
                ),
                yaw: num(i, &e["yaw_deg"])?.to_radians(),
                opening: num(i, &e["opening"])?,
            })
            .map_err(|e| format!("{trace}:{}: {e}", i + 1))?;
        pushes.clear();
    }
    Ok(grasps)
}

/// The worst pair's residual (metres): how far one item's centre ended from where the other
/// item's motion would have carried it, the smaller of the two ways round.
fn rigid_residual(
    items: &[usize],
    before: &[rapier3d::prelude::Pose],
    after: &[rapier3d::prelude::Pose],
) -> f32 {
    let carried = |by: usize, of: usize| {
        let motion = after[by] * before[by].inverse();
        (motion.transform_point(before[of].translation) - after[of].translation).length()
    };
    let mut worst = 0.0f32;
    for (k, &a) in items.iter().enumerate() {
        for &b in &items[k + 1..] {
            if a < before.len() && b < before.len() {
                worst = worst.max(carried(a, b).min(carried(b, a)));
            }
        }
    }
    worst
}
