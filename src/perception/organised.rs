//! Exact Euclidean clustering of an organised cloud (points that remember their pixel of a
//! depth image): the same partition as [`euclidean_clusters`](super::cluster::euclidean_clusters),
//! found on the image grid.
//!
//! 1. Image components: a union-find joins each point with its right and lower 8-neighbours
//!    whose 3-D points are within the tolerance. Every join is a true edge of the Euclidean
//!    graph, so these components only ever split a cluster, never merge two.
//! 2. Exact merge: points within the tolerance that are not image neighbours (across a
//!    dropout hole, an occlusion edge, a thin gap) project at most `reach` pixels apart,
//!    a bound from the tolerance, the focal lengths and the nearest depth. The image is cut
//!    into tiles of 16 x 16 pixels; the points of one component in one tile are a fragment
//!    with a 3-D bounding box. Fragments of tiles within reach are compared only when they
//!    are still in different components and their boxes come within the tolerance, and then
//!    point by point until a pair within the tolerance joins them.
//!
//! No pair within the tolerance is missed (each is in two fragments whose tiles are within
//! reach and whose boxes are within the tolerance), and no pair farther apart is joined, so
//! the components are exactly those of the Euclidean graph.

use nalgebra::Point3;

use crate::observation::Intrinsics;

use super::cluster::ClusterParams;

/// Side of a tile in pixels: small enough that a fragment's box is tight, large enough that
/// the tiles within reach are few (8 and 32 were up to 10 % slower on the Fig. 8 frames and
/// the real clouds).
const TILE: usize = 16;

/// A cloud whose points know their pixel in a `width` x `height` depth image.
#[derive(Debug, Clone, Copy)]
pub struct Organised<'a> {
    /// The points (any rigid frame: distances are what matter).
    pub points: &'a [Point3<f32>],
    /// Row-major pixel of each point, strictly increasing.
    pub pixels: &'a [u32],
    /// Camera model of the image the pixels index.
    pub intrinsics: &'a Intrinsics,
    /// The smallest camera depth (optical-axis z, metres) among the points.
    pub min_depth: f32,
}

/// Clusters of point indices, each ascending, ordered by their first index, filtered by
/// size: the same result as `euclidean_clusters(cloud.points, params)`.
pub fn organised_clusters(cloud: &Organised<'_>, params: &ClusterParams) -> Vec<Vec<u32>> {
    let tol = params.tolerance;
    let n = cloud.points.len();
    if n == 0 || tol.is_nan() || tol <= 0.0 || cloud.pixels.len() != n {
        return Vec::new();
    }
    let k = cloud.intrinsics;
    let (w, h) = (k.width as usize, k.height as usize);
    let uv = columns_rows(cloud.pixels, w);
    let mut uf = UnionFind::new(n);
    image_components(cloud, &uv, w, tol * tol, &mut uf);
    let frags = Fragments::new(cloud.points, &uv, w, h, &mut uf);
    let reach = reach(k, cloud.min_depth, tol);
    frags.merge(cloud.points, tol * tol, reach, &mut uf);
    group(&mut uf, params)
}

/// Column and row of every point, without a division per point (pixels are increasing).
fn columns_rows(pixels: &[u32], w: usize) -> Vec<(u32, u32)> {
    let (mut v, mut row_start) = (0u32, 0usize);
    pixels
        .iter()
        .map(|&px| {
            let px = px as usize;
            while px >= row_start + w {
                row_start += w;
                v += 1;
            }
            ((px - row_start) as u32, v)
        })
        .collect()
}

/// Step 1: joins 8-neighbours within the tolerance. The neighbours below are found by a
/// cursor that walks the (increasing) pixels one row ahead, not by a per-pixel index map.
fn image_components(
    cloud: &Organised<'_>,
    uv: &[(u32, u32)],
    w: usize,
    tol2: f32,
    uf: &mut UnionFind,
) {
    let (p, pixels) = (cloud.points, cloud.pixels);
    let n = pixels.len();
    let mut below = 0;
    for i in 0..n {
        let px = pixels[i] as usize;
        let u = uv[i].0 as usize;
        let mut join = |j: usize| {
            if (p[j] - p[i]).norm_squared() <= tol2 {
                uf.union(i, j);
            }
        };
        if u + 1 < w && i + 1 < n && pixels[i + 1] as usize == px + 1 {
            join(i + 1);
        }
        // The first pixel that may be a lower neighbour: below-left, or below at column 0.
        let first = px + w - usize::from(u > 0);
        while below < n && (pixels[below] as usize) < first {
            below += 1;
        }
        let last = px + w + usize::from(u + 1 < w);
        let mut j = below;
        while j < n && pixels[j] as usize <= last {
            join(j);
            j += 1;
        }
    }
}

