//! Pushes: a commanded 3 cm push moves an isolated box 2-4 cm; a push off the table loses
//! the item; the workspace guard refuses pushes that leave the workspace.

use std::path::Path;

use nalgebra::{Point2, Vector2};
use pile::robot::sim::{ItemId, ItemState, LostReason, Scene, SimRobot};
use pile::robot::{PushCommand, Robot, RobotError};

fn one_box() -> SimRobot {
    let text = "seed = 5\n[pile]\nradius = 0.0\ntumble = false\n[camera]\nnoise = false\n\
                [timing]\npush = 7.5\n\
                [[item]]\nshape = \"box\"\nsize = [0.05, 0.05, 0.04]\ncolor = [0, 0, 200]\nmass = 0.1\n";
    let mut r = SimRobot::new(Scene::parse(text, Path::new("inline.toml")).unwrap()).unwrap();
    r.world_mut().place(ItemId(0), 0.0, 0.0, 0.0);
    assert!(r.world_mut().settle(2.0));
    r
}

fn xy(r: &SimRobot) -> Point2<f64> {
    let p = r.items()[0].position;
    Point2::new(p[0], p[1])
}

#[test]
fn three_cm_push_moves_an_isolated_box_two_to_four_cm() {
    let mut r = one_box();
    let before = xy(&r);
    // The closed fingertips are 2.2 cm deep along the push: starting with their centre at
    // x = -4.6 cm leaves a 1 cm gap to the box's face at -2.5 cm, so 3 cm of the 4 cm push
    // are in contact.
    let report = r
        .push(&PushCommand {
            start: Point2::new(-0.046, 0.0),
            direction: Vector2::new(1.0, 0.0),
            length: 0.04,
            height: 0.015,
        })
        .unwrap();
    assert!(report.contact);
    let moved = xy(&r) - before;
    assert!((0.02..=0.04).contains(&moved.x), "moved {moved:?}");
    assert!(moved.y.abs() < 0.01, "moved {moved:?}");
    assert_eq!(r.items()[0].state, ItemState::InPile);
    assert_eq!(r.clock().pushes, 1);
    assert_eq!(
        report.duration, 7.5,
        "the scene's [timing] sets the robot time of a push"
    );
    assert_eq!(r.elapsed(), 7.5);
}

#[test]
fn push_that_misses_reports_no_contact_and_moves_nothing() {
    let mut r = one_box();
    let before = xy(&r);
    let report = r
        .push(&PushCommand {
            start: Point2::new(-0.1, 0.15),
            direction: Vector2::new(1.0, 0.0),
            length: 0.1,
            height: 0.015,
        })
        .unwrap();
    assert!(!report.contact);
    assert!((xy(&r) - before).norm() < 1e-3);
}

#[test]
fn item_pushed_off_the_table_is_lost() {
    let mut r = one_box();
    // Put the box at the workspace edge next to the table's far end and push it over.
    r.world_mut().place(ItemId(0), 0.27, 0.0, 0.0);
    assert!(r.world_mut().settle(2.0));
    r.world_mut().workspace.x_max = 0.6;
    r.push(&PushCommand {
        start: Point2::new(0.235, 0.0),
        direction: Vector2::new(1.0, 0.0),
        length: 0.28,
        height: 0.015,
    })
    .unwrap();
    let state = r.items()[0].state;
    assert!(
        matches!(
            state,
            ItemState::Lost(LostReason::FellOffTable | LostReason::LeftWorkspace)
        ),
        "{state:?} at {:?}",
        r.items()[0].position
    );
    assert_eq!(r.lost_items(), vec![ItemId(0)]);
}

#[test]
fn workspace_guard_refuses_a_push_leaving_the_workspace() {
    let mut r = one_box();
    let before = xy(&r);
    let err = r
        .push(&PushCommand {
            start: Point2::new(0.2, 0.0),
            direction: Vector2::new(1.0, 0.0),
            length: 0.2,
            height: 0.015,
        })
        .unwrap_err();
    assert!(
        matches!(
            err,
            RobotError::OutsideWorkspace {
                what: "push end",
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(r.clock().pushes, 0);
    assert!((xy(&r) - before).norm() < 1e-6);
}

/// Regression: a kinematic body passes through sleeping bodies unless they are woken.
#[test]
fn gripper_wakes_and_moves_a_sleeping_item() {
    let mut r = one_box();
    r.world_mut().run(3.0);
    let body = r.world().items[0].body;
    assert!(
        r.world().physics.bodies[body].is_sleeping(),
        "the set-up needs a sleeping box"
    );
    let before = xy(&r);
    r.push(&PushCommand {
        start: Point2::new(0.0, -0.07),
        direction: Vector2::new(0.0, 1.0),
        length: 0.06,
        height: 0.015,
    })
    .unwrap();
    assert!((xy(&r) - before).y > 0.01, "{:?} -> {:?}", before, xy(&r));
}
