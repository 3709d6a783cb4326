//! The push planner of Sec. IV: a straight push through a footprint boundary point toward the
//! centroid, in the direction with large forward and small backward clearance, so that the
//! target moves away from its neighbours.

use nalgebra::{Point2, Rotation2, Vector2};

use super::PlanError;
use super::aim;
use super::geometry::{Bounds, Footprint, ray_polygon};
use super::layers::layers;
use crate::eval::{Direction, PushAction};

/// Settings of the push planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushPlanner {
    /// Boundary points sampled as candidate contacts.
    pub samples: usize,
    /// Gap between the fingertips' front face and the contact when they come down, metres.
    pub approach: f64,
    /// Depth of the closed fingertips along the push, metres (the simulated PR2-like pads
    /// are 2.2 cm).
    pub finger_depth: f64,
    /// Room the closed fingertips need behind the contact to come down beside the target,
    /// metres: their depth plus a few millimetres.
    pub gripper_clearance: f64,
    /// Margin to the workspace edge for the gripper path and the moved centroid, metres.
    pub margin: f64,
    /// Lowest fingertip height while pushing, metres.
    pub min_height: f64,
}

impl Default for PushPlanner {
    fn default() -> PushPlanner {
        PushPlanner {
            samples: 24,
            approach: 0.01,
            finger_depth: 0.022,
            gripper_clearance: 0.025,
            margin: 0.01,
            min_height: 0.005,
        }
    }
}

/// The default shortest push (`push`'s `min` option), metres: above the matcher's 1 cm
/// background tolerance (`MatchParams::depth_tolerance`), since a shorter motion is hard to
/// tell from no motion.
pub const MIN_PUSH: f64 = 0.015;

/// Width of the two closed fingertips across the push, metres (two 1 cm pads).
const FINGERTIPS_WIDTH: f64 = 0.02;

/// A push that left less than this fraction of its unit matching moved a part of it, or
/// moved its parts apart (see `plan_around`).
const PART_MOVED: f64 = 0.95;

/// A push across the last one is at most this far from perpendicular to it: the cosine of
/// 60 degrees.
const ACROSS: f64 = 0.5;

/// How far the pushes of a unit that no push through its centroid can move turn off the
/// centroid, degrees, in the order they are tried (see `plan_around`).
const OFF_CENTRE_DEG: [f64; 6] = [15.0, -15.0, 30.0, -30.0, 45.0, -45.0];

/// Heights of the target's visible points above the table, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heights {
    /// The lowest (about the segmentation's table crop for a unit resting on the table;
    /// higher for a unit resting on others).
    pub bottom: f64,
    /// The highest.
    pub top: f64,
}

/// Whether a target with these heights rests on other units: its lower half is not there
/// (its lowest point is above both the requested height and half its top).
fn resting(heights: Heights, requested: f64) -> bool {
    heights.bottom > requested.max(0.5 * heights.top)
}

/// A planned push, ready to become a robot command.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PushPlan {
    /// Where the fingertips' centre starts (behind the contact).
    pub start: Point2<f64>,
    /// The boundary point the push goes through.
    pub contact: Point2<f64>,
    /// Unit direction of motion.
    pub direction: Vector2<f64>,
    /// Fingertip travel, metres: the approach gap plus the planned motion of the target.
    pub length: f64,
    /// Planned motion of the target: boundary-to-centroid distance, capped.
    pub motion: f64,
    /// Fingertip height above the table, metres.
    pub height: f64,
    /// Free distance ahead of the target along the push, metres.
    pub forward_clearance: f64,
    /// Free distance behind the contact, metres.
    pub backward_clearance: f64,
    /// True when no contact had room for the fingertips behind it: the push comes from
    /// the freest side, the fingertips coming down partly over a neighbour's footprint.
    pub boxed_in: bool,
}

impl PushPlan {
    /// Where the fingertips stop.
    pub fn end(&self) -> Point2<f64> {
        self.start + self.direction * self.length
    }

    /// The direction of motion as an angle in the table plane, degrees from +x.
    pub fn direction_deg(&self) -> f64 {
        self.direction.y.atan2(self.direction.x).to_degrees()
    }
}

impl From<PushPlan> for crate::robot::PushCommand {
    fn from(plan: PushPlan) -> Self {
        crate::robot::PushCommand {
            start: plan.start,
            direction: plan.direction,
            length: plan.length,
            height: plan.height,
        }
    }
}

/// How much further each retry of an unmoved target pushes it, metres.
const RETRY_STEP: f64 = 0.01;

/// How much further the paper's policy pushes after a push with evidence (the push across
/// one that moved the unit as one, or the one that carries on a push that moved its parts
/// apart), metres. At the plain length the parts mostly stayed touching: on the design
/// heaps (adaptive, seeds 1..16) pushes per counted item fell from 7.8 to 6.3, targets
/// given up after ten pushes from 119 to 66 (seeds 1..8), and single grasps per attempt
/// rose from .909 to .935.
const FOLLOW_UP_STEP: f64 = 0.02;

struct Candidate {
    plan: PushPlan,
    score: f64,
    room: f64,
}

/// What the planner knows of the table around the target.
#[derive(Debug, Clone, Copy)]
pub struct Surroundings<'a> {
    /// The other units' footprints.
    pub others: &'a [&'a Footprint],
    /// The workspace on the table.
    pub workspace: &'a Bounds,
    /// The centre of everything on the table (`outward`).
    pub pile_centre: Point2<f64>,
    /// Unit directions of the pushes tried on the target since it was chosen (`untried`).
    pub tried: &'a [Vector2<f64>],
    /// The match fraction of the target's last push with evidence (0 without).
    pub last_match: f64,
}

