//! Which units the sphere fit of `perception::sphere` takes for one resting ball, on design
//! scenes (never the test piles `scenes/fig8*`), labelled by ground truth.
//!
//! Each drop of each scene is observed, then pushed PUSHES times (one of the three smallest
//! units, a random direction, up to 4 cm) and observed after each push; every unit of every
//! observation prints one line: its points, the items in it and their names, the fitted
//! radius, RMS distance, share of points within the tolerance, the centre's height above
//! its radius, and whether `resting_ball` accepts it.
//!
//! `cargo run --release --example round_units -- SEEDS PUSHES SCENE...`
use pile::eval::{Direction, PushAction, UnitId as EvalUnitId};
use pile::framework::cycle::{PushHistory, plan_push};
use pile::framework::geometry::crop;
use pile::perception::sphere::{RoundParams, fit_sphere, resting_ball};
use pile::perception::{SegmentParams, segment};
use pile::planning::PushPlanner;
use pile::robot::sim::{Scene, SimRobot};
use pile::robot::{GroundTruth, PushCommand, Robot};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        return Err("usage: round_units SEEDS PUSHES SCENE...".into());
    }
    let seeds: u64 = args[0].parse()?;
    let pushes: u32 = args[1].parse()?;
    let rp = RoundParams::default();
    println!("scene\tseed\tstep\tunit\tpoints\titems\tnames\tr\trms\tinside\trest\tball");
    for path in &args[2..] {
        if path.contains("fig8") {
            return Err(format!("{path}: the test piles are not for design").into());
        }
        for seed in 1..=seeds {
            let mut scene = Scene::load(path)?;
            scene.seed = 9000 + seed;
            let mut robot = SimRobot::new(scene)?;
            let w = robot.workspace();
            let params = SegmentParams {
                workspace: Some(crop(&w)),
                ..SegmentParams::default()
            };
            for k in 0..=pushes {
                let obs = robot.observe()?;
                let s = segment(&obs, &params)?;
                for u in &s.units {
                    let items = robot.items_in_pixels(&u.cloud.pixels, 0.05);
                    let names: Vec<String> = items
                        .iter()
                        .map(|&i| robot.world().items[i as usize].name.clone())
                        .collect();
                    let f = fit_sphere(&u.cloud.points, rp.tolerance);
                    let ball = resting_ball(&u.cloud.points, &rp).is_some();
                    match f {
                        Some(f) => println!(
                            "{path}\t{seed}\t{k}\t{}\t{}\t{}\t{}\t{:.4}\t{:.4}\t{:.3}\t{:.4}\t{ball}",
                            u.id.0,
                            u.cloud.len(),
                            items.len(),
                            names.join(","),
                            f.radius,
                            f.rms,
                            f.inside,
                            f.centre.z - f.radius
                        ),
                        None => println!(
                            "{path}\t{seed}\t{k}\t{}\t{}\t{}\t{}\tNaN\tNaN\tNaN\tNaN\t{ball}",
                            u.id.0,
                            u.cloud.len(),
                            items.len(),
                            names.join(",")
                        ),
                    }
                }
                if k == pushes || s.units.is_empty() {
                    break;
                }
                // One of the three smallest units (the strategies push the smallest), in turn.
                let mut ids: Vec<_> = s.units.iter().collect();
                ids.sort_by(|a, b| a.footprint_area.total_cmp(&b.footprint_area));
                let unit = ids[(k as usize * 7 + seed as usize) % ids.len().min(3)];
                let action = PushAction {
                    unit: EvalUnitId(unit.id.0),
                    max_length: 0.04,
                    direction: Direction::Random,
                    height: 0.02,
                    min_length: pile::planning::MIN_PUSH,
                    angle: 0.0,
                };
                let Ok(plan) = plan_push(
                    &PushPlanner::default(),
                    &s,
                    unit.id,
                    &action,
                    &w,
                    seed * 100 + u64::from(k),
                    PushHistory::default(),
                ) else {
                    continue;
                };
                let _ = robot.push(&PushCommand {
                    start: plan.start,
                    direction: plan.direction,
                    length: plan.length,
                    height: plan.height,
                });
            }
        }
    }
    Ok(())
}
