//! The push planner's direction policies beyond the paper's: each aims where it says, and
//! none leaves the workspace.

use nalgebra::{Point2, Point3, Vector2};

use super::aim::lines;
use super::geometry::{Bounds, Footprint};
use super::push::{Heights, MIN_PUSH, PushPlan, PushPlanner, Surroundings};
use crate::eval::{Direction, PushAction, UnitId};

const ON_TABLE: Heights = Heights {
    bottom: 0.005,
    top: 0.04,
};

fn table() -> Bounds {
    Bounds {
        min: Point2::new(-0.3, -0.25),
        max: Point2::new(0.3, 0.25),
    }
}

fn push(direction: Direction) -> PushAction {
    PushAction {
        unit: UnitId(0),
        max_length: 0.04,
        direction,
        height: 0.02,
        min_length: MIN_PUSH,
        angle: 0.0,
    }
}

/// A box footprint filled with points 4 cm high, every 2 mm.
fn filled(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    let mut x = x0;
    while x <= x1 {
        let mut y = y0;
        while y <= y1 {
            out.push(Point3::new(x, y, 0.04));
            y += 0.002;
        }
        x += 0.002;
    }
    out
}

fn unit(points: Vec<Point3<f64>>) -> Footprint {
    let (lo, hi) = points.iter().fold(
        (
            Point2::new(f64::MAX, f64::MAX),
            Point2::new(f64::MIN, f64::MIN),
        ),
        |(lo, hi), p| {
            (
                Point2::new(lo.x.min(p.x), lo.y.min(p.y)),
                Point2::new(hi.x.max(p.x), hi.y.max(p.y)),
            )
        },
    );
    let mut f = Footprint::rectangle(
        Point2::from((lo.coords + hi.coords) / 2.0),
        hi.x - lo.x,
        hi.y - lo.y,
    );
    f.points = points;
    f
}

fn plan(
    target: &Footprint,
    action: &PushAction,
    tried: &[Vector2<f64>],
    centre: Point2<f64>,
) -> PushPlan {
    let around = Surroundings {
        others: &[],
        workspace: &table(),
        pile_centre: centre,
        tried,
        last_match: 0.0,
    };
    PushPlanner::default()
        .plan_around(target, ON_TABLE, &around, action, 7, 0)
        .expect("a push")
}

#[test]
fn along_and_across_push_on_the_principal_axes() {
    let bar = unit(filled(-0.05, -0.01, 0.05, 0.01));
    let along = plan(&bar, &push(Direction::Along), &[], Point2::origin());
    assert!(along.direction.x.abs() > 0.99, "{along:?}");
    let across = plan(&bar, &push(Direction::Across), &[], Point2::origin());
    assert!(across.direction.y.abs() > 0.99, "{across:?}");
}

/// A 6 x 6 cm box with a 4 x 2 cm bar on its right: the neck runs along y at x = 6 cm.
fn box_with_bar() -> Footprint {
    let mut points = filled(0.0, 0.0, 0.06, 0.06);
    points.extend(filled(0.062, 0.02, 0.10, 0.04));
    unit(points)
}

#[test]
fn a_joint_push_shears_the_smaller_side_along_the_neck() {
    let target = box_with_bar();
    let p = plan(&target, &push(Direction::Joint), &[], Point2::origin());
    assert!(p.direction.y.abs() > 0.95, "along the neck: {p:?}");
    assert!(p.contact.x > 0.06, "on the bar's side: {p:?}");
}

