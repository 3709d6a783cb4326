//! The grasp planner shared by every strategy (Sec. IV): a top-down parallel-jaw grasp at the
//! unit's centroid, the fingers closing across its narrow axis.

use nalgebra::{Point2, SymmetricEigen, Vector2};

use super::geometry::{Footprint, moments};
use crate::eval::GraspAction;

/// Settings of the grasp planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspPlanner {
    /// Widest the gripper opens, metres (PR2: about 9 cm).
    pub max_opening: f64,
    /// Lowest fingertip height at the bottom of the descent, metres: low enough that the
    /// pads squeeze a 1.2 cm flat or round item (a puck, a crayon, a domino) well below its
    /// middle. At 5 mm, such items tilted out under a fingertip (issue 12, item 5).
    pub min_height: f64,
    /// Length of the finger pads above the fingertips, metres (the simulated PR2-like pads
    /// are 5 cm): the grasp centres them on the middle of the item's height.
    pub pad_length: f64,
    /// How much wider than the gripper opens a unit may be seen and still be grasped,
    /// metres. Segmentation overstates a box's width by up to about 5 mm (the 5 cm crayon
    /// box of `scenes/train_single_2` is seen 5.3-5.5 cm wide at 640 x 480), and the
    /// fingers need about as much room beside the item for a grasp centred on the unit's
    /// centroid: a unit seen wider than the opening leaves none, and the fingers land on it
    /// (issue 12; no design-heap grasp of a unit seen wider than 8 cm held one item).
    pub width_margin: f64,
}

impl Default for GraspPlanner {
    fn default() -> GraspPlanner {
        GraspPlanner {
            max_opening: 0.09,
            min_height: 0.0015,
            pad_length: 0.05,
            width_margin: 0.0,
        }
    }
}

/// A planned grasp, ready to become a robot command.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GraspPlan {
    /// Grasp centre on the table plane.
    pub center: Point2<f64>,
    /// Fingertip height at the bottom of the descent, metres.
    pub height: f64,
    /// Angle of the closing direction about the table's z axis, radians (0 = along x).
    pub yaw: f64,
    /// Opening before the descent, metres.
    pub opening: f64,
    /// Footprint extent along the closing direction, metres.
    pub width: f64,
}

impl From<GraspPlan> for crate::robot::GraspCommand {
    fn from(plan: GraspPlan) -> Self {
        crate::robot::GraspCommand {
            center: nalgebra::Point3::new(plan.center.x, plan.center.y, plan.height),
            yaw: plan.yaw,
            opening: plan.opening,
        }
    }
}

impl GraspPlanner {
    /// Whether the fingers, opened to `max_opening` (the robot's), can close around a unit
    /// this plan sees `width` wide.
    pub fn fits(&self, plan: &GraspPlan, max_opening: f64) -> bool {
        plan.width <= max_opening + self.width_margin
    }

    /// Plans `action` on a unit with this footprint; `unit_height` is the height of the unit
    /// where the fingers go down (the loop passes its highest point near the grasp centre,
    /// 0 over a gap, so that the fingers reach the items there). The fingertips go down so
    /// far that the pads' middle is at half that height (a squeeze above the centre of mass
    /// tips a tall item over), never below `min_height`.
    pub fn plan(&self, target: &Footprint, unit_height: f64, action: &GraspAction) -> GraspPlan {
        let closing = match moments(&target.polygon) {
            Some(m) => {
                let eigen = SymmetricEigen::new(m.covariance);
                // The narrow axis: the eigenvector of the smaller eigenvalue.
                let i = if eigen.eigenvalues[0] <= eigen.eigenvalues[1] {
                    0
                } else {
                    1
                };
                let v = eigen.eigenvectors.column(i);
                Vector2::new(v[0], v[1])
            }
            None => Vector2::x(),
        };
        // A canonical sign, so that equal footprints give equal yaws.
        let closing = if closing.x < 0.0 || (closing.x == 0.0 && closing.y < 0.0) {
            -closing
        } else {
            closing
        };
        let projections = target
            .polygon
            .iter()
            .map(|p| (p - target.centroid).dot(&closing));
        let (lo, hi) = projections.fold((0.0f64, 0.0f64), |(lo, hi), d| (lo.min(d), hi.max(d)));
        GraspPlan {
            center: Point2::from(target.centroid.coords),
            height: (0.5 * (unit_height - self.pad_length)).max(self.min_height),
            yaw: closing.y.atan2(closing.x),
            opening: action.opening.min(self.max_opening),
            width: hi - lo,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::UnitId;

    #[test]
    fn fingers_close_across_the_narrow_axis() {
        let long_in_x = Footprint::rectangle(Point2::new(0.1, 0.05), 0.12, 0.04);
        let a = GraspAction {
            unit: UnitId(1),
            opening: 0.12,
        };
        let plan = GraspPlanner::default().plan(&long_in_x, 0.05, &a);
        assert!(
            (plan.yaw.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-6,
            "{plan:?}"
        );
        assert!((plan.width - 0.04).abs() < 1e-9);
        assert!((plan.center - Point2::new(0.1, 0.05)).norm() < 1e-12);
        assert_eq!(plan.opening, 0.09, "capped at the gripper's opening");
        // A 5 cm item: the pads (5 cm) reach down to the minimum height.
        assert_eq!(plan.height, 0.0015);
        // A 13 cm carton: the pads' middle at 6.5 cm, the fingertips at 4 cm.
        let tall = GraspPlanner::default().plan(&long_in_x, 0.13, &a);
        assert!((tall.height - 0.04).abs() < 1e-12, "{tall:?}");
    }

    #[test]
    fn a_rotated_box_is_grasped_across() {
        let angle: f64 = 0.5;
        let (c, s) = (angle.cos(), angle.sin());
        let corners = [
            (-0.05, -0.015),
            (0.05, -0.015),
            (0.05, 0.015),
            (-0.05, 0.015),
        ];
        let polygon = corners
            .iter()
            .map(|&(x, y)| Point2::new(c * x - s * y, s * x + c * y))
            .collect();
        let plan = GraspPlanner::default().plan(
            &Footprint::new(polygon),
            0.002,
            &GraspAction {
                unit: UnitId(1),
                opening: 0.09,
            },
        );
        let across = angle + std::f64::consts::FRAC_PI_2;
        let diff = (plan.yaw - across).rem_euclid(std::f64::consts::PI);
        assert!(
            diff < 1e-6 || (std::f64::consts::PI - diff) < 1e-6,
            "{plan:?}"
        );
        assert!((plan.width - 0.03).abs() < 1e-9);
        assert_eq!(plan.height, 0.0015, "never below the minimum height");
    }
}
