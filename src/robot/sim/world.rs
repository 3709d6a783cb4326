//! The simulated tabletop: a rapier3d world with a table, a floor and the scene's items.

use std::sync::Arc;

use rapier3d::prelude::*;

use super::SimError;
use super::assets::AssetCache;
use super::camera::Camera;
use super::hull;
use super::mesh::{RenderMesh, Surface};
use super::scene::{ItemSpec, Look, Scene, ShapeSpec};
use super::truth::{ItemId, ItemState};
use crate::robot::Workspace;

/// Physics step, seconds: small enough for 2 cm items and finger contacts.
pub const DT: f32 = 1.0 / 240.0;
/// Horizontal reach of the gripper around its tool point: half the palm's length and a
/// margin (see [`SimWorld::clear_above`]).
const REACH: f32 = 0.07;
/// Free space kept between the fingertips and the highest item within reach before a
/// push's descent and after its lift.
const CLEAR: f32 = 0.01;
const MIN_CLEAR: f32 = 0.02;
/// The descent's height before [`SimWorld::clear_above`]: 12 cm above the push.
const MAX_CLEAR: f32 = 0.12;
/// The table top is the plane z = 0 of the table frame; these are its bounds.
pub const TABLE_X: [f32; 2] = [-0.40, 0.50];
/// Table top y bounds (the arrangement area lies at negative y beside the workspace).
pub const TABLE_Y: [f32; 2] = [-0.70, 0.50];
/// Height of the floor below the table top.
pub const FLOOR_Z: f32 = -0.75;
/// Linear and angular damping while a pile is built: falling items lose energy quickly so
/// that round items do not roll out of the pile.
pub const BUILD_DAMPING: [f32; 2] = [0.5, 8.0];
/// Damping once the pile is built, during pushes and grasps.
pub const ACTION_DAMPING: [f32; 2] = [0.1, 1.0];
/// Rolling resistance coefficient of the items on the table and on each other (rolling
/// resistance force / normal force): a firm tabletop under household items. rapier has no
/// rolling resistance, so without it a pushed can or lemon rolls on until the damping
/// stops it, often off the workspace.
pub const ROLLING_RESISTANCE: f32 = 0.02;
/// Angular speed under which an item counts as resting, rad/s.
const REST_ANGVEL: f32 = 0.1;
/// Collider user data marking the gripper's bodies (items use their index + 1).
pub const GRIPPER_TAG: u128 = 1 << 100;

/// One item instance in the world.
#[derive(Debug, Clone)]
pub struct SimItem {
    /// Its id (index in `SimWorld::items`).
    pub id: ItemId,
    /// Scene name plus instance number.
    pub name: String,
    /// Rigid body.
    pub body: RigidBodyHandle,
    /// Render geometry in the body frame.
    pub mesh: Arc<RenderMesh>,
    /// Colour override and pattern.
    pub look: Look,
    /// Scoring state.
    pub state: ItemState,
}

/// The physical world of the simulator.
pub struct SimWorld {
    /// rapier's state.
    pub physics: PhysicsWorld,
    /// Items in scene order.
    pub items: Vec<SimItem>,
    /// The head camera.
    pub camera: Camera,
    /// The workspace that the pile must stay in.
    pub workspace: Workspace,
    /// Seed of the scene (noise, drop).
    pub seed: u64,
    /// Simulated physics time, seconds.
    pub time: f64,
    pub(crate) frame: u64,
    /// The last head-camera frame's rays (see [`super::camera::RenderCache`]).
    pub(crate) render_cache: super::camera::RenderCache,
    /// Whether rolling resistance acts (off while a pile is dropped: the build's heavy
    /// damping settles it; on for the robot's actions).
    pub rolling_resistance: bool,
}

