//! The workspace crop of [`segment`](super::segment()) in one pass over the depth image:
//! the pixels whose points are above the table, below the workspace ceiling, within range
//! and inside the optional table-frame box, back-projected to the table frame.
//!
//! Most pixels of a tabletop frame are table. A point's height above the table is linear in
//! its depth along the pixel's ray, `h = z (col[u] + row[v]) + t`, so one multiply-add per
//! pixel rejects those clearly outside the height band (by a margin far above the f32
//! rounding of that estimate). Only the rest are back-projected and tested exactly as one
//! point at a time would be, so the kept points are the same, bit for bit.

use nalgebra::{Isometry3, Point3};

use crate::observation::Observation;

use super::cloud::{Cloud, camera_point};

/// Which points a crop keeps (see [`SegmentParams`](super::SegmentParams)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CropParams {
    /// Points must be higher than this above the table (metres).
    pub min_height: f32,
    /// ... and not higher than this.
    pub max_height: f32,
    /// ... and not farther than this from the camera.
    pub max_range: f32,
    /// ... and inside this table-frame box `[x_min, y_min, x_max, y_max]`, if any.
    pub workspace: Option<[f32; 4]>,
}

/// The kept points in the table frame, in pixel order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cropped {
    /// Points, colours and pixels.
    pub cloud: Cloud,
    /// The smallest camera depth among the kept points (`INFINITY` when none).
    pub min_depth: f32,
}

/// Crops `obs` with the camera-to-table transform `table_from_camera`.
pub fn crop(obs: &Observation, table_from_camera: &Isometry3<f64>, params: &CropParams) -> Cropped {
    let k = &obs.intrinsics;
    let w = k.width as usize;
    let pose = table_from_camera.cast::<f32>();
    // Height = third row of the rotation . camera point + translation z.
    let r = table_from_camera.rotation.to_rotation_matrix();
    let (r0, r1, r2) = (r[(2, 0)], r[(2, 1)], r[(2, 2)]);
    let tz = table_from_camera.translation.z;
    let col: Vec<f32> = (0..w)
        .map(|u| (r0 * (u as f64 - k.cx) / k.fx) as f32)
        .collect();
    // The estimate and the exact height are both within ~1e-6 of the true value (relative
    // to the magnitudes summed: |tz| and z times the largest |(x/z, y/z, 1)|), so a margin
    // of a thousand times that, folded into the coefficients, rejects only what the exact
    // test would reject. (A NaN height bound rejects everything, as the exact test does.)
    let slope = |c: f64, f: f64, n: u32| c.abs().max((f64::from(n) - 1.0 - c).abs()) / f;
    let scale = 1e-3 * (1.0 + slope(k.cx, k.fx, k.width) + slope(k.cy, k.fy, k.height));
    let offset = 1e-3 * (1.0 + tz.abs());
    let below = f64::from(params.min_height) - tz - offset;
    let above = f64::from(params.max_height) - tz + offset;
    let (below, above) = (below as f32, above as f32);
    let range2 = params.max_range * params.max_range;
    let mut out = Cropped {
        cloud: Cloud::default(),
        min_depth: f32::INFINITY,
    };
    for (v, depths) in obs.depth.chunks_exact(w.max(1)).enumerate() {
        let row = r1 * (v as f64 - k.cy) / k.fy + r2;
        let (row_lo, row_hi) = ((row + scale) as f32, (row - scale) as f32);
        for ((u, &z), &c) in depths.iter().enumerate().zip(&col) {
            // z <= 0 and NaN fail the first test, infinity the second (inf * 0 is NaN).
            if !(z > 0.0 && z * (c + row_lo) >= below && z * (c + row_hi) <= above) {
                continue;
            }
            let i = v * w + u;
            let p = camera_point(obs, u, v, z);
            if p.coords.norm_squared() > range2 {
                continue;
            }
            let t: Point3<f32> = pose * p;
            let in_box = params
                .workspace
                .is_none_or(|[x0, y0, x1, y1]| t.x >= x0 && t.x <= x1 && t.y >= y0 && t.y <= y1);
            if t.z > params.min_height && t.z <= params.max_height && in_box {
                out.cloud.push(t, obs.rgb[i], i as u32);
                out.min_depth = out.min_depth.min(z);
            }
        }
    }
    out
}

/// Every `step`-th valid pixel back-projected to the camera frame, `step` chosen so that at
/// most `max_points` are taken: the subset the plane is fitted on.
pub fn strided_points(obs: &Observation, max_points: usize) -> Vec<Point3<f32>> {
    let valid = |z: f32| z.is_finite() && z > 0.0;
    let n = obs.depth.iter().filter(|&&z| valid(z)).count();
    let step = n.div_ceil(max_points.max(1)).max(1);
    let w = obs.intrinsics.width as usize;
    obs.depth
        .iter()
        .enumerate()
        .filter(|&(_, &z)| valid(z))
        .step_by(step)
        .map(|(i, &z)| camera_point(obs, i % w, i / w, z))
        .collect()
}
