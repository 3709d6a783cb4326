//! Pictures of decisions (`pile run --images`): the observation with its units tinted, the
//! target in red, and the planned push or grasp drawn.

use image::{Rgb, RgbImage};
use nalgebra::{Point2, Point3};

use super::cycle::Planned;
use crate::observation::Observation;
use crate::perception::{SceneState, UnitId};

const PALETTE: [[u8; 3]; 6] = [
    [40, 120, 220],
    [40, 180, 90],
    [230, 160, 30],
    [150, 70, 200],
    [30, 190, 190],
    [200, 200, 60],
];

/// The observation as an image.
pub fn image_of(obs: &Observation) -> RgbImage {
    let (w, h) = (obs.intrinsics.width, obs.intrinsics.height);
    RgbImage::from_fn(w, h, |u, v| Rgb(obs.rgb[obs.index(u, v)]))
}

fn tint(img: &mut RgbImage, pixels: &[u32], color: [u8; 3], alpha: f32) {
    let w = img.width();
    for &p in pixels {
        let (u, v) = (p % w, p / w);
        if v < img.height() {
            let px = img.get_pixel_mut(u, v);
            for (channel, &c) in px.0.iter_mut().zip(&color) {
                *channel = (f32::from(*channel) * (1.0 - alpha) + f32::from(c) * alpha) as u8;
            }
        }
    }
}

/// Every unit tinted in its own colour.
pub fn units(obs: &Observation, scene: &SceneState) -> RgbImage {
    let mut img = image_of(obs);
    for (i, u) in scene.units.iter().enumerate() {
        tint(&mut img, &u.cloud.pixels, PALETTE[i % PALETTE.len()], 0.45);
    }
    img
}

fn project(obs: &Observation, p: Point3<f64>) -> Option<(f64, f64)> {
    let pose = obs.camera_pose?;
    obs.intrinsics.project(&(pose.inverse() * p))
}

fn line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), color: [u8; 3]) {
    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) * 2.0)
        .ceil()
        .max(1.0) as usize;
    for i in 0..=steps {
        let t = i as f64 / steps as f64;
        let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (-1, 0), (0, -1)] {
            let (u, v) = (x.round() as i64 + dx, y.round() as i64 + dy);
            if u >= 0 && v >= 0 && (u as u32) < img.width() && (v as u32) < img.height() {
                img.put_pixel(u as u32, v as u32, Rgb(color));
            }
        }
    }
}

fn segment(
    img: &mut RgbImage,
    obs: &Observation,
    a: Point2<f64>,
    b: Point2<f64>,
    z: f64,
    color: [u8; 3],
) {
    if let (Some(pa), Some(pb)) = (
        project(obs, Point3::new(a.x, a.y, z)),
        project(obs, Point3::new(b.x, b.y, z)),
    ) {
        line(img, pa, pb, color);
    }
}

/// One decision: units tinted, the target red, a push as a white arrow from start to end, a
/// grasp as the closing line across the unit.
pub fn decision(obs: &Observation, scene: &SceneState, target: UnitId, plan: &Planned) -> RgbImage {
    let mut img = units(obs, scene);
    if let Some(u) = scene.unit(target) {
        tint(&mut img, &u.cloud.pixels, [230, 30, 30], 0.6);
    }
    let white = [255, 255, 255];
    match plan {
        Planned::Push(p) => {
            let end = p.end();
            segment(&mut img, obs, p.start, end, p.height, white);
            // The arrow head.
            let back = -p.direction * 0.012;
            let side = nalgebra::Vector2::new(-p.direction.y, p.direction.x) * 0.007;
            segment(&mut img, obs, end, end + back + side, p.height, white);
            segment(&mut img, obs, end, end + back - side, p.height, white);
        }
        Planned::Grasp(g) => {
            let d = nalgebra::Vector2::new(g.yaw.cos(), g.yaw.sin()) * (g.opening / 2.0);
            segment(&mut img, obs, g.center - d, g.center + d, g.height, white);
        }
    }
    img
}