impl SimWorld {
    /// An empty table with the camera of `scene` (no items yet).
    pub fn empty(scene: &Scene) -> SimWorld {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -9.81);
        physics.integration_parameters.dt = DT;
        // Items are centimetres in size: scale rapier's tolerances (default 1 m) down.
        physics.integration_parameters.length_unit = 0.2;
        physics.integration_parameters.num_solver_iterations = 8;
        let hx = (TABLE_X[1] - TABLE_X[0]) / 2.0;
        let hy = (TABLE_Y[1] - TABLE_Y[0]) / 2.0;
        let centre = Vector::new(
            (TABLE_X[0] + TABLE_X[1]) / 2.0,
            (TABLE_Y[0] + TABLE_Y[1]) / 2.0,
            -0.025,
        );
        physics.insert(
            RigidBodyBuilder::fixed().translation(centre),
            ColliderBuilder::cuboid(hx, hy, 0.025)
                .friction(0.6)
                .restitution(0.0),
        );
        physics.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, FLOOR_Z - 0.05)),
            ColliderBuilder::cuboid(5.0, 5.0, 0.05).friction(0.8),
        );
        SimWorld {
            physics,
            items: Vec::new(),
            camera: Camera::from_spec(&scene.camera),
            workspace: scene.workspace,
            seed: scene.seed,
            time: 0.0,
            frame: 0,
            render_cache: Default::default(),
            rolling_resistance: true,
        }
    }

    /// Adds one item as a dynamic body at `pose`; returns its id.
    pub fn add_item(
        &mut self,
        name: String,
        spec: &ItemSpec,
        mesh: Arc<RenderMesh>,
        pose: Pose,
    ) -> Result<ItemId, SimError> {
        let id = ItemId(self.items.len() as u16);
        let collider = collider_for(&spec.shape, &mesh)
            .mass(spec.mass as f32)
            .friction(spec.friction as f32)
            .restitution(0.05)
            .user_data(u128::from(id.0) + 1);
        let body = RigidBodyBuilder::dynamic()
            .pose(pose)
            .linear_damping(BUILD_DAMPING[0])
            .angular_damping(BUILD_DAMPING[1]);
        let (body, _) = self.physics.insert(body, collider);
        self.items.push(SimItem {
            id,
            name,
            body,
            mesh,
            look: spec.look,
            state: ItemState::InPile,
        });
        Ok(id)
    }

    /// Advances the physics by one step.
    pub fn step(&mut self) {
        if self.rolling_resistance {
            self.resist_rolling();
        }
        self.physics.step();
        self.time += f64::from(DT);
    }

    /// Rolling resistance, which rapier lacks: an item in contact with something rolls
    /// against a torque of `ROLLING_RESISTANCE` times its weight times its rolling radius
    /// (the height of its centre of mass above its lowest point), applied against its
    /// rolling (horizontal) angular velocity; a roll slower than one step of that torque
    /// stops. Spin about the vertical is left to the contact friction.
    fn resist_rolling(&mut self) {
        let g = -self.physics.gravity.z;
        for i in 0..self.items.len() {
            let handle = self.items[i].body;
            let body = &self.physics.bodies[handle];
            if body.is_sleeping() || !body.is_dynamic() {
                continue;
            }
            let w = body.angvel();
            let rolling = Vector::new(w.x, w.y, 0.0);
            let speed = rolling.length();
            // Slower than what counts as resting: left to the damping and to sleeping, so
            // that the resistance never keeps a resting pile busy. Tested first, as it is the
            // cheapest: most awake items do not roll, and the contact and AABB queries below
            // were a few per cent of a push.
            if speed < REST_ANGVEL {
                continue;
            }
            let touching = body.colliders().iter().any(|&c| {
                self.physics
                    .contact_pairs_with(c)
                    .any(|pair| pair.has_any_active_contact())
            });
            if !touching {
                continue;
            }
            let id = self.items[i].id;
            let radius = (self.center(id).z - self.bottom(id)).max(0.005);
            let body = &mut self.physics.bodies[handle];
            let impulse = ROLLING_RESISTANCE * body.mass() * g * radius * DT;
            // The most this impulse can slow the body (about its smallest inertia): when that
            // could stop or reverse the roll, stop it instead, so that a resting item does not
            // jitter back and forth and never sleep.
            let inertia = body.mass_properties().local_mprops.principal_inertia();
            let i_min = inertia.x.min(inertia.y).min(inertia.z).max(1e-9);
            if impulse / i_min >= speed {
                body.set_angvel(Vector::new(0.0, 0.0, w.z), false);
            } else {
                body.apply_torque_impulse(-rolling / speed * impulse, false);
            }
        }
    }

    /// Steps for `seconds` of simulated time.
    pub fn run(&mut self, seconds: f64) {
        let n = (seconds / f64::from(DT)).round() as usize;
        for _ in 0..n {
            self.step();
        }
    }

    /// Steps until every item rests (or `max_seconds` pass); true if it came to rest.
    pub fn settle(&mut self, max_seconds: f64) -> bool {
        let n = (max_seconds / f64::from(DT)).ceil() as usize;
        for i in 0..n {
            self.step();
            if i % 24 == 23 && self.at_rest() {
                return true;
            }
        }
        self.at_rest()
    }

    /// True when no item on the table moves faster than 5 mm/s or 0.1 rad/s.
    pub fn at_rest(&self) -> bool {
        self.items.iter().all(|it| {
            let b = &self.physics.bodies[it.body];
            b.is_sleeping() || (b.linvel().length() < 0.005 && b.angvel().length() < REST_ANGVEL)
        })
    }

    /// The current pose of an item's body.
    pub fn pose(&self, id: ItemId) -> Pose {
        *self.physics.bodies[self.items[id.0 as usize].body].position()
    }

    /// The item's centre of mass, table frame.
    pub fn center(&self, id: ItemId) -> Vector {
        self.physics.bodies[self.items[id.0 as usize].body].center_of_mass()
    }

    /// Highest point of the item's collider (its AABB top), table frame.
    pub fn top(&self, id: ItemId) -> f32 {
        let body = &self.physics.bodies[self.items[id.0 as usize].body];
        body.colliders()
            .iter()
            .map(|c| self.physics.colliders[*c].compute_aabb().maxs.z)
            .fold(f32::MIN, f32::max)
    }

    /// Lowest point of the item's collider, table frame.
    pub fn bottom(&self, id: ItemId) -> f32 {
        let body = &self.physics.bodies[self.items[id.0 as usize].body];
        body.colliders()
            .iter()
            .map(|c| self.physics.colliders[*c].compute_aabb().mins.z)
            .fold(f32::MAX, f32::min)
    }

    /// Moves an item by hand so that it rests on the table at (x, y) with the given yaw and
    /// its current tilt removed (for test set-ups and hand-made scenes); call `settle` after.
    pub fn place(&mut self, id: ItemId, x: f32, y: f32, yaw: f32) {
        self.place_above(id, x, y, yaw, 0.0);
    }

    /// [`place`](Self::place) with the item's lowest point `bottom` above the table (to
    /// stack it on another item); call `settle` after.
    pub fn place_above(&mut self, id: ItemId, x: f32, y: f32, yaw: f32, bottom: f32) {
        let body = self.items[id.0 as usize].body;
        // Rotating about z keeps the local z extent, so the local AABB gives the rest height.
        let z = self.physics.bodies[body]
            .colliders()
            .iter()
            .map(|c| {
                -self.physics.colliders[*c]
                    .shape()
                    .compute_local_aabb()
                    .mins
                    .z
            })
            .fold(0.0f32, f32::max);
        let pose = Pose::from_parts(
            Vector::new(x, y, z + bottom + 0.0005),
            Rotation::from_rotation_z(yaw),
        );
        let b = &mut self.physics.bodies[body];
        b.set_position(pose, true);
        b.set_linvel(Vector::ZERO, true);
        b.set_angvel(Vector::ZERO, true);
    }

    /// Sets the damping of every item (see [`BUILD_DAMPING`] and [`ACTION_DAMPING`]).
    pub fn set_damping(&mut self, [linear, angular]: [f32; 2]) {
        for it in &self.items {
            let b = &mut self.physics.bodies[it.body];
            b.set_linear_damping(linear);
            b.set_angular_damping(angular);
        }
    }

    /// Where a push's fingertips start their descent to height `h` at `at`, and end their
    /// lift: [`CLEAR`] above the highest item within the gripper's reach of `at` (at least
    /// [`MIN_CLEAR`] above `h`, at most [`MAX_CLEAR`]). The descent and lift through free
    /// space above that were 390 of a push's 630 steps, every item within reach awake and
    /// solved on each (issue 14); from this height the gripper meets what it met from 12 cm.
    pub fn clear_above(&self, at: Vector, h: f32) -> f32 {
        let top = self
            .items
            .iter()
            .filter(|it| it.state == ItemState::InPile)
            .filter(|it| {
                let c = self.physics.bodies[it.body].translation();
                (c.truncate() - at.truncate()).length() < REACH + it.mesh.radius
            })
            .map(|it| self.top(it.id))
            .fold(f32::NEG_INFINITY, f32::max);
        (top + CLEAR).clamp(h + MIN_CLEAR, h + MAX_CLEAR)
    }

    /// Wakes every item within `radius` of `point` (kinematic bodies pass through sleepers).
    pub fn wake_near(&mut self, point: Vector, radius: f32) {
        for it in &self.items {
            let b = &self.physics.bodies[it.body];
            if b.is_sleeping() && b.translation().distance(point) < radius + it.mesh.radius {
                self.physics.wake_up(it.body, true);
            }
        }
    }
}

