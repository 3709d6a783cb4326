//! The workspace guard: the box in the table frame that every motion must stay inside.

use std::fmt;

use nalgebra::{Point2, Point3};

use super::RobotError;

/// An axis-aligned box above the table, in the table frame (metres, z up from the table top).
///
/// Every backend checks each commanded motion against it before moving, so that a strategy bug
/// cannot drive the arm into the rest of the world.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Workspace {
    /// Lower x bound.
    pub x_min: f64,
    /// Upper x bound.
    pub x_max: f64,
    /// Lower y bound.
    pub y_min: f64,
    /// Upper y bound.
    pub y_max: f64,
    /// Highest allowed gripper height above the table for commanded motions.
    pub z_max: f64,
}

impl Workspace {
    /// The default tabletop workspace: 60 x 50 cm centred on the table-frame origin, 30 cm high.
    pub const DEFAULT: Workspace = Workspace {
        x_min: -0.30,
        x_max: 0.30,
        y_min: -0.25,
        y_max: 0.25,
        z_max: 0.30,
    };

    /// True if the table-plane point lies inside the workspace footprint.
    pub fn contains_xy(&self, p: &Point2<f64>) -> bool {
        p.x >= self.x_min && p.x <= self.x_max && p.y >= self.y_min && p.y <= self.y_max
    }

    /// True if the point lies inside the workspace box (z between the table and `z_max`).
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        self.contains_xy(&p.xy()) && p.z >= 0.0 && p.z <= self.z_max
    }

    /// Centre of the footprint.
    pub fn center(&self) -> Point2<f64> {
        Point2::new(
            0.5 * (self.x_min + self.x_max),
            0.5 * (self.y_min + self.y_max),
        )
    }

    /// Refuses a point outside the box with [`RobotError::OutsideWorkspace`].
    pub fn guard(&self, what: &'static str, p: &Point3<f64>) -> Result<(), RobotError> {
        if p.iter().all(|c| c.is_finite()) && self.contains(p) {
            Ok(())
        } else {
            Err(RobotError::OutsideWorkspace {
                what,
                x: p.x,
                y: p.y,
                z: p.z,
                workspace: self.to_string(),
            })
        }
    }
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace::DEFAULT
    }
}

impl fmt::Display for Workspace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "x [{:.3}, {:.3}] y [{:.3}, {:.3}] z [0, {:.3}] m",
            self.x_min, self.x_max, self.y_min, self.y_max, self.z_max
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guard_accepts_inside_and_refuses_outside() {
        let w = Workspace::DEFAULT;
        assert!(w.guard("p", &Point3::new(0.1, -0.2, 0.02)).is_ok());
        let err = w
            .guard("push end", &Point3::new(0.31, 0.0, 0.02))
            .unwrap_err();
        assert!(err.to_string().contains("push end"), "{err}");
        assert!(w.guard("p", &Point3::new(0.0, 0.0, -0.01)).is_err());
        assert!(w.guard("p", &Point3::new(f64::NAN, 0.0, 0.01)).is_err());
    }
}
