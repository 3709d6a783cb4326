//! The push planner of Sec. IV: a straight push through a footprint boundary point toward the
//! centroid, in the direction with large forward and small backward clearance, so that the
//! target moves away from its neighbours.

use nalgebra::{Point2, Vector2};

use super::PlanError;
use super::geometry::{Bounds, Footprint, ray_polygon};
use crate::eval::{Direction, PushAction};

/// Settings of the push planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushPlanner {
    /// Boundary points sampled as candidate contacts.
    pub samples: usize,
    /// How far outside the boundary the fingertips start, metres.
    pub approach: f64,
    /// Room the closed fingertips need behind the contact, metres.
    pub gripper_clearance: f64,
    /// Shortest motion worth observing, metres (small units are pushed this far).
    pub min_length: f64,
    /// Margin to the workspace edge for the gripper path and the moved centroid, metres.
    pub margin: f64,
}

impl Default for PushPlanner {
    fn default() -> PushPlanner {
        PushPlanner {
            samples: 24,
            approach: 0.02,
            gripper_clearance: 0.012,
            min_length: 0.01,
            margin: 0.01,
        }
    }
}

/// A planned push, ready to become a robot command.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PushPlan {
    /// Where the fingertips start (outside the footprint).
    pub start: Point2<f64>,
    /// The boundary point the push goes through.
    pub contact: Point2<f64>,
    /// Unit direction of motion.
    pub direction: Vector2<f64>,
    /// Fingertip travel, metres: the approach plus the planned motion of the target.
    pub length: f64,
    /// Planned motion of the target: boundary-to-centroid distance, capped.
    pub motion: f64,
    /// Fingertip height above the table, metres.
    pub height: f64,
    /// Free distance ahead of the target along the push, metres.
    pub forward_clearance: f64,
    /// Free distance behind the contact, metres.
    pub backward_clearance: f64,
}

impl PushPlan {
    /// Where the fingertips stop.
    pub fn end(&self) -> Point2<f64> {
        self.start + self.direction * self.length
    }
}

struct Candidate {
    plan: PushPlan,
    score: f64,
}

