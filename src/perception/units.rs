//! Spatial units (clusters of points on the table) and the scene state they make up.

use nalgebra::{Isometry3, Matrix3, Point2, Point3, SymmetricEigen, Vector3};

use super::cloud::Cloud;
use super::plane::Plane;

pub use crate::vocab::UnitId;

/// A cluster of points that may be one item or several (paper Sec. IV).
///
/// Geometry is in the table frame of its scene: z is the height above the table plane.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialUnit {
    /// Index in the scene.
    pub id: UnitId,
    /// The unit's points (table frame), colours and pixel indices.
    pub cloud: Cloud,
    /// Mean position.
    pub centroid: Point3<f64>,
    /// Convex hull of the points projected on the table, counter-clockwise.
    pub footprint: Vec<Point2<f64>>,
    /// Area of `footprint` in square metres.
    pub footprint_area: f64,
    /// Highest point above the table, metres.
    pub height: f64,
    /// Principal axes (unit columns), largest spread first.
    pub axes: Matrix3<f64>,
    /// Standard deviation along each principal axis, metres.
    pub spread: Vector3<f64>,
    /// Mean colour (0-255 per channel).
    pub color_mean: [f64; 3],
    /// Colour standard deviation per channel.
    pub color_std: [f64; 3],
}

impl SpatialUnit {
    /// Computes every statistic of a unit from its table-frame cloud.
    /// `None` for an empty cloud.
    pub fn from_cloud(id: UnitId, cloud: Cloud) -> Option<SpatialUnit> {
        let centroid = cloud.centroid()?;
        let (axes, spread) = principal_axes(&cloud.points, &centroid);
        let footprint = convex_hull(
            cloud
                .points
                .iter()
                .map(|p| Point2::new(f64::from(p.x), f64::from(p.y)))
                .collect(),
        );
        let height = cloud
            .points
            .iter()
            .map(|p| f64::from(p.z))
            .fold(f64::NEG_INFINITY, f64::max);
        let n = cloud.len() as f64;
        let (mut m, mut s) = ([0.0; 3], [0.0; 3]);
        for c in &cloud.colors {
            for k in 0..3 {
                m[k] += f64::from(c[k]);
                s[k] += f64::from(c[k]) * f64::from(c[k]);
            }
        }
        let color_mean = m.map(|x| x / n);
        let color_std = [0, 1, 2].map(|k| (s[k] / n - color_mean[k].powi(2)).max(0.0).sqrt());
        Some(SpatialUnit {
            id,
            footprint_area: polygon_area(&footprint),
            footprint,
            centroid,
            height,
            axes,
            spread,
            color_mean,
            color_std,
            cloud,
        })
    }

    /// Number of points.
    pub fn point_count(&self) -> usize {
        self.cloud.len()
    }
}

/// The perceived state of the table: its units and how the camera sees the table.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneState {
    /// Spatial units, ids equal to their index.
    pub units: Vec<SpatialUnit>,
    /// Maps camera-frame points to the table frame used by the units.
    pub table_from_camera: Isometry3<f64>,
    /// The table plane in the camera frame, normal towards the camera.
    pub plane: Plane,
    /// Per pixel, the index of the unit it belongs to, or `u32::MAX`.
    pub labels: Vec<u32>,
}

impl SceneState {
    /// The unit with this id.
    pub fn unit(&self, id: UnitId) -> Option<&SpatialUnit> {
        self.units.get(id.0 as usize)
    }

    /// The unit with the smallest footprint (the paper's highest-utility target).
    pub fn smallest(&self) -> Option<&SpatialUnit> {
        self.units
            .iter()
            .min_by(|a, b| a.footprint_area.total_cmp(&b.footprint_area))
    }
}

