//! Planar geometry of footprints: polygons on the table plane, rays against them, and their
//! area moments.

use nalgebra::{Matrix2, Point2, Point3, Vector2};

/// A unit's footprint on the table plane (table frame, metres): a simple polygon and its
/// centroid.
#[derive(Debug, Clone, PartialEq)]
pub struct Footprint {
    /// Vertices in order (either orientation); at least three for a proper polygon.
    pub polygon: Vec<Point2<f64>>,
    /// Area centroid.
    pub centroid: Point2<f64>,
    /// The unit's points (table frame), where known (a sample is enough); empty for a bare
    /// polygon. The polygon is their convex hull, so parts of it may be empty space.
    pub points: Vec<Point3<f64>>,
}

impl Footprint {
    /// A footprint from its polygon, with the area centroid computed (the vertex mean for
    /// degenerate polygons).
    pub fn new(polygon: Vec<Point2<f64>>) -> Footprint {
        let centroid = moments(&polygon).map_or_else(|| vertex_mean(&polygon), |m| m.centroid);
        Footprint {
            polygon,
            centroid,
            points: Vec::new(),
        }
    }

    /// An axis-aligned rectangle (for tests and simple scenes).
    pub fn rectangle(center: Point2<f64>, size_x: f64, size_y: f64) -> Footprint {
        let (hx, hy) = (size_x / 2.0, size_y / 2.0);
        Footprint::new(vec![
            center + Vector2::new(-hx, -hy),
            center + Vector2::new(hx, -hy),
            center + Vector2::new(hx, hy),
            center + Vector2::new(-hx, hy),
        ])
    }

    /// Whether `p` lies inside the polygon (even-odd rule; the boundary counts as inside).
    pub fn contains(&self, p: Point2<f64>) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            let on_edge = {
                let (ab, ap) = (b - a, p - a);
                let cross = ab.x * ap.y - ab.y * ap.x;
                let t = ap.dot(&ab) / ab.norm_squared().max(1e-18);
                cross.abs() <= 1e-12 && (0.0..=1.0).contains(&t)
            };
            if on_edge {
                return true;
            }
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
                inside = !inside;
            }
        }
        inside
    }

    /// The polygon's edges as segments.
    pub fn edges(&self) -> impl Iterator<Item = (Point2<f64>, Point2<f64>)> + '_ {
        let n = self.polygon.len();
        (0..n).map(move |i| (self.polygon[i], self.polygon[(i + 1) % n]))
    }

    /// `count` points spread evenly along the boundary by arc length.
    pub fn boundary_samples(&self, count: usize) -> Vec<Point2<f64>> {
        let perimeter: f64 = self.edges().map(|(a, b)| (b - a).norm()).sum();
        if perimeter <= 0.0 || count == 0 {
            return self.polygon.first().copied().into_iter().collect();
        }
        let step = perimeter / count as f64;
        let mut out = Vec::with_capacity(count);
        let (mut along, mut next) = (0.0, step / 2.0);
        for (a, b) in self.edges() {
            let length = (b - a).norm();
            while next <= along + length && out.len() < count {
                let t = if length > 0.0 {
                    (next - along) / length
                } else {
                    0.0
                };
                out.push(a + (b - a) * t);
                next += step;
            }
            along += length;
        }
        out
    }
}

fn vertex_mean(points: &[Point2<f64>]) -> Point2<f64> {
    if points.is_empty() {
        return Point2::origin();
    }
    let sum = points.iter().fold(Vector2::zeros(), |s, p| s + p.coords);
    Point2::from(sum / points.len() as f64)
}

/// Area, centroid and second moments of a polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    /// Absolute area.
    pub area: f64,
    /// Area centroid.
    pub centroid: Point2<f64>,
    /// Second moments about the centroid, per unit area (the covariance of the filled shape).
    pub covariance: Matrix2<f64>,
}

/// The polygon's area moments (Green's theorem), `None` when its area is about zero.
pub fn moments(polygon: &[Point2<f64>]) -> Option<Moments> {
    let n = polygon.len();
    if n < 3 {
        return None;
    }
    // Shift to the first vertex for precision.
    let o = polygon[0].coords;
    let (mut a, mut cx, mut cy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        let p = polygon[i].coords - o;
        let q = polygon[(i + 1) % n].coords - o;
        let cross = p.x * q.y - q.x * p.y;
        a += cross;
        cx += (p.x + q.x) * cross;
        cy += (p.y + q.y) * cross;
        sxx += (p.x * p.x + p.x * q.x + q.x * q.x) * cross;
        syy += (p.y * p.y + p.y * q.y + q.y * q.y) * cross;
        sxy += (p.x * q.y + 2.0 * p.x * p.y + 2.0 * q.x * q.y + q.x * p.y) * cross;
    }
    a /= 2.0;
    if a.abs() < 1e-12 {
        return None;
    }
    let (mx, my) = (cx / (6.0 * a), cy / (6.0 * a));
    let (ixx, iyy, ixy) = (sxx / (12.0 * a), syy / (12.0 * a), sxy / (24.0 * a));
    let covariance = Matrix2::new(ixx - mx * mx, ixy - mx * my, ixy - mx * my, iyy - my * my);
    Some(Moments {
        area: a.abs(),
        centroid: Point2::new(mx + o.x, my + o.y),
        covariance,
    })
}

