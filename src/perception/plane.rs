//! Seeded RANSAC fit of the supporting plane, with a least-squares refinement.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A plane `normal . p + d = 0` with a unit normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal.
    pub normal: Vector3<f32>,
    /// Offset: the signed distance of the origin is `d`.
    pub d: f32,
}

impl Plane {
    /// Signed distance of `p` (positive on the side the normal points to).
    pub fn distance(&self, p: &Point3<f32>) -> f32 {
        self.normal.dot(&p.coords) + self.d
    }

    /// The plane through three points; `None` when they are (nearly) collinear.
    pub fn through(a: &Point3<f32>, b: &Point3<f32>, c: &Point3<f32>) -> Option<Plane> {
        let n = (b - a).cross(&(c - a));
        let len = n.norm();
        (len > 1e-9).then(|| {
            let normal = n / len;
            Plane {
                normal,
                d: -normal.dot(&a.coords),
            }
        })
    }

    /// The same plane with its normal pointing towards `p`.
    pub fn facing(self, p: &Point3<f32>) -> Plane {
        if self.distance(p) < 0.0 {
            Plane {
                normal: -self.normal,
                d: -self.d,
            }
        } else {
            self
        }
    }
}

/// Parameters of [`fit_plane`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneParams {
    /// Inlier distance in metres (PCL's distance threshold).
    pub threshold: f32,
    /// RANSAC hypotheses.
    pub iterations: usize,
    /// Hypotheses are scored on at most this many points drawn once; the winner is then
    /// classified and refined on the whole cloud.
    pub score_sample: usize,
    /// Only planes whose normal is within `max_tilt_deg` of this axis are accepted
    /// (a table seen by a head camera, not the wall behind it). `None`: any plane.
    pub axis: Option<Vector3<f32>>,
    /// See `axis`.
    pub max_tilt_deg: f32,
    /// Seed of every random choice.
    pub seed: u64,
}

impl Default for PlaneParams {
    fn default() -> Self {
        PlaneParams {
            threshold: 0.01,
            iterations: 300,
            score_sample: 4000,
            axis: None,
            max_tilt_deg: 45.0,
            seed: 0,
        }
    }
}

