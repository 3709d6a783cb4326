//! Scoring an episode from ground truth (simulation only), as an observer of the loop: every
//! grasp classified by Table I from the items in the target's pixels and the items
//! delivered, lost items recorded as they leave the scene, and the summary completed with
//! the pile's size. The loop itself never reads ground truth.

use std::collections::BTreeSet;

use super::outcome::{GraspRecord, summarise};
use crate::framework::trace::{Event, GraspTruth};
use crate::framework::{Observer, Summary};
use crate::perception::SpatialUnit;
use crate::robot::Robot;

/// Table I scoring of one episode.
#[derive(Debug, Clone)]
pub struct Scoring {
    /// An item belongs to a unit when it covers this fraction of the unit's pixels.
    pub item_fraction: f64,
    /// Every grasp with its class, in order.
    pub grasps: Vec<GraspRecord>,
    /// Items lost so far.
    pub lost: BTreeSet<u32>,
    /// Items in the target of the grasp under way.
    in_target: Option<BTreeSet<u32>>,
}

impl Default for Scoring {
    fn default() -> Self {
        Scoring::new(0.05)
    }
}

impl Scoring {
    /// Scoring with this item fraction.
    pub fn new(item_fraction: f64) -> Scoring {
        Scoring {
            item_fraction,
            grasps: Vec::new(),
            lost: BTreeSet::new(),
            in_target: None,
        }
    }
}

impl Observer for Scoring {
    fn grasping(&mut self, _cycle: u32, target: &SpatialUnit, robot: &dyn Robot) {
        self.in_target = robot
            .ground_truth()
            .map(|t| t.items_in_pixels(&target.cloud.pixels, self.item_fraction));
    }

    fn grasped(&mut self, cycle: u32, counted: bool, robot: &dyn Robot) -> Option<GraspTruth> {
        let (items, truth) = (self.in_target.take()?, robot.ground_truth()?);
        let record = GraspRecord::new(cycle, items, truth.last_grasp_placed(), counted);
        let out = GraspTruth {
            outcome: record.outcome,
            target_items: record.target_items.iter().copied().collect(),
            grasped_items: record.grasped_items.iter().copied().collect(),
        };
        self.grasps.push(record);
        Some(out)
    }

    fn acted(&mut self, cycle: u32, robot: &dyn Robot) -> Vec<Event> {
        let Some(truth) = robot.ground_truth() else {
            return Vec::new();
        };
        let lost: Vec<u32> = truth.lost_items().difference(&self.lost).copied().collect();
        if lost.is_empty() {
            return Vec::new();
        }
        self.lost.extend(lost.iter().copied());
        vec![Event::Lost { cycle, items: lost }]
    }

    fn ending(&mut self, summary: &mut Summary, robot: &dyn Robot) {
        let Some(truth) = robot.ground_truth() else {
            return;
        };
        *summary = summarise(
            truth.item_count() as u32,
            &self.grasps,
            summary.pushes,
            self.lost.len() as u32,
            summary.robot_seconds,
            summary.cycles,
            summary.end,
        );
    }
}
