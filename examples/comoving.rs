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

use pile::robot::Robot;
use pile::robot::sim::{ItemId, SimRobot};

mod replay;
use replay::{Move, Trace, item_ids};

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

fn several_item_grasps(path: &str) -> Result<Vec<Grasp>, String> {
    let trace = Trace::read(path)?;
    let (mut robot, _) = trace.robot(None)?;
    let poses = |robot: &SimRobot| {
        (0..robot.items().len())
            .map(|k| robot.world().pose(ItemId(k as u16)))
            .collect::<Vec<_>>()
    };
    let mut grasps = Vec::new();
    // Item poses before and after each push on the current target.
    let mut pushes = Vec::new();
    for (i, e) in trace.events.iter().enumerate() {
        if e["event"] == "target" && e["kept"] == false {
            pushes.clear();
        }
        let Some(command) = trace.move_at(i)? else {
            continue;
        };
        let before = poses(&robot);
        match command {
            Move::Push(push) => {
                robot
                    .push(&push)
                    .map_err(|e| format!("{}: {e}", trace.at(i)))?;
                pushes.push((before, poses(&robot)));
            }
            Move::Grasp(grasp) => {
                let truth = trace
                    .grasp_truth_after(i)
                    .ok_or_else(|| format!("{}: a grasp without its grasp event", trace.at(i)))?;
                let outcome = truth["outcome"].as_str().unwrap_or_default().to_string();
                if SEVERAL.contains(&outcome.as_str()) {
                    let items: Vec<usize> = item_ids(truth, "target_items")
                        .into_iter()
                        .map(|k| k as usize)
                        .collect();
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
                    .grasp_and_place(&grasp)
                    .map_err(|e| format!("{}: {e}", trace.at(i)))?;
                pushes.clear();
            }
        }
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
