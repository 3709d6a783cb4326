//! Pushes: a commanded 3 cm push moves an isolated box 2-4 cm; a push off the table loses
//! the item; the workspace guard refuses pushes that leave the workspace; the descent starts
//! just above the items within reach; an item lying on another is pushed over the lower one.

use std::path::Path;

use nalgebra::{Point2, Vector2};
use pile::perception::Topology;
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

/// A small box 4 cm beside a pair of large ones (one spatial unit of 200 cm2).
fn small_beside_large() -> SimRobot {
    let text = "seed = 5\n[pile]\nradius = 0.0\ntumble = false\n[camera]\nnoise = false\n\
                [[item]]\nshape = \"box\"\nsize = [0.04, 0.04, 0.04]\ncolor = [200, 30, 30]\n\
                pattern = \"checker\"\n\
                [[item]]\nshape = \"box\"\nsize = [0.1, 0.1, 0.04]\ncolor = [30, 30, 200]\n\
                pattern = \"stripes\"\ncount = 2\n";
    let mut r = SimRobot::new(Scene::parse(text, Path::new("inline.toml")).unwrap()).unwrap();
    let w = r.world_mut();
    w.place(ItemId(0), -0.05, 0.0, 0.0);
    w.place(ItemId(1), 0.07, 0.0, 0.0);
    w.place(ItemId(2), 0.17, 0.0, 0.0);
    assert!(w.settle(2.0));
    r
}

fn topology_of_push(start_x: f64, direction_x: f64, length: f64) -> Topology {
    use pile::perception::{SegmentParams, matching, segment};
    let mut r = small_beside_large();
    let params = SegmentParams::default();
    let before_obs = r.observe().unwrap();
    let before = segment(&before_obs, &params).unwrap();
    assert_eq!(before.units.len(), 2, "the small box and the pair");
    let target = before.smallest().unwrap().id;
    r.push(&PushCommand {
        start: Point2::new(start_x, 0.0),
        direction: Vector2::new(direction_x, 0.0),
        length,
        height: 0.015,
    })
    .unwrap();
    let after_obs = r.observe().unwrap();
    let after = segment(&after_obs, &params).unwrap();
    matching::match_target(
        (&before_obs, &before),
        (&after_obs, &after),
        target,
        &matching::MatchParams::default(),
    )
}

#[test]
fn a_unit_pushed_into_a_much_larger_one_is_a_merge() {
    // 3.5 cm toward the pair: the gap of 4 cm closes to less than the clustering tolerance.
    // The target changes well under 15 % of the merged unit's points, so no unit counts as
    // moved; the unit now covering the target also covers the pair: merged, not unmoved.
    let topology = topology_of_push(-0.086, 1.0, 0.04);
    assert!(matches!(topology, Topology::Merged { .. }), "{topology:?}");
    // The same push away from the pair is a matched motion.
    let topology = topology_of_push(-0.014, -1.0, 0.04);
    assert!(matches!(topology, Topology::Matched { .. }), "{topology:?}");
}

#[test]
fn a_push_descends_from_just_above_the_items_within_reach() {
    use rapier3d::prelude::Vector;
    let mut r = one_box();
    let w = r.world_mut();
    let top = w.top(ItemId(0));
    assert!((top - 0.04).abs() < 2e-3, "the box is 4 cm tall: {top}");
    // Beside the box (within the palm's reach): 1 cm above its top.
    let beside = w.clear_above(Vector::new(-0.046, 0.0, 0.015), 0.015);
    assert!((beside - (top + 0.01)).abs() < 1e-6, "{beside}");
    // Far from every item: 2 cm above the push, not the 12 cm of free space it descended.
    let far = w.clear_above(Vector::new(0.3, 0.3, 0.015), 0.015);
    assert!((far - 0.035).abs() < 1e-6, "{far}");
    // Moved out of reach, the box is no longer in the way.
    w.place(ItemId(0), 0.3, 0.3, 0.0);
    let gone = w.clear_above(Vector::new(-0.046, 0.0, 0.015), 0.015);
    assert!((gone - 0.035).abs() < 1e-6, "{gone}");
}

/// A 2 x 5 x 1.2 cm box (a card deck) lying on the left part of a 6 x 4 x 3 cm block.
fn deck_on_block() -> SimRobot {
    let text = "seed = 5\n[pile]\nradius = 0.0\ntumble = false\n[camera]\nnoise = false\n\
                [[item]]\nshape = \"box\"\nsize = [0.06, 0.04, 0.03]\ncolor = [30, 30, 200]\n\
                pattern = \"stripes\"\n\
                [[item]]\nshape = \"box\"\nsize = [0.02, 0.05, 0.012]\ncolor = [200, 30, 30]\n\
                pattern = \"checker\"\n";
    let mut r = SimRobot::new(Scene::parse(text, Path::new("inline.toml")).unwrap()).unwrap();
    let w = r.world_mut();
    w.place(ItemId(0), 0.0, 0.0, 0.0);
    w.place_above(ItemId(1), -0.018, 0.0, 0.0, 0.03);
    assert!(w.settle(2.0));
    assert!(
        r.world().bottom(ItemId(1)) > 0.025,
        "the deck rests on the block"
    );
    r
}

/// How far each of the two items moved on the table plane.
fn moved(before: &[pile::robot::sim::ItemTruth], r: &SimRobot) -> Vec<f64> {
    before
        .iter()
        .zip(r.items())
        .map(|(b, a)| (a.position[0] - b.position[0]).hypot(a.position[1] - b.position[1]))
        .collect()
}

#[test]
fn an_item_lying_on_another_is_pushed_over_the_lower_one_and_slides_off() {
    use pile::eval::{Direction, PushAction};
    use pile::framework::geometry::{footprint, heights};
    use pile::perception::{SegmentParams, segment};
    use pile::planning::{Bounds, PushPlanner, Surroundings};
    let mut r = deck_on_block();
    let seen = segment(&r.observe().unwrap(), &SegmentParams::default()).unwrap();
    assert_eq!(seen.units.len(), 1, "the deck and the block are one unit");
    let unit = &seen.units[0];
    let workspace = Bounds {
        min: Point2::new(-0.3, -0.25),
        max: Point2::new(0.3, 0.25),
    };
    let action = PushAction {
        unit: unit.id,
        max_length: 0.04,
        direction: Direction::Away,
        height: 0.02,
        min_length: 0.015,
        angle: 0.0,
    };
    let around = Surroundings {
        others: &[],
        workspace: &workspace,
        pile_centre: Point2::new(unit.centroid.x, unit.centroid.y),
        tried: &[],
        last_match: 0.0,
    };
    let plan = PushPlanner::default()
        .plan_around(&footprint(unit), heights(unit), &around, &action, 0, 0)
        .unwrap();
    assert!(plan.height > 0.03, "over the block's top: {plan:?}");
    // The same push at the plain 2 cm moves the block, which carries the deck.
    let mut plain = deck_on_block();
    let before = plain.items();
    plain
        .push(&PushCommand {
            height: 0.02,
            ..plan.into()
        })
        .unwrap();
    let m = moved(&before, &plain);
    assert!(m[0] > 0.015 && m[1] > 0.015, "plain: {m:?}");
    // Over the block, the fingertips meet only the deck.
    let before = r.items();
    r.push(&plan.into()).unwrap();
    let m = moved(&before, &r);
    assert!(m[0] < 0.005 && m[1] > 0.015, "over the lower one: {m:?}");
}