/// The candidate ranked `retry`-th (modulo their number) by `key`, highest first; among
/// equal keys the later contact first (the paper's `max_by` takes the last of equals), then
/// the higher clearance score.
fn ranked<'c>(
    free: &[&'c Candidate],
    retry: u32,
    key: impl Fn(&Candidate) -> f64,
) -> &'c Candidate {
    let mut order: Vec<&Candidate> = free.iter().rev().copied().collect();
    order.sort_by(|a, b| key(b).total_cmp(&key(a)).then(b.score.total_cmp(&a.score)));
    order[retry as usize % order.len()]
}

impl PushPlanner {
    /// Plans `action` on `target` (its footprint and the heights of its points) among the
    /// `others`, inside `workspace`. `seed` drives the `random` direction policy.
    ///
    /// Contacts need [`gripper_clearance`](Self::gripper_clearance) behind them. When no
    /// contact has it (a target boxed in by its neighbours' footprints, which are convex
    /// hulls and so often larger than the items), the planner does not give up: it takes
    /// the contact with the most room behind it, the fingertips coming down as far back as
    /// there is room (`boxed_in` in the plan). Only a target with no contact whose push
    /// stays inside the workspace has no push.
    ///
    /// The fingertips push at the action's height, lowered to half the target's top height
    /// so that they meet a low item below its top instead of passing over it, and raised to
    /// the middle of a target resting on other units (its lowest point above that height),
    /// so that the push moves the target rather than what it rests on.
    ///
    /// With the target's points in the footprint, each contact moves in from the hull to
    /// where the fingertips meet the first of them, and a contact whose path meets none is
    /// not used.
    pub fn plan(
        &self,
        target: &Footprint,
        heights: Heights,
        others: &[&Footprint],
        workspace: &Bounds,
        action: &PushAction,
        seed: u64,
    ) -> Result<PushPlan, PlanError> {
        self.plan_retry(target, heights, others, workspace, action, seed, 0)
    }

    /// [`plan`](Self::plan) after `retry` pushes in a row that left the target where it
    /// was: such a push is not repeated as it was. Each retry goes through the next best
    /// contact (by the clearance score) and moves the target one more centimetre, up to
    /// twice the action's longest push.
    #[allow(clippy::too_many_arguments)]
    pub fn plan_retry(
        &self,
        target: &Footprint,
        heights: Heights,
        others: &[&Footprint],
        workspace: &Bounds,
        action: &PushAction,
        seed: u64,
        retry: u32,
    ) -> Result<PushPlan, PlanError> {
        let around = Surroundings {
            others,
            workspace,
            pile_centre: target.centroid,
            tried: &[],
            last_match: 0.0,
        };
        self.plan_around(target, heights, &around, action, seed, retry)
    }

