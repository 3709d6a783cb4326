//! Rigid transforms from 3-D correspondences: Kabsch (SVD) and cascaded RANSAC (paper
//! Sec. V-C: several candidate motions from the sparse features only).

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A 3-D point seen before the action and where it was found after.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correspondence {
    /// Position before, evaluation frame.
    pub before: Point3<f64>,
    /// Position after, evaluation frame.
    pub after: Point3<f64>,
}

/// A candidate rigid motion and the correspondences that support it.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidCandidate {
    /// Maps before-points to after-points.
    pub transform: Isometry3<f64>,
    /// Number of supporting correspondences.
    pub inliers: usize,
}

/// Parameters of [`cascaded_ransac`].
#[derive(Debug, Clone, PartialEq)]
pub struct RigidParams {
    /// At most this many candidates (the paper uses 5).
    pub max_transforms: usize,
    /// RANSAC hypotheses per stage.
    pub iterations: usize,
    /// A correspondence supports a transform when it maps within this distance (metres).
    pub inlier_distance: f64,
    /// A stage stops the cascade when its best transform has fewer inliers.
    pub min_inliers: usize,
    /// Seed of every random choice.
    pub seed: u64,
}

impl Default for RigidParams {
    fn default() -> Self {
        RigidParams {
            max_transforms: 5,
            iterations: 200,
            inlier_distance: 0.01,
            min_inliers: 5,
            seed: 0,
        }
    }
}

/// Least-squares rigid transform mapping `before` onto `after` (Kabsch). `None` for fewer
/// than three pairs or a degenerate (collinear) set.
pub fn kabsch(pairs: &[Correspondence]) -> Option<Isometry3<f64>> {
    if pairs.len() < 3 {
        return None;
    }
    let n = pairs.len() as f64;
    let cb = pairs.iter().map(|c| c.before.coords).sum::<Vector3<f64>>() / n;
    let ca = pairs.iter().map(|c| c.after.coords).sum::<Vector3<f64>>() / n;
    let mut h = Matrix3::zeros();
    for c in pairs {
        h += (c.before.coords - cb) * (c.after.coords - ca).transpose();
    }
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    // Rank below 2 means collinear points: the rotation about that line is undetermined.
    let mut s = svd.singular_values;
    s.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
    if s[1] <= 1e-9 * s[0].max(1e-12) {
        return None;
    }
    let d = (v_t.transpose() * u.transpose()).determinant().signum();
    let r = v_t.transpose() * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let t = ca - rot * cb;
    Some(Isometry3::from_parts(Translation3::from(t), rot))
}

/// Up to `max_transforms` rigid motions: each stage runs RANSAC on the correspondences left
/// by the previous stages, refines its best hypothesis on its inliers and removes them.
pub fn cascaded_ransac(corr: &[Correspondence], params: &RigidParams) -> Vec<RigidCandidate> {
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let mut left: Vec<Correspondence> = corr.to_vec();
    let mut out = Vec::new();
    let min = params.min_inliers.max(3);
    let d2 = params.inlier_distance * params.inlier_distance;
    let supports =
        |t: &Isometry3<f64>, c: &Correspondence| (t * c.before - c.after).norm_squared() <= d2;
    while out.len() < params.max_transforms && left.len() >= min {
        let mut best: Option<(Isometry3<f64>, usize)> = None;
        for _ in 0..params.iterations {
            let idx = [0; 3].map(|_| rng.random_range(0..left.len()));
            if idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2] {
                continue;
            }
            let sample = idx.map(|i| left[i]);
            let Some(t) = kabsch(&sample) else { continue };
            let score = left.iter().filter(|c| supports(&t, c)).count();
            if best.is_none_or(|(_, s)| score > s) {
                best = Some((t, score));
            }
        }
        let Some((mut t, _)) = best else { break };
        for _ in 0..2 {
            let inl: Vec<Correspondence> =
                left.iter().copied().filter(|c| supports(&t, c)).collect();
            match kabsch(&inl) {
                Some(refined) => t = refined,
                None => break,
            }
        }
        let (inl, rest): (Vec<Correspondence>, Vec<Correspondence>) =
            left.iter().partition(|c| supports(&t, c));
        if inl.len() < min {
            break;
        }
        out.push(RigidCandidate {
            transform: t,
            inliers: inl.len(),
        });
        left = rest;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn moved(t: &Isometry3<f64>, pts: &[Point3<f64>]) -> Vec<Correspondence> {
        pts.iter()
            .map(|&p| Correspondence {
                before: p,
                after: t * p,
            })
            .collect()
    }

    fn grid(n: usize, x0: f64) -> Vec<Point3<f64>> {
        (0..n)
            .map(|k| {
                Point3::new(
                    x0 + (k % 7) as f64 * 0.01,
                    (k / 7) as f64 * 0.013,
                    0.02 * (k % 3) as f64,
                )
            })
            .collect()
    }

    #[test]
    fn kabsch_recovers_a_motion_exactly() {
        let t = Isometry3::new(Vector3::new(0.03, -0.01, 0.0), Vector3::new(0.0, 0.0, 0.3));
        let est = kabsch(&moved(&t, &grid(20, 0.0))).unwrap();
        assert!((est.translation.vector - t.translation.vector).norm() < 1e-9);
        assert!(est.rotation.angle_to(&t.rotation) < 1e-9);
    }

    #[test]
    fn kabsch_rejects_collinear_points() {
        let pts: Vec<Point3<f64>> = (0..5).map(|k| Point3::new(k as f64, 0.0, 0.0)).collect();
        assert!(kabsch(&moved(&Isometry3::identity(), &pts)).is_none());
    }

    #[test]
    fn cascade_separates_two_motions_and_is_seeded() {
        let a = Isometry3::new(Vector3::new(0.03, 0.0, 0.0), Vector3::zeros());
        let b = Isometry3::new(Vector3::new(0.0, 0.04, 0.0), Vector3::new(0.0, 0.0, 0.2));
        let mut corr = moved(&a, &grid(30, 0.0));
        corr.extend(moved(&b, &grid(20, 0.2)));
        let p = RigidParams::default();
        let c = cascaded_ransac(&corr, &p);
        assert_eq!(c.len(), 2);
        assert_eq!((c[0].inliers, c[1].inliers), (30, 20));
        assert!((c[1].transform.translation.vector - b.translation.vector).norm() < 1e-6);
        assert_eq!(c, cascaded_ransac(&corr, &p));
    }
}
