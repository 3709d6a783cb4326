//! Perception's spatial units as the planners see them: footprints with a sample of their
//! points, heights, and the robot's workspace as bounds and as segmentation's crop.

use nalgebra::Point2;

use crate::perception::{SceneState, SpatialUnit};
use crate::planning::{Bounds, Footprint, Heights};
use crate::robot::Workspace;
use crate::vocab::UnitId;

/// A unit's footprint for planning, with a sample of its points.
pub fn footprint(unit: &SpatialUnit) -> Footprint {
    let polygon = unit.footprint.clone();
    let centroid = Point2::new(unit.centroid.x, unit.centroid.y);
    // At most about 2000 points, evenly strided: enough to find where the fingertips meet it.
    let step = unit.cloud.points.len().div_ceil(2000).max(1);
    let points = unit
        .cloud
        .points
        .iter()
        .step_by(step)
        .map(|p| p.cast::<f64>())
        .collect();
    Footprint {
        polygon,
        centroid,
        points,
    }
}

/// The footprints of every unit of `scene` but `target`: the push planner's neighbours.
pub fn other_footprints(scene: &SceneState, target: UnitId) -> Vec<Footprint> {
    scene
        .units
        .iter()
        .filter(|u| u.id != target)
        .map(footprint)
        .collect()
}

/// A robot's workspace as the planners' bounds on the table.
pub fn bounds(w: &Workspace) -> Bounds {
    Bounds {
        min: Point2::new(w.x_min, w.y_min),
        max: Point2::new(w.x_max, w.y_max),
    }
}

/// A robot's workspace as segmentation's crop (`SegmentParams::workspace`): only the
/// workspace holds the pile; the arrangement area and the rest of the table are not units.
pub fn crop(w: &Workspace) -> [f32; 4] {
    [w.x_min, w.y_min, w.x_max, w.y_max].map(|v| v as f32)
}

/// The heights of a unit's points above the table, for the push planner.
pub fn heights(unit: &SpatialUnit) -> Heights {
    let (bottom, top) = unit
        .cloud
        .points
        .iter()
        .map(|p| f64::from(p.z))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| {
            (lo.min(z), hi.max(z))
        });
    if bottom.is_finite() {
        Heights { bottom, top }
    } else {
        Heights {
            bottom: 0.0,
            top: unit.height,
        }
    }
}

/// The highest point of `unit` within `radius` of `center` on the table plane (0 when
/// none is that close: the grasp centre lies over a gap of the unit).
pub fn top_near(unit: &SpatialUnit, center: Point2<f64>, radius: f64) -> f64 {
    let r2 = radius * radius;
    unit.cloud
        .points
        .iter()
        .filter(|p| {
            let (dx, dy) = (f64::from(p.x) - center.x, f64::from(p.y) - center.y);
            dx * dx + dy * dy <= r2
        })
        .map(|p| f64::from(p.z))
        .fold(0.0, f64::max)
}
