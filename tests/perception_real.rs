//! Perception on real recorded sensor data (../shared/data or $PILE_REAL_DATA); each test
//! skips with a message when the data is absent.

mod common;

use pile::perception::{
    EvaluateParams, SceneState, SegmentParams, Target, Topology, View, evaluate, load_observation,
    segment,
};

const MILK: &str = "pcl/milk_cartoon_all_small_clorox.pcd";
const MUG: &str = "pcl/table_scene_mug_stereo_textured.pcd";
const GRAB0: &str = "pcl/grabber_sequences/frame_20121214T142255.814212.xml";
const GRAB1: &str = "pcl/grabber_sequences/frame_20121214T142256.068683.xml";

fn valid(obs: &pile::observation::Observation) -> usize {
    obs.depth.iter().filter(|d| d.is_finite()).count()
}

#[test]
fn compressed_pcd_files_load_with_every_valid_point() {
    let Some(dir) = common::real_data("compressed_pcd_files_load") else {
        return;
    };
    let milk = load_observation(&dir.join(MILK)).unwrap();
    assert_eq!(valid(&milk), 241_407);
    // Organized Kinect cloud: the recovered camera is the Kinect's.
    assert!(
        (milk.intrinsics.fx - 525.0).abs() < 0.5,
        "{:?}",
        milk.intrinsics
    );
    assert!((milk.intrinsics.cx - 319.5).abs() < 0.5);
    let mug = load_observation(&dir.join(MUG)).unwrap();
    assert_eq!(valid(&mug), 209_280);
    assert_eq!((mug.intrinsics.width, mug.intrinsics.height), (640, 480));
}

#[test]
fn milk_scene_has_three_object_units() {
    let Some(dir) = common::real_data("milk_scene_has_three_object_units") else {
        return;
    };
    let obs = load_observation(&dir.join(MILK)).unwrap();
    let scene = segment(&obs, &SegmentParams::default()).unwrap();
    let big: Vec<usize> = scene
        .units
        .iter()
        .map(|u| u.point_count())
        .filter(|&n| n >= 10_000)
        .collect();
    assert_eq!(big.len(), 3, "units: {:?}", sizes(&scene));
    // Seeded: the same input gives the same scene.
    assert_eq!(scene, segment(&obs, &SegmentParams::default()).unwrap());
    assert!(big.iter().all(|&n| n <= 14_000), "{big:?}");
    for u in scene.units.iter().filter(|u| u.point_count() >= 10_000) {
        // Bottles and a carton: 20-30 cm tall, standing on the floor.
        assert!(u.height > 0.18 && u.height < 0.32, "height {}", u.height);
        assert!(u.footprint_area > 0.002 && u.footprint_area < 0.03);
    }
}

#[test]
fn mug_scene_finds_the_mug_on_the_table_not_the_wall() {
    let Some(dir) = common::real_data("mug_scene_finds_the_mug") else {
        return;
    };
    let obs = load_observation(&dir.join(MUG)).unwrap();
    let scene = segment(&obs, &SegmentParams::default()).unwrap();
    let big: Vec<_> = scene
        .units
        .iter()
        .filter(|u| u.point_count() >= 2_000)
        .collect();
    assert_eq!(big.len(), 1, "units: {:?}", sizes(&scene));
    let mug = big[0];
    assert!(
        mug.height > 0.07 && mug.height < 0.15,
        "mug height {}",
        mug.height
    );
    assert!(
        mug.footprint_area < 0.02,
        "mug footprint {}",
        mug.footprint_area
    );
    // The wall is seen beyond the table edge, below the table plane (> 50k points): a
    // plane fit that took it for the table would put the mug far above or below it.
    let pose = scene.table_from_camera.cast::<f32>();
    let wall = pile::perception::Cloud::from_observation(&obs)
        .points
        .iter()
        .filter(|p| (pose * *p).z < -0.15)
        .count();
    assert!(wall > 50_000, "{wall} wall points");
    // The mug stands on the plane: its lowest points are near height 0.
    let low = mug
        .cloud
        .points
        .iter()
        .map(|p| p.z)
        .fold(f32::INFINITY, f32::min);
    assert!((0.0..0.02).contains(&low), "mug bottom at {low}");
}

fn sizes(s: &SceneState) -> Vec<usize> {
    s.units.iter().map(|u| u.point_count()).collect()
}

