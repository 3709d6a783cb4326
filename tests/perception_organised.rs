//! The organised segmentation path equals the point-at-a-time reference: the same kept
//! points, the same clusters as `euclidean_clusters`, the same scene, on the real clouds
//! (skipped with a message when ../shared/data is absent), on frames of the simulator's
//! scenes and on analytic renders with many dropouts.

mod common;

use common::Item;
use nalgebra::Point3;
use pile::observation::Observation;
use pile::perception::cloud::Cloud;
use pile::perception::cluster::{ClusterParams, euclidean_clusters};
use pile::perception::crop::{crop, strided_points};
use pile::perception::organised::{Organised, organised_clusters};
use pile::perception::plane::fit_plane;
use pile::perception::segment::{PlaneSource, frame_of, table};
use pile::perception::units::{SceneState, SpatialUnit, UnitId};
use pile::perception::{SegmentParams, load_observation, segment};
use pile::robot::Robot;
use pile::robot::sim::{Scene, SimRobot};

/// Segmentation as it was before the organised path: every valid pixel back-projected,
/// cropped one point at a time, clustered with the cell-hash reference.
fn reference_segment(obs: &Observation, params: &SegmentParams) -> SceneState {
    let camera = Cloud::from_observation(obs);
    let step = camera.len().div_ceil(params.fit_points.max(1)).max(1);
    let subset: Vec<Point3<f32>> = camera.points.iter().step_by(step).copied().collect();
    assert_eq!(subset, strided_points(obs, params.fit_points));
    let (plane, table_from_camera) = match (params.plane_source, obs.camera_pose) {
        (PlaneSource::Fit, _) | (PlaneSource::Auto, None) => {
            let plane = fit_plane(&subset, &params.plane)
                .unwrap()
                .0
                .facing(&Point3::origin());
            (plane, frame_of(&plane))
        }
        _ => table(obs, params).unwrap(),
    };
    let pose = table_from_camera.cast::<f32>();
    let mut kept = Cloud::default();
    for i in 0..camera.len() {
        let p = camera.points[i];
        if p.coords.norm_squared() > params.max_range * params.max_range {
            continue;
        }
        let t = pose * p;
        let in_box = params
            .workspace
            .is_none_or(|[x0, y0, x1, y1]| t.x >= x0 && t.x <= x1 && t.y >= y0 && t.y <= y1);
        if t.z > params.min_height && t.z <= params.max_height && in_box {
            kept.push(t, camera.colors[i], camera.pixels[i]);
        }
    }
    let mut units = Vec::new();
    let mut labels = vec![u32::MAX; obs.depth.len()];
    for members in euclidean_clusters(&kept.points, &params.cluster) {
        let id = UnitId(units.len() as u32);
        let unit = SpatialUnit::from_cloud(id, kept.select(&members)).unwrap();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &unit.footprint {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if (hi[0] - lo[0]).max(hi[1] - lo[1]) > params.max_unit_extent {
            continue;
        }
        for &px in &unit.cloud.pixels {
            labels[px as usize] = id.0;
        }
        units.push(unit);
    }
    SceneState {
        units,
        table_from_camera,
        plane,
        labels,
    }
}

/// Checks the organised path against the reference; returns the number of clusters.
fn same_as_reference(name: &str, obs: &Observation, params: &SegmentParams) -> usize {
    let scene = segment(obs, params).unwrap();
    let reference = reference_segment(obs, params);
    assert_eq!(
        scene.table_from_camera, reference.table_from_camera,
        "{name}"
    );
    let kept = crop(obs, &scene.table_from_camera, &params.crop());
    let organised = Organised {
        points: &kept.cloud.points,
        pixels: &kept.cloud.pixels,
        intrinsics: &obs.intrinsics,
        min_depth: kept.min_depth,
    };
    // Also with small clusters kept and a smaller and a larger tolerance.
    for cluster in [
        params.cluster,
        ClusterParams {
            min_points: 1,
            ..params.cluster
        },
        ClusterParams {
            tolerance: 0.005,
            min_points: 1,
            ..params.cluster
        },
        ClusterParams {
            tolerance: 0.05,
            ..params.cluster
        },
    ] {
        assert_eq!(
            organised_clusters(&organised, &cluster),
            euclidean_clusters(&kept.cloud.points, &cluster),
            "{name}: {cluster:?}"
        );
    }
    let sizes = |s: &SceneState| s.units.iter().map(|u| u.point_count()).collect::<Vec<_>>();
    assert_eq!(sizes(&scene), sizes(&reference), "{name}");
    assert!(scene == reference, "{name}: scenes differ");
    scene.units.len()
}

#[test]
fn real_clouds_segment_as_the_reference_does() {
    let Some(dir) = common::real_data("real_clouds_segment_as_the_reference_does") else {
        return;
    };
    for f in [
        "pcl/milk_cartoon_all_small_clorox.pcd",
        "pcl/table_scene_mug_stereo_textured.pcd",
        "pcl/grabber_sequences/frame_20121214T142255.814212.xml",
    ] {
        let obs = load_observation(&dir.join(f)).unwrap();
        same_as_reference(f, &obs, &SegmentParams::default());
    }
}

#[test]
fn simulator_frames_segment_as_the_reference_does() {
    for name in ["fig8a", "fig8c", "demo"] {
        let scene = Scene::load(format!("scenes/{name}.toml")).unwrap();
        let mut robot = SimRobot::new(scene).unwrap();
        let w = robot.workspace();
        let params = SegmentParams {
            workspace: Some(pile::framework::geometry::crop(&w)),
            ..SegmentParams::default()
        };
        let obs = robot.observe().unwrap();
        assert!(same_as_reference(name, &obs, &params) >= 1, "{name}");
        // Without the workspace crop the arrangement area and the table's far side count.
        same_as_reference(name, &obs, &SegmentParams::default());
    }
}

fn hash(x: u64) -> u64 {
    let mut x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// Knocks out a fraction of the pixels, plus holes and stripes a few pixels wide: the
/// image neighbours of many points are gone while their 3-D neighbours are not.
fn with_dropouts(mut obs: Observation, fraction: f64, seed: u64) -> Observation {
    let w = obs.intrinsics.width as usize;
    for (i, z) in obs.depth.iter_mut().enumerate() {
        let (u, v) = (i % w, i / w);
        let h = hash(seed ^ hash(i as u64));
        let hole = hash(seed ^ hash(((u / 6) * 1000 + v / 6) as u64)).is_multiple_of(9);
        let stripe = (u + v / 3) % 23 < 3;
        if (h >> 11) as f64 / (1u64 << 53) as f64 <= fraction || hole || stripe {
            *z = f32::NAN;
        }
    }
    obs
}

fn boxes() -> Vec<Item> {
    vec![
        Item::textured(-0.12, 0.25, [0.08, 0.06, 0.05], 1),
        Item::textured(0.0, 0.2, [0.1, 0.07, 0.06], 2),
        // 1.5 cm from the second: one unit in 3-D, apart in the image.
        Item::textured(0.0, 0.28, [0.1, 0.06, 0.12], 3),
        Item::textured(0.15, 0.35, [0.06, 0.06, 0.04], 4),
    ]
}

#[test]
fn dropout_heavy_renders_segment_as_the_reference_does() {
    let clean = common::with_noise(common::render(&boxes()), 7);
    let clean_units = same_as_reference("clean", &clean, &SegmentParams::default());
    for (fraction, seed) in [(0.1, 1), (0.3, 2), (0.5, 3)] {
        let obs = with_dropouts(clean.clone(), fraction, seed);
        let lost = obs.depth.iter().filter(|z| z.is_nan()).count() as f64;
        assert!(lost > fraction * obs.depth.len() as f64);
        let name = format!("dropouts {fraction}");
        let units = same_as_reference(&name, &obs, &SegmentParams::default());
        // The holes split no item: its pieces are within the tolerance in 3-D.
        assert_eq!(units, clean_units, "{name}");
    }
}

#[test]
fn a_gap_wider_than_one_pixel_is_bridged_when_the_points_are_close() {
    // One box cut by a vertical band of missing depth 6 pixels wide (about 9 mm at this
    // range): 8-neighbour components give two pieces, the Euclidean graph one unit.
    let mut obs = common::render(&[Item::textured(0.0, 0.2, [0.1, 0.07, 0.06], 5)]);
    let w = obs.intrinsics.width as usize;
    let scene = segment(&obs, &SegmentParams::default()).unwrap();
    assert_eq!(scene.units.len(), 1);
    let px = &scene.units[0].cloud.pixels;
    let (lo, hi) = px.iter().fold((w, 0), |(lo, hi), &p| {
        (lo.min(p as usize % w), hi.max(p as usize % w))
    });
    let mid = (lo + hi) / 2;
    for (i, z) in obs.depth.iter_mut().enumerate() {
        if (mid..mid + 6).contains(&(i % w)) {
            *z = f32::NAN;
        }
    }
    assert_eq!(
        same_as_reference("band", &obs, &SegmentParams::default()),
        1
    );
    // With a 5 mm tolerance the band does separate the halves.
    let params = SegmentParams {
        cluster: ClusterParams {
            tolerance: 0.005,
            ..ClusterParams::default()
        },
        ..SegmentParams::default()
    };
    assert_eq!(same_as_reference("band 5 mm", &obs, &params), 2);
}