/// Loads or generates the render mesh of an item kind; `None` for an absent optional mesh.
pub fn mesh_for(
    spec: &ItemSpec,
    cache: &mut AssetCache,
) -> Result<Option<Arc<RenderMesh>>, SimError> {
    let color = spec
        .look
        .color
        .map(super::material::unit_color)
        .unwrap_or([0.7, 0.7, 0.7]);
    let s = Surface::Color(color);
    Ok(Some(Arc::new(match &spec.shape {
        ShapeSpec::Box { size } => RenderMesh::cuboid(size.map(|x| x as f32), s),
        ShapeSpec::Cylinder { radius, height } => {
            RenderMesh::cylinder(*radius as f32, *height as f32, 32, s)
        }
        ShapeSpec::Sphere { radius } => RenderMesh::capsule(*radius as f32, 0.0, s),
        ShapeSpec::Capsule { radius, length } => {
            RenderMesh::capsule(*radius as f32, *length as f32, s)
        }
        ShapeSpec::Mesh {
            path,
            scale,
            rotate_deg,
            optional,
            collision,
        } => {
            if *optional && !path.is_file() {
                return Ok(None);
            }
            return cache
                .mesh(path, *scale, *rotate_deg, collision.as_deref())
                .map(Some);
        }
    })))
}