    /// [`plan_retry`](Self::plan_retry) with everything the direction policies read: the
    /// pile's centre (`outward`) and the directions already tried (`untried`).
    ///
    /// The paper's policy and `random`, `free` and `untried` rank the contacts through the
    /// footprint's boundary toward its centroid; after a push that moved the unit
    /// measurably but left less than 95 % of it matching (its parts moved apart), the
    /// paper's policy takes the contact nearest in direction to that push, so that the next
    /// push carries the parts further apart instead of pushing them back together; after one
    /// that moved it as one body, the best contact across that push. Either push after
    /// evidence goes `FOLLOW_UP_STEP` further. Before either, a unit in two height layers
    /// (an item on or in another) is pushed over the lower one, when that push has room
    /// (see `over_lower_layer`); retries are not.
    /// `along`, `across`, `angle`, `outward` and `joint` name lines (see [`aim::lines`]);
    /// when none of them has room for the fingertips and stays in the workspace, the
    /// contact nearest in direction to the first line is taken instead. Every push keeps
    /// the target's whole footprint, its path and the fingertips' start inside the
    /// workspace.
    pub fn plan_around(
        &self,
        target: &Footprint,
        heights: Heights,
        around: &Surroundings,
        action: &PushAction,
        seed: u64,
        retry: u32,
    ) -> Result<PushPlan, PlanError> {
        if target.polygon.len() < 3 {
            return Err(PlanError::DegenerateFootprint {
                points: target.polygon.len(),
            });
        }
        let height = self.retry_height(heights, action.height, retry);
        let follow_up = action.direction == Direction::Away
            && retry == 0
            && around.last_match > 0.0
            && !around.tried.is_empty();
        let extra = RETRY_STEP * f64::from(retry) + if follow_up { FOLLOW_UP_STEP } else { 0.0 };
        // Every push of this plan, from a contact toward an aim, at a height.
        let push_at = |height, contact, aim| {
            self.candidate(target, around, action, height, extra, contact, aim)
        };
        let push = |contact, aim| push_at(height, contact, aim);
        let samples = target.boundary_samples(self.samples);
        let candidates: Vec<Candidate> = samples
            .iter()
            .filter_map(|&contact| push(contact, target.centroid))
            .collect();
        // No push through the centroid stays in the workspace: the unit lies at its edge,
        // where every such push needs the fingertips outside it or carries the footprint
        // out. Pushes from the same contacts turned off the centroid still meet the unit
        // and move it along the edge. Without them the unit was left out until the scene
        // changed, and an episode whose last unit lay there ended unreached (on the design
        // heaps 2 of adaptive's 144 episodes, a 4 cm2 item 1 cm from the edge among them).
        let candidates = if candidates.is_empty() {
            off_centre(target, &samples, push)
        } else {
            candidates
        };
        let free: Vec<&Candidate> = candidates
            .iter()
            .filter(|c| c.room >= self.gripper_clearance)
            .collect();
        if free.is_empty() {
            // Boxed in: the freest side, ties broken by the score.
            let chosen = candidates
                .iter()
                .max_by(|a, b| a.room.total_cmp(&b.room).then(a.score.total_cmp(&b.score)))
                .ok_or(PlanError::NoFeasiblePush {
                    samples: self.samples,
                })?;
            return Ok(PushPlan {
                boxed_in: true,
                ..chosen.plan
            });
        }
        let lines = aim::lines(target, action, around.pile_centre);
        if let Some(first) = lines.first() {
            let on_lines: Vec<Candidate> = lines
                .iter()
                .filter_map(|l| {
                    let back = ray_polygon(l.through, -l.direction, target)?;
                    let entry = l.through - l.direction * back;
                    push(entry, l.through)
                })
                .filter(|c| c.room >= self.gripper_clearance)
                .collect();
            let refs: Vec<&Candidate> = on_lines.iter().collect();
            // A joint push that moved part of the unit without splitting it (no motion
            // measured, the rest matching less than `PART_MOVED`) is carried on, not
            // reversed: the line nearest the last push's direction, further each retry.
            // Reversed, it brought back what the last push had slid along the joint (on the
            // design heaps a rock went back and forth across a heap eleven times).
            let part_moved = retry > 0 && around.last_match < PART_MOVED;
            if action.direction == Direction::Joint
                && part_moved
                && let Some(last) = around.tried.last()
                && let Some(on) = refs.iter().max_by(|a, b| {
                    let along = |c: &Candidate| c.plan.direction.dot(last);
                    along(a).total_cmp(&along(b))
                })
            {
                return Ok(on.plan);
            }
            if !refs.is_empty() {
                return Ok(ranked(&refs, retry, |c| c.score).plan);
            }
            // No line is free: the contact closest in direction to the first.
            let d = first.direction;
            return Ok(ranked(&free, retry, |c| c.plan.direction.dot(&d)).plan);
        }
        // Two layers (an item on or in another): the paper's push goes over the lower one.
        if action.direction == Direction::Away
            && retry == 0
            && let Some(plan) = self.over_lower_layer(target, &samples, height, push_at)
        {
            return Ok(plan);
        }
        let chosen = match action.direction {
            Direction::Random => {
                free[(splitmix(seed ^ u64::from(retry)) % free.len() as u64) as usize]
            }
            Direction::Free => ranked(&free, retry, |c| c.plan.forward_clearance),
            Direction::Untried if !around.tried.is_empty() => ranked(&free, retry, |c| {
                around
                    .tried
                    .iter()
                    .map(|t| c.plan.direction.dot(t).clamp(-1.0, 1.0).acos())
                    .fold(f64::INFINITY, f64::min)
            }),
            // A push that moved the unit measurably but left less than `PART_MOVED` of it
            // matching moved its parts apart: the next one carries on the same way. Ranked
            // by clearance it mostly went back where the unit came from and pushed the parts
            // together again (on the design heaps adaptive's pushes per counted item fell
            // from 8.4 to 6.5 with this, 144 episodes).
            Direction::Away
                if retry == 0
                    && around.last_match > 0.0
                    && around.last_match < PART_MOVED
                    && let Some(last) = around.tried.last() =>
            {
                ranked(&free, 0, |c| c.plan.direction.dot(last))
            }
            // A push that moved the unit as one body (matching `PART_MOVED` or more) is
            // followed by one from a side across it, 60 to 120 degrees away, the best by
            // clearance among those: two items that moved together along one line may part
            // across it. The paper's next push mostly came from where the last one did, and
            // a rigid pair pushed so twice was grasped as one item (`docs/results.md`,
            // issue 12).
            Direction::Away
                if retry == 0
                    && around.last_match >= PART_MOVED
                    && let Some(last) = around.tried.last()
                    && let across = free
                        .iter()
                        .copied()
                        .filter(|c| c.plan.direction.dot(last).abs() <= ACROSS)
                        .collect::<Vec<_>>()
                    && !across.is_empty() =>
            {
                ranked(&across, 0, |c| c.score)
            }
            // The paper's: large forward, small backward clearance; each retry the next best.
            _ => ranked(&free, retry, |c| c.score),
        };
        Ok(chosen.plan)
    }

