//! The motions a strategy can command, and what the robot reports back.

use nalgebra::{Point2, Point3, Vector2};

use super::{RobotError, Workspace};

/// A straight push in the table plane with the closed gripper.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PushCommand {
    /// Where the fingertips start, table frame (metres).
    pub start: Point2<f64>,
    /// Direction of motion in the table plane; normalised by the backend.
    pub direction: Vector2<f64>,
    /// Distance travelled by the fingertips, metres.
    pub length: f64,
    /// Height of the fingertips above the table during the push, metres.
    pub height: f64,
}

impl PushCommand {
    /// The fingertip end point of the push.
    pub fn end(&self) -> Point2<f64> {
        self.start + self.direction.normalize() * self.length
    }

    /// Checks the command is well formed and that start and end lie inside `workspace`.
    pub fn validate(&self, workspace: &Workspace) -> Result<(), RobotError> {
        let invalid = |problem: &str| RobotError::InvalidCommand {
            command: "push",
            problem: problem.to_string(),
        };
        let n = self.direction.norm();
        if !n.is_finite() || n < 1e-9 {
            return Err(invalid("direction must be a finite, non-zero vector"));
        }
        if !self.length.is_finite() || self.length <= 0.0 {
            return Err(invalid("length must be positive"));
        }
        let s = Point3::new(self.start.x, self.start.y, self.height);
        let e = self.end();
        workspace.guard("push start", &s)?;
        workspace.guard("push end", &Point3::new(e.x, e.y, self.height))
    }
}

/// What happened during a push.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PushReport {
    /// Whether the gripper touched anything on the way.
    pub contact: bool,
    /// Robot time the push took, seconds.
    pub duration: f64,
}

/// A top-down parallel-jaw grasp followed by placing the result in the arrangement area.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraspCommand {
    /// Grasp centre, table frame; `z` is the fingertip height at the bottom of the descent.
    pub center: Point3<f64>,
    /// Rotation about the table's z axis of the closing direction (0 = fingers close along x).
    pub yaw: f64,
    /// Opening before the descent, metres (inner finger distance).
    pub opening: f64,
}

impl GraspCommand {
    /// Checks the command is well formed, fits the gripper and lies inside `workspace`.
    pub fn validate(&self, workspace: &Workspace, max_opening: f64) -> Result<(), RobotError> {
        let invalid = |problem: String| RobotError::InvalidCommand {
            command: "grasp",
            problem,
        };
        if !self.yaw.is_finite() {
            return Err(invalid("yaw must be finite".into()));
        }
        if !self.opening.is_finite() || self.opening <= 0.0 || self.opening > max_opening + 1e-9 {
            return Err(invalid(format!(
                "opening {:.3} m must be in (0, {max_opening:.3}] m",
                self.opening
            )));
        }
        workspace.guard("grasp centre", &self.center)
    }
}

/// What the robot saw during a grasp-and-place.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraspReport {
    /// The finger position signal after closing: true means nothing was between the fingers
    /// (the paper's test: an item is "counted" when the fingers do *not* close fully).
    pub fingers_closed_fully: bool,
    /// Inner finger distance measured after closing and lifting, metres.
    pub final_opening: f64,
    /// Where the gripper released, table frame.
    pub placed_at: Point2<f64>,
    /// Robot time the grasp-and-place took, seconds.
    pub duration: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_validation_uses_the_end_point() {
        let w = Workspace::DEFAULT;
        let mut p = PushCommand {
            start: Point2::new(0.25, 0.0),
            direction: Vector2::new(2.0, 0.0),
            length: 0.03,
            height: 0.02,
        };
        assert!((p.end().x - 0.28).abs() < 1e-12);
        assert!(p.validate(&w).is_ok());
        p.length = 0.08;
        assert!(matches!(
            p.validate(&w),
            Err(RobotError::OutsideWorkspace {
                what: "push end",
                ..
            })
        ));
        p.direction = Vector2::zeros();
        assert!(matches!(
            p.validate(&w),
            Err(RobotError::InvalidCommand { .. })
        ));
    }

    #[test]
    fn grasp_validation_checks_the_opening() {
        let w = Workspace::DEFAULT;
        let g = GraspCommand {
            center: Point3::new(0.0, 0.0, 0.01),
            yaw: 0.3,
            opening: 0.12,
        };
        assert!(g.validate(&w, 0.09).is_err());
        assert!(
            GraspCommand { opening: 0.08, ..g }
                .validate(&w, 0.09)
                .is_ok()
        );
    }
}
