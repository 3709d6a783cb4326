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
        Direction::Along => both(c, principal_axes(target).0),
        Direction::Across => both(c, principal_axes(target).1),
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
            None => both(c, principal_axes(target).1),
        },
    }
}

/// The footprint's long and short axes (unit vectors; x and y for a round or degenerate
/// footprint).
pub fn principal_axes(target: &Footprint) -> (Vector2<f64>, Vector2<f64>) {
    let Some(m) = moments(&target.polygon) else {
        return (Vector2::x(), Vector2::y());
    };
    let (a, b, d) = (
        m.covariance[(0, 0)],
        m.covariance[(0, 1)],
        m.covariance[(1, 1)],
    );
    // The larger eigenvalue's eigenvector of [[a, b], [b, d]].
    let angle = 0.5 * (2.0 * b).atan2(a - d);
    let long = Vector2::new(angle.cos(), angle.sin());
    (long, Vector2::new(-long.y, long.x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::UnitId;

    fn push(direction: Direction) -> PushAction {
        PushAction {
            unit: UnitId(0),
            max_length: 0.04,
            direction,
            height: 0.02,
            min_length: 0.015,
            angle: std::f64::consts::FRAC_PI_2,
        }
    }

    #[test]
    fn along_and_across_follow_the_long_axis() {
        let bar = Footprint::rectangle(Point2::new(0.1, 0.0), 0.02, 0.10);
        let along = lines(&bar, &push(Direction::Along), Point2::origin());
        assert!(along[0].direction.y.abs() > 0.99, "{along:?}");
        let across = lines(&bar, &push(Direction::Across), Point2::origin());
        assert!(across[0].direction.x.abs() > 0.99, "{across:?}");
        assert_eq!(along.len(), 2);
    }

    #[test]
    fn outward_leaves_the_pile_centre_and_angle_is_the_table_frame() {
        let unit = Footprint::rectangle(Point2::new(0.1, 0.0), 0.03, 0.03);
        let out = lines(&unit, &push(Direction::Outward), Point2::origin());
        assert!((out[0].direction.x - 1.0).abs() < 1e-9);
        let at = lines(&unit, &push(Direction::Angle), Point2::origin());
        assert!((at[0].direction.y - 1.0).abs() < 1e-9);
        let centred = lines(&unit, &push(Direction::Outward), Point2::new(0.1, 0.0));
        assert!(centred.is_empty());
        assert!(lines(&unit, &push(Direction::Away), Point2::origin()).is_empty());
    }
}
