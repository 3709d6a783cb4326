//! The interpreter's view of the loop: [`LoopContext`] answers a strategy's queries about the
//! scene, the tracked target, `last` and `history` (a [`DecisionContext`]).

use std::cell::OnceCell;

use nalgebra::Point2;

use crate::builtins::{HistoryAttr, LastAttr, UnitAttr};
use crate::eval::{ContextSnapshot, DecisionContext, UnitSnapshot, Value};
use crate::perception::SceneState;
use crate::planning::{Footprint, Joint, principal_axes, weakest_joint};
use crate::vocab::UnitId;

use super::geometry::footprint;
use super::state::LoopState;

/// Extents of a footprint along and across its principal axis: (length, width).
fn extents(f: &Footprint) -> (f64, f64) {
    let Some((a, b)) = principal_axes(f) else {
        return (0.0, 0.0);
    };
    let span = |axis: nalgebra::Vector2<f64>| {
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
    state: &'a LoopState,
    prints: Vec<Footprint>,
    /// Each unit's weakest joint, found when first read.
    joints: Vec<OnceCell<Option<Joint>>>,
}

impl<'a> LoopContext<'a> {
    /// The context for one decision on `scene`.
    pub fn new(scene: &'a SceneState, state: &'a LoopState) -> LoopContext<'a> {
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
            state,
            joints: prints.iter().map(|_| OnceCell::new()).collect(),
            prints,
        }
    }

    /// Everything a strategy can read of this context, as plain data: what the trace
    /// records so that `pile replay` decides again on the very same values.
    pub fn snapshot(&self) -> ContextSnapshot {
        let units = self
            .units()
            .into_iter()
            .map(|id| {
                let f = |attr| self.unit_field(id, attr);
                let count = |attr| f(attr).map_or(0, |v| v as u32);
                UnitSnapshot {
                    id: id.0,
                    area: f(UnitAttr::Area),
                    height: f(UnitAttr::Height),
                    width: f(UnitAttr::Width),
                    length: f(UnitAttr::Length),
                    x: f(UnitAttr::X),
                    y: f(UnitAttr::Y),
                    points: f(UnitAttr::Points).map(|v| v as u32),
                    clearance: f(UnitAttr::Clearance),
                    pushes: count(UnitAttr::Pushes),
                    grasps: count(UnitAttr::Grasps),
                    pushes_since_grasp: f(UnitAttr::PushesSinceGrasp).map(|v| v as u32),
                    ratio: f(UnitAttr::Ratio),
                    given_up: f(UnitAttr::GivenUp).is_some_and(|v| v != 0.0),
                    drops: count(UnitAttr::Drops),
                    unmoved: count(UnitAttr::Unmoved),
                    last_match: f(UnitAttr::LastMatch),
                    // One joint search for both of its fields.
                    neck: self.joint(id).map(|j| j.neck).or(Some(0.0)),
                    step: self.joint(id).map(|j| j.step).or(Some(0.0)),
                    candidates: count(UnitAttr::Candidates),
                    trend: f(UnitAttr::Trend),
                }
            })
            .collect();
        ContextSnapshot {
            units,
            last_target: self.state.target.map(|t| t.0),
            last: self.state.last.clone(),
            history: self.state.history.clone(),
            index: Default::default(),
        }
    }

    /// The unit's weakest joint (see [`weakest_joint`]), found once per unit and context.
    fn joint(&self, unit: UnitId) -> Option<Joint> {
        let i = self.index(unit)?;
        *self.joints[i].get_or_init(|| weakest_joint(&self.prints[i].points))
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
            // Units no push can reach in this observation are left out.
            .filter(|u| !self.state.unreachable.contains(u))
            .collect()
    }

    fn unit_field(&self, unit: UnitId, attr: UnitAttr) -> Option<f64> {
        let i = self.index(unit)?;
        let (u, facts) = (&self.scene.units[i], &self.facts[i]);
        let m = self.state.memory.get(unit);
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
            UnitAttr::Pushes => f64::from(m.pushes),
            UnitAttr::Grasps => f64::from(m.grasps),
            UnitAttr::PushesSinceGrasp => f64::from(m.pushes_since_grasp),
            UnitAttr::Ratio => m.ratio.ratio,
            UnitAttr::GivenUp => f64::from(u8::from(m.given_up())),
            UnitAttr::Drops => f64::from(m.drops),
            UnitAttr::Unmoved => f64::from(m.unmoved),
            UnitAttr::LastMatch => m.last_match,
            UnitAttr::Neck => self.joint(unit).map_or(0.0, |j| j.neck),
            UnitAttr::Step => self.joint(unit).map_or(0.0, |j| j.step),
            UnitAttr::Candidates => f64::from(m.candidates),
            UnitAttr::Trend => m.trend(),
        })
    }

    fn last_target(&self) -> Option<UnitId> {
        self.state.target
    }

    fn last(&self, attr: LastAttr) -> Option<Value> {
        self.state.last.value(attr)
    }

    fn history(&self, attr: HistoryAttr) -> Option<f64> {
        Some(self.state.history.value(attr))
    }
}
