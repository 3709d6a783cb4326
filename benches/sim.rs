//! Simulator benchmarks: a 640 x 480 RGB-D render (whole, and reusing the last frame's
//! hits), pile settling and one push.
//!
//! `CARGO_TARGET_DIR=/work/target-sim cargo bench --bench sim`

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::{Point2, Vector2};
use pile::robot::sim::pile::build;
use pile::robot::sim::{Scene, SimRobot, camera};
use pile::robot::{PushCommand, Robot};

fn render(c: &mut Criterion) {
    for name in ["demo", "fig8a"] {
        let scene = Scene::load(format!("scenes/{name}.toml")).unwrap();
        let (mut world, _) = build(&scene).unwrap();
        // A whole frame: every ray cast.
        c.bench_function(&format!("render 640x480 {name}"), |b| {
            b.iter(|| black_box(camera::render(&world, 1)))
        });
        // The loop's next frame when nothing moved: every hit reused, the noise drawn afresh
        // (the floor of an observation; after a push, the pixels items that moved can reach
        // are recast on top of it).
        c.bench_function(&format!("render 640x480 {name} nothing moved"), |b| {
            b.iter(|| black_box(world.render_with_truth()))
        });
    }
}

fn settle(c: &mut Criterion) {
    let mut group = c.benchmark_group("pile");
    group.sample_size(10);
    for name in ["demo", "fig8a"] {
        let scene = Scene::load(format!("scenes/{name}.toml")).unwrap();
        group.bench_function(format!("drop and settle {name}"), |b| {
            b.iter(|| black_box(build(&scene).unwrap()))
        });
    }
    group.finish();
}

fn push(c: &mut Criterion) {
    let scene = Scene::load("scenes/demo.toml").unwrap();
    let mut group = c.benchmark_group("robot");
    group.sample_size(10);
    group.bench_function("one 4 cm push into demo pile", |b| {
        b.iter_batched(
            || SimRobot::new(scene.clone()).unwrap(),
            |mut robot| {
                let cmd = PushCommand {
                    start: Point2::new(-0.12, 0.0),
                    direction: Vector2::new(1.0, 0.0),
                    length: 0.12,
                    height: 0.015,
                };
                black_box(robot.push(&cmd).unwrap())
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

criterion_group!(benches, render, settle, push);
criterion_main!(benches);
