//! Euclidean clustering: connected components of the graph joining points closer than a
//! tolerance (PCL's `EuclideanClusterExtraction`).
//!
//! [`euclidean_clusters`] is exact and fast: points are hashed into cubic cells of side
//! `tol / sqrt(3)`, so two points in one cell are always within `tol` and each cell is
//! connected; cells up to two apart are joined by a union-find only when some pair of their
//! points is within `tol`, and pairs of cells already in one component are never compared.
//! [`euclidean_clusters_kdtree`] is the textbook region growing over a kiddo kd-tree that PCL
//! also uses; it gives the same partition and is kept as the reference the tests compare to.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::Point3;

/// Parameters of the clustering.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterParams {
    /// Two points closer than this (metres) are in one cluster.
    pub tolerance: f32,
    /// Smaller clusters are dropped.
    pub min_points: usize,
    /// Larger clusters are dropped.
    pub max_points: usize,
}

impl Default for ClusterParams {
    fn default() -> Self {
        ClusterParams {
            tolerance: 0.02,
            min_points: 100,
            max_points: usize::MAX,
        }
    }
}

/// Clusters of point indices, each sorted ascending; clusters are ordered by their first
/// index, so the result does not depend on hashing.
pub fn euclidean_clusters(points: &[Point3<f32>], params: &ClusterParams) -> Vec<Vec<u32>> {
    let tol = params.tolerance;
    if points.is_empty() || tol.is_nan() || tol <= 0.0 {
        return Vec::new();
    }
    let side = tol / 3f32.sqrt();
    let key = |p: &Point3<f32>| {
        let c = |x: f32| (x / side).floor() as i64;
        (c(p.x), c(p.y), c(p.z))
    };
    // Cells as contiguous runs of a key-sorted index list.
    let mut order: Vec<u32> = (0..points.len() as u32).collect();
    let keys: Vec<(i64, i64, i64)> = points.iter().map(key).collect();
    order.sort_unstable_by_key(|&i| keys[i as usize]);
    let mut starts = Vec::new();
    let mut cell_of: HashMap<(i64, i64, i64), u32, BuildHasherDefault<CellHasher>> =
        HashMap::default();
    for (pos, &i) in order.iter().enumerate() {
        let k = keys[i as usize];
        if pos == 0 || keys[order[pos - 1] as usize] != k {
            cell_of.insert(k, starts.len() as u32);
            starts.push(pos);
        }
    }
    starts.push(order.len());
    let ncells = starts.len() - 1;
    let cell_points = |c: usize| &order[starts[c]..starts[c + 1]];
    let mut boxes = Vec::with_capacity(ncells);
    for c in 0..ncells {
        boxes.push(BoundingBox::of(
            cell_points(c).iter().map(|&i| &points[i as usize]),
        ));
    }
    let mut uf = UnionFind::new(ncells);
    let tol2 = tol * tol;
    for c in 0..ncells {
        let (x, y, z) = keys[cell_points(c)[0] as usize];
        for dx in -2..=2i64 {
            for dy in -2..=2i64 {
                for dz in -2..=2i64 {
                    // Each unordered pair once.
                    if (dx, dy, dz) <= (0, 0, 0) {
                        continue;
                    }
                    let Some(&n) = cell_of.get(&(x + dx, y + dy, z + dz)) else {
                        continue;
                    };
                    let n = n as usize;
                    if uf.find(c) == uf.find(n) || boxes[c].gap2(&boxes[n]) > tol2 {
                        continue;
                    }
                    let close = cell_points(c).iter().any(|&i| {
                        let p = &points[i as usize];
                        cell_points(n)
                            .iter()
                            .any(|&j| (points[j as usize] - p).norm_squared() <= tol2)
                    });
                    if close {
                        uf.union(c, n);
                    }
                }
            }
        }
    }
    let mut label: Vec<u32> = vec![0; points.len()];
    for c in 0..ncells {
        let root = uf.find(c) as u32;
        for &i in cell_points(c) {
            label[i as usize] = root;
        }
    }
    group(&label, params)
}

