//! The items' triangles rasterised on the camera image: for every pixel, the one triangle
//! its ray meets first, when that is certain, so that the renderer tests the ray against
//! that triangle alone instead of walking the BVHs of every item the ray comes near.
//!
//! A ray meets a triangle only if the pixel lies inside the triangle's projection; on a pile
//! a pixel lies inside several (the front and back of an item, the items behind it). Every
//! triangle is projected once a frame and binned by the rows it reaches; a row is scanned
//! when the renderer's thread traces it, into a buffer of one row (in the core's cache, not
//! a frame's worth of memory), and each pixel keeps the two nearest depths of the triangles
//! that can cover it. The renderer trusts the answer only
//! when it cannot differ from the BVHs': the nearest triangle covers the pixel with
//! [`EDGE`] pixels to spare (projection rounding is below a thousandth of a pixel) and every
//! other triangle that can cover it is [`DEPTH`] farther. Elsewhere (near edges and where
//! surfaces meet) it casts the ray as before, so a frame is the same byte for byte (a test
//! in camera.rs checks it).
//!
//! The same scan bounds the projector's shadows. The projector sits on the camera's x axis,
//! so the projector ray of a hit at depth `z` in column `u` runs along the hit's own row
//! towards larger columns, and its inverse depth grows linearly: `1/z + (x - u) / (fx b)` at
//! column `x` (`b` the baseline). The ray is blocked only where an item's surface in that row
//! is nearer than the ray. With `W(x)` an upper bound of the items' inverse depth in each
//! column of the row, the ray is certainly free when `W(x) - x / (fx b)` stays below
//! `1/z - u / (fx b)` for every `x >= u`: one suffix maximum per row answers that for every
//! pixel. Only where it is not certain is the projector ray cast.

use rapier3d::prelude::Pose;

use super::camera::Camera;
use super::mesh::RenderMesh;

/// Pixels by which a pixel must lie inside a triangle to be certainly covered, and outside
/// it to be certainly not: a hundred times the rounding of the projection.
const EDGE: f64 = 0.01;

/// Depth (m) by which every other triangle that can cover a pixel must lie behind the
/// nearest one for the nearest to be certainly what the ray meets first.
const DEPTH: f32 = 1e-4;

/// Inverse depth (1/m) by which the projector ray must pass in front of every item in its
/// row to be certainly free: at 1 m, 0.1 mm.
const SHADOW: f64 = 1e-4;

/// Nearest camera depth (m) at which vertices are projected: a frame with an item nearer
/// (or behind the camera) gets no coverage and every ray is cast.
const NEAR: f32 = 0.02;

/// What the ray of one pixel meets first among the items' triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Front {
    /// No triangle can cover the pixel: the ray meets no item.
    Empty,
    /// Certainly this triangle (`tri`) of this item (`item`: its index in the list the
    /// coverage was built from), if the ray meets any item at all before the table.
    Triangle { item: usize, tri: u32 },
    /// Not certain: cast the ray.
    Unsure,
}

/// The two nearest triangles that can cover a pixel (16 bytes: a row's cells stay in the
/// core's cache while its pixels are traced).
#[derive(Debug, Clone, Copy)]
struct Cell {
    /// Depth of the nearest (a lower bound when it is not certainly covering).
    near: f32,
    /// Depth of the second nearest.
    second: f32,
    tri: u32,
    item: u16,
    /// Whether the nearest certainly covers the pixel.
    sure: bool,
}

const CLEAR: Cell = Cell {
    near: f32::MAX,
    second: f32::MAX,
    tri: u32::MAX,
    item: u16::MAX,
    sure: false,
};

/// One projected triangle: (pixel x, pixel y, camera depth) per corner, and whose it is.
#[derive(Debug, Clone, Copy)]
struct Projected {
    corners: [[f64; 3]; 3],
    item: u16,
    tri: u32,
}

impl Projected {
    /// The rows, clipped to `rows`, whose pixels the triangle can cover or whose projector
    /// rays it can cross.
    fn rows(&self, rows: &std::ops::Range<usize>) -> std::ops::Range<usize> {
        let (lo, hi) = self
            .corners
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), c| {
                (lo.min(c[1]), hi.max(c[1]))
            });
        let first = (lo - EDGE).ceil().max(rows.start as f64);
        let last = (hi + EDGE).floor().min(rows.end as f64 - 1.0);
        if last < first {
            return 0..0;
        }
        first as usize..last as usize + 1
    }
}

/// The items' triangles of one frame, projected and binned by the rows they reach; each
/// row is rasterised when the renderer traces it ([`Coverage::fill_row`]), into a buffer of
/// one row that stays in the core's cache.
#[derive(Debug, Clone, Default)]
pub(super) struct Coverage {
    width: usize,
    /// The rows binned: outside them every pixel is [`Front::Unsure`] (none when the frame
    /// has an item too near the camera to project).
    rows: std::ops::Range<usize>,
    triangles: Vec<Projected>,
    /// Indices into `triangles`, row by row.
    binned: Vec<u32>,
    /// Where each row's indices start in `binned` (one more entry than `rows`).
    starts: Vec<u32>,
    /// Focal length (px) times the projector's baseline (m).
    fx_baseline: f64,
}