/// Evaluates `all` between two observations (no table needed).
fn compare_all(a: &str, b: &str) -> Option<pile::perception::Evidence> {
    let dir = common::real_data("grabber pair")?;
    let (oa, ob) = (
        load_observation(&dir.join(a)).unwrap(),
        load_observation(&dir.join(b)).unwrap(),
    );
    let empty = |o: &pile::observation::Observation| segment(o, &SegmentParams::default()).unwrap();
    let (sa, sb) = (empty(&oa), empty(&ob));
    Some(
        evaluate(
            View {
                observation: &oa,
                scene: &sa,
            },
            View {
                observation: &ob,
                scene: &sb,
            },
            Target::All,
            &EvaluateParams::default(),
        )
        .unwrap(),
    )
}

#[test]
fn grabber_pair_is_one_rigid_camera_motion() {
    let Some(ev) = compare_all(GRAB0, GRAB1) else {
        return;
    };
    assert_eq!(ev.topology, Topology::Scene);
    let best = ev.best().expect("evidence");
    let (motion, tracked) = (ev.image_motion_px.unwrap(), ev.tracked_motion_px.unwrap());
    eprintln!("{ev:#?}");
    // The data README says "about 9 px"; the transform and the tracks give 6.6 px, which
    // agrees with OpenCV's own global estimates (see the phase-correlation test below).
    assert!((5.0..12.0).contains(&motion), "image motion {motion} px");
    assert!(
        (motion - tracked).abs() < 1.5,
        "transform {motion} px, tracks {tracked} px"
    );
    assert!(best.match_fraction > 0.9, "match {}", best.match_fraction);
    assert!(
        best.inliers as f64 > 0.7 * ev.features.1 as f64,
        "{} of {}",
        best.inliers,
        ev.features.1
    );
    // The motion matters: leaving the points where they were matches clearly fewer.
    let still = identity_fraction(GRAB0, GRAB1).unwrap();
    assert!(
        best.match_fraction > still + 0.1,
        "best {} identity {still}",
        best.match_fraction
    );
}

/// The dense match fraction of `all` with no motion at all.
fn identity_fraction(a: &str, b: &str) -> Option<f64> {
    use pile::perception::dense::{AfterView, DenseParams, match_fraction, subsample};
    let dir = common::real_data("grabber pair")?;
    let (oa, ob) = (
        load_observation(&dir.join(a)).unwrap(),
        load_observation(&dir.join(b)).unwrap(),
    );
    let p = DenseParams::default();
    let cloud = subsample(
        &pile::perception::Cloud::from_observation(&oa),
        p.max_points,
    );
    let view = AfterView {
        observation: &ob,
        eval_from_camera: nalgebra::Isometry3::identity(),
        mask: None,
        occluders: None,
    };
    Some(match_fraction(
        &cloud,
        &nalgebra::Isometry3::identity(),
        &view,
        &p,
    ))
}

#[test]
fn unrelated_scenes_are_not_one_rigid_motion() {
    let Some(ev) = compare_all(GRAB0, MILK) else {
        return;
    };
    let same = compare_all(GRAB0, GRAB1).unwrap();
    let f = ev.best().map_or(0.0, |b| b.match_fraction);
    eprintln!(
        "unrelated: {f} vs related {}",
        same.best().unwrap().match_fraction
    );
    assert!(f < 0.3, "match {f}");
}

#[test]
fn grid_clustering_equals_kdtree_region_growing_on_the_milk_cloud() {
    use pile::perception::cluster::{ClusterParams, euclidean_clusters, euclidean_clusters_kdtree};
    let Some(dir) = common::real_data("grid_clustering_equals_kdtree") else {
        return;
    };
    let obs = load_observation(&dir.join(MILK)).unwrap();
    let scene = segment(&obs, &SegmentParams::default()).unwrap();
    let pose = scene.table_from_camera.cast::<f32>();
    let above: Vec<_> = pile::perception::Cloud::from_observation(&obs)
        .points
        .iter()
        .map(|p| pose * p)
        .filter(|p| p.z > 0.01)
        .collect();
    for tolerance in [0.005, 0.02] {
        let p = ClusterParams {
            tolerance,
            min_points: 50,
            ..ClusterParams::default()
        };
        let grid = euclidean_clusters(&above, &p);
        assert!(!grid.is_empty());
        assert_eq!(
            grid,
            euclidean_clusters_kdtree(&above, &p),
            "tolerance {tolerance}"
        );
    }
}

