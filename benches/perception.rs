//! Criterion benchmarks of `segment` and `evaluate` on 640 x 480 frames: the real clouds of
//! ../shared/data (skipped when absent), frames of the simulator's Fig. 8 scenes and
//! analytic renders.
//!
//! `taskset -c 0 cargo bench --bench perception` (one core; OpenCV is told to use one thread).

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use pile::observation::Observation;
use pile::perception::cloud::Cloud;
use pile::perception::cluster::{ClusterParams, euclidean_clusters, euclidean_clusters_kdtree};
use pile::perception::crop::crop;
use pile::perception::organised::{Organised, organised_clusters};
use pile::perception::plane::fit_plane;
use pile::perception::{
    EvaluateParams, SceneState, SegmentParams, Target, View, evaluate, load_observation,
    real_data_dir, segment,
};
use pile::robot::Robot;
use pile::robot::sim::{Scene, SimRobot};

fn real(name: &str) -> Option<Observation> {
    let dir = real_data_dir()?;
    load_observation(&dir.join("pcl").join(name)).ok()
}

fn sim_pair() -> (Observation, Observation) {
    let items = [
        common::Item::textured(-0.12, 0.25, [0.08, 0.06, 0.05], 1),
        common::Item::textured(0.0, 0.2, [0.1, 0.07, 0.06], 2),
        common::Item::textured(0.095, 0.2, [0.08, 0.08, 0.09], 3),
        common::Item::textured(0.15, 0.35, [0.06, 0.06, 0.04], 4),
    ];
    let mut pushed = items;
    pushed[0] = items[0].pushed(-0.02, 0.01, 0.1); // away from its neighbour
    (common::render(&items), common::render(&pushed))
}

fn bench_segment(c: &mut Criterion) {
    let params = SegmentParams::default();
    let mut g = c.benchmark_group("segment");
    for name in [
        "milk_cartoon_all_small_clorox.pcd",
        "table_scene_mug_stereo_textured.pcd",
    ] {
        let Some(obs) = real(name) else {
            eprintln!("no real data: skipping segment/{name}");
            continue;
        };
        g.bench_function(name, |b| b.iter(|| segment(&obs, &params).unwrap()));
    }
    let (sim, _) = sim_pair();
    g.bench_function("sim_4_boxes", |b| {
        b.iter(|| segment(&sim, &params).unwrap())
    });
    // A frame of the simulator as the run loop segments it (with its workspace crop).
    for name in ["fig8a", "fig8c"] {
        let scene = Scene::load(format!("scenes/{name}.toml")).unwrap();
        let mut robot = SimRobot::new(scene).unwrap();
        let w = robot.workspace();
        let params = SegmentParams {
            workspace: Some(pile::framework::geometry::crop(&w)),
            ..SegmentParams::default()
        };
        let obs = robot.observe().unwrap();
        g.bench_function(format!("sim_{name}"), |b| {
            b.iter(|| segment(&obs, &params).unwrap())
        });
    }
    g.finish();
}

