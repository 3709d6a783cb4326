//! Making a pile: items are dropped one by one into a small disc so that they touch and
//! overlap, then the pile settles. Every random choice comes from the scene's seed.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::{Pose, Rotation, Vector};

use super::SimError;
use super::assets::AssetCache;
use super::scene::Scene;
use super::world::{SimWorld, mesh_for};

/// What building the pile did.
#[derive(Debug, Clone, PartialEq)]
pub struct PileReport {
    /// Items dropped.
    pub dropped: usize,
    /// Optional items skipped because their mesh file is absent.
    pub skipped: Vec<String>,
    /// Whether the pile came to rest within the scene's settling time.
    pub settled: bool,
    /// Simulated seconds spent dropping and settling.
    pub sim_seconds: f64,
}

/// Builds the world of `scene`: the table, then the pile dropped and settled.
pub fn build(scene: &Scene) -> Result<(SimWorld, PileReport), SimError> {
    let mut world = SimWorld::empty(scene);
    world.rolling_resistance = false;
    let mut cache = AssetCache::default();
    let mut rng = ChaCha8Rng::seed_from_u64(scene.seed);
    let mut instances = Vec::new();
    let mut skipped = Vec::new();
    for spec in &scene.items {
        let Some(mesh) = mesh_for(spec, &mut cache)? else {
            skipped.push(spec.name.clone());
            continue;
        };
        for k in 0..spec.count {
            let name = if spec.count > 1 {
                format!("{} #{}", spec.name, k + 1)
            } else {
                spec.name.clone()
            };
            instances.push((name, spec, mesh.clone()));
        }
    }
    // Drop order is random too, so that the same items make different piles per seed.
    instances.shuffle(&mut rng);
    let p = &scene.pile;
    for (name, spec, mesh) in instances {
        let r = p.radius * rng.random::<f64>().sqrt();
        let a = rng.random::<f64>() * std::f64::consts::TAU;
        let (x, y) = (p.center[0] + r * a.cos(), p.center[1] + r * a.sin());
        let rotation = if p.tumble {
            random_rotation(&mut rng)
        } else {
            Rotation::from_rotation_z(rng.random::<f32>() * std::f32::consts::TAU)
        };
        let top = (0..world.items.len())
            .map(|i| world.top(super::truth::ItemId(i as u16)))
            .fold(0.0f32, f32::max);
        let z = top + p.drop_clearance as f32 + mesh.radius;
        let pose = Pose::from_parts(Vector::new(x as f32, y as f32, z), rotation);
        world.add_item(name, spec, mesh, pose)?;
        world.run(p.interval);
    }
    let settled = world.settle(p.settle);
    world.set_damping(super::world::ACTION_DAMPING);
    world.rolling_resistance = true;
    let report = PileReport {
        dropped: world.items.len(),
        skipped,
        settled,
        sim_seconds: world.time,
    };
    Ok((world, report))
}

/// A uniformly random rotation (Shoemake's method).
fn random_rotation(rng: &mut ChaCha8Rng) -> Rotation {
    let (u1, u2, u3): (f32, f32, f32) = (rng.random(), rng.random(), rng.random());
    let tau = std::f32::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    Rotation::from_xyzw(
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
        b * (tau * u3).cos(),
    )
    .normalize()
}
