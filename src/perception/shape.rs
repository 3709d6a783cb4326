//! Shape-based candidate motions for textureless items (paper Sec. VI-D): align the
//! centroids and principal axes of the before and after clouds, then perturb that
//! alignment with small seeded random rotations; the dense match picks among them.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::cloud::Cloud;
use super::units::principal_axes;

/// Parameters of [`shape_candidates`].
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeParams {
    /// Random perturbations of each reference alignment.
    pub perturbations: usize,
    /// Largest perturbation angle in degrees.
    pub max_angle_deg: f64,
    /// Seed of every random choice.
    pub seed: u64,
}

impl Default for ShapeParams {
    fn default() -> Self {
        ShapeParams {
            // The `perception shape` options' defaults (builtins), which a test keeps equal.
            perturbations: 20,
            max_angle_deg: 10.0,
            seed: 0,
        }
    }
}

/// Candidate transforms mapping `before` onto `after` (same frame). Reference alignments:
/// the pure centroid translation (pushes rarely turn an item much), then the principal-axes
/// alignments with each of the four proper sign choices of the axes; each followed by its
/// perturbations. Empty when either cloud has fewer than three points.
pub fn shape_candidates(
    before: &Cloud,
    after: &Cloud,
    params: &ShapeParams,
) -> Vec<Isometry3<f64>> {
    if before.len() < 3 || after.len() < 3 {
        return Vec::new();
    }
    let (Some(cb), Some(ca)) = (before.centroid(), after.centroid()) else {
        return Vec::new();
    };
    let (ab, _) = principal_axes(&before.points, &cb);
    let (aa, _) = principal_axes(&after.points, &ca);
    let mut bases = vec![Matrix3::identity()];
    for s in [
        [1.0, 1.0, 1.0],
        [-1.0, -1.0, 1.0],
        [-1.0, 1.0, -1.0],
        [1.0, -1.0, -1.0],
    ] {
        bases.push(aa * Matrix3::from_diagonal(&Vector3::from(s)) * ab.transpose());
    }
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let max = params.max_angle_deg.to_radians();
    let mut out = Vec::new();
    for r in bases {
        let base = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        let with = |q: UnitQuaternion<f64>| {
            let rot = q * base;
            Isometry3::from_parts(Translation3::from(ca.coords - rot * cb.coords), rot)
        };
        out.push(with(UnitQuaternion::identity()));
        for _ in 0..params.perturbations {
            let axis = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let Some(axis) = nalgebra::Unit::try_new(axis, 1e-6) else {
                continue;
            };
            // The checker keeps `max_rotation` positive; a library caller may not.
            let angle = if max > 0.0 && max.is_finite() {
                rng.random_range(-max..max)
            } else {
                0.0
            };
            out.push(with(UnitQuaternion::from_axis_angle(&axis, angle)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn recovers_a_translation_and_a_turn_of_a_box() {
        let mut before = Cloud::default();
        for i in 0..30 {
            for j in 0..12 {
                before.push(
                    Point3::new(i as f32 * 0.005, j as f32 * 0.005, 0.04),
                    [9, 200, 9],
                    0,
                );
            }
        }
        let turn = Isometry3::new(Vector3::new(0.03, 0.01, 0.0), Vector3::new(0.0, 0.0, 0.25));
        let after = before.transformed(&turn);
        let c = shape_candidates(&before, &after, &ShapeParams::default());
        // Five reference alignments, each with its perturbations.
        assert_eq!(c.len(), 5 * (1 + ShapeParams::default().perturbations));
        let p = Point3::new(0.1, 0.05, 0.04);
        let best = c
            .iter()
            .map(|t| (t * p - turn * p).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-3, "{best}");
        assert_eq!(
            c,
            shape_candidates(&before, &after, &ShapeParams::default())
        );
    }
}
