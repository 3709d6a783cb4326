//! The scene as `visualization_msgs/MarkerArray`s in the table frame, for Foxglove's 3D panel
//! and RViz: each unit's footprint outline at its height with its id, the target in red, and
//! the planned push (an arrow at fingertip height) or grasp (the closing line and the opening).
//!
//! Every array starts with `DELETEALL`, so a player shows exactly the latest scene.

use super::msgs::{ColorRgba, Header, Marker, MarkerArray, Point, Pose, Quaternion, Time};
use crate::framework::Planned;
use crate::perception::{SceneState, UnitId};
use crate::robot::ros2::TABLE_FRAME;

const ARROW: i32 = 0;
const LINE_STRIP: i32 = 4;
const LINE_LIST: i32 = 5;
const TEXT_VIEW_FACING: i32 = 9;
const DELETEALL: i32 = 3;

/// The namespace of unit outlines.
pub const UNITS_NS: &str = "units";
/// The namespace of unit labels.
pub const LABELS_NS: &str = "labels";
/// The namespace of the planned action.
pub const PLAN_NS: &str = "plan";

const PALETTE: [[f32; 3]; 6] = [
    [0.24, 0.71, 0.29],
    [0.0, 0.51, 0.78],
    [1.0, 0.88, 0.1],
    [0.96, 0.51, 0.19],
    [0.57, 0.12, 0.71],
    [0.27, 0.94, 0.94],
];
const RED: ColorRgba = ColorRgba {
    r: 0.9,
    g: 0.1,
    b: 0.1,
    a: 1.0,
};
const WHITE: ColorRgba = ColorRgba {
    r: 1.0,
    g: 1.0,
    b: 1.0,
    a: 1.0,
};

fn marker(ns: &str, id: i32, kind: i32, stamp: Time) -> Marker {
    Marker {
        header: Header {
            stamp,
            frame_id: TABLE_FRAME.into(),
        },
        ns: ns.into(),
        id,
        kind,
        action: 0,
        pose: Pose {
            position: Point::default(),
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
        },
        scale: Point {
            x: 0.004,
            y: 0.004,
            z: 0.004,
        },
        color: WHITE,
        lifetime: Time::default(),
        frame_locked: false,
        points: Vec::new(),
        colors: Vec::new(),
        texture_resource: String::new(),
        texture: Default::default(),
        uv_coordinates: Vec::new(),
        text: String::new(),
        mesh_resource: String::new(),
        mesh_file: Default::default(),
        mesh_use_embedded_materials: false,
    }
}

fn p(x: f64, y: f64, z: f64) -> Point {
    Point { x, y, z }
}

/// The units of `scene` (the target in red) and the plan, stamped `stamp`.
pub fn scene(
    scene: &SceneState,
    target: Option<UnitId>,
    plan: Option<&Planned>,
    stamp: Time,
) -> MarkerArray {
    let mut markers = vec![Marker {
        action: DELETEALL,
        ..marker("", 0, 0, stamp)
    }];
    for (i, u) in scene.units.iter().enumerate() {
        let [r, g, b] = PALETTE[i % PALETTE.len()];
        let is_target = target == Some(u.id);
        let color = if is_target {
            RED
        } else {
            ColorRgba { r, g, b, a: 1.0 }
        };
        let mut outline = marker(UNITS_NS, u.id.0 as i32, LINE_STRIP, stamp);
        outline.color = color;
        outline.scale.x = if is_target { 0.006 } else { 0.003 };
        outline.points = u
            .footprint
            .iter()
            .chain(u.footprint.first())
            .map(|q| p(q.x, q.y, u.height))
            .collect();
        markers.push(outline);
        let mut label = marker(LABELS_NS, u.id.0 as i32, TEXT_VIEW_FACING, stamp);
        label.pose.position = p(u.centroid.x, u.centroid.y, u.height + 0.03);
        label.scale.z = 0.02;
        label.color = color;
        label.text = format!("unit {}", u.id.0);
        markers.push(label);
    }
    match plan {
        Some(Planned::Push(push)) => {
            let mut arrow = marker(PLAN_NS, 0, ARROW, stamp);
            let end = push.end();
            arrow.points = vec![
                p(push.start.x, push.start.y, push.height),
                p(end.x, end.y, push.height),
            ];
            // Shaft diameter, head diameter, head length.
            arrow.scale = p(0.006, 0.012, 0.012);
            arrow.color = RED;
            arrow.text = format!("push {:.1} cm", push.length * 100.0);
            markers.push(arrow);
        }
        Some(Planned::Grasp(grasp)) => {
            let mut jaws = marker(PLAN_NS, 0, LINE_LIST, stamp);
            let (s, c) = grasp.yaw.sin_cos();
            let h = grasp.opening / 2.0;
            let z = grasp.height;
            let (x, y) = (grasp.center.x, grasp.center.y);
            // The closing line, and each finger as a short bar across it.
            let f = 0.01;
            jaws.points = vec![
                p(x - c * h, y - s * h, z),
                p(x + c * h, y + s * h, z),
                p(x - c * h + s * f, y - s * h - c * f, z),
                p(x - c * h - s * f, y - s * h + c * f, z),
                p(x + c * h + s * f, y + s * h - c * f, z),
                p(x + c * h - s * f, y + s * h + c * f, z),
            ];
            jaws.scale.x = 0.005;
            jaws.color = RED;
            markers.push(jaws);
        }
        None => {}
    }
    MarkerArray { markers }
}
