//! Pictures of decisions (`pile run --images`, `pile run --report`): the observation with
//! every unit outlined in its own saturated colour and labelled with its id, the target
//! outlined thick inside a black and white halo, and the planned push drawn as an arrow or
//! the grasp as its closing line with the fingers. [`annotated`] adds the legend (colour, id,
//! size) and a caption under the picture, for the files of `--images`.

mod draw;

use image::{Rgb, RgbImage};
use nalgebra::{Point2, Point3, Vector2};

use super::cycle::Planned;
use crate::observation::Observation;
use crate::perception::{SceneState, SpatialUnit, UnitId};

/// Outline colours, by unit id (saturated and far apart; Trubetskoy's list of distinct
/// colours). An outline never tints the unit, so an item's own colour stays visible.
pub const PALETTE: [[u8; 3]; 10] = [
    [230, 25, 75],
    [60, 180, 75],
    [255, 225, 25],
    [0, 130, 200],
    [245, 130, 48],
    [145, 30, 180],
    [70, 240, 240],
    [240, 50, 230],
    [210, 245, 60],
    [0, 128, 128],
];

/// The outline colour of a unit.
pub fn colour_of(id: UnitId) -> [u8; 3] {
    PALETTE[id.0 as usize % PALETTE.len()]
}

/// The observation as an image.
pub fn image_of(obs: &Observation) -> RgbImage {
    let (w, h) = (obs.intrinsics.width, obs.intrinsics.height);
    RgbImage::from_fn(w, h, |u, v| Rgb(obs.rgb[obs.index(u, v)]))
}

/// Where a unit's label goes: centred over the mask's columns, just above its top row (so
/// that the label does not hide a small unit).
fn label_point(unit: &SpatialUnit, width: u32) -> Option<(i32, i32)> {
    let n = unit.cloud.pixels.len() as f64;
    let top = unit.cloud.pixels.iter().map(|&p| p / width).min()?;
    let su: f64 = unit
        .cloud
        .pixels
        .iter()
        .map(|&p| f64::from(p % width))
        .sum();
    Some(((su / n) as i32, top as i32))
}

/// Every unit outlined in its colour with its id; `target`, if any, thick and haloed.
pub fn outlined(obs: &Observation, scene: &SceneState, target: Option<UnitId>) -> RgbImage {
    let mut img = image_of(obs);
    let (w, h) = img.dimensions();
    for u in &scene.units {
        let edge = draw::boundary(w, h, &u.cloud.pixels);
        if Some(u.id) == target {
            draw::outline(&mut img, &edge, 4, [0, 0, 0]);
            draw::outline(&mut img, &edge, 3, [255, 255, 255]);
            draw::outline(&mut img, &edge, 2, colour_of(u.id));
        } else {
            draw::outline(&mut img, &edge, 1, colour_of(u.id));
        }
    }
    // Labels after every outline, so that no outline crosses a label.
    for u in &scene.units {
        if let Some((x, y)) = label_point(u, w) {
            let c = colour_of(u.id);
            let label = if Some(u.id) == target {
                format!("{} target", u.id)
            } else {
                u.id.to_string()
            };
            let size = if Some(u.id) == target { 16 } else { 14 };
            let (bw, bh) = draw::text_size(&label, size);
            let above = y - bh as i32 - 5;
            let at = (x - bw as i32 / 2, if above >= 0 { above } else { y + 5 });
            draw::text(&mut img, at, &label, size, draw::ink_on(c), Some(c));
        }
    }
    img
}

/// Every unit outlined and labelled (the settled pile, the final scene).
pub fn units(obs: &Observation, scene: &SceneState) -> RgbImage {
    outlined(obs, scene, None)
}

fn project(obs: &Observation, p: Point3<f64>) -> Option<(f64, f64)> {
    let pose = obs.camera_pose?;
    obs.intrinsics.project(&(pose.inverse() * p))
}

/// A table-frame segment at height `z`, projected and drawn white on black.
fn segment(img: &mut RgbImage, obs: &Observation, a: Point2<f64>, b: Point2<f64>, z: f64) {
    if let (Some(pa), Some(pb)) = (
        project(obs, Point3::new(a.x, a.y, z)),
        project(obs, Point3::new(b.x, b.y, z)),
    ) {
        draw::bordered_line(img, pa, pb, 1);
    }
}

/// One decision: the units outlined, the target highlighted, a push as an arrow from start
/// to end, a grasp as the closing line across the unit with the two fingers at its ends.
pub fn decision(obs: &Observation, scene: &SceneState, target: UnitId, plan: &Planned) -> RgbImage {
    let mut img = outlined(obs, scene, Some(target));
    match plan {
        Planned::Push(p) => {
            let end = p.end();
            segment(&mut img, obs, p.start, end, p.height);
            let back = -p.direction * 0.015;
            let side = Vector2::new(-p.direction.y, p.direction.x) * 0.009;
            segment(&mut img, obs, end, end + back + side, p.height);
            segment(&mut img, obs, end, end + back - side, p.height);
        }
        Planned::Grasp(g) => {
            let d = Vector2::new(g.yaw.cos(), g.yaw.sin()) * (g.opening / 2.0);
            let finger = Vector2::new(-d.y, d.x).normalize() * 0.012;
            let (a, b) = (g.center - d, g.center + d);
            segment(&mut img, obs, a, b, g.height);
            segment(&mut img, obs, a - finger, a + finger, g.height);
            segment(&mut img, obs, b - finger, b + finger, g.height);
        }
    }
    img
}

/// `picture` with a legend at its right (each unit's colour, id and footprint; the target
/// marked) and `caption` (one line each) below it.
pub fn annotated(
    picture: &RgbImage,
    scene: &SceneState,
    target: Option<UnitId>,
    caption: &[String],
) -> RgbImage {
    let (size, line) = (13u32, 18u32);
    let legend: Vec<(UnitId, String)> = scene
        .units
        .iter()
        .map(|u| {
            let mark = if Some(u.id) == target { " target" } else { "" };
            let text = format!("unit {}: {:.1} cm²{mark}", u.id, u.footprint_area * 1e4);
            (u.id, text)
        })
        .collect();
    let legend_w = 190;
    let (pw, ph) = picture.dimensions();
    let legend_h = (legend.len() as u32 + 1) * line + 8;
    let width = pw + legend_w;
    let height = ph.max(legend_h) + caption.len() as u32 * line + 8;
    let mut img = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    image::imageops::replace(&mut img, picture, 0, 0);
    let x = pw as i32 + 8;
    draw::text(&mut img, (x, 4), "units", size, [0, 0, 0], None);
    for (k, (id, text)) in legend.iter().enumerate() {
        let y = 4 + (k as i32 + 1) * line as i32;
        let c = colour_of(*id);
        draw::text(&mut img, (x, y), "    ", size, c, Some(c));
        draw::text(&mut img, (x + 26, y), text, size, [0, 0, 0], None);
    }
    for (k, text) in caption.iter().enumerate() {
        let y = (ph.max(legend_h) + 4) as i32 + k as i32 * line as i32;
        draw::text(&mut img, (6, y), text, size, [0, 0, 0], None);
    }
    img
}
