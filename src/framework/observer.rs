//! Everything that watches an episode is an [`Observer`]: the trace sinks, the pictures of
//! `--images`, the wall-time [`Timings`](super::Timings), and scoring from ground truth
//! (`experiment::Scoring`). Every method has a no-op default, so an observer implements only
//! what it watches; the loop never depends on who is watching.
//!
//! Observers see the robot as `&dyn Robot` at the moments where ground truth means something
//! (before and after a grasp, after every action), so that the loop itself never reads it.

use std::io;
use std::time::Duration;

use super::cycle::{Perceived, Planned};
use super::summary::Summary;
use super::trace::{Event, GraspTruth};
use crate::perception::SpatialUnit;
use crate::robot::Robot;
use crate::vocab::UnitId;

/// A stage of the cycle whose wall time is reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// `Robot::observe` (the simulator renders here).
    Observe,
    /// Segmentation.
    Segment,
    /// The strategy's decision.
    Decide,
    /// A push, from the approach to the retreat (the simulator's physics here).
    Push,
    /// A grasp and the placing of what it lifted (the simulator's physics here).
    Grasp,
    /// Evaluation of a push.
    Evaluate,
}

/// Watches an episode. Called by the loop in the order of the cycle.
pub trait Observer {
    /// A trace event. Failing to record one ends the episode (a trace must not lose events).
    fn event(&mut self, _event: &Event) -> io::Result<()> {
        Ok(())
    }

    /// A new observation, segmented, made at robot time `time` (seconds): the one `cycle`
    /// decides on. Called once per observation (not again when a cycle decides again on the
    /// same one after a skip).
    fn observed(&mut self, _cycle: u32, _time: f64, _view: &Perceived) {}

    /// The decision of `cycle` on `view`, planned, before the robot moves.
    fn decided(&mut self, _cycle: u32, _view: &Perceived, _target: UnitId, _plan: &Planned) {}

    /// A grasp of `target` is about to start.
    fn grasping(&mut self, _cycle: u32, _target: &SpatialUnit, _robot: &dyn Robot) {}

    /// The grasp finished; `counted` is the robot's verdict. An observer that knows what
    /// really happened returns it (the first answer goes into the trace).
    fn grasped(&mut self, _cycle: u32, _counted: bool, _robot: &dyn Robot) -> Option<GraspTruth> {
        None
    }

    /// The action of `cycle` is done and observed. Events returned go into the trace.
    fn acted(&mut self, _cycle: u32, _robot: &dyn Robot) -> Vec<Event> {
        Vec::new()
    }

    /// Wall time spent in one stage.
    fn stage(&mut self, _stage: Stage, _wall: Duration) {}

    /// The episode is over: an observer with ground truth completes the summary before the
    /// `end` event records it.
    fn ending(&mut self, _summary: &mut Summary, _robot: &dyn Robot) {}
}

/// Watching nothing.
impl Observer for () {}

/// Several observers at once, each called in order.
#[derive(Default)]
pub struct Observers<'a> {
    list: Vec<&'a mut dyn Observer>,
}

impl<'a> Observers<'a> {
    /// These observers, in order.
    pub fn new(list: Vec<&'a mut dyn Observer>) -> Observers<'a> {
        Observers { list }
    }

    /// One more, after the others.
    pub fn with(mut self, observer: &'a mut dyn Observer) -> Observers<'a> {
        self.list.push(observer);
        self
    }
}

impl Observer for Observers<'_> {
    fn event(&mut self, event: &Event) -> io::Result<()> {
        self.list.iter_mut().try_for_each(|o| o.event(event))
    }

    fn observed(&mut self, cycle: u32, time: f64, view: &Perceived) {
        self.list
            .iter_mut()
            .for_each(|o| o.observed(cycle, time, view));
    }

    fn decided(&mut self, cycle: u32, view: &Perceived, target: UnitId, plan: &Planned) {
        for o in &mut self.list {
            o.decided(cycle, view, target, plan);
        }
    }

    fn grasping(&mut self, cycle: u32, target: &SpatialUnit, robot: &dyn Robot) {
        for o in &mut self.list {
            o.grasping(cycle, target, robot);
        }
    }

    fn grasped(&mut self, cycle: u32, counted: bool, robot: &dyn Robot) -> Option<GraspTruth> {
        // Every observer hears of the grasp; the first that knows the truth tells it.
        self.list
            .iter_mut()
            .map(|o| o.grasped(cycle, counted, robot))
            .fold(None, |first, t| first.or(t))
    }

    fn acted(&mut self, cycle: u32, robot: &dyn Robot) -> Vec<Event> {
        self.list
            .iter_mut()
            .flat_map(|o| o.acted(cycle, robot))
            .collect()
    }

    fn stage(&mut self, stage: Stage, wall: Duration) {
        self.list.iter_mut().for_each(|o| o.stage(stage, wall));
    }

    fn ending(&mut self, summary: &mut Summary, robot: &dyn Robot) {
        self.list.iter_mut().for_each(|o| o.ending(summary, robot));
    }
}
