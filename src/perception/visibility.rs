//! Which before-points of a target the after camera can see (DESIGN section 9, "evidence
//! where it is hard"): a point moved by a candidate transform that lands behind a neighbour,
//! faces away from the after camera, falls outside the image or on a pixel without depth
//! cannot be matched whatever the motion was, so it leaves the dense match's denominator.
//!
//! Only a target unit is judged so; `Target::All` (the whole observation) keeps the paper's
//! fraction.
//!
//! Normals come from the before depth image (the cloud is organised): central differences
//! over neighbours about [`VisibilityParams::normal_spacing`] metres apart, so the estimate
//! does not depend on the camera resolution.

use nalgebra::{Point3, Vector3};

use crate::observation::Observation;

/// Parameters of the visibility test of the dense match.
#[derive(Debug, Clone, PartialEq)]
pub struct VisibilityParams {
    /// Off: every before-point counts, as in the paper.
    pub enabled: bool,
    /// A moved point is occluded when, at its after pixel, a point of another unit is this
    /// much (metres) nearer the camera.
    pub occlusion_margin: f32,
    /// A moved point faces away when the cosine between its normal and the direction to the
    /// after camera is below this.
    pub min_facing_cos: f32,
    /// The denominator is at least this fraction of the points: a transform cannot win by
    /// hiding the target.
    pub min_visible: f64,
    /// Spacing (metres) of the depth-image neighbours a normal is estimated from.
    pub normal_spacing: f32,
    /// Neighbours further than this (metres) from the point in depth are across an edge.
    pub normal_max_step: f32,
}

impl Default for VisibilityParams {
    fn default() -> Self {
        VisibilityParams {
            enabled: true,
            occlusion_margin: 0.01,
            min_facing_cos: 0.1,
            min_visible: 0.5,
            normal_spacing: 0.005,
            normal_max_step: 0.015,
        }
    }
}

/// Unit surface normals of the observation's points at `pixels`, in its camera frame and
/// turned towards the camera; the zero vector where no normal can be estimated (an
/// isolated pixel, a depth edge on every side).
pub fn camera_normals(
    obs: &Observation,
    pixels: &[u32],
    params: &VisibilityParams,
) -> Vec<Vector3<f32>> {
    let k = obs.intrinsics;
    let (w, h) = (k.width as i64, k.height as i64);
    let point = |u: i64, v: i64| -> Option<Point3<f32>> {
        if u < 0 || v < 0 || u >= w || v >= h {
            return None;
        }
        let z = obs.depth[(v * w + u) as usize];
        (z.is_finite() && z > 0.0).then(|| {
            Point3::new(
                (u as f32 - k.cx as f32) * z / k.fx as f32,
                (v as f32 - k.cy as f32) * z / k.fy as f32,
                z,
            )
        })
    };
    pixels
        .iter()
        .map(|&px| {
            let (u, v) = (i64::from(px) % w, i64::from(px) / w);
            let Some(p) = point(u, v) else {
                return Vector3::zeros();
            };
            let s = ((params.normal_spacing * k.fx as f32 / p.z).round() as i64).clamp(1, 8);
            let near =
                |q: Option<Point3<f32>>| q.filter(|q| (q.z - p.z).abs() <= params.normal_max_step);
            // A central difference where both neighbours are on the surface, else one-sided.
            let diff = |a: Option<Point3<f32>>, b: Option<Point3<f32>>| match (near(a), near(b)) {
                (Some(a), Some(b)) => Some(b - a),
                (Some(a), None) => Some(p - a),
                (None, Some(b)) => Some(b - p),
                (None, None) => None,
            };
            let (Some(du), Some(dv)) = (
                diff(point(u - s, v), point(u + s, v)),
                diff(point(u, v - s), point(u, v + s)),
            ) else {
                return Vector3::zeros();
            };
            let n = du.cross(&dv);
            let Some(n) = n.try_normalize(1e-12) else {
                return Vector3::zeros();
            };
            if n.dot(&p.coords) > 0.0 { -n } else { n }
        })
        .collect()
}

/// Whether the after camera faces a point at `q` (its camera frame) with normal `n` (same
/// frame; zero = unknown, taken as facing).
pub fn faces_camera(q: &Point3<f32>, n: &Vector3<f32>, params: &VisibilityParams) -> bool {
    if n.norm_squared() == 0.0 {
        return true;
    }
    let to_camera = -q.coords;
    let d = to_camera.norm();
    d > 0.0 && n.dot(&to_camera) / d >= params.min_facing_cos
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::Intrinsics;

    /// A plane z = 1 + 0.5 x seen by a Kinect, with one NaN pixel.
    fn tilted() -> Observation {
        let k = Intrinsics::KINECT_V1;
        let mut depth = Vec::new();
        for v in 0..k.height {
            for u in 0..k.width {
                // Ray (a, b, 1) meets z = 1 + 0.5 x at z = 1 / (1 - 0.5 a).
                let a = (f64::from(u) - k.cx) / k.fx;
                let _ = v;
                depth.push((1.0 / (1.0 - 0.5 * a)) as f32);
            }
        }
        let n = depth.len();
        depth[240 * 640 + 320] = f32::NAN;
        Observation {
            intrinsics: k,
            rgb: vec![[0; 3]; n],
            depth,
            camera_pose: None,
            stamp: 0.0,
        }
    }

    #[test]
    fn normals_of_a_tilted_plane_point_to_the_camera() {
        let obs = tilted();
        let p = VisibilityParams::default();
        let px = [100 * 640 + 100, 240 * 640 + 321, 240 * 640 + 320];
        let n = camera_normals(&obs, &px, &p);
        // The plane's normal (0.5, 0, -1) / |.|, towards the camera.
        let want = Vector3::new(0.5f32, 0.0, -1.0).normalize();
        for m in &n[..2] {
            assert!((m - want).norm() < 0.02, "{m:?}");
        }
        assert_eq!(n[2], Vector3::zeros(), "no depth, no normal");
        let q = Point3::new(0.0f32, 0.0, 1.0);
        assert!(faces_camera(&q, &want, &p));
        assert!(!faces_camera(&q, &-want, &p));
        assert!(faces_camera(&q, &Vector3::zeros(), &p));
    }
}
