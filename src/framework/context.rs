//! The interpreter's view of the loop: [`LoopContext`] answers a strategy's queries about the
//! scene, the tracked target, `last` and `history` (a [`DecisionContext`]).

use nalgebra::Point2;

use crate::builtins::{HistoryAttr, LastAttr, UnitAttr};
use crate::eval::{DecisionContext, Value};
use crate::perception::SceneState;
use crate::planning::Footprint;
use crate::planning::geometry::moments;
use crate::vocab::UnitId;

use super::geometry::footprint;
use super::state::{History, Last, Tracked};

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
    pub fn without(mut self, units: impl IntoIterator<Item = UnitId>) -> Self {
        self.left_out = units.into_iter().collect();
        self
    }

    fn index(&self, unit: UnitId) -> Option<usize> {
        self.scene.units.iter().position(|u| u.id == unit)
    }
}

impl DecisionContext for LoopContext<'_> {
    fn units(&self) -> Vec<UnitId> {
        self.scene
            .units
            .iter()
            .map(|u| u.id)
            .filter(|u| !self.left_out.contains(u))
            .collect()
    }

    fn unit_field(&self, unit: UnitId, attr: UnitAttr) -> Option<f64> {
        let i = self.index(unit)?;
        let (u, facts) = (&self.scene.units[i], &self.facts[i]);
        let tracked = self.tracked.filter(|t| t.unit == unit);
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
        self.tracked.map(|t| t.unit)
    }

    fn last(&self, attr: LastAttr) -> Option<Value> {
        self.last.value(attr)
    }

    fn history(&self, attr: HistoryAttr) -> Option<f64> {
        Some(self.history.value(attr))
    }
}