impl Coverage {
    /// Covers no row: every pixel is [`Front::Unsure`] until the next [`Coverage::build`].
    pub fn clear(&mut self) {
        self.rows = 0..0;
    }

    /// Projects `items` (mesh and pose) and bins their triangles by row, for rows `rows`
    /// only and a projector at `fx_baseline` (focal length in pixels times baseline in
    /// metres); no row is covered when a vertex is too near the camera plane to project.
    pub fn build(
        &mut self,
        cam: &Camera,
        items: &[(&RenderMesh, Pose)],
        rows: std::ops::Range<usize>,
        fx_baseline: f64,
    ) {
        let k = cam.intrinsics;
        let h = k.height as usize;
        let rows = rows.start.min(h)..rows.end.min(h);
        (self.width, self.fx_baseline, self.rows) = (k.width as usize, fx_baseline, 0..0);
        self.triangles.clear();
        if items.len() >= usize::from(u16::MAX) || rows.is_empty() {
            return;
        }
        let camera_inverse = cam.pose.inverse();
        let mut projected: Vec<[f64; 3]> = Vec::new();
        for (index, &(mesh, pose)) in items.iter().enumerate() {
            let to_camera = camera_inverse * pose;
            projected.clear();
            for &p in &mesh.positions {
                let c = to_camera * p;
                if c.z < NEAR {
                    return;
                }
                let z = f64::from(c.z);
                projected.push([
                    k.fx * f64::from(c.x) / z + k.cx,
                    k.fy * f64::from(c.y) / z + k.cy,
                    z,
                ]);
            }
            for (t, tri) in mesh.triangles.iter().enumerate() {
                let triangle = Projected {
                    corners: tri.map(|i| projected[i as usize]),
                    item: index as u16,
                    tri: t as u32,
                };
                if !triangle.rows(&rows).is_empty() {
                    self.triangles.push(triangle);
                }
            }
        }
        // Counting sort by row: the counts, their running sums, then the indices.
        self.starts.clear();
        self.starts.resize(rows.len() + 1, 0);
        for t in &self.triangles {
            for y in t.rows(&rows) {
                self.starts[y - rows.start + 1] += 1;
            }
        }
        for i in 1..self.starts.len() {
            self.starts[i] += self.starts[i - 1];
        }
        let mut next = self.starts.clone();
        self.binned.clear();
        self.binned
            .resize(*self.starts.last().unwrap_or(&0) as usize, 0);
        for (i, t) in self.triangles.iter().enumerate() {
            for y in t.rows(&rows) {
                let slot = &mut next[y - rows.start];
                self.binned[*slot as usize] = i as u32;
                *slot += 1;
            }
        }
        self.rows = rows;
    }

    /// Rasterises row `v` into `row`.
    pub fn fill_row(&self, v: usize, row: &mut RowCoverage) {
        row.v = Some(v);
        row.known = self.rows.contains(&v);
        if !row.known {
            return;
        }
        let w = self.width;
        row.cells.clear();
        row.cells.resize(w, CLEAR);
        row.bound.clear();
        row.bound.resize(w, f64::NEG_INFINITY);
        let i = v - self.rows.start;
        for &t in &self.binned[self.starts[i] as usize..self.starts[i + 1] as usize] {
            let t = &self.triangles[t as usize];
            if let Some(columns) = bound_shadows(&mut row.bound, v, t.corners) {
                scan(&mut row.cells, v, columns, t);
            }
        }
        // Each column's bound becomes the greatest `W(x') - x' / (fx b)` over the columns
        // `x' >= x`, plus `x / (fx b)` and the margin, so that a hit at depth `z` in column
        // `x` is free when `z` times it is below 1.
        row.shadow.clear();
        row.shadow.resize(w, f64::NEG_INFINITY);
        let mut suffix = f64::NEG_INFINITY;
        for x in (0..w).rev() {
            if row.bound[x] > f64::NEG_INFINITY {
                suffix = suffix.max(row.bound[x] - x as f64 / self.fx_baseline);
            }
            row.shadow[x] = suffix + x as f64 / self.fx_baseline + SHADOW;
        }
    }
}

/// One row of the coverage, rasterised: reused from row to row by a rendering thread.
#[derive(Debug, Clone, Default)]
pub(super) struct RowCoverage {
    /// The row it holds, if any.
    pub v: Option<usize>,
    /// Whether the row was binned (else every answer is "not certain").
    known: bool,
    cells: Vec<Cell>,
    /// The items' inverse-depth bound per column (module doc), before the suffix maxima.
    bound: Vec<f64>,
    /// Per column, the bound a hit's depth times which must stay below 1 for the hit's
    /// projector ray to be free.
    shadow: Vec<f64>,
}

