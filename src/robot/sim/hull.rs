//! Convex collision hulls whose faces have at most four corners, so that an item resting on
//! a face (the cap of a cylinder, the flat side of a scanned mesh) is supported on its whole
//! extent.
//!
//! parry's contact manifold between polyhedra takes at most four corners of the touching
//! face, the first four in order (`ConvexPolyhedron::local_support_feature`: "if there are
//! more than 4 vertices, we need to select four vertices that maximize the area"). On a
//! cylinder's 24-corner cap those four span a sliver at one side of the rim, so a jar
//! standing on its cap rocked on it and walked 3.4 mm a second without ever coming to rest
//! (val_heap_3, seed 6; every push on that pile then saw a second unit move and reset its
//! target). Here every face with more than four corners keeps the four that span the
//! largest quadrilateral and its other corners move [`BEVEL`] into the item, so that the
//! face becomes that quadrilateral and a narrow bevel around it: the shape changes by half
//! a millimetre, the manifold spans the face, and no collider is added (massless feet under
//! such faces, tried first, made a push's physics twice as slow).

use parry3d::shape::ConvexPolyhedron;
use rapier3d::math::Vector;

/// How far the corners a face gives up move into the item, metres.
pub const BEVEL: f32 = 0.0005;

/// Most corners of one face searched for the largest quadrilateral (evenly sampled above).
const MAX_CORNERS: usize = 48;

/// Rounds of bevelling: moving corners can leave a neighbouring face with more than four.
const ROUNDS: usize = 4;

/// The points of a convex hull of `points` whose faces have at most four corners (the
/// points themselves when the hull's faces already do, or no hull can be made). The caller
/// builds the collision hull from them: the last round's hull is built here only to check
/// its faces, and keeping it instead gives a polyhedron whose corners come in another order,
/// which changes the contacts and so every trace (tried; not worth it for a build-time
/// saving).
pub fn square_faces(points: &[Vector]) -> Vec<Vector> {
    let mut points = points.to_vec();
    for _ in 0..ROUNDS {
        let Some(hull) = ConvexPolyhedron::from_convex_hull(&points) else {
            break;
        };
        let moved = bevel(&hull);
        if moved.is_empty() {
            return hull.points().to_vec();
        }
        let mut next = hull.points().to_vec();
        for (i, offset) in moved {
            next[i] += offset;
        }
        points = next;
    }
    points
}

/// For every face of `hull` with more than four corners, the corners off its largest
/// quadrilateral and how far each moves (into the item along the face's normal).
fn bevel(hull: &ConvexPolyhedron) -> Vec<(usize, Vector)> {
    let adjacent = hull.vertices_adj_to_face();
    let points = hull.points();
    let mut moved = Vec::new();
    for f in hull.faces().iter().filter(|f| f.num_vertices_or_edges > 4) {
        let first = f.first_vertex_or_edge as usize;
        let ids: Vec<usize> = adjacent[first..first + f.num_vertices_or_edges as usize]
            .iter()
            .map(|&v| v as usize)
            .collect();
        let corners: Vec<Vector> = ids.iter().map(|&i| points[i]).collect();
        let Some(keep) = largest_quad(&corners) else {
            continue;
        };
        for (k, &i) in ids.iter().enumerate() {
            if !keep.contains(&k) {
                moved.push((i, -f.normal * BEVEL));
            }
        }
    }
    moved
}

/// The indices of the four corners of a convex polygon (in order) that span the
/// quadrilateral of largest area.
fn largest_quad(corners: &[Vector]) -> Option<[usize; 4]> {
    let n = corners.len();
    let sample: Vec<usize> = if n > MAX_CORNERS {
        (0..MAX_CORNERS).map(|k| k * n / MAX_CORNERS).collect()
    } else {
        (0..n).collect()
    };
    let m = sample.len();
    let area = |q: [usize; 4]| {
        let p = q.map(|i| corners[i]);
        (p[2] - p[0]).cross(p[3] - p[1]).length() * 0.5
    };
    let mut best: Option<([usize; 4], f32)> = None;
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                for l in k + 1..m {
                    let q = [sample[i], sample[j], sample[k], sample[l]];
                    let a = area(q);
                    if best.is_none_or(|(_, b)| a > b) {
                        best = Some((q, a));
                    }
                }
            }
        }
    }
    best.filter(|(_, a)| *a > 1e-10).map(|(q, _)| q)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::robot::sim::mesh::{RenderMesh, Surface};

    fn most_corners(hull: &ConvexPolyhedron) -> u32 {
        hull.faces()
            .iter()
            .map(|f| f.num_vertices_or_edges)
            .max()
            .unwrap()
    }

    #[test]
    fn a_cylinder_rests_on_the_inscribed_square_of_its_cap() {
        // The simulator's own cylinder: its rims and the centres of its caps.
        let points = RenderMesh::cylinder(0.022, 0.06, 24, Surface::Color([1.0; 3])).positions;
        let before = ConvexPolyhedron::from_convex_hull(&points).unwrap();
        assert_eq!(most_corners(&before), 24, "the caps");
        let hull = ConvexPolyhedron::from_convex_hull(&square_faces(&points)).unwrap();
        assert!(most_corners(&hull) <= 4);
        // The bottom face: the square of the 2.2 cm disc, 3.1 cm a side, at the cap.
        let bottom = hull
            .faces()
            .iter()
            .find(|f| f.normal.z < -0.999)
            .expect("a flat bottom");
        let first = bottom.first_vertex_or_edge as usize;
        let corners: Vec<Vector> = hull.vertices_adj_to_face()
            [first..first + bottom.num_vertices_or_edges as usize]
            .iter()
            .map(|&v| hull.points()[v as usize])
            .collect();
        assert_eq!(corners.len(), 4);
        let side = corners[0].distance(corners[1]);
        assert!((side - 0.022 * 2f32.sqrt()).abs() < 1e-4, "{side}");
        assert!(corners.iter().all(|c| (c.z + 0.03).abs() < 1e-6));
        // Nothing moved by more than the bevel.
        for p in hull.points() {
            let r = p.x.hypot(p.y);
            assert!((0.022 - 1e-4..=0.022 + 1e-6).contains(&r), "{p:?}");
            assert!(
                p.z.abs() <= 0.03 + 1e-6 && p.z.abs() >= 0.03 - BEVEL - 1e-6,
                "{p:?}"
            );
        }
    }

    #[test]
    fn a_box_is_left_as_it_is() {
        let corners: Vec<Vector> = (0..8)
            .map(|i| {
                let s = |b: u32| if i & (1 << b) != 0 { 1.0 } else { -1.0 };
                Vector::new(0.03 * s(0), 0.02 * s(1), 0.01 * s(2))
            })
            .collect();
        let mut out = square_faces(&corners);
        let mut sorted = corners.clone();
        let key = |p: &Vector| (p.x, p.y, p.z);
        out.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        sorted.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        assert_eq!(out, sorted);
    }

    #[test]
    fn the_largest_quadrilateral_of_a_regular_polygon_is_its_square() {
        let corners: Vec<Vector> = (0..12)
            .map(|i| {
                let a = i as f32 / 12.0 * std::f32::consts::TAU;
                Vector::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let q = largest_quad(&corners).unwrap();
        let p = q.map(|i| corners[i]);
        let area = (p[2] - p[0]).cross(p[3] - p[1]).length() * 0.5;
        assert!((area - 2.0).abs() < 1e-5, "{area}");
    }
}