/// How far apart in pixels (columns, rows) two points within `tol` of each other can be.
///
/// For camera points c, c' with |c - c'| <= t: u - u' = fx (x/z - x'/z') and
/// x/z - x'/z' = ((x - x') - (x/z)(z - z')) / z', so |u - u'| <= fx t sqrt(1 + (x/z)^2) / z'
/// (Cauchy-Schwarz); likewise for rows. The tolerance is padded for the f32 rounding of the
/// rigid transform between the camera frame and the points' frame.
fn reach(k: &Intrinsics, min_depth: f32, tol: f32) -> (usize, usize) {
    let t = f64::from(tol) * 1.001 + 1e-6;
    let z = f64::from(min_depth);
    if !(z.is_finite() && z > 0.0) {
        return (k.width as usize, k.height as usize);
    }
    let slope = |c: f64, f: f64, n: u32| c.abs().max((f64::from(n) - 1.0 - c).abs()) / f;
    let along = |f: f64, c: f64, n: u32| {
        let s = slope(c, f, n);
        let r = f * t * (1.0 + s * s).sqrt() / z;
        (r.ceil() + 1.0).min(f64::from(n)) as usize
    };
    (along(k.fx, k.cx, k.width), along(k.fy, k.cy, k.height))
}

/// The points of one image component inside one tile.
#[derive(Debug, Clone, Copy)]
struct Fragment {
    /// A point of the fragment (its union-find element).
    point: u32,
    lo: [f32; 3],
    hi: [f32; 3],
    /// Range in `Fragments::members`.
    start: u32,
    end: u32,
}

/// Fragments grouped by tile.
struct Fragments {
    tiles_x: usize,
    tiles_y: usize,
    /// Per tile, its fragments: `frags[tile_start[t]..tile_start[t + 1]]`.
    tile_start: Vec<u32>,
    frags: Vec<Fragment>,
    /// Point indices of every fragment, contiguous per fragment.
    members: Vec<u32>,
}

impl Fragments {
    fn new(
        points: &[Point3<f32>],
        uv: &[(u32, u32)],
        w: usize,
        h: usize,
        uf: &mut UnionFind,
    ) -> Fragments {
        let (tiles_x, tiles_y) = (w.div_ceil(TILE), h.div_ceil(TILE));
        let ntiles = tiles_x * tiles_y;
        let tiles: Vec<u32> = uv
            .iter()
            .map(|&(u, v)| ((v as usize / TILE) * tiles_x + u as usize / TILE) as u32)
            .collect();
        // Points by tile (counting sort; ascending within a tile).
        let mut count = vec![0u32; ntiles + 1];
        for &t in &tiles {
            count[t as usize + 1] += 1;
        }
        for t in 0..ntiles {
            count[t + 1] += count[t];
        }
        let mut by_tile = vec![0u32; tiles.len()];
        let mut next = count.clone();
        for (i, &t) in tiles.iter().enumerate() {
            by_tile[next[t as usize] as usize] = i as u32;
            next[t as usize] += 1;
        }
        // Within a tile, points by component root (few roots per tile).
        let mut tile_start = Vec::with_capacity(ntiles + 1);
        let mut frags: Vec<Fragment> = Vec::new();
        let mut members = Vec::with_capacity(by_tile.len());
        let mut roots: Vec<(usize, Vec<u32>)> = Vec::new();
        for t in 0..ntiles {
            tile_start.push(frags.len() as u32);
            roots.iter_mut().for_each(|(_, v)| v.clear());
            let mut used = 0;
            for &i in &by_tile[count[t] as usize..count[t + 1] as usize] {
                let r = uf.find(i as usize);
                match roots[..used].iter_mut().find(|(root, _)| *root == r) {
                    Some((_, v)) => v.push(i),
                    None => {
                        if used == roots.len() {
                            roots.push((r, Vec::new()));
                        }
                        roots[used].0 = r;
                        roots[used].1.push(i);
                        used += 1;
                    }
                }
            }
            for (_, pts) in &roots[..used] {
                let start = members.len() as u32;
                let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
                for &i in pts {
                    let p = &points[i as usize];
                    for a in 0..3 {
                        lo[a] = lo[a].min(p[a]);
                        hi[a] = hi[a].max(p[a]);
                    }
                }
                members.extend_from_slice(pts);
                frags.push(Fragment {
                    point: pts[0],
                    lo,
                    hi,
                    start,
                    end: members.len() as u32,
                });
            }
        }
        tile_start.push(frags.len() as u32);
        Fragments {
            tiles_x,
            tiles_y,
            tile_start,
            frags,
            members,
        }
    }