    /// The push of a unit in two [`layers`] that meets only the upper one: the fingertips
    /// pass over the lower layer, through the upper one's centre, from the lower one's side
    /// where there is room (from any side otherwise), the best by clearance. `samples` are
    /// the contacts and `push_at` makes the push from one at a height. `None` when the unit
    /// is one layer, when `height` (the plain push's) already clears the lower one, or when
    /// no such push has room for the fingertips.
    ///
    /// Pushed at the plain height, the lower item carries the upper one: on the design
    /// heaps 5 of the 6 pairs examined that moved as one body push after push and were
    /// grasped as one item lay one on or in the other (a dowel on a block, a card on the
    /// tray, a ball in it). With this push adaptive's grasps of several items fell from 11
    /// to 8 and its pushes per counted item from 6.4 to 5.8 (144 episodes).
    fn over_lower_layer(
        &self,
        target: &Footprint,
        samples: &[Point2<f64>],
        height: f64,
        push_at: impl Fn(f64, Point2<f64>, Point2<f64>) -> Option<Candidate>,
    ) -> Option<PushPlan> {
        let l = layers(&target.points)?;
        if l.over_lower <= height {
            return None;
        }
        let from_lower = l.upper - l.lower;
        let candidates: Vec<Candidate> = samples
            .iter()
            .filter_map(|&contact| push_at(l.over_lower, contact, l.upper))
            .filter(|c| c.room >= self.gripper_clearance)
            .collect();
        let from_side: Vec<&Candidate> = candidates
            .iter()
            .filter(|c| c.plan.direction.dot(&from_lower) > 0.0)
            .collect();
        let pick = if from_side.is_empty() {
            candidates.iter().collect()
        } else {
            from_side
        };
        (!pick.is_empty()).then(|| ranked(&pick, 0, |c| c.score).plan)
    }

    /// The push from the hull point `contact` toward `aim`, if its path meets the target and
    /// it stays in the workspace.
    #[allow(clippy::too_many_arguments)]
    fn candidate(
        &self,
        target: &Footprint,
        around: &Surroundings,
        action: &PushAction,
        height: f64,
        extra: f64,
        contact: Point2<f64>,
        aim: Point2<f64>,
    ) -> Option<Candidate> {
        let to_aim = aim - contact;
        let distance = to_aim.norm();
        if distance < 1e-6 {
            return None;
        }
        let direction = to_aim / distance;
        // The footprint is a convex hull: the fingertips meet the target where its first
        // points at or above their height lie on their path, which may be inside the hull
        // (a push into a concavity of a heap meets nothing at the hull).
        let reach = self.first_hit(target, contact, direction, distance, height)?;
        let contact = contact + direction * reach;
        let distance = distance - reach;
        // Small units still get a push worth observing; a retry pushes further.
        let longest = (action.max_length + extra).min(2.0 * action.max_length);
        let motion = (distance + extra)
            .min(longest)
            .max(action.min_length.min(longest));
        let (others, workspace) = (around.others, around.workspace);
        // The whole footprint stays inside, not only its centroid: a large unit pushed
        // towards the edge carried the item on its leading side out of the workspace
        // (fig8c, seed 5, lost its glue stick and cereal box so). Such a push is shortened
        // to the room ahead, and refused only when that is less than the shortest push (a
        // heap as long as the workspace still has pushes).
        let ahead = target
            .polygon
            .iter()
            .map(|&p| workspace.exit_distance(p, direction))
            .fold(f64::INFINITY, f64::min);
        if ahead < action.min_length.min(longest) {
            return None;
        }
        let motion = motion.min(ahead);
        let forward = self.clearance(target, others, workspace, direction);
        let backward = self.clearance(target, others, workspace, -direction);
        // The fingertips come down behind the contact, leaving the approach gap where
        // there is room for it and the fingertips' clearance.
        let room = ray_to_others(contact, -direction, others, workspace);
        let gap = self.approach.min(room - self.gripper_clearance).max(0.0);
        let start = contact - direction * (gap + 0.5 * self.finger_depth);
        let moved = target.centroid + direction * motion;
        let inside = workspace.contains(start, self.margin)
            && workspace.contains(moved, self.margin)
            && workspace.contains(contact + direction * motion, self.margin);
        if !inside {
            return None;
        }
        // Large forward clearance, small backward clearance: away from the neighbours.
        // Clearances beyond 10 cm count the same: the push is free either way.
        let score = forward.min(0.1) - backward.min(0.1);
        Some(Candidate {
            plan: PushPlan {
                start,
                contact,
                direction,
                length: gap + motion,
                motion,
                height,
                forward_clearance: forward,
                backward_clearance: backward,
                boxed_in: false,
            },
            score,
            room,
        })
    }

    /// How far along `direction` from the hull point `contact` the fingertips at `height`
    /// meet the target's points (those at or above that height within half a fingertip
    /// width of the path), up to `distance` (the centroid); 0 without points, `None` when
    /// the path meets none of them.
    fn first_hit(
        &self,
        target: &Footprint,
        contact: Point2<f64>,
        direction: Vector2<f64>,
        distance: f64,
        height: f64,
    ) -> Option<f64> {
        if target.points.is_empty() {
            return Some(0.0);
        }
        let half_width = 0.5 * FINGERTIPS_WIDTH;
        target
            .points
            .iter()
            .filter(|p| p.z >= height)
            .filter_map(|p| {
                let d = Point2::new(p.x, p.y) - contact;
                let along = d.dot(&direction);
                let across = (d - direction * along).norm();
                (across <= half_width && (0.0..=distance).contains(&along)).then_some(along)
            })
            .min_by(f64::total_cmp)
    }

    /// [`height`](Self::height) after `retry` pushes that left the target where it was: each
    /// halves it, down to the lowest, since such a push most often passed over the low items
    /// at the edge of a heap (a straw 1.6 cm thick under fingertips at 1.6 cm, pushed twelve
    /// times on the design heaps). A target resting on other units keeps its middle.
    pub fn retry_height(&self, heights: Heights, requested: f64, retry: u32) -> f64 {
        let height = self.height(heights, requested);
        if resting(heights, requested) || retry == 0 {
            return height;
        }
        (height * 0.5f64.powi(retry.min(16) as i32)).max(self.min_height)
    }

