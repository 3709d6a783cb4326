//! [`SimRobot`]: the simulator behind the [`Robot`] trait, with ground truth for scoring.

use std::collections::BTreeSet;
use std::path::Path;

use nalgebra::Point2;
use rapier3d::prelude::Vector;

use super::gripper::{Gripper, MAX_OPENING};
use super::pile::{self, PileReport};
use super::truth::{GraspTruth, InstanceImage, ItemId, ItemState, ItemTruth, LostReason};
use super::{ActionTimes, RobotClock, Scene, SimError, SimWorld};
use crate::observation::Observation;
use crate::robot::{
    GraspCommand, GraspReport, GroundTruth, PushCommand, PushReport, Robot, RobotError, Workspace,
};

/// Arrangement area beside the workspace (table frame): x range, y range.
pub const ARRANGEMENT: [[f32; 2]; 2] = [[-0.33, 0.33], [-0.68, -0.33]];
/// Noise frames of the looks at the arrangement area start here, far from the pile's.
const LOOK_FRAMES: u64 = 1 << 40;
/// Height of the tool point while carrying and before descending.
const CARRY_Z: f32 = 0.20;
/// Lowest the fingertips go above the table, metres: the pads must reach below the middle
/// of a 1.2 cm item, or a squeeze tilts it out under a fingertip.
const MIN_FINGERTIP_HEIGHT: f32 = 0.001;
/// Gripper speeds, m/s: approach and lift; pushing (slow, as on the PR2); carrying.
const APPROACH_SPEED: f32 = 0.15;
const PUSH_SPEED: f32 = 0.05;
const CARRY_SPEED: f32 = 0.35;

/// The simulated robot: a settled pile, a head camera, a PR2-like gripper and a clock.
pub struct SimRobot {
    world: SimWorld,
    gripper: Gripper,
    scene: Scene,
    times: ActionTimes,
    clock: RobotClock,
    pile: PileReport,
    last_grasp: Option<GraspTruth>,
    /// Instance ids of the last observation, for scoring.
    last_instances: Option<InstanceImage>,
}

impl SimRobot {
    /// Builds the scene's pile and a parked gripper.
    pub fn new(scene: Scene) -> Result<SimRobot, SimError> {
        let (mut world, pile) = pile::build(&scene)?;
        let gripper = Gripper::new(&mut world);
        Ok(SimRobot {
            world,
            gripper,
            times: scene.timing,
            scene,
            clock: RobotClock::default(),
            pile,
            last_grasp: None,
            last_instances: None,
        })
    }

    /// Loads a scene file (optionally with another seed) and builds it.
    pub fn from_file(path: impl AsRef<Path>, seed: Option<u64>) -> Result<SimRobot, SimError> {
        let mut scene = Scene::load(path)?;
        if let Some(s) = seed {
            scene.seed = s;
        }
        SimRobot::new(scene)
    }

    /// The scene this robot was built from.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// How the pile was built.
    pub fn pile_report(&self) -> &PileReport {
        &self.pile
    }

    /// The physical world (read-only: for inspection and tests).
    pub fn world(&self) -> &SimWorld {
        &self.world
    }

    /// The physical world, mutable: for test set-ups that place items by hand.
    pub fn world_mut(&mut self) -> &mut SimWorld {
        &mut self.world
    }

    /// Action counts and robot time.
    pub fn clock(&self) -> &RobotClock {
        &self.clock
    }

    /// Ground truth of every item: position and scoring state.
    pub fn items(&self) -> Vec<ItemTruth> {
        self.world
            .items
            .iter()
            .map(|it| {
                let c = self.world.center(it.id);
                ItemTruth {
                    id: it.id,
                    name: it.name.clone(),
                    position: [c.x, c.y, c.z].map(f64::from),
                    state: it.state,
                }
            })
            .collect()
    }

    /// Items still in the pile.
    pub fn items_in_pile(&self) -> Vec<ItemId> {
        self.ids_where(|s| s == ItemState::InPile)
    }

    /// Items lost so far (Table I, vii).
    pub fn lost_items(&self) -> Vec<ItemId> {
        self.ids_where(|s| matches!(s, ItemState::Lost(_)))
    }