#[test]
fn a_joint_push_that_moved_part_of_the_unit_goes_on_the_same_way() {
    let target = box_with_bar();
    let first = plan(&target, &push(Direction::Joint), &[], Point2::origin());
    let retry = |last_match: f64| {
        let tried = [first.direction];
        let around = Surroundings {
            others: &[],
            workspace: &table(),
            pile_centre: Point2::origin(),
            tried: &tried,
            last_match,
        };
        PushPlanner::default()
            .plan_around(&target, ON_TABLE, &around, &push(Direction::Joint), 7, 1)
            .expect("a push")
    };
    // The bar slid along the neck but the unit stayed whole (most of it did not move):
    // pushed on the same way, further, not back.
    let on = retry(0.84);
    assert!(
        on.direction.dot(&first.direction) > 0.95,
        "{first:?} then {on:?}"
    );
    assert!(on.motion > first.motion, "{first:?} then {on:?}");
    // Nothing moved at all: the next line, as for any push that left its target.
    let other = retry(0.999);
    assert!(
        other.direction.dot(&first.direction) < -0.95,
        "{first:?} then {other:?}"
    );
}

#[test]
fn untried_turns_away_from_the_directions_tried() {
    let square = unit(filled(-0.02, -0.02, 0.02, 0.02));
    let tried = [Vector2::x()];
    let p = plan(&square, &push(Direction::Untried), &tried, Point2::origin());
    assert!(p.direction.x < -0.9, "the opposite of +x: {p:?}");
}

#[test]
fn outward_and_angle_push_where_they_say() {
    let square = unit(filled(0.08, -0.02, 0.12, 0.02));
    let out = plan(&square, &push(Direction::Outward), &[], Point2::origin());
    assert!(out.direction.x > 0.99, "{out:?}");
    let mut at = push(Direction::Angle);
    at.angle = std::f64::consts::FRAC_PI_2;
    let up = plan(&square, &at, &[], Point2::origin());
    assert!(up.direction.y > 0.99, "{up:?}");
}

#[test]
fn free_takes_the_most_open_side() {
    let square = unit(filled(0.2, -0.02, 0.24, 0.02));
    let p = plan(&square, &push(Direction::Free), &[], Point2::origin());
    // The workspace edge is 6 cm to the right and 25 cm up and down, 50 cm to the left
    // (the contacts go through the centroid from 24 boundary points: not exactly -x).
    assert!(p.direction.x < -0.85, "{p:?}");
}

#[test]
fn no_mode_pushes_out_of_the_workspace() {
    // At the right edge: outward and an angle of 0 would leave it; both fall back inside.
    let square = unit(filled(0.255, -0.02, 0.285, 0.02));
    for direction in [
        Direction::Outward,
        Direction::Angle,
        Direction::Along,
        Direction::Across,
        Direction::Joint,
        Direction::Free,
        Direction::Untried,
    ] {
        let p = plan(&square, &push(direction), &[Vector2::x()], Point2::origin());
        let moved = square.centroid + p.direction * p.motion;
        assert!(table().contains(moved, 0.01), "{direction:?}: {p:?}");
        assert!(table().contains(p.end(), 0.0), "{direction:?}: {p:?}");
    }
}

#[test]
fn the_named_lines_follow_the_axes_the_pile_centre_and_the_angle() {
    let bar = Footprint::rectangle(Point2::new(0.1, 0.0), 0.02, 0.10);
    let along = lines(&bar, &push(Direction::Along), Point2::origin());
    assert_eq!(along.len(), 2);
    assert!(along[0].direction.y.abs() > 0.99, "{along:?}");
    let across = lines(&bar, &push(Direction::Across), Point2::origin());
    assert!(across[0].direction.x.abs() > 0.99, "{across:?}");
    let unit = Footprint::rectangle(Point2::new(0.1, 0.0), 0.03, 0.03);
    let out = lines(&unit, &push(Direction::Outward), Point2::origin());
    assert!((out[0].direction.x - 1.0).abs() < 1e-9);
    let mut at = push(Direction::Angle);
    at.angle = std::f64::consts::FRAC_PI_2;
    assert!((lines(&unit, &at, Point2::origin())[0].direction.y - 1.0).abs() < 1e-9);
    assert!(lines(&unit, &push(Direction::Outward), Point2::new(0.1, 0.0)).is_empty());
    assert!(lines(&unit, &push(Direction::Away), Point2::origin()).is_empty());
}