#[test]
fn cli_functions_report_units_and_camera_motion() {
    use pile::perception::cli::{compare, parse_target, perceive};
    let Some(dir) = common::real_data("cli_functions") else {
        return;
    };
    let out = std::env::temp_dir().join(format!("pile-overlay-{}.png", std::process::id()));
    let json: serde_json::Value =
        serde_json::from_str(&perceive(&dir.join(MUG), true, Some(&out)).unwrap()).unwrap();
    let units = json["units"].as_array().unwrap();
    assert!(units.iter().any(|u| u["points"].as_u64().unwrap() > 10_000));
    for key in ["id", "points", "centroid", "footprint_area", "height"] {
        assert!(units[0].get(key).is_some(), "missing {key}");
    }
    let overlay = image::open(&out).unwrap();
    assert_eq!((overlay.width(), overlay.height()), (640, 480));
    std::fs::remove_file(&out).unwrap();
    let all = parse_target("all").unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&compare(&dir.join(GRAB0), &dir.join(GRAB1), all, true).unwrap())
            .unwrap();
    assert_eq!(json["topology"], "scene");
    assert!(json["best"]["match_fraction"].as_f64().unwrap() > 0.9);
    assert!(!json["transforms"].as_array().unwrap().is_empty());
    assert!(json["likelihood_ratio"].as_f64().is_some());
    let text = compare(&dir.join(GRAB0), &dir.join(GRAB1), all, false).unwrap();
    assert!(
        text.contains("<- best") && text.contains("likelihood ratio"),
        "{text}"
    );
    assert!(parse_target("seven").is_err());
}

#[test]
fn ascii_unorganized_plane_cloud_loads_and_its_plane_is_found() {
    use pile::perception::pcd::load_pcd_cloud;
    use pile::perception::plane::{PlaneParams, fit_plane};
    let Some(dir) = common::real_data("ascii_unorganized_plane_cloud") else {
        return;
    };
    let path = dir.join("pcl/sac_plane_test.pcd");
    let cloud = load_pcd_cloud(&path).unwrap();
    assert_eq!(cloud.len(), 3283);
    let (plane, inliers) = fit_plane(&cloud.points, &PlaneParams::default()).unwrap();
    // The file's own normals (first point: -0.337 -0.590 -0.733) describe the plane.
    let n = nalgebra::Vector3::new(-0.33680952f32, -0.5904243, -0.73345655);
    assert!(plane.normal.dot(&n).abs() > 0.95, "{plane:?}");
    assert!(inliers.len() > 1500, "{} inliers", inliers.len());
    // Not a camera view: as an observation it is a clear error, not an empty image.
    let e = load_observation(&path).unwrap_err().to_string();
    assert!(
        e.contains("sac_plane_test.pcd") && e.contains("unorganized"),
        "{e}"
    );
}