    /// What physically happened in the last grasp-and-place.
    pub fn last_grasp(&self) -> Option<&GraspTruth> {
        self.last_grasp.as_ref()
    }

    /// [`Robot::observe`] plus the instance ids of the same frame (for scoring the outcome of
    /// the next grasp against what perception saw); charges one observation.
    pub fn observe_with_truth(&mut self) -> (Observation, InstanceImage) {
        self.clock.observe(&self.times);
        self.render_with_truth()
    }

    /// A noise-free picture of the arrangement area from above (the paper's Fig. 8), without
    /// charging robot time or advancing the observation sequence.
    pub fn render_arrangement(&mut self) -> image::RgbImage {
        let intrinsics = crate::observation::Intrinsics::KINECT_V1;
        let obs = self.render_from(arrangement_camera(intrinsics, false), u64::MAX);
        image::RgbImage::from_fn(intrinsics.width, intrinsics.height, |u, v| {
            image::Rgb(obs.rgb[obs.index(u, v)])
        })
    }

    /// Renders the world from `camera` instead of the head camera's usual view, with the
    /// noise of frame `frame`, leaving the observation sequence as it was.
    fn render_from(&mut self, camera: super::Camera, frame: u64) -> Observation {
        let saved = std::mem::replace(&mut self.world.camera, camera);
        let (obs, _) = super::camera::render(&self.world, frame);
        self.world.camera = saved;
        obs
    }

    /// Renders a frame with its instance ids without charging robot time (for evaluation).
    pub fn render_with_truth(&mut self) -> (Observation, InstanceImage) {
        let (mut obs, ids) = self.world.render_with_truth();
        obs.stamp = self.clock.elapsed;
        (obs, ids)
    }

    fn ids_where(&self, f: impl Fn(ItemState) -> bool) -> Vec<ItemId> {
        self.world
            .items
            .iter()
            .filter(|it| f(it.state))
            .map(|it| it.id)
            .collect()
    }

    /// Centre of the `k`-th arrangement slot (0-based): a 6 x 2 grid, then offset rows.
    pub fn arrangement_slot(k: usize) -> Point2<f64> {
        let (col, row, layer) = (k % 6, (k / 6) % 2, k / 12);
        Point2::new(
            -0.25 + 0.1 * col as f64 + 0.05 * (layer % 2) as f64,
            -0.43 - 0.13 * row as f64,
        )
    }

    /// Re-classifies every item still in the pile after an action; `lifted` are the items a
    /// grasp lifted, `grasp` its 1-based number. Returns (placed, newly lost).
    fn update_states(
        &mut self,
        lifted: &[ItemId],
        grasp: Option<u32>,
    ) -> (Vec<ItemId>, Vec<ItemId>) {
        let (mut placed, mut lost) = (Vec::new(), Vec::new());
        let ws = self.world.workspace;
        for i in 0..self.world.items.len() {
            let id = self.world.items[i].id;
            if self.world.items[i].state != ItemState::InPile {
                continue;
            }
            let c = self.world.center(id);
            let in_arrangement = (ARRANGEMENT[0][0]..=ARRANGEMENT[0][1]).contains(&c.x)
                && (ARRANGEMENT[1][0]..=ARRANGEMENT[1][1]).contains(&c.y)
                && c.z > -0.05;
            let was_lifted = lifted.contains(&id);
            let new_state = if c.z < -0.05 {
                Some(ItemState::Lost(if was_lifted {
                    LostReason::DroppedInTransit
                } else {
                    LostReason::FellOffTable
                }))
            } else if in_arrangement && was_lifted {
                grasp.map(|g| ItemState::Arranged { grasp: g })
            } else if !ws.contains_xy(&Point2::new(f64::from(c.x), f64::from(c.y))) {
                Some(ItemState::Lost(if was_lifted {
                    LostReason::DroppedInTransit
                } else {
                    LostReason::LeftWorkspace
                }))
            } else if !self.world.camera.sees(c) {
                Some(ItemState::Lost(LostReason::OutOfView))
            } else {
                None
            };
            match new_state {
                Some(s @ ItemState::Arranged { .. }) => {
                    self.world.items[i].state = s;
                    placed.push(id);
                }
                Some(s) => {
                    self.world.items[i].state = s;
                    lost.push(id);
                }
                None => {}
            }
        }
        (placed, lost)
    }

