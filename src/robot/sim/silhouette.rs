//! Row spans of an item's silhouette on the camera image: for every row, the columns its
//! projected triangles can cover.
//!
//! The renderer casts a pixel's ray against an item's BVH only where the ray enters the
//! item's bounding sphere; on a pile most such casts miss (the sphere of a dowel or a domino
//! covers far more than the item). A ray that hits the mesh hits a triangle whose projection
//! contains the pixel, so inside that triangle's bounding box. The span of a row is the
//! union of those boxes, widened by [`MARGIN`] pixels against rounding: outside it every
//! cast misses and is skipped, so a frame is the one casting everywhere gives, byte for
//! byte. The projector's ray from a hit runs along the hit's own image row (the projector
//! sits on the camera's x axis), towards larger columns, so an item can shadow a pixel only
//! if its span on that row reaches the pixel's column or beyond.

use rapier3d::prelude::Pose;

use super::camera::Camera;
use super::mesh::RenderMesh;

/// Pixels added on each side of a triangle's projected bounding box: projection rounding is
/// below a thousandth of a pixel, so two are far on the safe side.
const MARGIN: f64 = 2.0;

/// Nearest camera depth (m) at which vertices are projected: an item with a vertex nearer
/// (or behind the camera) gets no spans and is cast wherever its sphere is.
const NEAR: f32 = 0.02;

/// An item's columns `[first, last]` per image row (`first > last`: none).
#[derive(Debug, Clone, PartialEq)]
pub struct Spans {
    rows: Vec<[i64; 2]>,
    /// The nearest camera depth of any vertex (m).
    nearest: f32,
}

impl Spans {
    /// The spans of `mesh` at `pose`, or `None` when a vertex is too near the camera plane
    /// to be projected (the caller then treats every column as covered).
    pub fn new(cam: &Camera, mesh: &RenderMesh, pose: &Pose) -> Option<Spans> {
        let k = cam.intrinsics;
        let (w, h) = (i64::from(k.width), i64::from(k.height));
        let to_camera = cam.pose.inverse() * *pose;
        let mut projected = Vec::with_capacity(mesh.positions.len());
        let mut nearest = f32::MAX;
        for &p in &mesh.positions {
            let c = to_camera * p;
            if c.z < NEAR {
                return None;
            }
            nearest = nearest.min(c.z);
            let z = f64::from(c.z);
            projected.push((
                k.fx * f64::from(c.x) / z + k.cx,
                k.fy * f64::from(c.y) / z + k.cy,
            ));
        }
        let mut rows = vec![[i64::MAX, i64::MIN]; h as usize];
        for tri in &mesh.triangles {
            let [a, b, c] = tri.map(|i| projected[i as usize]);
            let v0 = ((a.1.min(b.1).min(c.1) - MARGIN).ceil() as i64).max(0);
            let v1 = ((a.1.max(b.1).max(c.1) + MARGIN).floor() as i64).min(h - 1);
            if v0 > v1 {
                continue;
            }
            let u0 = ((a.0.min(b.0).min(c.0) - MARGIN).floor() as i64).max(0);
            let u1 = ((a.0.max(b.0).max(c.0) + MARGIN).ceil() as i64).min(w - 1);
            if u0 > u1 {
                continue;
            }
            for span in &mut rows[v0 as usize..=v1 as usize] {
                span[0] = span[0].min(u0);
                span[1] = span[1].max(u1);
            }
        }
        Some(Spans { rows, nearest })
    }

    /// The columns of row `v`: `None` when the item covers none of it.
    pub fn row(&self, v: usize) -> Option<[i64; 2]> {
        let span = *self.rows.get(v)?;
        (span[0] <= span[1]).then_some(span)
    }

    /// Whether the item can block the projector's view of a hit at depth `z` in column `u`
    /// of a row where the item covers `span`, with `fx_baseline` the focal length (px) times
    /// the projector's distance from the camera (m). The projector ray of the hit projects
    /// onto the hit's row, from `u` towards larger columns, and its depth falls as it goes:
    /// at column `u + c` it is `fx_baseline / (c + fx_baseline / z)`. An item all of whose
    /// points lie farther than the ray's depth where the ray enters its span is behind the
    /// ray wherever the ray passes it (5 mm to spare).
    pub fn may_shadow(&self, span: [i64; 2], u: i64, z: f32, fx_baseline: f64) -> bool {
        let columns = (span[0].max(u) - u) as f64;
        // nearest <= fx_baseline / (columns + fx_baseline / z), without the two divisions
        // (both sides are positive; the margin covers the rounding).
        (f64::from(self.nearest) - 0.005) * (columns * f64::from(z) + fx_baseline)
            <= fx_baseline * f64::from(z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::sim::mesh::Surface;
    use crate::robot::sim::scene::CameraSpec;
    use rapier3d::prelude::Vector;

    #[test]
    fn every_pixel_whose_ray_hits_the_item_is_inside_its_span() {
        use parry3d::query::{Ray, RayCast};

        let cam = Camera::from_spec(&CameraSpec::default());
        let mesh = RenderMesh::cylinder(0.03, 0.1, 24, Surface::Color([1.0; 3]));
        // Lying on its side, turned, so its sphere covers far more than its silhouette.
        let pose = Pose::from_parts(
            Vector::new(0.05, -0.02, 0.03),
            rapier3d::prelude::Rotation::from_rotation_x(1.5707964)
                * rapier3d::prelude::Rotation::from_rotation_z(0.6),
        );
        let spans = Spans::new(&cam, &mesh, &pose).unwrap();
        let k = cam.intrinsics;
        let inverse = pose.inverse();
        let (mut hits, mut inside) = (0, 0);
        for v in 0..k.height as usize {
            for u in 0..k.width as usize {
                let dir = cam.pose.rotation
                    * Vector::new(
                        ((u as f64 - k.cx) / k.fx) as f32,
                        ((v as f64 - k.cy) / k.fy) as f32,
                        1.0,
                    );
                let ray = Ray::new(inverse * cam.pose.translation, inverse.rotation * dir);
                let covered = spans
                    .row(v)
                    .is_some_and(|[a, b]| (a..=b).contains(&(u as i64)));
                if mesh.bvh.cast_local_ray(&ray, f32::MAX, true).is_some() {
                    hits += 1;
                    assert!(covered, "pixel ({u}, {v}) hits the item outside its span");
                }
                inside += usize::from(covered);
            }
        }
        assert!(hits > 500, "{hits}");
        // Tight: the spans are the silhouette and a margin, not the sphere.
        assert!(
            inside < hits * 2,
            "{inside} pixels in spans for {hits} hits"
        );
    }
}