impl PushPlanner {
    /// Plans `action` on `target` among the `others`, inside `workspace`. `seed` drives the
    /// `random` direction policy.
    pub fn plan(
        &self,
        target: &Footprint,
        others: &[&Footprint],
        workspace: &Bounds,
        action: &PushAction,
        seed: u64,
    ) -> Result<PushPlan, PlanError> {
        if target.polygon.len() < 3 {
            return Err(PlanError::DegenerateFootprint {
                points: target.polygon.len(),
            });
        }
        let mut candidates = Vec::new();
        for contact in target.boundary_samples(self.samples) {
            let to_centroid = target.centroid - contact;
            let distance = to_centroid.norm();
            if distance < 1e-6 {
                continue;
            }
            let direction = to_centroid / distance;
            // Small units still get a push worth observing.
            let motion = distance
                .min(action.max_length)
                .max(self.min_length.min(action.max_length));
            let forward = self.clearance(target, others, workspace, direction);
            let backward = self.clearance(target, others, workspace, -direction);
            // The fingertips start behind the contact, as far back as there is room.
            let room = ray_to_others(contact, -direction, others, workspace);
            let approach = self.approach.min(room - 0.5 * self.gripper_clearance);
            let start = contact - direction * approach;
            let moved = target.centroid + direction * motion;
            let feasible = room >= self.gripper_clearance
                && workspace.contains(start, self.margin)
                && workspace.contains(moved, self.margin)
                && workspace.contains(contact + direction * motion, self.margin);
            if !feasible {
                continue;
            }
            // Large forward clearance, small backward clearance: away from the neighbours.
            // Clearances beyond 10 cm count the same: the push is free either way.
            let score = forward.min(0.1) - backward.min(0.1);
            candidates.push(Candidate {
                plan: PushPlan {
                    start,
                    contact,
                    direction,
                    length: approach + motion,
                    motion,
                    height: action.height,
                    forward_clearance: forward,
                    backward_clearance: backward,
                },
                score,
            });
        }
        if candidates.is_empty() {
            return Err(PlanError::NoFeasiblePush {
                samples: self.samples,
            });
        }
        let chosen = match action.direction {
            Direction::Away => candidates
                .iter()
                .max_by(|a, b| a.score.total_cmp(&b.score))
                .expect("candidates"),
            Direction::Random => &candidates[(splitmix(seed) % candidates.len() as u64) as usize],
        };
        Ok(chosen.plan)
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
        }
    }

    fn table() -> Bounds {
        Bounds {
            min: Point2::new(-0.3, -0.25),
            max: Point2::new(0.3, 0.25),
        }
    }

    #[test]
    fn pushes_the_target_away_from_its_neighbour() {
        let target = Footprint::rectangle(Point2::new(0.0, 0.0), 0.06, 0.06);
        // A neighbour 2.5 cm to the left (negative x): room for the fingertips behind.
        let left = Footprint::rectangle(Point2::new(-0.085, 0.0), 0.06, 0.06);
        let plan = PushPlanner::default()
            .plan(&target, &[&left], &table(), &action(Direction::Away), 0)
            .unwrap();
        assert!(
            plan.direction.x > 0.7,
            "pushed away from the left neighbour: {plan:?}"
        );
        assert!(plan.backward_clearance < plan.forward_clearance);
        // Boundary to centroid is 3-4.2 cm on a 6 cm square; capped at 4 cm.
        assert!(plan.motion > 0.029 && plan.motion <= 0.04, "{plan:?}");
        assert!(plan.length > plan.motion && plan.length <= plan.motion + 0.02 + 1e-12);
        // The fingertips start between the two units, not inside the neighbour.
        assert!(plan.start.x > -0.055 && plan.start.x < -0.03, "{plan:?}");
    }

    #[test]
    fn the_length_is_capped_by_the_action() {
        let target = Footprint::rectangle(Point2::origin(), 0.2, 0.2);
        let mut a = action(Direction::Away);
        a.max_length = 0.015;
        let plan = PushPlanner::default()
            .plan(&target, &[], &table(), &a, 0)
            .unwrap();
        assert!((plan.motion - 0.015).abs() < 1e-12);
    }

    #[test]
    fn no_push_leaves_the_workspace() {
        // A target in the corner: every feasible push keeps the centroid inside.
        let target = Footprint::rectangle(Point2::new(0.27, 0.22), 0.04, 0.04);
        for seed in 0..20 {
            if let Ok(plan) = PushPlanner::default().plan(
                &target,
                &[],
                &table(),
                &action(Direction::Random),
                seed,
            ) {
                assert!(
                    table().contains(plan.start, 0.0) && table().contains(plan.end(), 0.0),
                    "{plan:?}"
                );
            }
        }
    }

    #[test]
    fn a_boxed_in_target_has_no_push() {
        let target = Footprint::rectangle(Point2::origin(), 0.04, 0.04);
        let ring: Vec<Footprint> = [
            (-0.045, 0.0),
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
        let result =
            PushPlanner::default().plan(&target, &others, &table(), &action(Direction::Away), 0);
        assert!(
            matches!(result, Err(PlanError::NoFeasiblePush { .. })),
            "{result:?}"
        );
    }

    #[test]
    fn random_pushes_are_seeded() {
        let target = Footprint::rectangle(Point2::origin(), 0.06, 0.03);
        let p = PushPlanner::default();
        let a = p
            .plan(&target, &[], &table(), &action(Direction::Random), 7)
            .unwrap();
        let b = p
            .plan(&target, &[], &table(), &action(Direction::Random), 7)
            .unwrap();
        assert_eq!(a, b);
        let distinct: std::collections::BTreeSet<String> = (0..16)
            .map(|s| {
                format!(
                    "{:.3}",
                    p.plan(&target, &[], &table(), &action(Direction::Random), s)
                        .unwrap()
                        .direction
                        .x
                )
            })
            .collect();
        assert!(distinct.len() > 2);
    }
}
