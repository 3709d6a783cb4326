//! Times repeated renders of a scene: `cargo run --release --example render_timing -- SCENE N`.

use std::time::Instant;

use pile::robot::sim::Scene;
use pile::robot::sim::pile::build;

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "scenes/demo.toml".into());
    let n: usize = args
        .next()
        .map_or(20, |s| s.parse().expect("N must be a number"));
    let scene = Scene::load(&path).expect("scene loads");
    let (mut world, _) = build(&scene).expect("pile builds");
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(world.render_with_truth());
    }
    let ms = t.elapsed().as_secs_f64() * 1e3 / n as f64;
    println!("{path}: {ms:.1} ms per 640x480 frame over {n} frames");
}
