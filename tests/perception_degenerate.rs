//! Degenerate and broken input: no evidence or a clear error, never a panic.

mod common;

use common::{Item, render};
use pile::observation::Observation;
use pile::perception::units::{SpatialUnit, UnitId};
use pile::perception::{
    Cloud, EvaluateParams, LikelihoodModel, Module, PerceptionError, SegmentParams, Target, View,
    evaluate, load_observation, segment,
};

fn eval(
    a: &Observation,
    b: &Observation,
    target: Target,
    module: Module,
) -> Result<pile::perception::Evidence, PerceptionError> {
    let (sa, sb) = (
        segment(a, &SegmentParams::default())?,
        segment(b, &SegmentParams::default())?,
    );
    let params = EvaluateParams {
        module,
        ..EvaluateParams::default()
    };
    evaluate(
        View {
            observation: a,
            scene: &sa,
        },
        View {
            observation: b,
            scene: &sb,
        },
        target,
        &params,
    )
}

fn box_scene() -> Observation {
    render(&[Item::textured(0.0, 0.2, [0.1, 0.06, 0.06], 1)])
}

#[test]
fn all_nan_depth_gives_no_units_or_no_table() {
    let mut obs = box_scene();
    obs.depth.iter_mut().for_each(|d| *d = f32::NAN);
    assert!(
        segment(&obs, &SegmentParams::default())
            .unwrap()
            .units
            .is_empty()
    );
    let ev = eval(&obs, &obs, Target::All, Module::Sparse).unwrap();
    assert!(ev.best().is_none());
    obs.camera_pose = None;
    let e = segment(&obs, &SegmentParams::default()).unwrap_err();
    assert!(matches!(e, PerceptionError::NoTable(_)), "{e}");
}

#[test]
fn a_black_image_has_no_features_and_no_evidence() {
    let mut obs = box_scene();
    obs.rgb.iter_mut().for_each(|c| *c = [0, 0, 0]);
    let s = segment(&obs, &SegmentParams::default()).unwrap();
    assert_eq!(s.units.len(), 1, "geometry alone still finds the box");
    let ev = eval(&obs, &obs, Target::Unit(UnitId(0)), Module::Sparse).unwrap();
    assert_eq!(ev.features.0, 0);
    assert!(ev.best().is_none());
    assert_eq!(LikelihoodModel::shipped().assess(&ev), None);
}

#[test]
fn a_three_point_target_is_no_evidence() {
    let obs = box_scene();
    let mut s = segment(&obs, &SegmentParams::default()).unwrap();
    let tiny: Vec<u32> = s.units[0].cloud.pixels.iter().copied().take(3).collect();
    let cloud = Cloud::from_pixels(&obs, &tiny, &s.table_from_camera);
    s.units[0] = SpatialUnit::from_cloud(UnitId(0), cloud).unwrap();
    for module in [Module::Sparse, Module::Shape] {
        let ev = evaluate(
            View {
                observation: &obs,
                scene: &s,
            },
            View {
                observation: &obs,
                scene: &s,
            },
            Target::Unit(UnitId(0)),
            &EvaluateParams {
                module,
                ..EvaluateParams::default()
            },
        );
        let ev = ev.unwrap();
        assert!(
            matches!(ev.topology, pile::perception::Topology::Unmoved { .. }),
            "{:?}",
            ev.topology
        );
        assert!(ev.best().is_none(), "{module:?}: {:?}", ev.best());
    }
}

#[test]
fn an_unknown_target_and_inconsistent_buffers_are_errors() {
    let obs = box_scene();
    let e = eval(&obs, &obs, Target::Unit(UnitId(7)), Module::Sparse).unwrap_err();
    assert!(e.to_string().contains("7"), "{e}");
    // A scene that belongs to another observation size.
    let small = Observation {
        intrinsics: obs.intrinsics.downscaled(2),
        rgb: vec![[0; 3]; 320 * 240],
        depth: vec![f32::NAN; 320 * 240],
        ..obs.clone()
    };
    let s = segment(&obs, &SegmentParams::default()).unwrap();
    let e = evaluate(
        View {
            observation: &small,
            scene: &s,
        },
        View {
            observation: &small,
            scene: &s,
        },
        Target::Unit(UnitId(0)),
        &EvaluateParams::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("before scene"), "{e}");
    let mut bad = obs.clone();
    bad.rgb.pop();
    let e = segment(&bad, &SegmentParams::default()).unwrap_err();
    assert!(matches!(e, PerceptionError::BadObservation(_)), "{e}");
}

#[test]
fn unreadable_files_name_the_file_and_the_problem() {
    let dir = std::env::temp_dir().join(format!("pile-perception-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("missing.pcd");
    let e = load_observation(&missing).unwrap_err();
    assert!(e.to_string().contains("missing.pcd"), "{e}");
    let junk = dir.join("junk.pcd");
    std::fs::write(&junk, "not a point cloud\n").unwrap();
    let e = load_observation(&junk).unwrap_err().to_string();
    assert!(e.contains("junk.pcd") && e.contains("PCD"), "{e}");
    let xml = dir.join("frame.xml");
    std::fs::write(&xml, "<depth><focal_length_x>525</focal_length_x></depth>").unwrap();
    let e = load_observation(&xml).unwrap_err().to_string();
    assert!(
        e.contains("frame.xml") && e.contains("focal_length_y"),
        "{e}"
    );
    // A TOML frame whose depth image is 8-bit.
    image::RgbImage::new(4, 3).save(dir.join("c.png")).unwrap();
    image::GrayImage::new(4, 3).save(dir.join("d.png")).unwrap();
    let toml = dir.join("f.toml");
    std::fs::write(&toml, "rgb = \"c.png\"\ndepth = \"d.png\"\ndepth_scale = 0.001\nfx = 5.0\nfy = 5.0\ncx = 2.0\ncy = 1.5\n").unwrap();
    let e = load_observation(&toml).unwrap_err().to_string();
    assert!(e.contains("d.png") && e.contains("16-bit"), "{e}");
    // A good 16-bit frame loads, with 0 meaning no return.
    let mut d = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::new(4, 3);
    d.put_pixel(1, 1, image::Luma([750]));
    d.save(dir.join("d.png")).unwrap();
    let obs = load_observation(&toml).unwrap();
    assert_eq!(obs.depth.iter().filter(|z| z.is_finite()).count(), 1);
    assert!((obs.depth[5] - 0.75).abs() < 1e-6);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn broken_likelihood_models_are_rejected() {
    let e = LikelihoodModel::from_toml("small_motion_max = 0.01").unwrap_err();
    assert!(matches!(e, PerceptionError::BadModel(_)));
    let mut m = LikelihoodModel::shipped();
    m.small.single.pop();
    let e = LikelihoodModel::from_toml(&m.to_toml()).unwrap_err();
    assert!(e.to_string().contains("small"), "{e}");
}