/// The plane with the most inliers and the indices of its inliers, or `None` when no
/// acceptable plane has at least three inliers.
pub fn fit_plane(points: &[Point3<f32>], params: &PlaneParams) -> Option<(Plane, Vec<u32>)> {
    if points.len() < 3 {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let sample: Vec<Point3<f32>> = if points.len() <= params.score_sample {
        points.to_vec()
    } else {
        (0..params.score_sample)
            .map(|_| points[rng.random_range(0..points.len())])
            .collect()
    };
    let soa = Columns::of(&sample);
    let min_cos = params.max_tilt_deg.to_radians().cos();
    let mut best: Option<(Plane, usize)> = None;
    for _ in 0..params.iterations {
        let pick = |rng: &mut ChaCha8Rng| sample[rng.random_range(0..sample.len())];
        let (a, b, c) = (pick(&mut rng), pick(&mut rng), pick(&mut rng));
        let Some(plane) = Plane::through(&a, &b, &c) else {
            continue;
        };
        if let Some(axis) = params.axis
            && plane.normal.dot(&axis).abs() < min_cos
        {
            continue;
        }
        let score = soa.within(&plane, params.threshold);
        if best.is_none_or(|(_, s)| score > s) {
            best = Some((plane, score));
        }
    }
    let (mut plane, _) = best?;
    // Two refinement rounds: least squares on the inliers, then re-classify.
    let mut inliers = inliers_of(points, &plane, params.threshold);
    for _ in 0..2 {
        match least_squares(points, &inliers) {
            Some(p) => plane = p,
            None => break,
        }
        inliers = inliers_of(points, &plane, params.threshold);
    }
    (inliers.len() >= 3).then_some((plane, inliers))
}

/// The sample as three coordinate arrays, so that scoring a hypothesis is a loop the
/// compiler vectorises.
struct Columns {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
}

impl Columns {
    fn of(points: &[Point3<f32>]) -> Columns {
        Columns {
            x: points.iter().map(|p| p.x).collect(),
            y: points.iter().map(|p| p.y).collect(),
            z: points.iter().map(|p| p.z).collect(),
        }
    }

    /// How many points are within `threshold` of `plane`: the same count as
    /// `plane.distance(p).abs() <= threshold` (the same operations in the same order).
    fn within(&self, plane: &Plane, threshold: f32) -> usize {
        let n = plane.normal;
        let (x, y, z) = (
            &self.x[..],
            &self.y[..self.x.len()],
            &self.z[..self.x.len()],
        );
        let mut count = 0u32;
        for i in 0..x.len() {
            let d = n.x * x[i] + n.y * y[i] + n.z * z[i] + plane.d;
            count += u32::from(d.abs() <= threshold);
        }
        count as usize
    }
}

/// Indices of the points within `threshold` of `plane`.
pub fn inliers_of(points: &[Point3<f32>], plane: &Plane, threshold: f32) -> Vec<u32> {
    (0..points.len() as u32)
        .filter(|&i| plane.distance(&points[i as usize]).abs() <= threshold)
        .collect()
}

/// Total least-squares plane through the chosen points (smallest principal axis).
pub fn least_squares(points: &[Point3<f32>], indices: &[u32]) -> Option<Plane> {
    if indices.len() < 3 {
        return None;
    }
    let mut mean = Vector3::<f64>::zeros();
    for &i in indices {
        mean += points[i as usize].coords.cast::<f64>();
    }
    mean /= indices.len() as f64;
    let mut cov = Matrix3::<f64>::zeros();
    for &i in indices {
        let d = points[i as usize].coords.cast::<f64>() - mean;
        cov += d * d.transpose();
    }
    let eig = SymmetricEigen::new(cov);
    let k = eig.eigenvalues.imin();
    let n = eig.eigenvectors.column(k).into_owned();
    if !n.iter().all(|x| x.is_finite()) || n.norm() < 0.5 {
        return None;
    }
    let normal = n.normalize().cast::<f32>();
    Some(Plane {
        normal,
        d: -normal.dot(&mean.cast::<f32>()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_tilted_plane_among_outliers() {
        let mut pts = Vec::new();
        for i in 0..40 {
            for j in 0..40 {
                let (x, y) = (i as f32 * 0.01, j as f32 * 0.01);
                pts.push(Point3::new(x, y, 0.5 + 0.2 * x));
            }
        }
        for k in 0..300 {
            pts.push(Point3::new(k as f32 * 0.001, 0.2, 1.0 + k as f32 * 0.002));
        }
        let (plane, inl) = fit_plane(&pts, &PlaneParams::default()).unwrap();
        assert!(inl.len() >= 1600 && inl.len() < 1700, "{}", inl.len());
        let expect = Vector3::new(-0.2, 0.0, 1.0).normalize();
        assert!(plane.normal.dot(&expect).abs() > 0.999);
    }

    #[test]
    fn column_scoring_counts_as_the_point_distance_does() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let pts: Vec<Point3<f32>> = (0..5000)
            .map(|_| Point3::new(rng.random(), rng.random(), rng.random::<f32>() * 0.05))
            .collect();
        let cols = Columns::of(&pts);
        for k in 0..50 {
            let plane = Plane::through(&pts[k], &pts[k + 50], &pts[k + 100]).unwrap();
            for threshold in [0.001, 0.01, 0.03] {
                let expect = pts
                    .iter()
                    .filter(|p| plane.distance(p).abs() <= threshold)
                    .count();
                assert_eq!(cols.within(&plane, threshold), expect);
            }
        }
    }

    #[test]
    fn axis_constraint_rejects_the_larger_wall() {
        let mut pts = Vec::new();
        for i in 0..60 {
            for j in 0..60 {
                pts.push(Point3::new(i as f32 * 0.01, j as f32 * 0.01, 1.0)); // wall, z = 1
            }
        }
        for i in 0..30 {
            for j in 0..30 {
                pts.push(Point3::new(i as f32 * 0.01, 0.7, 0.5 + j as f32 * 0.01)); // floor
            }
        }
        let params = PlaneParams {
            axis: Some(Vector3::new(0.0, -1.0, 0.0)),
            ..PlaneParams::default()
        };
        let (plane, inl) = fit_plane(&pts, &params).unwrap();
        assert_eq!(inl.len(), 900);
        assert!(plane.normal.y.abs() > 0.999);
    }
}