    /// Items the gripper holds up at the top of the lift: off the table and reaching up to
    /// the fingers (items merely resting high on the pile do not reach that far).
    fn lifted_items(&self) -> Vec<ItemId> {
        let tool = self.gripper.tool_point(&self.world);
        self.world
            .items
            .iter()
            .filter(|it| it.state == ItemState::InPile)
            .map(|it| it.id)
            .filter(|&id| {
                let c = self.world.center(id);
                let near = Vector::new(c.x - tool.x, c.y - tool.y, 0.0).length() < 0.15;
                near && self.world.bottom(id) > 0.03 && self.world.top(id) > tool.z - 0.04
            })
            .collect()
    }
}

impl Robot for SimRobot {
    fn observe(&mut self) -> Result<Observation, RobotError> {
        let (obs, ids) = self.observe_with_truth();
        self.last_instances = Some(ids);
        Ok(obs)
    }

    fn push(&mut self, command: &PushCommand) -> Result<PushReport, RobotError> {
        command.validate(&self.world.workspace)?;
        let d = command.direction.normalize();
        let (s, e, h) = (
            command.start,
            command.end(),
            command.height.max(0.003) as f32,
        );
        // The closing axis is across the push so the closed fingertips form a 2 cm pusher.
        let yaw = (d.y.atan2(d.x) + std::f64::consts::FRAC_PI_2) as f32;
        let (s, e) = (
            Vector::new(s.x as f32, s.y as f32, h),
            Vector::new(e.x as f32, e.y as f32, h),
        );
        let w = &mut self.world;
        self.gripper
            .teleport(w, s.with_z(w.clear_above(s, h)), yaw, 0.0);
        let mut contact = self.gripper.move_to(w, s, APPROACH_SPEED);
        contact |= self.gripper.move_to(w, e, PUSH_SPEED);
        let up = e.with_z(w.clear_above(e, h));
        contact |= self.gripper.move_to(w, up, APPROACH_SPEED);
        self.gripper.park(w);
        // Until what was pushed rests (a rolled item takes a moment), as the robot would wait.
        w.settle(2.0);
        self.update_states(&[], None);
        Ok(PushReport {
            contact,
            duration: self.clock.push(&self.times),
        })
    }

    fn grasp_and_place(&mut self, command: &GraspCommand) -> Result<GraspReport, RobotError> {
        command.validate(&self.world.workspace, f64::from(MAX_OPENING))?;
        let c = command.center;
        let (x, y, z) = (
            c.x as f32,
            c.y as f32,
            (c.z as f32).max(MIN_FINGERTIP_HEIGHT),
        );
        let slot = SimRobot::arrangement_slot(self.clock.grasps as usize);
        let w = &mut self.world;
        let g = &mut self.gripper;
        g.teleport(
            w,
            Vector::new(x, y, CARRY_Z),
            command.yaw as f32,
            command.opening as f32,
        );
        g.wait(w, 0.1);
        g.move_to(w, Vector::new(x, y, z), APPROACH_SPEED);
        g.command_opening(w, 0.0);
        g.wait(w, 0.6);
        g.move_to(w, Vector::new(x, y, CARRY_Z), APPROACH_SPEED * 0.7);
        g.wait(w, 0.2);
        let final_opening = f64::from(g.opening(w));
        let fingers_closed_fully = g.closed_fully(w);
        let lifted = self.lifted_items();
        let (w, g) = (&mut self.world, &mut self.gripper);
        let (sx, sy) = (slot.x as f32, slot.y as f32);
        g.move_to(w, Vector::new(sx, sy, CARRY_Z), CARRY_SPEED);
        g.move_to(w, Vector::new(sx, sy, 0.07), APPROACH_SPEED);
        g.command_opening(w, MAX_OPENING);
        g.wait(w, 0.4);
        g.move_to(w, Vector::new(sx, sy, CARRY_Z), APPROACH_SPEED);
        g.park(w);
        w.settle(1.0);
        let duration = self.clock.grasp(&self.times);
        let (placed, lost) = self.update_states(&lifted, Some(self.clock.grasps));
        self.last_grasp = Some(GraspTruth {
            lifted,
            placed,
            lost,
        });
        Ok(GraspReport {
            fingers_closed_fully,
            final_opening,
            placed_at: slot,
            duration,
        })
    }