/// The same partition as [`euclidean_clusters`], by region growing over a kd-tree.
pub fn euclidean_clusters_kdtree(points: &[Point3<f32>], params: &ClusterParams) -> Vec<Vec<u32>> {
    if points.is_empty() || params.tolerance.is_nan() || params.tolerance <= 0.0 {
        return Vec::new();
    }
    let entries: Vec<[f32; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
    let Ok(tree) = ImmutableKdTree::<f32, 3>::new_from_slice(&entries) else {
        return Vec::new();
    };
    let tol2 = params.tolerance * params.tolerance;
    let mut label = vec![u32::MAX; points.len()];
    let mut stack = Vec::new();
    for seed in 0..points.len() {
        if label[seed] != u32::MAX {
            continue;
        }
        label[seed] = seed as u32;
        stack.push(seed);
        while let Some(i) = stack.pop() {
            let found = tree
                .query(&entries[i])
                .within::<SquaredEuclidean<f32>>(tol2)
                .unsorted()
                .execute();
            for n in found {
                let j = n.item as usize;
                if label[j] == u32::MAX {
                    label[j] = seed as u32;
                    stack.push(j);
                }
            }
        }
    }
    group(&label, params)
}

/// Groups indices by label, filters by size, orders by first index.
fn group(label: &[u32], params: &ClusterParams) -> Vec<Vec<u32>> {
    let mut by_label: HashMap<u32, Vec<u32>> = HashMap::new();
    for (i, &l) in label.iter().enumerate() {
        by_label.entry(l).or_default().push(i as u32);
    }
    let mut clusters: Vec<Vec<u32>> = by_label
        .into_values()
        .filter(|c| c.len() >= params.min_points && c.len() <= params.max_points)
        .collect();
    clusters.sort_unstable_by_key(|c| c[0]);
    clusters
}

#[derive(Debug, Clone, Copy)]
struct BoundingBox {
    lo: [f32; 3],
    hi: [f32; 3],
}

impl BoundingBox {
    fn of<'a>(pts: impl Iterator<Item = &'a Point3<f32>>) -> Self {
        let mut b = BoundingBox {
            lo: [f32::INFINITY; 3],
            hi: [f32::NEG_INFINITY; 3],
        };
        for p in pts {
            for k in 0..3 {
                b.lo[k] = b.lo[k].min(p[k]);
                b.hi[k] = b.hi[k].max(p[k]);
            }
        }
        b
    }

    /// Squared distance between the boxes (0 when they overlap).
    fn gap2(&self, o: &BoundingBox) -> f32 {
        (0..3)
            .map(|k| {
                let g = (self.lo[k] - o.hi[k]).max(o.lo[k] - self.hi[k]).max(0.0);
                g * g
            })
            .sum()
    }
}

struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }
}

/// A small multiplicative hasher for integer cell keys (the std SipHash costs more than
/// the clustering itself here; keys are not attacker-controlled).
#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blob(cx: f32, n: usize, step: f32) -> Vec<Point3<f32>> {
        (0..n * n)
            .map(|k| Point3::new(cx + (k % n) as f32 * step, (k / n) as f32 * step, 1.0))
            .collect()
    }

    #[test]
    fn separates_blobs_just_beyond_the_tolerance() {
        let mut pts = blob(0.0, 20, 0.005); // spans 0 .. 0.095
        pts.extend(blob(0.116, 20, 0.005)); // gap 0.021 > 0.02
        pts.extend(blob(0.2515, 20, 0.005)); // gap 0.0405
        let p = ClusterParams::default();
        let c = euclidean_clusters(&pts, &p);
        assert_eq!(
            c.iter().map(Vec::len).collect::<Vec<_>>(),
            vec![400, 400, 400]
        );
        assert_eq!(c, euclidean_clusters_kdtree(&pts, &p));
        let joined = ClusterParams {
            tolerance: 0.022,
            ..p
        };
        assert_eq!(euclidean_clusters(&pts, &joined).len(), 2);
    }

    #[test]
    fn drops_small_clusters_and_survives_empty_input() {
        let p = ClusterParams {
            min_points: 500,
            ..ClusterParams::default()
        };
        assert!(euclidean_clusters(&blob(0.0, 20, 0.005), &p).is_empty());
        assert!(euclidean_clusters(&[], &p).is_empty());
    }
}