#[test]
fn synthetic_pushes_of_the_real_carton_separate_rigid_from_cut_motion() {
    use nalgebra::Vector3;
    use pile::perception::LikelihoodModel;
    use pile::perception::synth::{Motion, move_unit, push_about};
    let Some(dir) = common::real_data("synthetic_pushes_of_the_real_carton") else {
        return;
    };
    let obs = load_observation(&dir.join(MILK)).unwrap();
    let scene = segment(&obs, &SegmentParams::default()).unwrap();
    let model = LikelihoodModel::shipped();
    let mut fractions = Vec::new();
    for unit in scene.units.iter().filter(|u| u.point_count() >= 10_000) {
        // Away from the nearest other unit, so that the push cannot merge them.
        let near = scene
            .units
            .iter()
            .filter(|o| o.id != unit.id)
            .min_by(|a, b| {
                let d =
                    |o: &pile::perception::SpatialUnit| (o.centroid - unit.centroid).xy().norm();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let away = (unit.centroid - near.centroid).xy().normalize() * 0.022;
        let base = push_about(&unit.centroid, away.x, away.y, 0.1);
        let extra = push_about(&unit.centroid, -away.y, away.x, -0.2);
        let normal = Vector3::new(away.x, away.y, 0.0).normalize();
        let cut = Motion::Cut {
            normal,
            a: base,
            b: extra * base,
        };
        let mut f = Vec::new();
        for motion in [Motion::Rigid(base), cut] {
            let after = move_unit(&obs, &scene.table_from_camera, unit, &motion);
            let after_scene = segment(&after, &SegmentParams::default()).unwrap();
            let ev = evaluate(
                View {
                    observation: &obs,
                    scene: &scene,
                },
                View {
                    observation: &after,
                    scene: &after_scene,
                },
                Target::Unit(unit.id),
                &EvaluateParams::default(),
            )
            .unwrap();
            assert!(
                matches!(ev.topology, Topology::Matched { .. }),
                "{:?}",
                ev.topology
            );
            let (_, ratio) = model.assess(&ev).unwrap();
            f.push((
                ev.best().unwrap().match_fraction,
                ratio,
                ev.translation().unwrap(),
            ));
        }
        eprintln!("unit {}: rigid {:?} cut {:?}", unit.id.0, f[0], f[1]);
        let expected = 0.022;
        assert!(
            (f[0].2 - expected).abs() < 0.005,
            "rigid shift {} vs {expected}",
            f[0].2
        );
        assert!(f[0].0 > 0.9 && f[0].1 > 1.0, "rigid {:?}", f[0]);
        fractions.push((f[0].0, f[1].0));
    }
    assert_eq!(fractions.len(), 3);
    // A cut object moves as no single rigid motion: its best match is clearly lower.
    for (rigid, cut) in fractions {
        assert!(cut < rigid - 0.1, "rigid {rigid} cut {cut}");
    }
}

/// OpenCV's phase correlation of the whole grey images: a global image shift that knows
/// nothing of our features, depth or RANSAC.
fn phase_shift(a: &str, b: &str) -> Option<f64> {
    use opencv::core::{CV_32F, Mat, no_array};
    use opencv::prelude::*;
    let dir = common::real_data("grabber pair")?;
    let grey = |name: &str| {
        let o = load_observation(&dir.join(name)).unwrap();
        let g: Vec<f32> = o
            .rgb
            .iter()
            .map(|c| 0.299 * f32::from(c[0]) + 0.587 * f32::from(c[1]) + 0.114 * f32::from(c[2]))
            .collect();
        let k = o.intrinsics;
        let m = Mat::new_rows_cols_with_data(k.height as i32, k.width as i32, &g)
            .unwrap()
            .try_clone()
            .unwrap();
        assert_eq!(m.typ(), CV_32F);
        m
    };
    let mut response = 0.0;
    let shift =
        opencv::imgproc::phase_correlate(&grey(a), &grey(b), &no_array(), Some(&mut response))
            .unwrap();
    eprintln!("phase correlation {shift:?}, response {response}");
    Some(shift.x.hypot(shift.y))
}

#[test]
fn grabber_image_motion_agrees_with_opencv_phase_correlation() {
    let (Some(ev), Some(global)) = (compare_all(GRAB0, GRAB1), phase_shift(GRAB0, GRAB1)) else {
        return;
    };
    let motion = ev.image_motion_px.unwrap();
    // The camera rotated and translated, so a single image shift only approximates the
    // per-point motion: agree within a quarter.
    assert!(
        (motion - global).abs() < 0.25 * global,
        "our image motion {motion} px, phase correlation {global} px"
    );
}

/// The sphere fit that lets a unit be matched by its shape alone takes nothing of the real
/// recordings for a resting ball: the carton and bottles, the mug and the units of the
/// grabber frames are none, though the fit finds a sphere of some radius for each.
#[test]
fn no_unit_of_the_real_recordings_is_taken_for_a_resting_ball() {
    use pile::perception::sphere::{RoundParams, fit_sphere, resting_ball};
    let Some(dir) = common::real_data("no_unit_of_the_real_recordings_is_a_ball") else {
        return;
    };
    let params = RoundParams::default();
    let mut units = 0;
    for file in [MILK, MUG, GRAB0, GRAB1] {
        let obs = load_observation(&dir.join(file)).unwrap();
        let scene = segment(&obs, &SegmentParams::default()).unwrap();
        for u in &scene.units {
            let fit = fit_sphere(&u.cloud.points, params.tolerance);
            assert!(
                fit.is_some(),
                "{file}: unit {} has no sphere at all",
                u.id.0
            );
            assert_eq!(
                resting_ball(&u.cloud.points, &params),
                None,
                "{file}: unit {} ({} points, {:.0} cm2)",
                u.id.0,
                u.cloud.len(),
                u.footprint_area * 1e4
            );
            units += 1;
        }
    }
    assert!(units >= 15, "{units} units");
}