    fn tile(&self, t: usize) -> std::ops::Range<usize> {
        self.tile_start[t] as usize..self.tile_start[t + 1] as usize
    }

    /// Step 2: joins fragments of tiles within reach that hold a pair within the tolerance.
    fn merge(&self, points: &[Point3<f32>], tol2: f32, reach: (usize, usize), uf: &mut UnionFind) {
        // Tiles whose pixels can be `reach` apart: the nearest pixels of tiles d apart are
        // (d - 1) * TILE + 1 apart.
        let (rx, ry) = (reach.0 / TILE + 1, reach.1 / TILE + 1);
        for ty in 0..self.tiles_y {
            for tx in 0..self.tiles_x {
                let t = ty * self.tiles_x + tx;
                for a in self.tile(t) {
                    // Each unordered pair once: later fragments of this tile, then the tiles
                    // after this one in row-major order.
                    for b in a + 1..self.tile_start[t + 1] as usize {
                        self.join(a, b, points, tol2, uf);
                    }
                    for dy in 0..=ry.min(self.tiles_y - 1 - ty) {
                        let x0 = if dy == 0 {
                            tx + 1
                        } else {
                            tx.saturating_sub(rx)
                        };
                        let x1 = (tx + rx).min(self.tiles_x - 1);
                        for nx in x0..=x1 {
                            for b in self.tile((ty + dy) * self.tiles_x + nx) {
                                self.join(a, b, points, tol2, uf);
                            }
                        }
                    }
                }
            }
        }
    }

    /// Joins fragments `a` and `b` when some pair of their points is within the tolerance.
    fn join(&self, a: usize, b: usize, points: &[Point3<f32>], tol2: f32, uf: &mut UnionFind) {
        let (fa, fb) = (&self.frags[a], &self.frags[b]);
        if box_gap2(&fa.lo, &fa.hi, &fb.lo, &fb.hi) > tol2 {
            return;
        }
        let (ra, rb) = (uf.find(fa.point as usize), uf.find(fb.point as usize));
        if ra == rb {
            return;
        }
        let of = |f: &Fragment| &self.members[f.start as usize..f.end as usize];
        let close = of(fa).iter().any(|&i| {
            let p = &points[i as usize];
            let p3 = [p.x, p.y, p.z];
            box_gap2(&p3, &p3, &fb.lo, &fb.hi) <= tol2
                && of(fb)
                    .iter()
                    .any(|&j| (points[j as usize] - p).norm_squared() <= tol2)
        });
        if close {
            uf.union(ra, rb);
        }
    }
}

/// Squared distance between two boxes (0 when they overlap).
fn box_gap2(alo: &[f32; 3], ahi: &[f32; 3], blo: &[f32; 3], bhi: &[f32; 3]) -> f32 {
    (0..3)
        .map(|k| {
            let g = (alo[k] - bhi[k]).max(blo[k] - ahi[k]).max(0.0);
            g * g
        })
        .sum()
}

/// Clusters by root in order of their first point, filtered by size.
fn group(uf: &mut UnionFind, params: &ClusterParams) -> Vec<Vec<u32>> {
    let n = uf.parent.len();
    let mut cluster_of = vec![u32::MAX; n];
    let mut clusters: Vec<Vec<u32>> = Vec::new();
    for i in 0..n {
        let r = uf.find(i);
        if cluster_of[r] == u32::MAX {
            cluster_of[r] = clusters.len() as u32;
            clusters.push(Vec::new());
        }
        clusters[cluster_of[r] as usize].push(i as u32);
    }
    clusters.retain(|c| c.len() >= params.min_points && c.len() <= params.max_points);
    clusters
}

/// Union-find with path halving; the smaller index becomes the root.
struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] as usize != x {
            let p = self.parent[x] as usize;
            self.parent[x] = self.parent[p];
            x = self.parent[x] as usize;
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb) as u32;
        }
    }
}
