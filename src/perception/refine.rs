//! Local refinement of a candidate motion: a few point-to-point ICP steps on the after view.
//!
//! The sparse transform is fitted to a few dozen tracked corners. On an item that rolls or
//! tips (a ball, a lying can) the corners' 3-D positions are noisy and few, and the
//! transform lands a few millimetres off: the true motion of a single item then matches at
//! 0.90-0.95 and reads as evidence against it (`docs/evidence.md`). Each step pairs every
//! before-point, moved by the current transform, with the nearest after-point that would
//! match it (the dense match's radius and colour test), and fits the rigid motion of those
//! pairs (Kabsch). Only one rigid motion is fitted, so two items that moved differently
//! still cannot both match: refinement corrects an inaccurate transform, it does not make
//! one out of several. Two items that moved nearly as one do match better after it, and
//! a finely speckled ball is capped by its colour test, not by its transform (both measured
//! in `docs/evidence.md`).

use nalgebra::{Isometry3, Point3};

use super::cloud::Cloud;
use super::dense::{DenseParams, PreparedAfter, Window};
use super::rigid::{Correspondence, kabsch};

/// A step stops the refinement when fewer than this share of the points found a partner:
/// the transform is too far off for nearest points to say which way to go.
const MIN_PAIRED: f64 = 0.2;

/// `start` refined by up to `steps` ICP steps against `after`, or `None` when no step
/// could be taken. `before` is the evaluation-frame cloud the dense match scores.
pub fn refine(
    before: &Cloud,
    start: &Isometry3<f64>,
    after: &PreparedAfter<'_>,
    params: &DenseParams,
    steps: usize,
) -> Option<Isometry3<f64>> {
    let view = after.view();
    let k = view.observation.intrinsics;
    let camera_from_eval = view.eval_from_camera.inverse();
    let c2 = params.color_tolerance * params.color_tolerance;
    let min_pairs = ((MIN_PAIRED * before.len() as f64).ceil() as usize).max(3);
    let mut t = *start;
    let mut moved = false;
    for _ in 0..steps {
        let to_camera = (camera_from_eval * t).cast::<f32>();
        let pairs: Vec<Correspondence> = before
            .points
            .iter()
            .zip(&before.colors)
            .filter_map(|(p, color)| {
                let q: Point3<f32> = to_camera * p;
                if q.z <= 0.0 {
                    return None;
                }
                let win = Window::around(&q, &k, params);
                let a = after.nearest(&win, &q, color, c2, params.shading)?;
                Some(Correspondence {
                    before: p.cast(),
                    after: view.eval_from_camera * a.cast(),
                })
            })
            .collect();
        if pairs.len() < min_pairs {
            break;
        }
        let Some(next) = kabsch(&pairs) else { break };
        let step = t.inverse() * next;
        t = next;
        moved = true;
        // Under a tenth of a millimetre and a hundredth of a degree: converged.
        if step.translation.vector.norm() < 1e-4 && step.rotation.angle() < 2e-4 {
            break;
        }
    }
    moved.then_some(t)
}

#[cfg(test)]
mod tests {
    use nalgebra::{Isometry3, Point3, Vector3};

    use super::*;
    use crate::observation::{Intrinsics, Observation};
    use crate::perception::dense::{AfterView, dense_match};

    /// A bumpy surface of 1 cm squares of three colours seen by a camera 0.8 m away (1.6
    /// mm a pixel) where `covers(column, row)`: the after view.
    fn surface(covers: impl Fn(f32, f32) -> bool) -> Observation {
        let k = Intrinsics {
            width: 120,
            height: 90,
            fx: 500.0,
            fy: 500.0,
            cx: 59.5,
            cy: 44.5,
        };
        let mut obs = Observation::blank(k);
        for i in 0..obs.depth.len() {
            let (x, y) = ((i % 120) as f32, (i / 120) as f32);
            if !covers(x, y) {
                continue;
            }
            obs.depth[i] = 0.8 + 0.006 * (x * 0.4).sin() * (y * 0.3).cos();
            // Squares of three colours in no repeating pattern.
            let cell = (x as u32 / 6) * 7919 + (y as u32 / 6) * 104_729;
            obs.rgb[i] = [[210, 60, 50], [40, 60, 200], [230, 220, 40]]
                [(cell.wrapping_mul(2_654_435_761) >> 29) as usize % 3];
        }
        obs
    }

