//! Render meshes: triangles with normals, texture coordinates and materials, plus the
//! ray-casting BVH (a parry `TriMesh`) that the camera uses. Primitives are generated here.

use std::sync::Arc;

use parry3d::math::Vector;
use parry3d::shape::TriMesh;

use super::material::Texture;

/// The surface of one group of triangles.
#[derive(Debug, Clone)]
pub enum Surface {
    /// Uniform colour (linear 0-1 RGB).
    Color([f32; 3]),
    /// An image looked up by texture coordinates, modulated by a tint.
    Texture {
        /// The image.
        image: Arc<Texture>,
        /// Multiplies the texel colour.
        tint: [f32; 3],
    },
}

/// A triangle mesh in the item's local frame (metres, centred near the centre of mass).
#[derive(Debug, Clone)]
pub struct RenderMesh {
    /// Vertex positions.
    pub positions: Vec<Vector>,
    /// Vertex normals (unit).
    pub normals: Vec<Vector>,
    /// Texture coordinates per vertex (zero when the mesh has none).
    pub uvs: Vec<[f32; 2]>,
    /// Triangles as vertex index triples.
    pub triangles: Vec<[u32; 3]>,
    /// Index into `surfaces` per triangle.
    pub triangle_surface: Vec<u16>,
    /// Surfaces.
    pub surfaces: Vec<Surface>,
    /// Ray-casting structure over the same triangles.
    pub bvh: TriMesh,
    /// Radius of the bounding sphere about the local origin.
    pub radius: f32,
    /// Convex parts of a shipped convex decomposition (VHACD), in the same local frame;
    /// empty when the collision shape is the hull of the render mesh.
    pub collision_parts: Vec<Vec<Vector>>,
}

impl RenderMesh {
    /// Builds the mesh and its BVH; normals are computed when `normals` is empty.
    pub fn new(
        positions: Vec<Vector>,
        mut normals: Vec<Vector>,
        mut uvs: Vec<[f32; 2]>,
        triangles: Vec<[u32; 3]>,
        triangle_surface: Vec<u16>,
        surfaces: Vec<Surface>,
    ) -> Result<RenderMesh, String> {
        if normals.len() != positions.len() {
            normals = vertex_normals(&positions, &triangles);
        }
        if uvs.len() != positions.len() {
            uvs = vec![[0.0, 0.0]; positions.len()];
        }
        let bvh = TriMesh::new(positions.clone(), triangles.clone()).map_err(|e| e.to_string())?;
        let radius = positions.iter().map(|p| p.length()).fold(0.0, f32::max);
        Ok(RenderMesh {
            positions,
            normals,
            uvs,
            triangles,
            triangle_surface,
            surfaces,
            bvh,
            radius,
            collision_parts: Vec::new(),
        })
    }

    /// A box with full side lengths `size`, one surface.
    pub fn cuboid(size: [f32; 3], surface: Surface) -> RenderMesh {
        let h = Vector::new(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0);
        let mut b = Builder::default();
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let mut n = Vector::ZERO;
                n[axis] = sign;
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let mut corner = |a: f32, c: f32| {
                    let mut p = Vector::ZERO;
                    p[axis] = sign * h[axis];
                    p[u] = a * h[u];
                    p[v] = c * h[v];
                    b.vertex(p, n, [(a + 1.0) / 2.0, (c + 1.0) / 2.0])
                };
                let q = [
                    corner(-1.0, -1.0),
                    corner(1.0, -1.0),
                    corner(1.0, 1.0),
                    corner(-1.0, 1.0),
                ];
                b.quad(q, sign > 0.0);
            }
        }
        b.finish(surface)
    }

    /// An upright cylinder with `segments` sides.
    pub fn cylinder(radius: f32, height: f32, segments: u32, surface: Surface) -> RenderMesh {
        let mut b = Builder::default();
        let hz = height / 2.0;
        let ring = |i: u32| {
            let a = i as f32 / segments as f32 * std::f32::consts::TAU;
            (a.cos(), a.sin())
        };
        for i in 0..segments {
            let ((c0, s0), (c1, s1)) = (ring(i), ring(i + 1));
            let (u0, u1) = (i as f32 / segments as f32, (i + 1) as f32 / segments as f32);
            let v = |c: f32, s: f32, z: f32, u: f32, t: f32, b: &mut Builder| {
                b.vertex(
                    Vector::new(radius * c, radius * s, z),
                    Vector::new(c, s, 0.0),
                    [u, t],
                )
            };
            let q = [
                v(c0, s0, -hz, u0, 0.0, &mut b),
                v(c1, s1, -hz, u1, 0.0, &mut b),
                v(c1, s1, hz, u1, 1.0, &mut b),
                v(c0, s0, hz, u0, 1.0, &mut b),
            ];
            b.quad(q, true);
            for (z, up) in [(hz, true), (-hz, false)] {
                let n = Vector::new(0.0, 0.0, if up { 1.0 } else { -1.0 });
                let uv = |c: f32, s: f32| [(c + 1.0) / 2.0, (s + 1.0) / 2.0];
                let centre = b.vertex(Vector::new(0.0, 0.0, z), n, [0.5, 0.5]);
                let p0 = b.vertex(Vector::new(radius * c0, radius * s0, z), n, uv(c0, s0));
                let p1 = b.vertex(Vector::new(radius * c1, radius * s1, z), n, uv(c1, s1));
                b.triangle(if up {
                    [centre, p0, p1]
                } else {
                    [centre, p1, p0]
                });
            }
        }
        b.finish(surface)
    }

    /// A capsule along z (`length` = straight part); `length` 0 gives a sphere.
    pub fn capsule(radius: f32, length: f32, surface: Surface) -> RenderMesh {
        let (rings, segments) = (16u32, 24u32);
        let mut b = Builder::default();
        let mut rows = Vec::new();
        for j in 0..=rings {
            let polar = j as f32 / rings as f32 * std::f32::consts::PI;
            let (nz, nr) = (polar.cos(), polar.sin());
            let offset = if j <= rings / 2 {
                length / 2.0
            } else {
                -length / 2.0
            };
            let row: Vec<u32> = (0..=segments)
                .map(|i| {
                    let a = i as f32 / segments as f32 * std::f32::consts::TAU;
                    let n = Vector::new(nr * a.cos(), nr * a.sin(), nz);
                    let p = n * radius + Vector::new(0.0, 0.0, offset);
                    b.vertex(p, n, [i as f32 / segments as f32, j as f32 / rings as f32])
                })
                .collect();
            rows.push(row);
            if j == rings / 2 && length > 0.0 {
                rows.push(
                    (0..=segments)
                        .map(|i| {
                            let a = i as f32 / segments as f32 * std::f32::consts::TAU;
                            let n = Vector::new(a.cos(), a.sin(), 0.0);
                            let p = n * radius - Vector::new(0.0, 0.0, length / 2.0);
                            b.vertex(p, n, [i as f32 / segments as f32, 0.5])
                        })
                        .collect(),
                );
            }
        }
        for w in rows.windows(2) {
            for i in 0..segments as usize {
                let (a, bb, c, d) = (w[0][i], w[0][i + 1], w[1][i + 1], w[1][i]);
                // Skip the degenerate triangles at the poles.
                if b.positions[a as usize] != b.positions[bb as usize] {
                    b.triangle([a, d, bb]);
                }
                if b.positions[c as usize] != b.positions[d as usize] {
                    b.triangle([bb, d, c]);
                }
            }
        }
        b.finish(surface)
    }
}

