//! The camera: frames are deterministic byte for byte, and a known 3-D point lands on the
//! pixel the intrinsics give, with the depth the geometry gives.

use std::path::Path;

use nalgebra::Point3;
use pile::robot::sim::pile::build;
use pile::robot::sim::{ItemId, Scene, SimWorld};

fn demo(seed: u64) -> SimWorld {
    let mut scene = Scene::load("scenes/demo.toml").unwrap();
    scene.seed = seed;
    build(&scene).unwrap().0
}

#[test]
fn same_scene_and_seed_render_identical_frames() {
    let (a, ia) = demo(11).render_with_truth();
    let (b, ib) = demo(11).render_with_truth();
    assert_eq!(a.rgb, b.rgb);
    let bits = |d: &[f32]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.depth), bits(&b.depth));
    assert_eq!(ia, ib);
    assert_eq!(a.camera_pose, b.camera_pose);
    // Another seed drops another pile.
    let (c, _) = demo(12).render_with_truth();
    assert_ne!(a.rgb, c.rgb);
}

#[test]
fn frame_has_items_table_and_noisy_valid_depth() {
    let mut w = demo(11);
    let (obs, ids) = w.render_with_truth();
    assert_eq!(obs.rgb.len(), 640 * 480);
    for k in 0..w.items.len() as u16 {
        assert!(ids.pixel_count(ItemId(k)) > 50, "item {k} is visible");
    }
    let valid = obs.depth.iter().filter(|d| d.is_finite()).count();
    assert!(valid > 640 * 480 / 2, "{valid}");
    assert!(
        obs.depth.iter().any(|d| d.is_nan()),
        "the sensor has invalid pixels"
    );
    // Fresh noise per frame, same colours.
    let (next, _) = w.render_with_truth();
    assert_eq!(obs.rgb, next.rgb);
    assert_ne!(
        obs.depth.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        next.depth.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
}

#[test]
fn known_point_projects_to_the_pixel_the_intrinsics_give() {
    let text = "[pile]\nradius = 0.0\n[camera]\nnoise = false\n\
                [[item]]\nshape = \"sphere\"\nradius = 0.02\ncolor = [250, 250, 250]\n";
    let scene = Scene::parse(text, Path::new("inline.toml")).unwrap();
    let mut w = build(&scene).unwrap().0;
    let (x, y) = (0.08f32, -0.05f32);
    w.place(ItemId(0), x, y, 0.0);
    let (obs, ids) = w.render_with_truth();
    let k = obs.intrinsics;
    let centre = Point3::new(f64::from(x), f64::from(y), 0.02);
    let pose = obs.camera_pose.unwrap();
    let pc = pose.inverse_transform_point(&centre);
    let u = k.fx * pc.x / pc.z + k.cx;
    let v = k.fy * pc.y / pc.z + k.cy;
    let (ui, vi) = (u.round() as u32, v.round() as u32);
    assert_eq!(
        ids.item_at(ui, vi),
        Some(ItemId(0)),
        "pixel ({u:.1}, {v:.1})"
    );
    // The pixel's depth, back-projected and moved to the table frame, lies on the sphere.
    let z = f64::from(obs.depth[obs.index(ui, vi)]);
    assert!(z < pc.z && z > pc.z - 0.021, "depth {z} vs centre {}", pc.z);
    let p = pose * k.back_project(f64::from(ui), f64::from(vi), z);
    assert!(
        ((p - centre).norm() - 0.02).abs() < 0.0015,
        "{p} is not on the sphere"
    );
    // A table pixel far from the sphere is at the table plane.
    let (tu, tv) = (20u32, 460u32);
    let zt = f64::from(obs.depth[obs.index(tu, tv)]);
    let pt = pose * k.back_project(f64::from(tu), f64::from(tv), zt);
    assert!(pt.z.abs() < 1e-3 && ids.item_at(tu, tv).is_none(), "{pt}");
}

#[test]
fn texture_turns_with_the_item() {
    let text = "[pile]\nradius = 0.0\ntumble = false\n[camera]\nnoise = false\n\
                [[item]]\nshape = \"mesh\"\npath = \"../assets/robosuite/meshes/can.obj\"\n";
    let scene = Scene::parse(text, Path::new("scenes/inline.toml")).unwrap();
    let mut w = build(&scene).unwrap().0;
    let shot = |w: &mut SimWorld, yaw: f32| {
        w.place(ItemId(0), 0.0, 0.0, yaw);
        let (obs, ids) = w.render_with_truth();
        (obs.rgb, ids)
    };
    let (a, ia) = shot(&mut w, 0.0);
    let (b, ib) = shot(&mut w, 1.5);
    let (c, _) = shot(&mut w, 0.0);
    assert_eq!(a, c, "same pose, same picture");
    let both: Vec<usize> = (0..a.len())
        .filter(|&i| ia.ids[i] != 0 && ib.ids[i] != 0)
        .collect();
    assert!(both.len() > 500, "{}", both.len());
    let changed = both.iter().filter(|&&i| a[i] != b[i]).count();
    assert!(
        changed * 4 > both.len(),
        "{changed} of {} pixels changed",
        both.len()
    );
}

#[test]
fn projector_shadow_blanks_depth_beside_the_left_edges() {
    let text = "[pile]\nradius = 0.0\ntumble = false\n\
                [[item]]\nshape = \"box\"\nsize = [0.04, 0.04, 0.12]\ncolor = [200, 200, 200]\n";
    let scene = Scene::parse(text, Path::new("inline.toml")).unwrap();
    let mut w = build(&scene).unwrap().0;
    w.place(ItemId(0), 0.0, 0.0, 0.0);
    let (obs, ids) = w.render_with_truth();
    let width = obs.intrinsics.width;
    let (mut left, mut right) = (0, 0);
    for v in 0..obs.intrinsics.height {
        let row: Vec<u32> = (0..width)
            .filter(|&u| ids.item_at(u, v).is_some())
            .collect();
        let (Some(&first), Some(&last)) = (row.first(), row.last()) else {
            continue;
        };
        // Table pixels within 6 px outside the silhouette without a depth return.
        let nan = |u: u32| u < width && obs.depth[obs.index(u, v)].is_nan();
        left += (first.saturating_sub(6)..first).filter(|&u| nan(u)).count();
        right += (last + 1..last + 7).filter(|&u| nan(u)).count();
    }
    assert!(left > 100 && left > 5 * right, "left {left}, right {right}");
}
