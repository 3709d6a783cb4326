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

use pile::robot::Robot;
use pile::robot::sim::{ItemState, ItemTruth};

mod replay;
use replay::{Move, Trace, item_ids};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        return Err("usage: replay_truth TRACE.jsonl [SCENE.toml] [LAST_CYCLE]".into());
    };
    let trace = Trace::read(path)?;
    let last: u64 = match args.get(2) {
        Some(c) => c
            .parse()
            .map_err(|_| format!("LAST_CYCLE must be a whole number, not `{c}`"))?,
        None => u64::MAX,
    };
    let (mut robot, scene) = trace.robot(args.get(1).map(PathBuf::from).as_deref())?;
    println!("{}, seed {}: {}", trace.scene, trace.seed, scene.display());
    for (i, e) in trace.events.iter().enumerate() {
        let Some(command) = trace.move_at(i)? else {
            continue;
        };
        let cycle = e["cycle"]
            .as_u64()
            .ok_or_else(|| format!("{}: an act event without its cycle", trace.at(i)))?;
        if cycle > last {
            break;
        }
        let before = robot.items();
        let what = match command {
            Move::Push(push) => {
                let report = robot.push(&push)?;
                format!(
                    "push from ({:.3}, {:.3}) toward {:.0} deg, {:.1} cm at {:.1} cm{}",
                    push.start.x,
                    push.start.y,
                    push.direction.y.atan2(push.direction.x).to_degrees(),
                    push.length * 100.0,
                    push.height * 100.0,
                    if report.contact {
                        ""
                    } else {
                        ", touching nothing"
                    }
                )
            }
            Move::Grasp(grasp) => {
                robot.grasp_and_place(&grasp)?;
                let ids = |items: &[pile::robot::sim::ItemId]| -> Vec<u64> {
                    items.iter().map(|id| u64::from(id.0)).collect()
                };
                let (lifted, placed) = robot
                    .last_grasp()
                    .map_or_else(Default::default, |g| (ids(&g.lifted), ids(&g.placed)));
                let recorded = trace
                    .grasp_truth_after(i)
                    .map(|t| item_ids(t, "grasped_items"));
                if recorded.as_ref().is_some_and(|r| *r != placed) {
                    return Err(format!(
                        "{}: the replay placed items {placed:?} where the trace's grasp \
                         placed {recorded:?}: the scene, seed or pile differ from the run's",
                        trace.at(i),
                        recorded = recorded.unwrap_or_default()
                    )
                    .into());
                }
                format!(
                    "grasp at ({:.3}, {:.3}), lifting {lifted:?}, placing {placed:?}",
                    grasp.center.x, grasp.center.y
                )
            }
        };
        println!("{cycle:4} {what}: {}", moved(&before, &robot.items()));
    }
    Ok(())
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