/// Accumulates vertices and triangles for the primitive generators.
#[derive(Default)]
struct Builder {
    positions: Vec<Vector>,
    normals: Vec<Vector>,
    uvs: Vec<[f32; 2]>,
    triangles: Vec<[u32; 3]>,
}

impl Builder {
    fn vertex(&mut self, p: Vector, n: Vector, uv: [f32; 2]) -> u32 {
        self.positions.push(p);
        self.normals.push(n.normalize());
        self.uvs.push(uv);
        (self.positions.len() - 1) as u32
    }

    fn triangle(&mut self, t: [u32; 3]) {
        self.triangles.push(t);
    }

    /// Two triangles; `ccw` says whether the corners wind counter-clockwise seen from outside.
    fn quad(&mut self, q: [u32; 4], ccw: bool) {
        if ccw {
            self.triangles.push([q[0], q[1], q[2]]);
            self.triangles.push([q[0], q[2], q[3]]);
        } else {
            self.triangles.push([q[0], q[2], q[1]]);
            self.triangles.push([q[0], q[3], q[2]]);
        }
    }

    fn finish(self, surface: Surface) -> RenderMesh {
        let n = self.triangles.len();
        RenderMesh::new(
            self.positions,
            self.normals,
            self.uvs,
            self.triangles,
            vec![0; n],
            vec![surface],
        )
        .expect("generated primitives are valid triangle meshes")
    }
}

/// Area-weighted vertex normals.
fn vertex_normals(positions: &[Vector], triangles: &[[u32; 3]]) -> Vec<Vector> {
    let mut normals = vec![Vector::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            normals[i as usize] += n;
        }
    }
    normals.iter().map(|n| n.normalize_or_zero()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d::query::{Ray, RayCast};

    #[test]
    fn primitives_are_closed_towards_rays() {
        let s = Surface::Color([1.0, 0.0, 0.0]);
        for mesh in [
            RenderMesh::cuboid([0.04, 0.06, 0.02], s.clone()),
            RenderMesh::cylinder(0.03, 0.1, 24, s.clone()),
            RenderMesh::capsule(0.02, 0.05, s.clone()),
        ] {
            // A ray from above hits the top; from the side hits the flank.
            let down = Ray::new(Vector::new(0.0, 0.0, 1.0), Vector::new(0.0, 0.0, -1.0));
            let hit = mesh
                .bvh
                .cast_local_ray_and_get_normal(&down, 10.0, true)
                .unwrap();
            assert!(hit.normal.z > 0.9, "{:?}", hit.normal);
            let side = Ray::new(Vector::new(1.0, 0.0, 0.0), Vector::new(-1.0, 0.0, 0.0));
            let hit = mesh
                .bvh
                .cast_local_ray_and_get_normal(&side, 10.0, true)
                .unwrap();
            assert!(hit.normal.x > 0.9, "{:?}", hit.normal);
            let n = mesh.normals[mesh.triangles[hit.subshape as usize][0] as usize];
            assert!(n.x > 0.5, "vertex normals point outwards: {n:?}");
        }
    }
}