/// The collision shape: exact primitives where rapier handles them well, convex hulls for
/// cylinders (rapier issue #305: primitive cylinders sink into thin cuboids), capsules and
/// meshes, their faces cut to four corners so that an item rests on a face's whole extent
/// (see [`hull`]).
fn collider_for(shape: &ShapeSpec, mesh: &RenderMesh) -> ColliderBuilder {
    match shape {
        ShapeSpec::Box { size } => ColliderBuilder::cuboid(
            size[0] as f32 / 2.0,
            size[1] as f32 / 2.0,
            size[2] as f32 / 2.0,
        ),
        ShapeSpec::Sphere { radius } => ColliderBuilder::ball(*radius as f32),
        // Capsules as hulls too: a primitive capsule keeps rolling on the table at a steady
        // 1 rad/s whatever the damping, so it never settles.
        ShapeSpec::Mesh { .. } if !mesh.collision_parts.is_empty() => {
            let parts = mesh
                .collision_parts
                .iter()
                .filter_map(|p| SharedShape::convex_hull(&hull::square_faces(&hull_points(p))))
                .map(|s| (Pose::IDENTITY, s))
                .collect();
            ColliderBuilder::compound(parts)
        }
        ShapeSpec::Capsule { .. } | ShapeSpec::Cylinder { .. } | ShapeSpec::Mesh { .. } => {
            ColliderBuilder::convex_hull(&hull::square_faces(&hull_points(&mesh.positions)))
                .unwrap_or_else(|| {
                    // A degenerate (flat) mesh: fall back to its bounding sphere.
                    ColliderBuilder::ball(mesh.radius.max(0.005))
                })
        }
    }
}

/// The mesh vertices thinned to one per 4 mm cell: dense scans give hulls with hundreds of
/// tiny faces, on which resting contacts rock and never sleep.
fn hull_points(positions: &[Vector]) -> Vec<Vector> {
    let mut seen = std::collections::BTreeSet::new();
    positions
        .iter()
        .filter(|p| seen.insert((*p / 0.004).round().as_ivec3().to_array()))
        .copied()
        .collect()
}
