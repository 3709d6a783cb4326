//! Where a push aims for the direction policies that name a line rather than rank the
//! paper's contacts: along or across the footprint's principal axis, at an angle, away
//! from the pile's centre, or along the unit's weakest joint.

use nalgebra::{Point2, Vector2};

use super::geometry::{Footprint, moments};
use super::joint::weakest_joint;
use crate::eval::{Direction, PushAction};

/// A line for the push: through `through` (what it aims at), moving along `direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// The point the push aims at.
    pub through: Point2<f64>,
    /// Unit direction of motion.
    pub direction: Vector2<f64>,
}

/// The lines `action`'s direction policy asks for, best first; empty for the policies that
/// rank the paper's contacts instead (`away`, `random`, `free`, `untried`) and when the
/// policy has no line for this unit (`outward` for the unit at the pile's centre).
pub fn lines(target: &Footprint, action: &PushAction, pile_centre: Point2<f64>) -> Vec<Line> {
    let c = target.centroid;
    // A degenerate footprint has no axes: x and y.
    let axes = || principal_axes(target).unwrap_or((Vector2::x(), Vector2::y()));
    let both = |through: Point2<f64>, d: Vector2<f64>| {
        vec![
            Line {
                through,
                direction: d,
            },
            Line {
                through,
                direction: -d,
            },
        ]
    };
    match action.direction {
        Direction::Away | Direction::Random | Direction::Free | Direction::Untried => vec![],
        Direction::Along => both(c, axes().0),
        Direction::Across => both(c, axes().1),
        Direction::Angle => vec![Line {
            through: c,
            direction: Vector2::new(action.angle.cos(), action.angle.sin()),
        }],
        Direction::Outward => {
            let away = c - pile_centre;
            // At the pile's centre there is no outward: the paper's contacts decide.
            if away.norm() < 1e-3 {
                vec![]
            } else {
                vec![Line {
                    through: c,
                    direction: away.normalize(),
                }]
            }
        }
        Direction::Joint => match weakest_joint(&target.points) {
            Some(joint) => both(joint.smaller, joint.along),
            None => both(c, axes().1),
        },
    }
}

/// The footprint's long and short axes (unit vectors: the eigenvectors of its area
/// covariance, the larger eigenvalue's first), `None` for a degenerate footprint.
pub fn principal_axes(target: &Footprint) -> Option<(Vector2<f64>, Vector2<f64>)> {
    let m = moments(&target.polygon)?;
    let eigen = nalgebra::SymmetricEigen::new(m.covariance);
    let major = usize::from(eigen.eigenvalues[0] < eigen.eigenvalues[1]);
    Some((
        eigen.eigenvectors.column(major).into_owned(),
        eigen.eigenvectors.column(1 - major).into_owned(),
    ))
}