/// Stages on the milk cloud with PCL's parameters (plane 0.01 m, tolerance 0.02 m, min 100).
fn bench_stages(c: &mut Criterion) {
    let Some(obs) = real("milk_cartoon_all_small_clorox.pcd") else {
        return;
    };
    let cloud = Cloud::from_observation(&obs);
    let plane = SegmentParams::default().plane;
    let (p, _) = fit_plane(&cloud.points, &plane).unwrap();
    let step = cloud.len().div_ceil(SegmentParams::default().fit_points);
    let subset: Vec<_> = cloud.points.iter().step_by(step).copied().collect();
    let rest: Vec<_> = cloud
        .points
        .iter()
        .copied()
        .filter(|q| p.distance(q).abs() > 0.01)
        .collect();
    let cp = ClusterParams::default();
    let mut g = c.benchmark_group("stages_milk");
    g.bench_function("back_project", |b| b.iter(|| Cloud::from_observation(&obs)));
    g.bench_function("plane_ransac_all_points", |b| {
        b.iter(|| fit_plane(&cloud.points, &plane).unwrap())
    });
    g.bench_function("plane_ransac_as_in_segment", |b| {
        b.iter(|| fit_plane(&subset, &plane).unwrap())
    });
    g.bench_function("cluster_grid_all_nonplane", |b| {
        b.iter(|| euclidean_clusters(&rest, &cp))
    });
    // What segment clusters: the crop's points, on the image grid and with the cell hash.
    let seg = SegmentParams::default();
    let (_, pose) = pile::perception::segment::table(&obs, &seg).unwrap();
    g.bench_function("crop", |b| b.iter(|| crop(&obs, &pose, &seg.crop())));
    let kept = crop(&obs, &pose, &seg.crop());
    let organised = Organised {
        points: &kept.cloud.points,
        pixels: &kept.cloud.pixels,
        intrinsics: &obs.intrinsics,
        min_depth: kept.min_depth,
    };
    g.bench_function("cluster_organised_cropped", |b| {
        b.iter(|| organised_clusters(&organised, &cp))
    });
    g.bench_function("cluster_grid_cropped", |b| {
        b.iter(|| euclidean_clusters(&kept.cloud.points, &cp))
    });
    g.sample_size(10);
    g.bench_function("cluster_kdtree_all_nonplane", |b| {
        b.iter(|| euclidean_clusters_kdtree(&rest, &cp))
    });
    g.finish();
}

fn bench_evaluate(c: &mut Criterion) {
    let seg = SegmentParams::default();
    let params = EvaluateParams::default();
    let mut g = c.benchmark_group("evaluate");
    let dir = real_data_dir();
    if let Some(dir) = dir {
        let g0 =
            load_observation(&dir.join("pcl/grabber_sequences/frame_20121214T142255.814212.xml"));
        let g1 =
            load_observation(&dir.join("pcl/grabber_sequences/frame_20121214T142256.068683.xml"));
        if let (Ok(a), Ok(b)) = (g0, g1) {
            let (sa, sb) = (segment(&a, &seg).unwrap(), segment(&b, &seg).unwrap());
            g.bench_function("grabber_all", |bn| {
                bn.iter(|| evaluate(view(&a, &sa), view(&b, &sb), Target::All, &params).unwrap())
            });
        }
    }
    let (before, after) = sim_pair();
    let (sb, sa) = (
        segment(&before, &seg).unwrap(),
        segment(&after, &seg).unwrap(),
    );
    // The pushed item is items[0], the one nearest (-0.12, 0.25) on the table.
    let id = sb
        .units
        .iter()
        .min_by(|a, b| {
            let d = |u: &pile::perception::SpatialUnit| {
                (u.centroid.x + 0.12).hypot(u.centroid.y - 0.25)
            };
            d(a).total_cmp(&d(b))
        })
        .unwrap()
        .id;
    let target = Target::Unit(id);
    let ev = evaluate(view(&before, &sb), view(&after, &sa), target, &params).unwrap();
    eprintln!(
        "sim push: {} best {:?}",
        ev.topology.name(),
        ev.best().map(|b| b.match_fraction)
    );
    g.bench_function("sim_push_unit", |bn| {
        bn.iter(|| evaluate(view(&before, &sb), view(&after, &sa), target, &params).unwrap())
    });
    // The shape module (Sec. VI-D): about a hundred candidates scored by the dense match.
    let shape = EvaluateParams {
        module: pile::perception::evaluate::Module::Shape,
        ..params.clone()
    };
    g.bench_function("sim_push_unit_shape", |bn| {
        bn.iter(|| evaluate(view(&before, &sb), view(&after, &sa), target, &shape).unwrap())
    });
    g.bench_function("sim_segment_after_and_evaluate", |bn| {
        bn.iter(|| {
            let sa = segment(&after, &seg).unwrap();
            evaluate(view(&before, &sb), view(&after, &sa), target, &params).unwrap()
        })
    });
    g.finish();
}

fn view<'a>(o: &'a Observation, s: &'a SceneState) -> View<'a> {
    View {
        observation: o,
        scene: s,
    }
}

fn config() -> Criterion {
    let _ = opencv::core::set_num_threads(1);
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! { name = benches; config = config(); targets = bench_segment, bench_stages, bench_evaluate }
criterion_main!(benches);
