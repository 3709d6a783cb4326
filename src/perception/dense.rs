//! Dense evaluation of a candidate motion (paper Sec. V-C): the fraction of the target's
//! before-points that, moved by the transform, land next to an after-point of similar colour.
//!
//! The after-cloud is an organized image, so the neighbourhood of a moved point is found by
//! projecting it into the after image and scanning the pixel window that covers the ball
//! of radius `radius` around it: exact, and with no tree to build per frame.

use nalgebra::{Isometry3, Point3};

use crate::observation::Observation;

use super::cloud::Cloud;

/// Parameters of the dense match.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseParams {
    /// Neighbourhood radius in metres.
    pub radius: f32,
    /// Largest Euclidean RGB distance of "similar colour" (0-441).
    pub color_tolerance: f32,
    /// The before-cloud is subsampled (deterministic stride) to at most this many points.
    pub max_points: usize,
}

impl Default for DenseParams {
    fn default() -> Self {
        DenseParams {
            radius: 0.006,
            color_tolerance: 50.0,
            max_points: 3000,
        }
    }
}

/// The after side of a dense match: its observation, how its camera frame maps to the
/// evaluation frame, and which pixels belong to the after target (all when `None`).
#[derive(Debug, Clone, Copy)]
pub struct AfterView<'a> {
    /// The after observation.
    pub observation: &'a Observation,
    /// Camera frame of the after observation to the evaluation frame.
    pub eval_from_camera: Isometry3<f64>,
    /// Per pixel: part of the after target.
    pub mask: Option<&'a [bool]>,
}

/// Every `step`-th point so that at most `max` remain.
pub fn subsample(cloud: &Cloud, max: usize) -> Cloud {
    let step = cloud.len().div_ceil(max.max(1)).max(1);
    let idx: Vec<u32> = (0..cloud.len() as u32).step_by(step).collect();
    cloud.select(&idx)
}

/// Fraction of `before` (evaluation frame, already subsampled) matched under `transform`.
/// 0 for an empty cloud.
pub fn match_fraction(
    before: &Cloud,
    transform: &Isometry3<f64>,
    after: &AfterView<'_>,
    params: &DenseParams,
) -> f64 {
    if before.is_empty() {
        return 0.0;
    }
    let obs = after.observation;
    let k = obs.intrinsics;
    let (w, h) = (k.width as i64, k.height as i64);
    let to_camera = (after.eval_from_camera.inverse() * transform).cast::<f32>();
    let r2 = params.radius * params.radius;
    let c2 = params.color_tolerance * params.color_tolerance;
    let mut matched = 0usize;
    for (p, color) in before.points.iter().zip(&before.colors) {
        let q: Point3<f32> = to_camera * p;
        if q.z <= 0.0 {
            continue;
        }
        let u = k.fx as f32 * q.x / q.z + k.cx as f32;
        let v = k.fy as f32 * q.y / q.z + k.cy as f32;
        // Half-size of the window covering the ball's projection (+1 for rounding).
        let half = ((params.radius * k.fx as f32 / (q.z - params.radius).max(1e-3)).ceil() as i64
            + 1)
        .min(12);
        let (uc, vc) = (u.round() as i64, v.round() as i64);
        let mut hit = false;
        'window: for y in (vc - half).max(0)..=(vc + half).min(h - 1) {
            for x in (uc - half).max(0)..=(uc + half).min(w - 1) {
                let i = (y * w + x) as usize;
                if after.mask.is_some_and(|m| !m[i]) {
                    continue;
                }
                let z = obs.depth[i];
                if z.is_nan() || z <= 0.0 {
                    continue;
                }
                let px = (x as f32 - k.cx as f32) * z / k.fx as f32;
                let py = (y as f32 - k.cy as f32) * z / k.fy as f32;
                let d2 = (px - q.x).powi(2) + (py - q.y).powi(2) + (z - q.z).powi(2);
                if d2 <= r2 && color_distance2(color, &obs.rgb[i]) <= c2 {
                    hit = true;
                    break 'window;
                }
            }
        }
        matched += usize::from(hit);
    }
    matched as f64 / before.len() as f64
}

fn color_distance2(a: &[u8; 3], b: &[u8; 3]) -> f32 {
    (0..3)
        .map(|k| (f32::from(a[k]) - f32::from(b[k])).powi(2))
        .sum()
}
