//! Where `segment()`'s time goes, per sub-stage, on 640 x 480 frames of the simulator's
//! scenes and on the real clouds of ../shared/data (`$PILE_REAL_DATA`).
//!
//! ```text
//! taskset -c 0 cargo run --release --example segment_stages            # the stage table
//! taskset -c 0 cargo run --release --example segment_stages -- --time milk_cartoon_all_small_clorox.pcd
//! valgrind --tool=callgrind target/release/examples/segment_stages fig8a  # 5 calls, for profiles
//! target/release/examples/segment_stages --once milk_cartoon_all_small_clorox.pcd  # load + 1 call
//! ```
//!
//! Times are on-CPU (Linux `/proc/thread-self/schedstat`), averaged over at least 0.4 s of
//! calls, so that other processes sharing the core do not inflate them; `--time` also prints
//! the median wall time per call.

use std::hint::black_box;
use std::time::Instant;

use pile::observation::Observation;
use pile::perception::cloud::Cloud;
use pile::perception::cluster::euclidean_clusters;
use pile::perception::crop::crop;
use pile::perception::organised::{Organised, organised_clusters};
use pile::perception::segment::table;
use pile::perception::units::{SpatialUnit, UnitId};
use pile::perception::{SegmentParams, load_observation, segment};
use pile::robot::Robot;
use pile::robot::sim::{Scene, SimRobot};

const SCENES: [&str; 5] = ["fig8a", "fig8b", "fig8c", "fig8d", "demo"];
const CLOUDS: [&str; 2] = [
    "milk_cartoon_all_small_clorox.pcd",
    "table_scene_mug_stereo_textured.pcd",
];

/// On-CPU time of this thread in nanoseconds.
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// (median wall ms, mean on-CPU ms) per call over at least 0.4 s of CPU (schedstat is
/// updated in scheduler ticks, hence the long run).
fn time(mut f: impl FnMut()) -> (f64, f64) {
    f();
    let (t, start) = (cpu_ns(), Instant::now());
    let mut walls = Vec::new();
    while cpu_ns() - t < 400_000_000 && start.elapsed().as_secs() < 20 {
        let w = Instant::now();
        f();
        walls.push(w.elapsed().as_secs_f64() * 1e3);
    }
    let cpu = (cpu_ns() - t) as f64 / walls.len() as f64 / 1e6;
    walls.sort_by(f64::total_cmp);
    (walls[walls.len() / 2], cpu)
}

fn cpu(f: impl FnMut()) -> f64 {
    time(f).1
}

/// A frame of a scene as the run loop sees it, with the loop's workspace crop.
fn scene_frame(name: &str) -> (Observation, SegmentParams) {
    let scene = Scene::load(format!("scenes/{name}.toml")).expect("scene");
    let mut robot = SimRobot::new(scene).expect("robot");
    let w = robot.workspace();
    let params = SegmentParams {
        workspace: Some(pile::framework::geometry::crop(&w)),
        ..SegmentParams::default()
    };
    (robot.observe().expect("frame"), params)
}

fn real_frame(name: &str) -> Option<(Observation, SegmentParams)> {
    let dir = pile::perception::real_data_dir()?;
    let obs = load_observation(&dir.join("pcl").join(name)).ok()?;
    Some((obs, SegmentParams::default()))
}

fn frame(name: &str) -> (Observation, SegmentParams) {
    if name.ends_with(".pcd") {
        real_frame(name).unwrap_or_else(|| panic!("{name}: no real data"))
    } else {
        scene_frame(name)
    }
}

fn stages(name: &str, obs: &Observation, params: &SegmentParams) {
    let total = cpu(|| {
        black_box(segment(obs, params).unwrap());
    });
    let old_back_projection = cpu(|| {
        black_box(Cloud::from_observation(obs));
    });
    let plane = cpu(|| {
        black_box(table(obs, params).unwrap());
    });
    let (_, pose) = table(obs, params).unwrap();
    let crop_ms = cpu(|| {
        black_box(crop(obs, &pose, &params.crop()));
    });
    let kept = crop(obs, &pose, &params.crop());
    let organised = Organised {
        points: &kept.cloud.points,
        pixels: &kept.cloud.pixels,
        intrinsics: &obs.intrinsics,
        min_depth: kept.min_depth,
    };
    let reference = cpu(|| {
        black_box(euclidean_clusters(&kept.cloud.points, &params.cluster));
    });
    let clustering = cpu(|| {
        black_box(organised_clusters(&organised, &params.cluster));
    });
    let clusters = organised_clusters(&organised, &params.cluster);
    let units = cpu(|| {
        for (k, m) in clusters.iter().enumerate() {
            black_box(SpatialUnit::from_cloud(
                UnitId(k as u32),
                kept.cloud.select(m),
            ));
        }
    });
    println!(
        "{name:<36} {total:6.2} | {plane:6.2} {crop_ms:5.2} {clustering:6.2} {units:5.2} | \
         {reference:6.2} {old_back_projection:6.2} | {:6} {:3}",
        kept.cloud.len(),
        clusters.len()
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [flag, name] if flag == "--time" => {
            let (obs, params) = frame(name);
            let (wall, cpu) = time(|| {
                black_box(segment(&obs, &params).unwrap());
            });
            println!("{wall:.3} {cpu:.3}");
        }
        [flag, name] if flag == "--once" => {
            let (obs, params) = frame(name);
            let scene = segment(&obs, &params).unwrap();
            println!("{} units", scene.units.len());
        }
        [name] => {
            let (obs, params) = frame(name);
            for _ in 0..5 {
                black_box(segment(&obs, &params).unwrap());
            }
        }
        _ => {
            println!(
                "on-CPU ms per call; segment = plane + crop + cluster + units (+ labels)\n\
                 {:<36} {:>6} | {:>6} {:>5} {:>6} {:>5} | {:>6} {:>6} | {:>6} {:>3}",
                "frame",
                "segmnt",
                "plane",
                "crop",
                "clustr",
                "units",
                "refcl",
                "oldbp",
                "kept",
                "cl"
            );
            for name in SCENES {
                let (obs, params) = scene_frame(name);
                stages(name, &obs, &params);
            }
            for name in CLOUDS {
                match real_frame(name) {
                    Some((obs, params)) => stages(name, &obs, &params),
                    None => println!("{name}: no real data, skipped"),
                }
            }
            println!(
                "refcl: euclidean_clusters (cell hash) on the same kept points; \
                 oldbp: back-projecting every valid pixel, as segment did before"
            );
        }
    }
}