    /// The fingertip height for a target with these heights and a requested height.
    pub fn height(&self, heights: Heights, requested: f64) -> f64 {
        if resting(heights, requested) {
            // Resting on other units (its lower half is not there): push it at its middle.
            0.5 * (heights.bottom + heights.top)
        } else {
            requested.min(0.5 * heights.top).max(self.min_height)
        }
    }

    /// How far the target's sampled boundary can translate along `direction` before it
    /// meets another unit or the workspace edge.
    fn clearance(
        &self,
        target: &Footprint,
        others: &[&Footprint],
        workspace: &Bounds,
        direction: Vector2<f64>,
    ) -> f64 {
        target
            .boundary_samples(self.samples)
            .into_iter()
            .chain(target.polygon.iter().copied())
            .map(|p| ray_to_others(p, direction, others, workspace))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Distance from `p` along `direction` to the nearest other unit or the workspace edge
/// (0 when `p` lies inside another unit).
/// The pushes `push` makes from the boundary `samples` turned `OFF_CENTRE_DEG` off the
/// target's centroid.
fn off_centre(
    target: &Footprint,
    samples: &[Point2<f64>],
    push: impl Fn(Point2<f64>, Point2<f64>) -> Option<Candidate>,
) -> Vec<Candidate> {
    let push = &push;
    OFF_CENTRE_DEG
        .iter()
        .flat_map(|deg| {
            let turn = Rotation2::new(deg.to_radians());
            samples.iter().filter_map(move |&contact| {
                let aim = contact + turn * (target.centroid - contact);
                push(contact, aim)
            })
        })
        .collect()
}

fn ray_to_others(
    p: Point2<f64>,
    direction: Vector2<f64>,
    others: &[&Footprint],
    workspace: &Bounds,
) -> f64 {
    if others.iter().any(|o| o.contains(p)) {
        return 0.0;
    }
    others
        .iter()
        .filter_map(|o| ray_polygon(p, direction, o))
        .fold(workspace.exit_distance(p, direction), f64::min)
}

/// A small, well-mixed hash of the seed (SplitMix64), so that nearby seeds pick unrelated
/// boundary points.
fn splitmix(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::UnitId;

    fn action(direction: Direction) -> PushAction {
        PushAction {
            unit: UnitId(1),
            max_length: 0.04,
            direction,
            height: 0.02,
            min_length: MIN_PUSH,
            angle: 0.0,
        }
    }

    /// An item 5 cm high resting on the table.
    const ON_TABLE: Heights = Heights {
        bottom: 0.01,
        top: 0.05,
    };

    fn table() -> Bounds {
        Bounds {
            min: Point2::new(-0.3, -0.25),
            max: Point2::new(0.3, 0.25),
        }
    }

    #[test]
    fn pushes_the_target_away_from_its_neighbour() {
        let target = Footprint::rectangle(Point2::new(0.0, 0.0), 0.06, 0.06);
        // A neighbour 3 cm to the left (negative x): room for the 2.2 cm fingertips behind.
        let left = Footprint::rectangle(Point2::new(-0.09, 0.0), 0.06, 0.06);
        let plan = PushPlanner::default()
            .plan(
                &target,
                ON_TABLE,
                &[&left],
                &table(),
                &action(Direction::Away),
                0,
            )
            .unwrap();
        assert!(
            plan.direction.x > 0.7,
            "pushed away from the left neighbour: {plan:?}"
        );
        assert!(plan.backward_clearance < plan.forward_clearance);
        // Boundary to centroid is 3-4.2 cm on a 6 cm square; capped at 4 cm.
        assert!(plan.motion > 0.029 && plan.motion <= 0.04, "{plan:?}");
        assert!(plan.length > plan.motion && plan.length <= plan.motion + 0.01 + 1e-12);
        // The fingertips (2.2 cm deep) start between the two units, not over the neighbour.
        assert!(
            plan.start.x - 0.011 >= -0.06 - 1e-9 && plan.start.x + 0.011 < -0.03,
            "{plan:?}"
        );
        assert!(!plan.boxed_in);
        // The front face travels the gap, then moves the target by `motion`.
        let front_end = plan.end() + plan.direction * 0.011;
        assert!(
            (front_end - (plan.contact + plan.direction * plan.motion)).norm() < 1e-9,
            "{plan:?}"
        );
    }

    #[test]
    fn the_length_is_capped_by_the_action() {
        let target = Footprint::rectangle(Point2::origin(), 0.2, 0.2);
        let mut a = action(Direction::Away);
        a.max_length = 0.015;
        let plan = PushPlanner::default()
            .plan(&target, ON_TABLE, &[], &table(), &a, 0)
            .unwrap();
        assert!((plan.motion - 0.015).abs() < 1e-12);
    }

    /// The `random` pushes of `target` alone on the table for seeds `0..seeds`, where
    /// there is one.
    fn random_pushes(target: &Footprint, seeds: u64) -> Vec<PushPlan> {
        (0..seeds)
            .filter_map(|seed| {
                PushPlanner::default()
                    .plan(
                        target,
                        ON_TABLE,
                        &[],
                        &table(),
                        &action(Direction::Random),
                        seed,
                    )
                    .ok()
            })
            .collect()
    }

    #[test]
    fn no_push_leaves_the_workspace() {
        // A target in the corner: every feasible push keeps the centroid inside.
        let target = Footprint::rectangle(Point2::new(0.27, 0.22), 0.04, 0.04);
        for plan in random_pushes(&target, 20) {
            assert!(
                table().contains(plan.start, 0.0) && table().contains(plan.end(), 0.0),
                "{plan:?}"
            );
        }
    }

    #[test]
    fn no_push_carries_the_footprint_out_of_the_workspace() {
        // A 20 x 10 cm unit whose right edge is 2 cm from the workspace's: its centroid
        // could move 4 cm to the right and stay inside, its right side could not.
        let target = Footprint::rectangle(Point2::new(0.18, 0.0), 0.2, 0.1);
        let plans = random_pushes(&target, 40);
        for plan in &plans {
            for corner in &target.polygon {
                let moved = corner + plan.direction * plan.motion;
                assert!(
                    table().contains(moved, -1e-9),
                    "{corner} to {moved}: {plan:?}"
                );
            }
        }
        assert!(plans.len() > 20, "pushes inward remain: {}", plans.len());
        // Towards the edge, a push is shortened to the 2 cm of room, not refused.
        let mut a = action(Direction::Angle);
        a.angle = 0.0;
        let plan = PushPlanner::default()
            .plan(&target, ON_TABLE, &[], &table(), &a, 0)
            .unwrap();
        assert!(plan.direction.x > 0.99, "{plan:?}");
        assert!((plan.motion - 0.02).abs() < 1e-9, "{plan:?}");
    }

    /// The paper's push of `target` among `others` after the pushes `tried`, the last of
    /// which left `last_match` of the unit matching, on its `retry`-th retry.
    fn away_after(
        target: &Footprint,
        others: &[&Footprint],
        tried: &[Vector2<f64>],
        last_match: f64,
        retry: u32,
    ) -> PushPlan {
        let around = Surroundings {
            others,
            workspace: &table(),
            pile_centre: Point2::origin(),
            tried,
            last_match,
        };
        PushPlanner::default()
            .plan_around(
                target,
                ON_TABLE,
                &around,
                &action(Direction::Away),
                0,
                retry,
            )
            .unwrap()
    }

    #[test]
    fn a_push_that_moved_the_parts_apart_is_carried_on() {
        let target = Footprint::rectangle(Point2::new(0.0, 0.0), 0.06, 0.06);
        let left = Footprint::rectangle(Point2::new(-0.09, 0.0), 0.06, 0.06);
        // The last push went up (+y) and moved the unit measurably.
        let tried = [Vector2::y()];
        let plan = |last_match, retry| away_after(&target, &[&left], &tried, last_match, retry);
        // Less than 95 % of the unit matched: its parts moved apart, so the next push goes
        // on up rather than away from the left neighbour.
        let on = plan(0.8, 0);
        assert!(on.direction.y > 0.95, "{on:?}");
        // Everything matched (it moved as one), or there was no evidence, or the push left
        // the unit where it was (a retry): the paper's push, away from the neighbour.
        for (last_match, retry) in [(0.99, 0), (0.0, 0), (0.8, 1)] {
            let away = plan(last_match, retry);
            assert!(away.direction.x > 0.7, "{last_match} {retry}: {away:?}");
        }
    }

    #[test]
    fn a_push_that_moved_the_unit_as_one_is_followed_by_one_across_it() {
        let target = Footprint::rectangle(Point2::new(0.0, 0.0), 0.06, 0.06);
        let left = Footprint::rectangle(Point2::new(-0.09, 0.0), 0.06, 0.06);
        // The last push went right (+x), away from the left neighbour, as the paper's
        // would again.
        let tried = [Vector2::x()];
        let plan = |others: &[&Footprint], last_match, retry| {
            away_after(&target, others, &tried, last_match, retry)
        };
        // It matched 95 % or more: the next push comes from a side across it.
        for last_match in [0.95, 1.0] {
            let across = plan(&[&left], last_match, 0);
            assert!(
                across.direction.dot(&Vector2::x()).abs() <= ACROSS + 1e-9,
                "{last_match}: {across:?}"
            );
        }
        // Less matched, or a retry of an unmoved push: not across.
        for (last_match, retry) in [(0.94, 0), (0.99, 1)] {
            let p = plan(&[&left], last_match, retry);
            assert!(
                p.direction.dot(&Vector2::x()).abs() > ACROSS,
                "{last_match} {retry}: {p:?}"
            );
        }
        // Neighbours touching above and below leave no room behind the contacts across
        // it: the paper's push, away from the left neighbour.
        let above = Footprint::rectangle(Point2::new(0.0, 0.06), 0.06, 0.06);
        let below = Footprint::rectangle(Point2::new(0.0, -0.06), 0.06, 0.06);
        let boxed = plan(&[&left, &above, &below], 1.0, 0);
        assert!(boxed.direction.x > 0.7, "{boxed:?}");
    }

    #[test]
    fn a_push_after_evidence_goes_further() {
        let target = Footprint::rectangle(Point2::new(0.0, 0.0), 0.06, 0.06);
        let left = Footprint::rectangle(Point2::new(-0.09, 0.0), 0.06, 0.06);
        let tried = [Vector2::x()];
        // Beyond the contact-to-centroid distance the paper plans (3 cm here, below the
        // 4 cm cap): the parts moved apart (0.8) or the unit moved as one (1.0) add the
        // follow-up step; no evidence adds nothing, a retry its own step.
        for (last_match, retry, beyond) in [
            (0.8, 0, FOLLOW_UP_STEP),
            (1.0, 0, FOLLOW_UP_STEP),
            (0.0, 0, 0.0),
            (0.8, 1, RETRY_STEP),
        ] {
            let p = away_after(&target, &[&left], &tried, last_match, retry);
            let planned = (target.centroid - p.contact).norm();
            assert!(
                (p.motion - planned - beyond).abs() < 1e-9,
                "{last_match} {retry}: {p:?}"
            );
        }
    }

    #[test]
    fn a_boxed_in_target_is_pushed_from_its_freest_side() {
        let target = Footprint::rectangle(Point2::origin(), 0.04, 0.04);
        // Neighbours touch it all round, except for a 1 cm gap on the left: less than the
        // fingertips need, but the most room there is.
        let ring: Vec<Footprint> = [
            (-0.055, 0.0),
            (0.045, 0.0),
            (0.0, -0.045),
            (0.0, 0.045),
            (0.045, 0.045),
            (-0.045, 0.045),
            (0.045, -0.045),
            (-0.045, -0.045),
        ]
        .iter()
        .map(|&(x, y)| Footprint::rectangle(Point2::new(x, y), 0.05, 0.05))
        .collect();
        let others: Vec<&Footprint> = ring.iter().collect();
        let plan = PushPlanner::default()
            .plan(
                &target,
                ON_TABLE,
                &others,
                &table(),
                &action(Direction::Away),
                0,
            )
            .unwrap();
        assert!(plan.boxed_in, "{plan:?}");
        assert!(plan.direction.x > 0.8, "from the free left side: {plan:?}");
        assert!((plan.contact.x + 0.02).abs() < 1e-9, "{plan:?}");
        // The front face starts at the contact: no approach gap is left.
        let front = plan.start + plan.direction * 0.011;
        assert!((front - plan.contact).norm() < 1e-9, "{plan:?}");
    }

    #[test]
    fn a_free_contact_wins_over_a_boxed_in_one() {
        let target = Footprint::rectangle(Point2::origin(), 0.04, 0.04);
        // Boxed in on three sides, free on the right.
        let ring: Vec<Footprint> = [(-0.045, 0.0), (0.0, -0.045), (0.0, 0.045)]
            .iter()
            .map(|&(x, y)| Footprint::rectangle(Point2::new(x, y), 0.05, 0.05))
            .collect();
        let others: Vec<&Footprint> = ring.iter().collect();
        let plan = PushPlanner::default()
            .plan(
                &target,
                ON_TABLE,
                &others,
                &table(),
                &action(Direction::Away),
                0,
            )
            .unwrap();
        assert!(!plan.boxed_in, "{plan:?}");
        assert!(
            plan.direction.x < -0.5,
            "from the free right side: {plan:?}"
        );
    }

    #[test]
    fn a_target_outside_the_workspace_has_no_push() {
        let target = Footprint::rectangle(Point2::new(1.0, 1.0), 0.04, 0.04);
        let result = PushPlanner::default().plan(
            &target,
            ON_TABLE,
            &[],
            &table(),
            &action(Direction::Away),
            0,
        );
        assert!(
            matches!(result, Err(PlanError::NoFeasiblePush { .. })),
            "{result:?}"
        );
    }

    #[test]
    fn a_unit_at_the_edge_is_pushed_off_its_centre() {
        // A 2 cm item whose centroid is 0.5 mm nearer the edge than the fingertips may come
        // (the planner's 1 cm margin) and whose footprint reaches just past it: through the
        // centroid, a push along the edge starts too near it, one inwards starts outside,
        // and one outwards carries the footprint out.
        let target = Footprint::rectangle(Point2::new(0.0, -0.2405), 0.02, 0.02);
        let p = PushPlanner::default();
        let plan = p
            .plan(
                &target,
                ON_TABLE,
                &[],
                &table(),
                &action(Direction::Away),
                0,
            )
            .unwrap();
        let to_centroid = (target.centroid - plan.contact).normalize();
        let off = to_centroid.perp(&plan.direction).asin().to_degrees().abs();
        assert!(off > 10.0, "{off} deg off the centroid: {plan:?}");
        assert!(table().contains(plan.start, p.margin), "{plan:?}");
        for corner in &target.polygon {
            let moved = corner + plan.direction * plan.motion;
            assert!(
                moved.y >= corner.y.min(-0.25) - 1e-9,
                "{corner} to {moved}: {plan:?}"
            );
        }
    }

    #[test]
    fn an_item_on_another_is_pushed_over_the_lower_one() {
        // A 6 x 4 cm block 3 cm tall, a 1.2 cm dowel lying on it along its left side (the
        // pair is one unit). At the plain 2 cm the fingertips would push the block, which
        // carries the dowel.
        use crate::planning::layers::slab;
        let mut points = slab((0.0, 0.0), (0.06, 0.04), 0.03);
        points.retain(|p| p.x > -0.015);
        points.extend(slab((-0.022, 0.0), (0.015, 0.045), 0.042));
        let mut target = Footprint::rectangle(Point2::new(-0.00075, 0.0), 0.0615, 0.045);
        target.points = points;
        let heights = Heights {
            bottom: 0.0,
            top: 0.042,
        };
        let p = PushPlanner::default();
        let plan = |target: &Footprint, retry| {
            p.plan_retry(
                target,
                heights,
                &[],
                &table(),
                &action(Direction::Away),
                0,
                retry,
            )
            .unwrap()
        };
        let over = plan(&target, 0);
        assert!((over.height - 0.035).abs() < 1e-9, "{over:?}");
        // Away from the block's side, meeting the dowel's edge, not the block's.
        assert!(over.direction.x < 0.0, "{over:?}");
        let on_dowel = |c: Point2<f64>| (-0.03..=-0.0145).contains(&c.x) && c.y.abs() <= 0.023;
        assert!(on_dowel(over.contact), "{over:?}");
        // A retry of an unmoved push goes lower, as for any unit.
        assert!(plan(&target, 1).height <= 0.02);
        // The block alone is one layer: the plain height.
        target.points.retain(|q| q.z < 0.04);
        assert!((plan(&target, 0).height - 0.02).abs() < 1e-12);
    }

    #[test]
    fn the_fingertips_meet_the_target_below_its_top() {
        let p = PushPlanner::default();
        // A tube lying on the table, 1.8 cm high: pushed at 9 mm, not over its top at 2 cm.
        let low = Heights {
            bottom: 0.01,
            top: 0.018,
        };
        assert!((p.height(low, 0.02) - 0.009).abs() < 1e-12);
        // A tall item keeps the requested height.
        assert!((p.height(ON_TABLE, 0.02) - 0.02).abs() < 1e-12);
        // Never into the table.
        let flat = Heights {
            bottom: 0.0,
            top: 0.004,
        };
        assert_eq!(p.height(flat, 0.02), 0.005);
        // A mug resting on the pile, seen from 6 to 10 cm: pushed at its middle.
        let up = Heights {
            bottom: 0.06,
            top: 0.10,
        };
        assert!((p.height(up, 0.02) - 0.08).abs() < 1e-12);
        // A push that left its target where it was is tried lower, down to the lowest; the
        // mug on the pile stays at its middle.
        assert!((p.retry_height(ON_TABLE, 0.02, 1) - 0.01).abs() < 1e-12);
        assert!((p.retry_height(ON_TABLE, 0.02, 2) - 0.005).abs() < 1e-12);
        assert_eq!(p.retry_height(ON_TABLE, 0.02, 40), 0.005);
        assert!((p.retry_height(up, 0.02, 3) - 0.08).abs() < 1e-12);
        let target = Footprint::rectangle(Point2::origin(), 0.04, 0.04);
        let plan = p
            .plan(&target, low, &[], &table(), &action(Direction::Away), 0)
            .unwrap();
        assert!((plan.height - 0.009).abs() < 1e-12, "{plan:?}");
    }

    /// A 6 cm square footprint whose points fill only its right part (x from -5 mm), 4 cm
    /// high: the left part of the hull is empty space.
    fn half_filled() -> Footprint {
        let mut f = Footprint::rectangle(Point2::origin(), 0.06, 0.06);
        for i in 0..=35 {
            for j in 0..=60 {
                let (x, y) = (-0.005 + 0.001 * f64::from(i), -0.03 + 0.001 * f64::from(j));
                f.points.push(nalgebra::Point3::new(x, y, 0.04));
            }
        }
        f
    }

    #[test]
    fn the_fingertips_meet_the_first_points_on_their_path() {
        let p = PushPlanner::default();
        let f = half_filled();
        let (c, d) = (Point2::new(-0.03, 0.0), Vector2::new(1.0, 0.0));
        let reach = p.first_hit(&f, c, d, 0.03, 0.02).unwrap();
        assert!((reach - 0.025).abs() < 1e-9, "{reach}");
        // Points lower than the fingertips are passed over.
        assert_eq!(p.first_hit(&f, c, d, 0.03, 0.05), None);
        // A bare polygon is trusted.
        let bare = Footprint::rectangle(Point2::origin(), 0.06, 0.06);
        assert_eq!(p.first_hit(&bare, c, d, 0.03, 0.02), Some(0.0));
        // Planned pushes touch the points, not the empty part of the hull.
        for seed in 0..8 {
            let plan = p
                .plan(
                    &f,
                    ON_TABLE,
                    &[],
                    &table(),
                    &action(Direction::Random),
                    seed,
                )
                .unwrap();
            // Some point lies at the contact, across the fingertips' 2 cm front.
            let front = f.points.iter().any(|q| {
                let v = Point2::new(q.x, q.y) - plan.contact;
                let along = v.dot(&plan.direction);
                along.abs() < 0.002 && (v - plan.direction * along).norm() <= 0.01 + 1e-9
            });
            assert!(front, "{plan:?}");
        }
    }

    #[test]
    fn random_pushes_are_seeded() {
        let target = Footprint::rectangle(Point2::origin(), 0.06, 0.03);
        let p = PushPlanner::default();
        let a = p
            .plan(
                &target,
                ON_TABLE,
                &[],
                &table(),
                &action(Direction::Random),
                7,
            )
            .unwrap();
        let b = p
            .plan(
                &target,
                ON_TABLE,
                &[],
                &table(),
                &action(Direction::Random),
                7,
            )
            .unwrap();
        assert_eq!(a, b);
        let distinct: std::collections::BTreeSet<String> = (0..16)
            .map(|s| {
                format!(
                    "{:.3}",
                    p.plan(
                        &target,
                        ON_TABLE,
                        &[],
                        &table(),
                        &action(Direction::Random),
                        s
                    )
                    .unwrap()
                    .direction
                    .x
                )
            })
            .collect();
        assert!(distinct.len() > 2);
    }
}