impl RowCoverage {
    /// The front triangle of the pixel in column `u`.
    pub fn front(&self, u: usize) -> Front {
        if !self.known {
            return Front::Unsure;
        }
        let c = &self.cells[u];
        if c.near == f32::MAX {
            Front::Empty
        } else if c.sure && c.second >= c.near + DEPTH {
            Front::Triangle {
                item: usize::from(c.item),
                tri: c.tri,
            }
        } else {
            Front::Unsure
        }
    }

    /// Whether the projector's view of a hit at depth `z` in column `u` is certainly not
    /// blocked by an item (`false`: not certain, cast the projector ray).
    pub fn unshadowed(&self, u: usize, z: f32) -> bool {
        self.known && f64::from(z) * self.shadow[u] < 1.0
    }
}

/// Raises, in row `v`, the bound of the items' inverse depth over the columns one projected
/// triangle can cover (clamped to the image: a part beyond its right edge counts in the last
/// column, which only makes the test more cautious), and returns those columns: every pixel
/// of the row within [`EDGE`] of the triangle is among them. `None`: the triangle does not
/// reach the row.
fn bound_shadows(bound: &mut [f64], v: usize, corners: [[f64; 3]; 3]) -> Option<(usize, usize)> {
    let w = bound.len();
    // Corners as (x, y, inverse depth): the inverse depth is affine on the image, so it is
    // interpolated exactly along edges.
    let corners = corners.map(|c| [c[0], c[1], 1.0 / c[2]]);
    let (band_lo, band_hi) = (v as f64 - EDGE, v as f64 + EDGE);
    let (mut x_lo, mut x_hi, mut nearest) = (f64::MAX, f64::MIN, f64::MIN);
    let mut add = |p: [f64; 3]| {
        x_lo = x_lo.min(p[0]);
        x_hi = x_hi.max(p[0]);
        nearest = nearest.max(p[2]);
    };
    // The triangle's part in the band is a polygon whose corners are the triangle's
    // corners inside the band and its edges' crossings of the band's two lines.
    for (i, &p) in corners.iter().enumerate() {
        if (band_lo..=band_hi).contains(&p[1]) {
            add(p);
        }
        let q = corners[(i + 1) % 3];
        for line in [band_lo, band_hi] {
            if (p[1] - line) * (q[1] - line) <= 0.0 && p[1] != q[1] {
                let t = (line - p[1]) / (q[1] - p[1]);
                add([p[0] + t * (q[0] - p[0]), line, p[2] + t * (q[2] - p[2])]);
            }
        }
    }
    if x_lo > x_hi {
        return None;
    }
    let clamp = |x: f64| (x.floor().max(0.0) as usize).min(w - 1);
    let columns = (clamp(x_lo - EDGE), clamp(x_hi + EDGE));
    for b in &mut bound[columns.0..=columns.1] {
        *b = b.max(nearest);
    }
    Some(columns)
}

/// Enters one projected triangle into the cells of row `v`, in `columns` (those it can
/// reach, [`bound_shadows`]).
fn scan(cells: &mut [Cell], v: usize, columns: (usize, usize), t: &Projected) {
    let [a, mut b, mut c] = t.corners;
    let cross = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let mut area = cross(a, b, c);
    if area < 0.0 {
        std::mem::swap(&mut b, &mut c);
        area = -area;
    }
    let (x0, x1) = columns;
    let nearest = a[2].min(b[2]).min(c[2]) as f32;
    // Edges as (start, direction, length), in the order opposite corners a, b, c: the
    // edge function of each is twice the area of the triangle the pixel makes with it.
    let edges = [(b, c), (c, a), (a, b)].map(|(p, q)| {
        let d = [q[0] - p[0], q[1] - p[1]];
        (p, d, (d[0] * d[0] + d[1] * d[1]).sqrt())
    });
    // A triangle seen edge on covers no pixel certainly; it can cover those near it.
    let degenerate = edges.iter().any(|e| area <= e.2 * EDGE);
    let inverse_depth = [1.0 / a[2], 1.0 / b[2], 1.0 / c[2]];
    let py = v as f64;
    for (x, cell) in cells.iter_mut().enumerate().take(x1 + 1).skip(x0) {
        let px = x as f64;
        let mut weights = [0.0; 3];
        let mut inside = f64::MAX;
        for (i, (p, d, length)) in edges.iter().enumerate() {
            let e = d[0] * (py - p[1]) - d[1] * (px - p[0]);
            weights[i] = e;
            inside = inside.min(if *length > 0.0 { e / length } else { 0.0 });
        }
        if inside < -EDGE {
            continue;
        }
        let sure = !degenerate && inside >= EDGE;
        let depth = if sure {
            // Perspective-correct: the inverse depth is affine on the image.
            let s: f64 = (0..3).map(|i| weights[i] * inverse_depth[i]).sum();
            ((area / s) as f32).max(nearest)
        } else {
            nearest
        };
        if depth < cell.near {
            *cell = Cell {
                near: depth,
                second: cell.near,
                item: t.item,
                tri: t.tri,
                sure,
            };
        } else if depth < cell.second {
            cell.second = depth;
        }
    }
}
