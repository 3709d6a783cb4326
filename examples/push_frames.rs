//! Writes the two observation frames the README's `pile compare` example reads:
//! `cargo run --example push_frames -- [OUT_DIR]` (default `examples/frames`) observes the
//! demo pile at 320 x 240, pushes it once, observes again, and saves both as TOML frames
//! (`before.toml`, `after.toml` with their PNGs).

use nalgebra::{Point2, Vector2};
use pile::perception::io::save_toml_frame;
use pile::robot::sim::{Scene, SimRobot};
use pile::robot::{PushCommand, Robot};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/frames".into());
    let out = std::path::Path::new(&out);
    std::fs::create_dir_all(out)?;
    let mut scene = Scene::load(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/demo.toml"))?;
    scene.camera.downscale = 2;
    let mut robot = SimRobot::new(scene)?;
    let before = robot.observe()?;
    robot.push(&PushCommand {
        start: Point2::new(-0.12, 0.0),
        direction: Vector2::new(1.0, 0.0),
        length: 0.1,
        height: 0.015,
    })?;
    let after = robot.observe()?;
    for (obs, name) in [(&before, "before"), (&after, "after")] {
        let path = save_toml_frame(obs, out, name)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