/// Distance along the ray `origin + t * direction` (unit `direction`, `t >= 0`) to segment
/// `a`-`b`, if it hits.
pub fn ray_segment(
    origin: Point2<f64>,
    direction: Vector2<f64>,
    a: Point2<f64>,
    b: Point2<f64>,
) -> Option<f64> {
    let edge = b - a;
    let denom = direction.x * edge.y - direction.y * edge.x;
    if denom.abs() < 1e-12 {
        return None;
    }
    let w = a - origin;
    let t = (w.x * edge.y - w.y * edge.x) / denom;
    let s = (w.x * direction.y - w.y * direction.x) / denom;
    // Starting on the segment counts as a hit at distance 0.
    (t >= -1e-9 && (-1e-9..=1.0 + 1e-9).contains(&s)).then_some(t.max(0.0))
}

/// Distance from `origin` along `direction` to the first edge of `polygon`, if any.
pub fn ray_polygon(
    origin: Point2<f64>,
    direction: Vector2<f64>,
    polygon: &Footprint,
) -> Option<f64> {
    polygon
        .edges()
        .filter_map(|(a, b)| ray_segment(origin, direction, a, b))
        .min_by(f64::total_cmp)
}

/// An axis-aligned rectangle on the table (the workspace's footprint).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest corner.
    pub min: Point2<f64>,
    /// Largest corner.
    pub max: Point2<f64>,
}

impl Bounds {
    /// Whether `p` lies inside, at least `margin` from every edge.
    pub fn contains(&self, p: Point2<f64>, margin: f64) -> bool {
        p.x >= self.min.x + margin
            && p.x <= self.max.x - margin
            && p.y >= self.min.y + margin
            && p.y <= self.max.y - margin
    }

    /// Distance from an inside point along a unit `direction` to the boundary.
    pub fn exit_distance(&self, p: Point2<f64>, direction: Vector2<f64>) -> f64 {
        let along = |pos: f64, d: f64, lo: f64, hi: f64| {
            if d > 1e-12 {
                (hi - pos) / d
            } else if d < -1e-12 {
                (lo - pos) / d
            } else {
                f64::INFINITY
            }
        };
        along(p.x, direction.x, self.min.x, self.max.x)
            .min(along(p.y, direction.y, self.min.y, self.max.y))
            .max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_moments() {
        let r = Footprint::rectangle(Point2::new(0.1, -0.2), 0.06, 0.02);
        let m = moments(&r.polygon).unwrap();
        assert!((m.area - 0.0012).abs() < 1e-12);
        assert!((m.centroid - Point2::new(0.1, -0.2)).norm() < 1e-12);
        // Var of a uniform segment of length L is L^2 / 12.
        assert!((m.covariance[(0, 0)] - 0.06f64.powi(2) / 12.0).abs() < 1e-12);
        assert!((m.covariance[(1, 1)] - 0.02f64.powi(2) / 12.0).abs() < 1e-12);
        assert!(m.covariance[(0, 1)].abs() < 1e-12);
    }

    #[test]
    fn rays_hit_the_nearest_edge() {
        let r = Footprint::rectangle(Point2::new(1.0, 0.0), 0.2, 0.2);
        let d = ray_polygon(Point2::origin(), Vector2::x(), &r).unwrap();
        assert!((d - 0.9).abs() < 1e-12);
        assert!(ray_polygon(Point2::origin(), -Vector2::x(), &r).is_none());
    }

    #[test]
    fn containment_includes_the_boundary() {
        let r = Footprint::rectangle(Point2::origin(), 0.04, 0.02);
        assert!(r.contains(Point2::new(0.0, 0.0)));
        assert!(r.contains(Point2::new(0.02, 0.005)), "on an edge");
        assert!(!r.contains(Point2::new(0.021, 0.0)));
        assert!(!r.contains(Point2::new(0.0, -0.011)));
    }

    #[test]
    fn boundary_samples_are_on_the_boundary_and_evenly_spread() {
        let r = Footprint::rectangle(Point2::origin(), 0.04, 0.04);
        let s = r.boundary_samples(8);
        assert_eq!(s.len(), 8);
        for p in &s {
            assert!(
                (p.x.abs() - 0.02).abs() < 1e-12 || (p.y.abs() - 0.02).abs() < 1e-12,
                "{p}"
            );
        }
    }
}