    /// The after view's points, moved back by `motion(point)`: the before cloud whose true
    /// motion is `motion`.
    fn before_of(obs: &Observation, motion: impl Fn(&Point3<f32>) -> Isometry3<f64>) -> Cloud {
        let k = obs.intrinsics;
        let mut cloud = Cloud::default();
        for (i, &z) in obs.depth.iter().enumerate().step_by(2) {
            if z.is_nan() {
                continue;
            }
            let (x, y) = ((i % 120) as f32, (i / 120) as f32);
            let a = Point3::new(
                (x - k.cx as f32) * z / k.fx as f32,
                (y - k.cy as f32) * z / k.fy as f32,
                z,
            );
            let b = motion(&a).inverse().cast::<f32>() * a;
            cloud.push(b, obs.rgb[i], i as u32);
        }
        cloud
    }

    /// One 13 x 10 cm item.
    fn one_item() -> Observation {
        surface(|x, y| (20.0..100.0).contains(&x) && (15.0..75.0).contains(&y))
    }

    /// Every pixel of `obs` with depth, in the camera frame.
    fn whole(obs: &Observation) -> PreparedAfter<'_> {
        PreparedAfter::new(AfterView {
            observation: obs,
            eval_from_camera: Isometry3::identity(),
            mask: None,
            occluders: None,
        })
    }

    /// The paper's fraction: the synthetic view has no table, so a point moved off the
    /// items would count as hidden in the visibility-aware one.
    fn fraction(before: &Cloud, t: &Isometry3<f64>, after: &PreparedAfter<'_>) -> f64 {
        dense_match(before, None, t, after, &DenseParams::default()).plain_fraction
    }

    #[test]
    fn refinement_recovers_the_motion_an_inaccurate_candidate_missed() {
        let obs = one_item();
        let truth = Isometry3::new(Vector3::new(0.02, -0.01, 0.0), Vector3::new(0.0, 0.0, 0.1));
        let before = before_of(&obs, |_| truth);
        let after = whole(&obs);
        // A candidate 5 mm and 9 degrees off, as the sparse transform of a rolling item.
        let off =
            Isometry3::new(Vector3::new(0.0, 0.005, 0.0), Vector3::new(0.0, 0.0, 0.16)) * truth;
        let start = fraction(&before, &off, &after);
        assert!(fraction(&before, &truth, &after) > 0.99);
        assert!(start < 0.97, "{start}");
        // The shipped three steps raise the match; more steps converge on the truth (on a
        // nearly flat surface a slide converges slowly: only colour edges resist it).
        let three = refine(&before, &off, &after, &DenseParams::default(), 3).unwrap();
        assert!(fraction(&before, &three, &after) > start + 0.005);
        let refined = refine(&before, &off, &after, &DenseParams::default(), 20).unwrap();
        let end = fraction(&before, &refined, &after);
        assert!(end > 0.99, "{start} -> {end}");
        let error = refined.inverse() * truth;
        assert!(error.translation.vector.norm() < 1e-3, "{error}");
    }

    #[test]
    fn refinement_cannot_make_one_motion_out_of_two() {
        // Two 3 x 3 cm items 5 cm apart: the left one moved 3 cm right, the right one 3 cm
        // up.
        let square =
            |x: f32, y: f32, x0: f32| (x0..x0 + 19.0).contains(&x) && (30.0..49.0).contains(&y);
        let obs = surface(|x, y| square(x, y, 20.0) || square(x, y, 70.0));
        let left = Isometry3::translation(0.03, 0.0, 0.0);
        let right = Isometry3::translation(0.0, -0.03, 0.0);
        let before = before_of(&obs, |a| if a.x < 0.0 { left } else { right });
        let after = whole(&obs);
        let start = Isometry3::translation(0.032, 0.002, 0.0);
        let refined = refine(&before, &start, &after, &DenseParams::default(), 3).unwrap();
        let end = fraction(&before, &refined, &after);
        // About the left half's share, and far below a single item's match.
        assert!(end > 0.4 && end < 0.7, "{end}");
    }

    #[test]
    fn no_step_is_taken_when_nothing_is_near() {
        let obs = one_item();
        let before = before_of(&obs, |_| Isometry3::identity());
        let after = whole(&obs);
        let far = Isometry3::translation(0.5, 0.0, 0.0);
        assert_eq!(
            refine(&before, &far, &after, &DenseParams::default(), 3),
            None
        );
        assert_eq!(
            refine(&before, &far, &after, &DenseParams::default(), 0),
            None
        );
    }
}
