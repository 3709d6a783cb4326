//! Physical grasps: a single item comes up alone, an empty grasp closes fully, two touching
//! boxes can come up together, thin and round items lying on the table are held, and a look
//! at the arrangement area sees what a grasp delivered.

use std::path::Path;

use nalgebra::Point3;
use pile::perception::{Placement, PlacementParams};
use pile::robot::sim::{ItemState, Scene, SimRobot};
use pile::robot::{GraspCommand, Robot};

fn robot(items: &str, radius: f64) -> SimRobot {
    let text = format!(
        "seed = 3\n[pile]\nradius = {radius}\ntumble = false\nsettle = 2.0\n[camera]\nnoise = false\n{items}"
    );
    SimRobot::new(Scene::parse(&text, Path::new("inline.toml")).unwrap()).unwrap()
}

const BOX: &str =
    "[[item]]\nshape = \"box\"\nsize = [0.05, 0.05, 0.05]\ncolor = [200, 0, 0]\nmass = 0.1\n";

fn grasp_at(x: f64, y: f64, yaw: f64) -> GraspCommand {
    GraspCommand {
        center: Point3::new(x, y, 0.01),
        yaw,
        opening: 0.085,
    }
}

#[test]
fn grasp_on_isolated_item_lifts_exactly_it() {
    let mut r = robot(BOX, 0.0);
    let w = r.world_mut();
    w.place(pile::robot::sim::ItemId(0), 0.05, -0.02, 0.0);
    assert!(w.settle(2.0));
    let report = r.grasp_and_place(&grasp_at(0.05, -0.02, 0.0)).unwrap();
    assert!(!report.fingers_closed_fully, "{report:?}");
    assert!((report.final_opening - 0.05).abs() < 0.01, "{report:?}");
    let truth = r.last_grasp().unwrap().clone();
    assert_eq!(truth.lifted.len(), 1, "{truth:?}");
    assert_eq!(truth.placed, truth.lifted);
    assert_eq!(r.items()[0].state, ItemState::Arranged { grasp: 1 });
    assert!(r.items_in_pile().is_empty());
}

#[test]
fn grasp_on_empty_table_closes_fully() {
    let mut r = robot(BOX, 0.0);
    let report = r.grasp_and_place(&grasp_at(0.15, 0.15, 0.4)).unwrap();
    assert!(report.fingers_closed_fully, "{report:?}");
    let truth = r.last_grasp().unwrap();
    assert!(
        truth.lifted.is_empty() && truth.placed.is_empty(),
        "{truth:?}"
    );
    assert_eq!(r.items()[0].state, ItemState::InPile);
}

#[test]
fn grasp_across_two_touching_boxes_lifts_both() {
    let two = BOX
        .replace("[0.05, 0.05, 0.05]", "[0.05, 0.035, 0.05]")
        .replace("mass = 0.1", "mass = 0.08\ncount = 2");
    let mut r = robot(&two, 0.0);
    let ids = r.items_in_pile();
    let w = r.world_mut();
    w.place(ids[0], 0.0, 0.0175, 0.0);
    w.place(ids[1], 0.0, -0.0175, 0.0);
    assert!(w.settle(2.0));
    // Fingers close along y, across both 3.5 cm boxes (7 cm together).
    let report = r
        .grasp_and_place(&grasp_at(0.0, 0.0, std::f64::consts::FRAC_PI_2))
        .unwrap();
    assert!(!report.fingers_closed_fully, "{report:?}");
    let truth = r.last_grasp().unwrap();
    assert_eq!(truth.lifted.len(), 2, "{truth:?} {:?}", r.items());
    assert_eq!(truth.placed.len(), 2, "{truth:?} {:?}", r.items());
}

#[test]
fn heavy_slippery_item_slips_out_and_the_fingers_close() {
    let heavy = BOX.replace("mass = 0.1", "mass = 4.0\nfriction = 0.0");
    let mut r = robot(&heavy, 0.0);
    let w = r.world_mut();
    w.place(pile::robot::sim::ItemId(0), 0.0, 0.05, 0.0);
    assert!(w.settle(2.0));
    let report = r.grasp_and_place(&grasp_at(0.0, 0.05, 0.0)).unwrap();
    assert!(report.fingers_closed_fully, "{report:?}");
    assert!(r.last_grasp().unwrap().lifted.is_empty());
    assert_eq!(r.items()[0].state, ItemState::InPile);
}

#[test]
fn grasping_into_the_demo_pile_stays_physical() {
    let mut r = SimRobot::from_file("scenes/demo.toml", None).unwrap();
    let total = r.items().len();
    for _ in 0..3 {
        // Grasp the highest item still in the pile, as a naive planner would.
        let target = r
            .items()
            .into_iter()
            .filter(|t| t.state == ItemState::InPile)
            .max_by(|a, b| a.position[2].total_cmp(&b.position[2]))
            .unwrap();
        let p = target.position;
        let report = r.grasp_and_place(&grasp_at(p[0], p[1], 0.0)).unwrap();
        let truth = r.last_grasp().unwrap().clone();
        // The finger signal and the ground truth agree on whether something was held.
        assert_eq!(
            report.fingers_closed_fully,
            truth.lifted.is_empty(),
            "{report:?} {truth:?}"
        );
        for t in r.items() {
            assert!(
                t.position[2] > -0.8 && t.position[2] < 0.5,
                "{t:?} flew off"
            );
        }
        assert_eq!(
            r.items_in_pile().len() + r.lost_items().len() + arranged(&r),
            total
        );
    }
    assert!(
        arranged(&r) >= 1,
        "three grasps on the pile delivered nothing: {:?}",
        r.items()
    );
    assert_eq!(r.clock().grasps, 3);
}