    /// The head turns to the arrangement area and takes one frame (charged as an
    /// observation). Its noise comes from a sequence of its own, so a look never changes the
    /// noise of the pile's observations.
    fn look_at_placement(&mut self, _at: Point2<f64>) -> Result<Option<Observation>, RobotError> {
        let camera = &self.world.camera;
        let camera = arrangement_camera(camera.intrinsics, camera.noise);
        self.clock.look(&self.times);
        let frame = LOOK_FRAMES + u64::from(self.clock.looks);
        let mut obs = self.render_from(camera, frame);
        obs.stamp = self.clock.elapsed;
        Ok(Some(obs))
    }

    fn workspace(&self) -> Workspace {
        self.world.workspace
    }

    fn max_opening(&self) -> f64 {
        f64::from(MAX_OPENING)
    }

    fn elapsed(&self) -> f64 {
        self.clock.elapsed
    }

    fn ground_truth(&self) -> Option<&dyn GroundTruth> {
        Some(self)
    }
}

impl GroundTruth for SimRobot {
    fn item_count(&self) -> usize {
        self.world.items.len()
    }

    fn items_in_pixels(&self, pixels: &[u32], min_fraction: f64) -> BTreeSet<u32> {
        let Some(ids) = &self.last_instances else {
            return BTreeSet::new();
        };
        let mut counts = std::collections::BTreeMap::<u16, usize>::new();
        for &p in pixels {
            if let Some(&k) = ids.ids.get(p as usize)
                && k > 0
            {
                *counts.entry(k - 1).or_default() += 1;
            }
        }
        let need = (pixels.len() as f64 * min_fraction).max(1.0);
        counts
            .into_iter()
            .filter(|&(_, n)| n as f64 >= need)
            .map(|(k, _)| u32::from(k))
            .collect()
    }

    fn last_grasp_placed(&self) -> BTreeSet<u32> {
        self.last_grasp
            .iter()
            .flat_map(|g| g.placed.iter().map(|i| u32::from(i.0)))
            .collect()
    }

    fn lost_items(&self) -> BTreeSet<u32> {
        SimRobot::lost_items(self)
            .iter()
            .map(|i| u32::from(i.0))
            .collect()
    }
}

/// The head camera turned down to the arrangement area (the view of Fig. 8).
fn arrangement_camera(intrinsics: crate::observation::Intrinsics, noise: bool) -> super::Camera {
    let eye = Vector::new(0.05, -0.28, 0.8);
    let target = Vector::new(0.05, -0.50, 0.0);
    super::Camera::looking(eye, target, intrinsics, noise)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn items_are_classified_after_a_grasp() {
        let text = "[pile]\nradius = 0.0\ntumble = false\n[[item]]\nshape = \"box\"\n\
                    size = [0.04, 0.04, 0.04]\ncolor = [9, 9, 9]\ncount = 4\n";
        let scene = Scene::parse(text, Path::new("inline.toml")).unwrap();
        let mut r = SimRobot::new(scene).unwrap();
        let ids = r.items_in_pile();
        let w = r.world_mut();
        w.place(ids[0], 0.0, -0.5, 0.0); // delivered to the arrangement area
        w.place(ids[1], 0.36, 0.0, 0.0); // pushed off the workspace, still on the table
        w.place(ids[2], 0.0, -0.29, 0.0); // lifted, then dropped short of the area
        w.place(ids[3], 0.05, 0.05, 0.0); // still in the pile
        w.settle(1.0);
        let (placed, lost) = r.update_states(&[ids[0], ids[2]], Some(1));
        assert_eq!(placed, vec![ids[0]]);
        assert_eq!(lost, vec![ids[1], ids[2]]);
        let states: Vec<ItemState> = r.items().iter().map(|t| t.state).collect();
        assert_eq!(
            states,
            [
                ItemState::Arranged { grasp: 1 },
                ItemState::Lost(LostReason::LeftWorkspace),
                ItemState::Lost(LostReason::DroppedInTransit),
                ItemState::InPile,
            ]
        );
    }
}
