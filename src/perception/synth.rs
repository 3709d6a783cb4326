//! Synthetic pushes made from recorded observations: one unit's points are moved (rigidly,
//! or differently on either side of a cut, like two items shifting against each other) and
//! re-rendered into the image with a z-buffer. Used to fit the first likelihood model and by
//! tests until the simulator provides real pushes.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::observation::Observation;

use super::units::SpatialUnit;

/// How the points of a unit move (table frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// One rigid motion for every point.
    Rigid(Isometry3<f64>),
    /// Points on the positive side of the vertical plane through the centroid with normal
    /// `normal` move by `a`, the others by `b`.
    Cut {
        /// Horizontal normal of the cut (table frame).
        normal: Vector3<f64>,
        /// Motion of the positive side.
        a: Isometry3<f64>,
        /// Motion of the negative side.
        b: Isometry3<f64>,
    },
}

/// A copy of `obs` in which `unit` (of a scene of `obs` whose camera-to-table transform is
/// `table_from_camera`) has moved by `motion`.
///
/// The unit's old pixels are filled with the table plane (depth of the ray's intersection
/// with z = 0, colour of the nearest pixel on the row outside the unit), then the moved
/// points are drawn over 2 x 2 pixels each where they are nearer than what is there.
pub fn move_unit(
    obs: &Observation,
    table_from_camera: &Isometry3<f64>,
    unit: &SpatialUnit,
    motion: &Motion,
) -> Observation {
    let mut out = obs.clone();
    let k = obs.intrinsics;
    let w = k.width as usize;
    let mut inside = vec![false; obs.depth.len()];
    for &p in &unit.cloud.pixels {
        inside[p as usize] = true;
    }
    let camera_from_table = table_from_camera.inverse();
    let origin = table_from_camera * Point3::origin();
    for &p in &unit.cloud.pixels {
        let i = p as usize;
        let (u, v) = (i % w, i / w);
        let ray = table_from_camera.rotation * k.back_project(u as f64, v as f64, 1.0).coords;
        // Table-frame ray origin + s * ray hits z = 0 at s = -origin.z / ray.z (= depth).
        let s = -origin.z / ray.z;
        out.depth[i] = if s > 0.0 { s as f32 } else { f32::NAN };
        let row = &obs.rgb[v * w..(v + 1) * w];
        let fill = (1..w)
            .find_map(|d| {
                [u.checked_sub(d), Some(u + d).filter(|&x| x < w)]
                    .into_iter()
                    .flatten()
                    .find(|&x| !inside[v * w + x])
            })
            .map_or([128; 3], |x| row[x]);
        out.rgb[i] = fill;
    }
    let centroid = unit.centroid;
    for (tp, color) in unit.cloud.points.iter().zip(&unit.cloud.colors) {
        let tp = tp.cast::<f64>();
        let moved = match motion {
            Motion::Rigid(t) => t * tp,
            Motion::Cut { normal, a, b } => {
                if (tp - centroid).dot(normal) >= 0.0 {
                    a * tp
                } else {
                    b * tp
                }
            }
        };
        let c = camera_from_table * moved;
        let Some((u, v)) = k.project(&c) else {
            continue;
        };
        for (du, dv) in [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)] {
            let (x, y) = ((u + du).floor(), (v + dv).floor());
            if x < 0.0 || y < 0.0 || x >= f64::from(k.width) || y >= f64::from(k.height) {
                continue;
            }
            let i = y as usize * w + x as usize;
            let z = c.z as f32;
            if out.depth[i].is_nan() || out.depth[i] > z {
                out.depth[i] = z;
                out.rgb[i] = *color;
            }
        }
    }
    out
}

/// A push about the unit's centroid: translation `(dx, dy)` on the table and a turn of
/// `yaw` radians about the vertical through `centroid`.
pub fn push_about(centroid: &Point3<f64>, dx: f64, dy: f64, yaw: f64) -> Isometry3<f64> {
    let c = Vector3::new(centroid.x, centroid.y, 0.0);
    Isometry3::translation(c.x + dx, c.y + dy, 0.0)
        * Isometry3::rotation(Vector3::z() * yaw)
        * Isometry3::translation(-c.x, -c.y, 0.0)
}