fn arranged(r: &SimRobot) -> usize {
    r.items()
        .iter()
        .filter(|t| matches!(t.state, ItemState::Arranged { .. }))
        .count()
}

/// Items 1.2-1.5 cm high lying on the table, grasped at the planner's lowest fingertip height
/// across their narrow axis, are lifted and delivered: with the stiff finger motors and
/// fingertips at 5 mm of before (issue 12, item 5), the crayon and the puck squirted out under
/// a fingertip or into the table, and most such grasps on the training heaps came up empty.
#[test]
fn thin_and_round_items_lying_down_are_held() {
    let lowest = pile::planning::GraspPlanner::default().min_height;
    for (name, item, yaw) in [
        (
            "crayon",
            "shape = \"capsule\"\nradius = 0.006\nlength = 0.07\nmass = 0.01\n",
            std::f64::consts::FRAC_PI_2,
        ),
        (
            "puck",
            "shape = \"cylinder\"\nradius = 0.03\nheight = 0.012\nmass = 0.04\n",
            0.0,
        ),
        (
            "matchbox",
            "shape = \"box\"\nsize = [0.055, 0.035, 0.015]\nmass = 0.03\n",
            std::f64::consts::FRAC_PI_2,
        ),
    ] {
        let mut r = robot(&format!("[[item]]\ncolor = [40, 160, 60]\n{item}"), 0.0);
        let w = r.world_mut();
        w.place(pile::robot::sim::ItemId(0), 0.03, 0.02, 0.0);
        if name == "crayon" {
            // A capsule stands along z: lay it along x, on its side.
            use rapier3d::prelude::{Pose, Rotation, Vector};
            let body = w.items[0].body;
            let lying = Pose::from_parts(
                Vector::new(0.03, 0.02, 0.0065),
                Rotation::from_rotation_y(std::f32::consts::FRAC_PI_2),
            );
            w.physics.bodies[body].set_position(lying, true);
        }
        w.settle(2.0);
        let c = r.items()[0].position;
        let command = GraspCommand {
            center: Point3::new(c[0], c[1], lowest),
            yaw,
            opening: 0.085,
        };
        let report = r.grasp_and_place(&command).unwrap();
        let truth = r.last_grasp().unwrap();
        assert_eq!(truth.placed.len(), 1, "{name}: {truth:?} {:?}", r.items());
        // The crayon is delivered, but the fingers read "closed fully" (1 mm) around it: the
        // finger signal misses it. The look at its slot sees it (issue 12, item 5).
        if name != "crayon" {
            assert!(!report.fingers_closed_fully, "{name}: counted: {report:?}");
        }
        let at = report.placed_at;
        let obs = r
            .look_at_placement(at)
            .unwrap()
            .expect("the simulator looks");
        let look = Placement::look(&obs, at, &PlacementParams::default()).unwrap();
        assert!(look.arrived(None), "{name}: not seen at {at:?}");
    }
}

/// An empty grasp brings nothing to its slot, and an item that was already at a slot at the
/// previous look is not counted again.
#[test]
fn a_look_at_the_arrangement_area_counts_only_what_arrived() {
    let params = PlacementParams::default();
    let mut r = robot(BOX, 0.0);
    r.world_mut()
        .place(pile::robot::sim::ItemId(0), 0.05, -0.02, 0.0);
    r.world_mut().settle(2.0);
    // Nothing at (-0.1, 0.1): the fingers close on air and nothing reaches slot 1.
    let empty = r.grasp_and_place(&grasp_at(-0.1, 0.1, 0.0)).unwrap();
    assert!(empty.fingers_closed_fully, "{empty:?}");
    let at = empty.placed_at;
    let obs = r.look_at_placement(at).unwrap().unwrap();
    let before = Placement::look(&obs, at, &params).unwrap();
    assert!(!before.arrived(None), "{:?}", before.scene.units.len());
    // The box reaches slot 2; a look sees it there, and a later look with that one as its
    // previous does not count it a second time.
    let full = r.grasp_and_place(&grasp_at(0.05, -0.02, 0.0)).unwrap();
    let at = full.placed_at;
    let obs = r.look_at_placement(at).unwrap().unwrap();
    let after = Placement::look(&obs, at, &params).unwrap();
    assert!(after.arrived(Some(&before)));
    assert!(!after.arrived(Some(&after)));
    // Each look is charged robot time, as long as an observation.
    assert_eq!(r.clock().looks, 2);
}
