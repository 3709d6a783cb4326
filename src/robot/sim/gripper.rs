//! A PR2-like parallel-jaw gripper: a kinematic palm and two dynamic fingers on prismatic
//! joints whose force-limited motors close them until they stop. Grasp outcomes are physical:
//! friction between the fingers and whatever they squeeze lifts it, or not.

use rapier3d::prelude::*;

use super::world::{DT, GRIPPER_TAG, SimWorld};

/// Largest inner finger distance, metres (PR2: about 9 cm).
pub const MAX_OPENING: f32 = 0.09;
/// Finger pad half-extents: across the closing axis (thickness), width, length.
const FINGER_HALF: [f32; 3] = [0.005, 0.011, 0.025];
/// Palm half-extents.
const PALM_HALF: [f32; 3] = [0.06, 0.02, 0.015];
/// Squeezing force of each finger motor, newtons.
const GRIP_FORCE: f32 = 10.0;
/// Stiffness (N/m) and damping (N s/m) of the finger motors' position control. A soft,
/// overdamped closure (time constant damping / stiffness = 0.2 s), like the PR2 gripper's
/// slow effort-limited close: with a stiffness of 3000 the fingers struck thin and light
/// items (a 1.2 cm crayon, a 1.2 cm puck) so hard that they squirted out under a fingertip
/// or into the table, and 60% of single-item grasps on the training and validation heaps
/// came up empty (issue 12, item 5; measured there, never on the test piles).
const MOTOR_STIFFNESS: f32 = 300.0;
const MOTOR_DAMPING: f32 = 60.0;
/// Below this inner distance the fingers count as fully closed (the paper's "counted" test).
pub const CLOSED_THRESHOLD: f32 = 0.003;
/// Items whose bounding sphere comes this near the tool point are woken on every step of a
/// motion (a kinematic body passes through sleeping ones): the palm's half-length and 3 cm.
/// Items beyond it move only through contacts with items that move, which rapier's islands
/// wake themselves. It was 15 cm, which kept the whole pile awake and solved through every
/// push (issue 14; the design heaps' figures did not change, docs/performance.md).
const WAKE_RADIUS: f32 = 0.09;
/// Where the gripper waits between actions: high above the table, out of the way.
const PARK: Vector = Vector::new(0.0, 0.0, 0.6);

/// The gripper's bodies and joints inside a [`SimWorld`].
#[derive(Debug, Clone)]
pub struct Gripper {
    /// Kinematic palm; its frame origin is the tool point between the fingertips.
    pub palm: RigidBodyHandle,
    /// Left (+x) and right (-x) fingers.
    pub fingers: [RigidBodyHandle; 2],
    joints: [ImpulseJointHandle; 2],
    colliders: Vec<ColliderHandle>,
    yaw: f32,
}

fn finger_offset(opening: f32) -> f32 {
    opening.clamp(0.0, MAX_OPENING) / 2.0 + FINGER_HALF[0]
}

impl Gripper {
    /// Adds a closed gripper, parked, to the world.
    pub fn new(world: &mut SimWorld) -> Gripper {
        let pw = &mut world.physics;
        let palm = pw.insert_body(RigidBodyBuilder::kinematic_position_based().translation(PARK));
        let palm_collider = ColliderBuilder::cuboid(PALM_HALF[0], PALM_HALF[1], PALM_HALF[2])
            .translation(Vector::new(0.0, 0.0, 2.0 * FINGER_HALF[2] + PALM_HALF[2]))
            .friction(0.5)
            .user_data(GRIPPER_TAG);
        let mut colliders = vec![pw.insert_collider(palm_collider, Some(palm))];
        let mut fingers = Vec::new();
        let mut joints = Vec::new();
        for sign in [1.0f32, -1.0] {
            let off = finger_offset(0.0);
            let body = RigidBodyBuilder::dynamic()
                .translation(PARK + Vector::new(sign * off, 0.0, FINGER_HALF[2]))
                .gravity_scale(0.0)
                .angular_damping(5.0)
                .ccd_enabled(true);
            let collider = ColliderBuilder::cuboid(FINGER_HALF[0], FINGER_HALF[1], FINGER_HALF[2])
                .mass(0.15)
                .friction(1.0)
                .user_data(GRIPPER_TAG);
            let (finger, c) = pw.insert(body, collider);
            colliders.push(c);
            let joint = PrismaticJointBuilder::new(Vector::new(sign, 0.0, 0.0))
                .local_anchor1(Vector::new(0.0, 0.0, FINGER_HALF[2]))
                .local_anchor2(Vector::ZERO)
                .limits([finger_offset(0.0) + 0.0005, finger_offset(MAX_OPENING)])
                .motor_model(MotorModel::ForceBased)
                .motor_position(off, MOTOR_STIFFNESS, MOTOR_DAMPING)
                .motor_max_force(GRIP_FORCE)
                .contacts_enabled(false);
            joints.push(pw.insert_impulse_joint(palm, finger, joint));
            fingers.push(finger);
        }
        Gripper {
            palm,
            fingers: [fingers[0], fingers[1]],
            joints: [joints[0], joints[1]],
            colliders,
            yaw: 0.0,
        }
    }