/// Principal axes (columns, decreasing spread) and standard deviations.
pub fn principal_axes(points: &[Point3<f32>], c: &Point3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p.coords.cast::<f64>() - c.coords;
        cov += d * d.transpose();
    }
    cov /= points.len().max(1) as f64;
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let mut axes = Matrix3::zeros();
    let mut spread = Vector3::zeros();
    for (k, &o) in order.iter().enumerate() {
        axes.set_column(k, &eig.eigenvectors.column(o));
        spread[k] = eig.eigenvalues[o].max(0.0).sqrt();
    }
    // A right-handed frame, so the axes can serve as a rotation.
    if axes.determinant() < 0.0 {
        let c2 = -axes.column(2);
        axes.set_column(2, &c2);
    }
    (axes, spread)
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, without repeated points.
pub fn convex_hull(pts: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    let mut pts = without_interior(pts);
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut hull: Vec<Point2<f64>> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Point2<f64>>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for p in iter {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
    }
    hull
}

/// The points less those strictly inside the octagon of the set's extreme points in eight
/// directions (Akl-Toussaint). Those are interior to the hull, so the chain, which pops
/// every point that is not a strictly convex vertex, gives the same hull without them; a
/// unit's cloud loses almost all its points here before the sort.
fn without_interior(mut pts: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    if pts.len() < 32 || !pts.iter().all(|p| p.x.is_finite() && p.y.is_finite()) {
        return pts;
    }
    // Outward directions in counter-clockwise order, so their extreme points are too.
    const DIRS: [(f64, f64); 8] = [
        (-1.0, 0.0),
        (-1.0, -1.0),
        (0.0, -1.0),
        (1.0, -1.0),
        (1.0, 0.0),
        (1.0, 1.0),
        (0.0, 1.0),
        (-1.0, 1.0),
    ];
    let mut best = [(f64::NEG_INFINITY, pts[0]); 8];
    for p in &pts {
        for (k, (dx, dy)) in DIRS.iter().enumerate() {
            let s = dx * p.x + dy * p.y;
            if s > best[k].0 {
                best[k] = (s, *p);
            }
        }
    }
    let mut poly: Vec<Point2<f64>> = best.iter().map(|b| b.1).collect();
    poly.dedup();
    if poly.len() > 1 && poly[0] == poly[poly.len() - 1] {
        poly.pop();
    }
    if poly.len() < 3 {
        return pts;
    }
    // Points this close to an edge are kept: rounding cannot make a kept vertex interior.
    let (w, h) = (best[4].0 + best[0].0, best[6].0 + best[2].0);
    let eps = 1e-9 * (w * w + h * h);
    let inside = |p: &Point2<f64>| {
        (0..poly.len()).all(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x) > eps
        })
    };
    pts.retain(|p| !inside(p));
    pts
}

/// Area of a simple polygon (shoelace formula).
pub fn polygon_area(poly: &[Point2<f64>]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let mut a = 0.0;
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        a += p.x * q.y - q.x * p.y;
    }
    a.abs() / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_and_area_of_a_square_with_interior_points() {
        let mut pts = vec![
            Point2::new(0.0, 0.0),
            Point2::new(0.1, 0.0),
            Point2::new(0.1, 0.2),
            Point2::new(0.0, 0.2),
        ];
        pts.push(Point2::new(0.05, 0.1));
        pts.push(Point2::new(0.05, 0.0));
        let h = convex_hull(pts);
        assert_eq!(h.len(), 4);
        assert!((polygon_area(&h) - 0.02).abs() < 1e-12);
    }

    #[test]
    fn unit_statistics_of_a_box_top() {
        let mut c = Cloud::default();
        for i in 0..20 {
            for j in 0..10 {
                c.push(
                    Point3::new(i as f32 * 0.01, j as f32 * 0.01, 0.05),
                    [200, 10, 10],
                    0,
                );
            }
        }
        let u = SpatialUnit::from_cloud(UnitId(0), c).unwrap();
        assert!((u.footprint_area - 0.19 * 0.09).abs() < 1e-6);
        assert!((u.height - 0.05).abs() < 1e-6);
        assert!(u.axes.column(0).x.abs() > 0.999, "long axis is x");
        assert!(u.spread[0] > u.spread[1] && u.spread[2] < 1e-6);
        assert_eq!(u.color_mean, [200.0, 10.0, 10.0]);
    }
}
