//! Rolling resistance: rapier has none, so the simulator adds it. A rolling ball comes to
//! rest after a physically plausible distance instead of rolling on.

use std::path::Path;

use pile::robot::sim::{ItemId, Scene, SimRobot};
use rapier3d::prelude::Vector;

fn one_ball() -> SimRobot {
    let text = "seed = 5\n[pile]\nradius = 0.0\ntumble = false\n[camera]\nnoise = false\n\
                [[item]]\nshape = \"sphere\"\nradius = 0.03\ncolor = [200, 200, 0]\nmass = 0.1\n";
    let mut r = SimRobot::new(Scene::parse(text, Path::new("inline.toml")).unwrap()).unwrap();
    r.world_mut().place(ItemId(0), -0.2, 0.0, 0.0);
    assert!(r.world_mut().settle(2.0));
    r
}

#[test]
fn a_rolling_ball_stops() {
    let mut r = one_ball();
    let start = r.items()[0].position;
    // Rolling in +x at 0.3 m/s without slipping (v = w r).
    let w = r.world_mut();
    let body = &mut w.physics.bodies[w.items[0].body];
    body.set_linvel(Vector::new(0.3, 0.0, 0.0), true);
    body.set_angvel(Vector::new(0.0, 0.3 / 0.03, 0.0), true);
    w.run(0.5);
    let rolled = r.items()[0].position[0] - start[0];
    assert!(rolled > 0.05, "it rolls first: {rolled} m");
    // Rolling resistance C = 0.02 decelerates a rolling ball by C g / 1.4 = 0.14 m/s^2: it
    // stops after about 2 s and 0.3 m (the damping shortens that). Damping alone would leave
    // it rolling at several cm/s after 3 s.
    r.world_mut().run(2.5);
    let w = r.world();
    let body = &w.physics.bodies[w.items[0].body];
    assert!(
        body.linvel().length() < 0.005,
        "at rest after 3 s: {:?}",
        body.linvel()
    );
    let travelled = r.items()[0].position[0] - start[0];
    assert!(
        (0.1..0.4).contains(&travelled),
        "rolled {travelled} m before stopping"
    );
}

/// A cylinder dropped onto its cap from `seed`'s pose, settled.
fn one_jar(seed: u64) -> SimRobot {
    let text = format!(
        "seed = {seed}\n[pile]\nradius = 0.03\n[camera]\nnoise = false\n\
         [[item]]\nname = \"jar\"\nshape = \"cylinder\"\nradius = 0.022\nheight = 0.06\n\
         color = [160, 40, 40]\nmass = 0.07\n"
    );
    let mut r = SimRobot::new(Scene::parse(&text, Path::new("inline.toml")).unwrap()).unwrap();
    r.world_mut().settle(4.0);
    r
}

#[test]
fn a_cylinder_on_its_cap_stays_where_it_came_to_rest() {
    // parry's manifold takes four corners of the 24-corner cap, a sliver at one side of the
    // rim: before the hull's faces were cut to four corners (src/robot/sim/hull.rs) a jar
    // standing on its cap rocked and crept 3-4 mm a second forever (seed 2 here, like
    // val_heap_3's spice jar with seed 6).
    for seed in 1..=6 {
        let mut r = one_jar(seed);
        let before = r.items()[0].position;
        r.world_mut().run(2.0);
        let after = r.items()[0].position;
        let moved = (0..3)
            .map(|k| (after[k] - before[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(moved < 0.001, "seed {seed}: crept {moved} m in 2 s");
        assert!(r.world().at_rest(), "seed {seed}: not at rest");
    }
}
