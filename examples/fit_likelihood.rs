//! Fits a likelihood model from synthetic pushes of real recorded clouds: a comparison for
//! the shipped `models/likelihood.toml`, which `pile train` fits from simulated pushes.
//!
//! For every object unit of the milk and mug scenes (real Kinect / stereo data), a seeded
//! series of pushes is synthesised with `perception::synth::move_unit`:
//! * single item: the unit moves rigidly, 0-4 cm on the table and up to +-10 degrees;
//! * several items: the unit is cut by a random vertical plane through its centroid and
//!   the two parts move by the same push plus a relative shift of 1-3 cm and up to
//!   +-15 degrees (two items shifting against each other).
//!
//! Every after frame gets Kinect-like depth noise (sigma = 1.5 mm x z^2, z in metres).
//! Each push is evaluated with the sparse module and the best transform's translation and
//! match fraction are histogrammed. Prints the TOML model on stdout.
//!
//! `cargo run --release --example fit_likelihood > out/real_clouds.toml`, then for example
//! `pile eval --model out/real_clouds.toml ...`.

use nalgebra::Vector3;
use pile::perception::likelihood::TrainingPush;
use pile::perception::synth::{Motion, move_unit, push_about};
use pile::perception::{
    EvaluateParams, LikelihoodModel, SegmentParams, Target, View, evaluate, load_observation,
    real_data_dir, segment,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = real_data_dir().ok_or("no real data (set PILE_REAL_DATA)")?;
    let pushes_per_unit: usize = std::env::args().nth(1).map_or(Ok(40), |s| s.parse())?;
    let mut rng = ChaCha8Rng::seed_from_u64(2012);
    let mut pushes = Vec::new();
    for file in [
        "milk_cartoon_all_small_clorox.pcd",
        "table_scene_mug_stereo_textured.pcd",
    ] {
        let obs = load_observation(&dir.join("pcl").join(file))?;
        let scene = segment(&obs, &SegmentParams::default())?;
        for unit in scene.units.iter().filter(|u| u.point_count() >= 2000) {
            for k in 0..2 * pushes_per_unit {
                let single = k % 2 == 0;
                let dist = rng.random_range(0.0..0.04);
                let dir = rng.random_range(0.0..std::f64::consts::TAU);
                let yaw = rng.random_range(-10f64..10.0).to_radians();
                let base = push_about(&unit.centroid, dist * dir.cos(), dist * dir.sin(), yaw);
                let motion = if single {
                    Motion::Rigid(base)
                } else {
                    let cut = rng.random_range(0.0..std::f64::consts::TAU);
                    let rel = rng.random_range(0.01..0.03);
                    let rdir = rng.random_range(0.0..std::f64::consts::TAU);
                    let ryaw = rng.random_range(-15f64..15.0).to_radians();
                    let extra =
                        push_about(&unit.centroid, rel * rdir.cos(), rel * rdir.sin(), ryaw);
                    Motion::Cut {
                        normal: Vector3::new(cut.cos(), cut.sin(), 0.0),
                        a: base,
                        b: extra * base,
                    }
                };
                let mut after = move_unit(&obs, &scene.table_from_camera, unit, &motion);
                add_depth_noise(&mut after, &mut rng);
                let after_scene = segment(&after, &SegmentParams::default())?;
                let ev = evaluate(
                    View {
                        observation: &obs,
                        scene: &scene,
                    },
                    View {
                        observation: &after,
                        scene: &after_scene,
                    },
                    Target::Unit(unit.id),
                    &EvaluateParams::default(),
                )?;
                let (Some(t), Some(b)) = (ev.translation(), ev.best()) else {
                    eprintln!(
                        "{file} unit {} push {k}: {} (no evidence)",
                        unit.id.0,
                        ev.topology.name()
                    );
                    continue;
                };
                eprintln!(
                    "{file} unit {} push {k}: single {single} true {dist:.3} m est {t:.3} m match {:.3}",
                    unit.id.0, b.match_fraction
                );
                pushes.push(TrainingPush {
                    translation: t,
                    match_fraction: b.match_fraction,
                    single,
                });
            }
        }
    }
    let model = LikelihoodModel::fit(&pushes, 0.01, 10, 1.0, (0.05, 20.0))?;
    eprintln!("{} training pushes", pushes.len());
    print!("{}", model.to_toml());
    Ok(())
}

/// Adds seeded Gaussian depth noise, sigma = 1.5 mm at 1 m growing with z squared.
fn add_depth_noise(obs: &mut pile::observation::Observation, rng: &mut ChaCha8Rng) {
    for z in obs.depth.iter_mut().filter(|z| z.is_finite()) {
        // Box-Muller.
        let (u1, u2): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random_range(0.0..1.0));
        let g = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        *z += (0.0015 * f64::from(*z).powi(2) * g) as f32;
    }
}