    /// Current tool point (between the fingertips), table frame.
    pub fn tool_point(&self, world: &SimWorld) -> Vector {
        world.physics.bodies[self.palm].translation()
    }

    /// Inner distance between the finger pads, measured from the finger bodies.
    pub fn opening(&self, world: &SimWorld) -> f32 {
        let b = &world.physics.bodies;
        let d = b[self.fingers[0]].translation() - b[self.fingers[1]].translation();
        let axis = b[self.palm].rotation() * Vector::X;
        (d.dot(axis).abs() - 2.0 * FINGER_HALF[0]).max(0.0)
    }

    /// Whether the finger signal reads "closed fully" (nothing between the pads).
    pub fn closed_fully(&self, world: &SimWorld) -> bool {
        self.opening(world) < CLOSED_THRESHOLD
    }

    /// Sets the motors' target opening (0 closes with the full grip force).
    pub fn command_opening(&self, world: &mut SimWorld, opening: f32) {
        for j in self.joints {
            if let Some(joint) = world.physics.impulse_joints.get_mut(j, true) {
                let target = if opening <= 0.0 {
                    0.0
                } else {
                    finger_offset(opening)
                };
                joint.data.set_motor_position(
                    JointAxis::LinX,
                    target,
                    MOTOR_STIFFNESS,
                    MOTOR_DAMPING,
                );
            }
        }
    }

    /// Moves the whole gripper instantly (through free space above the pile) to `tool` with
    /// `yaw`, fingers at `opening`.
    pub fn teleport(&mut self, world: &mut SimWorld, tool: Vector, yaw: f32, opening: f32) {
        self.yaw = yaw;
        let rot = Rotation::from_rotation_z(yaw);
        let pose = Pose::from_parts(tool, rot);
        let b = &mut world.physics.bodies;
        b[self.palm].set_position(pose, true);
        b[self.palm].set_next_kinematic_position(pose);
        for (i, sign) in [1.0f32, -1.0].into_iter().enumerate() {
            let local = Vector::new(sign * finger_offset(opening), 0.0, FINGER_HALF[2]);
            let f = &mut b[self.fingers[i]];
            f.set_position(Pose::from_parts(tool + rot * local, rot), true);
            f.set_linvel(Vector::ZERO, true);
            f.set_angvel(Vector::ZERO, true);
        }
        self.command_opening(world, opening);
    }

    /// Parks the gripper above the table with closed fingers.
    pub fn park(&mut self, world: &mut SimWorld) {
        self.teleport(world, PARK, 0.0, 0.0);
    }

    /// Moves the tool point in a straight line to `target` at `speed` m/s, stepping the
    /// physics; returns whether any gripper collider touched an item on the way.
    pub fn move_to(&mut self, world: &mut SimWorld, target: Vector, speed: f32) -> bool {
        let start = self.tool_point(world);
        let steps = ((start.distance(target) / (speed * DT)).ceil() as usize).max(1);
        let rot = Rotation::from_rotation_z(self.yaw);
        let mut touched = false;
        for i in 1..=steps {
            let p = start.lerp(target, i as f32 / steps as f32);
            world.physics.bodies[self.palm].set_next_kinematic_position(Pose::from_parts(p, rot));
            world.wake_near(p, WAKE_RADIUS);
            world.step();
            touched |= self.touching_item(world);
        }
        touched
    }

    /// Holds still for `seconds` (motors keep acting); returns whether it touched an item.
    pub fn wait(&mut self, world: &mut SimWorld, seconds: f32) -> bool {
        let p = self.tool_point(world);
        let mut touched = false;
        for _ in 0..(seconds / DT).ceil() as usize {
            world.wake_near(p, WAKE_RADIUS);
            world.step();
            touched |= self.touching_item(world);
        }
        touched
    }

    /// True if a gripper collider is in contact with an item right now.
    pub fn touching_item(&self, world: &SimWorld) -> bool {
        self.colliders.iter().any(|&c| {
            world.physics.contact_pairs_with(c).any(|pair| {
                let other = if pair.collider1 == c {
                    pair.collider2
                } else {
                    pair.collider1
                };
                let tag = world
                    .physics
                    .colliders
                    .get(other)
                    .map_or(0, |o| o.user_data);
                tag != 0 && tag != GRIPPER_TAG && pair.has_any_active_contact()
            })
        })
    }
}
