//! The loop's state between cycles (Fig. 3's SceneState and ActionHistory), and the
//! [`DecisionContext`] the interpreter reads it through.

use nalgebra::Point2;

use crate::builtins::{HistoryAttr, LastAttr, UnitAttr};
use crate::eval::{DecisionContext, UnitId, Value};
use crate::perception::{self, Accumulated, SceneState, SpatialUnit};
use crate::planning::geometry::moments;
use crate::planning::{Bounds, Footprint, Heights};
use crate::robot::Workspace;

/// The target being tested and what has been done to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracked {
    /// Its unit in the current scene.
    pub unit: perception::UnitId,
    /// Pushes on it since it became the target.
    pub pushes: u32,
    /// Grasp attempts on it.
    pub grasps: u32,
    /// Pushes since its last grasp attempt.
    pub pushes_since_grasp: u32,
    /// Cumulative likelihood ratio.
    pub ratio: Accumulated,
}

impl Tracked {
    /// A fresh target.
    pub fn new(unit: perception::UnitId) -> Tracked {
        Tracked {
            unit,
            pushes: 0,
            grasps: 0,
            pushes_since_grasp: 0,
            ratio: Accumulated::default(),
        }
    }
}

/// The last action and what it did (the language's `last`): the same record as a
/// snapshot's.
pub type Last = crate::eval::LastSnapshot;

/// Episode counts (the language's `history`).
pub type History = crate::eval::HistorySnapshot;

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
pub fn other_footprints(scene: &SceneState, target: perception::UnitId) -> Vec<Footprint> {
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

/// Extents of a footprint along and across its principal axis: (length, width).
fn extents(f: &Footprint) -> (f64, f64) {
    let Some(m) = moments(&f.polygon) else {
        return (0.0, 0.0);
    };
    let eigen = nalgebra::SymmetricEigen::new(m.covariance);
    let major = if eigen.eigenvalues[0] >= eigen.eigenvalues[1] {
        0
    } else {
        1
    };
    let (a, b) = (
        eigen.eigenvectors.column(major),
        eigen.eigenvectors.column(1 - major),
    );
    let span = |axis: nalgebra::VectorView2<f64>| {
        let d: Vec<f64> = f
            .polygon
            .iter()
            .map(|p| (p - f.centroid).dot(&axis))
            .collect();
        let (lo, hi) = d
            .iter()
            .fold((0.0f64, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        hi - lo
    };
    (span(a), span(b))
}

/// Smallest gap between two footprints (0 when they touch or overlap).
fn gap(a: &Footprint, b: &Footprint) -> f64 {
    if a.polygon.iter().any(|p| b.contains(*p)) || b.polygon.iter().any(|p| a.contains(*p)) {
        return 0.0;
    }
    let point_segment = |p: Point2<f64>, (s, e): (Point2<f64>, Point2<f64>)| {
        let d = e - s;
        let t = ((p - s).dot(&d) / d.norm_squared().max(1e-18)).clamp(0.0, 1.0);
        (p - (s + d * t)).norm()
    };
    let one_way = |x: &Footprint, y: &Footprint| {
        x.polygon
            .iter()
            .flat_map(|p| y.edges().map(move |e| point_segment(*p, e)))
            .fold(f64::INFINITY, f64::min)
    };
    one_way(a, b).min(one_way(b, a))
}

/// Per-unit values computed once per observation.
struct UnitFacts {
    length: f64,
    width: f64,
    clearance: f64,
}

/// The interpreter's view of the loop's state.
pub struct LoopContext<'a> {
    scene: &'a SceneState,
    facts: Vec<UnitFacts>,
    tracked: Option<&'a Tracked>,
    last: &'a Last,
    history: &'a History,
    left_out: Vec<UnitId>,
}

impl<'a> LoopContext<'a> {
    /// The context for one decision.
    pub fn new(
        scene: &'a SceneState,
        tracked: Option<&'a Tracked>,
        last: &'a Last,
        history: &'a History,
    ) -> LoopContext<'a> {
        let prints: Vec<Footprint> = scene.units.iter().map(footprint).collect();
        let facts = prints
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let (length, width) = extents(f);
                let clearance = prints
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, o)| gap(f, o))
                    .fold(f64::INFINITY, f64::min);
                UnitFacts {
                    length,
                    width,
                    clearance,
                }
            })
            .collect();
        LoopContext {
            scene,
            facts,
            tracked,
            last,
            history,
            left_out: Vec::new(),
        }
    }

    /// The same context without these units: the strategy does not see them (units the
    /// robot cannot act on in this observation).
    pub fn without(mut self, units: impl IntoIterator<Item = perception::UnitId>) -> Self {
        self.left_out = units.into_iter().map(|u| UnitId(u.0)).collect();
        self
    }

    fn index(&self, unit: UnitId) -> Option<usize> {
        self.scene.units.iter().position(|u| u.id.0 == unit.0)
    }
}

impl DecisionContext for LoopContext<'_> {
    fn units(&self) -> Vec<UnitId> {
        self.scene
            .units
            .iter()
            .map(|u| UnitId(u.id.0))
            .filter(|u| !self.left_out.contains(u))
            .collect()
    }

    fn unit_field(&self, unit: UnitId, attr: UnitAttr) -> Option<f64> {
        let i = self.index(unit)?;
        let (u, facts) = (&self.scene.units[i], &self.facts[i]);
        let tracked = self.tracked.filter(|t| t.unit.0 == unit.0);
        Some(match attr {
            UnitAttr::Id => f64::from(unit.0),
            UnitAttr::Area => u.footprint_area,
            UnitAttr::Height => u.height,
            UnitAttr::Width => facts.width,
            UnitAttr::Length => facts.length,
            UnitAttr::X => u.centroid.x,
            UnitAttr::Y => u.centroid.y,
            UnitAttr::Points => u.point_count() as f64,
            UnitAttr::Clearance => facts.clearance,
            UnitAttr::Pushes => tracked.map_or(0.0, |t| f64::from(t.pushes)),
            UnitAttr::Grasps => tracked.map_or(0.0, |t| f64::from(t.grasps)),
            UnitAttr::PushesSinceGrasp => tracked.map_or(0.0, |t| f64::from(t.pushes_since_grasp)),
            UnitAttr::Ratio => tracked.map_or(1.0, |t| t.ratio.ratio),
        })
    }

    fn last_target(&self) -> Option<UnitId> {
        self.tracked.map(|t| UnitId(t.unit.0))
    }

    fn last(&self, attr: LastAttr) -> Option<Value> {
        self.last.value(attr)
    }

    fn history(&self, attr: HistoryAttr) -> Option<f64> {
        Some(self.history.value(attr))
    }
}
