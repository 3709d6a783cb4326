//! Scene files: every shipped scene loads and builds a settled pile inside the workspace;
//! a bad scene file gives an error naming the file, the key and the problem.

use std::path::Path;

use nalgebra::Point2;
use pile::robot::Workspace;
use pile::robot::sim::pile::build;
use pile::robot::sim::{ItemState, Scene, SimError};

fn error_of(text: &str) -> (String, String) {
    match Scene::parse(text, Path::new("scenes/bad.toml")) {
        Err(SimError::Scene { file, key, problem }) => {
            assert_eq!(file, Path::new("scenes/bad.toml"));
            (key, problem)
        }
        other => panic!("expected a scene error, got {other:?}"),
    }
}

const ITEM: &str = "[[item]]\nshape = \"box\"\nsize = [0.05, 0.04, 0.03]\ncolor = [1, 2, 3]\n";

#[test]
fn bad_scenes_name_the_key_and_the_problem() {
    let (key, problem) = error_of(ITEM);
    assert_eq!(key, "pile", "{problem}");
    let (key, problem) = error_of(&format!(
        "[pile]\nradius = 0.05\n{}",
        ITEM.replace("[0.05, 0.04, 0.03]", "[0.05, 0.04]")
    ));
    assert_eq!(key, "item[0].size");
    assert!(problem.contains("3 numbers"), "{problem}");
    let (key, problem) = error_of(&format!(
        "[pile]\nradius = 0.05\n{ITEM}{}",
        ITEM.replace("color", "colour")
    ));
    assert_eq!(key, "item[1].colour");
    assert!(problem.contains("did you mean `color`"), "{problem}");
    let (key, problem) = error_of(&format!("[pile]\nradius = 2.0\n{ITEM}"));
    assert_eq!(key, "pile.radius");
    assert!(problem.contains("out of range"), "{problem}");
    let (key, _) = error_of(&format!("[pile]\nradius = \"wide\"\n{ITEM}"));
    assert_eq!(key, "pile.radius");
    let (key, problem) = error_of(&format!(
        "[pile]\nradius = 0.05\n{}",
        ITEM.replace("box", "cone")
    ));
    assert_eq!(key, "item[0].shape");
    assert!(problem.contains("cone"), "{problem}");
    let (key, problem) = error_of(&format!("[pile]\nradius = 0.05\n{ITEM}count = 100\n"));
    assert_eq!(key, "item[0].count");
    assert!(problem.contains("[1, 64]"), "{problem}");
    let (key, problem) = error_of("[pile\nradius = 0.05");
    assert_eq!(key, "(file)");
    assert!(problem.contains("TOML"), "{problem}");
    let err = Scene::parse(
        &format!("sed = 3\n[pile]\nradius = 0.05\n{ITEM}"),
        Path::new("scenes/bad.toml"),
    )
    .unwrap_err();
    assert!(
        err.to_string().starts_with("scenes/bad.toml: `sed`"),
        "{err}"
    );
}

#[test]
fn missing_mesh_is_an_asset_error_unless_optional() {
    let text = "[pile]\nradius = 0.05\n[[item]]\nshape = \"mesh\"\npath = \"nope.obj\"\n";
    let scene = Scene::parse(text, Path::new("scenes/x.toml")).unwrap();
    assert!(matches!(build(&scene), Err(SimError::Asset { .. })));
    let scene = Scene::parse(
        &format!("{text}optional = true\n{ITEM}"),
        Path::new("scenes/x.toml"),
    )
    .unwrap();
    let (_, report) = build(&scene).unwrap();
    assert_eq!(report.skipped, vec!["nope".to_string()]);
    assert_eq!(report.dropped, 1);
}

#[test]
fn demo_pile_settles_at_rest_inside_the_workspace() {
    let scene = Scene::load("scenes/demo.toml").unwrap();
    let (world, report) = build(&scene).unwrap();
    assert!(report.settled, "{report:?}");
    assert!(world.at_rest());
    assert_eq!(world.items.len(), scene.item_count());
    let ws = Workspace::DEFAULT;
    for it in &world.items {
        let c = world.center(it.id);
        assert_eq!(it.state, ItemState::InPile);
        assert!(
            ws.contains_xy(&Point2::new(f64::from(c.x), f64::from(c.y))),
            "{} at {c:?}",
            it.name
        );
        assert!(
            world.bottom(it.id) > -0.002,
            "{} sank into the table",
            it.name
        );
    }
    // A pile, not a scatter: most items stay near the drop centre (a can may roll off).
    let near = world.items.iter().filter(|it| {
        let c = world.center(it.id);
        c.x.hypot(c.y) < 0.08
    });
    assert!(near.count() * 2 > world.items.len());
}

#[test]
fn every_shipped_scene_builds_a_settled_pile() {
    let mut paths: Vec<_> = std::fs::read_dir("scenes")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 14, "{paths:?}");
    let ws = Workspace::DEFAULT;
    let mut problems = Vec::new();
    for path in paths {
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let (world, report) = build(&scene).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            report.dropped + report.skipped.len(),
            scene.item_count().max(report.dropped)
        );
        if !report.settled {
            problems.push(format!("{path:?} did not settle: {report:?}"));
        }
        for it in &world.items {
            let c = world.center(it.id);
            if !ws.contains_xy(&Point2::new(f64::from(c.x), f64::from(c.y))) || c.z < 0.0 {
                problems.push(format!("{path:?}: {} at {c:?}", it.name));
            }
        }
    }
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn convex_decomposition_keeps_the_gap_behind_the_mug_handle() {
    let mug = |collision: &str| {
        let text = format!(
            "[pile]\nradius = 0.0\ntumble = false\n[[item]]\nshape = \"mesh\"\n\
             path = \"../assets/pybullet_data/objects/mug.obj\"\n{collision}"
        );
        let scene = Scene::parse(&text, Path::new("scenes/mug.toml")).unwrap();
        let (world, _) = build(&scene).unwrap();
        let body = &world.physics.bodies[world.items[0].body];
        let shape = world.physics.colliders[body.colliders()[0]]
            .shared_shape()
            .clone();
        // Between the cup wall (y = 4.1 cm in the file) and the handle (y >= 6.2 cm) at
        // half height; the mesh is re-centred on its bounding box (0, 1.98, 5) cm.
        let gap = rapier3d::prelude::Vector::new(0.0, 0.055 - 0.0198, 0.0);
        (
            shape.as_compound().is_some(),
            shape.contains_local_point(gap),
        )
    };
    assert_eq!(mug(""), (false, true), "the hull fills the handle's gap");
    let vhacd = "collision = \"../assets/pybullet_data/objects/mug_col.obj\"";
    assert_eq!(
        mug(vhacd),
        (true, false),
        "the decomposition leaves it open"
    );
}

/// fig8b's lego brick: six convex parts merged from pybullet's 83 (a push's contacts cost
/// ten times those of a hull, issue 14) still leave its underside hollow, as the 83 do.
#[test]
fn the_merged_lego_parts_keep_the_hollow_underside() {
    let lego = |collision: &str| {
        let text = format!(
            "[pile]\nradius = 0.0\ntumble = false\n[[item]]\nshape = \"mesh\"\n\
             path = \"../assets/pybullet_data/lego/lego.obj\"\nscale = 0.1\n{collision}"
        );
        let scene = Scene::parse(&text, Path::new("scenes/lego.toml")).unwrap();
        let (world, _) = build(&scene).unwrap();
        let body = &world.physics.bodies[world.items[0].body];
        let shape = world.physics.colliders[body.colliders()[0]]
            .shared_shape()
            .clone();
        // Inside the brick (3.17 x 2.3 x 3.18 cm, up along the file's y, re-centred on its
        // bounding box), 3 mm above its open bottom, between a wall and the middle tube.
        let cavity = rapier3d::prelude::Vector::new(-0.0089, -0.0085, 0.0);
        (
            shape.as_compound().map(|c| c.shapes().len()),
            shape.contains_local_point(cavity),
        )
    };
    assert_eq!(lego(""), (None, true), "the hull fills the underside");
    let vhacd = "collision = \"../assets/pybullet_data/lego/lego_vhacd.obj\"";
    // 82 of its 83 parts: one is too thin for a hull of points 4 mm apart.
    assert_eq!(lego(vhacd), (Some(82), false));
    let merged = "collision = \"../assets/pybullet_data/lego/lego_parts6.obj\"";
    assert_eq!(
        lego(merged),
        (Some(6), false),
        "the six parts leave it open"
    );
}

#[test]
fn workspace_is_configurable_and_must_hold_the_drop_disc() {
    let text = format!("[pile]\nradius = 0.05\n[workspace]\nx = [-0.2, 0.2]\nz_max = 0.2\n{ITEM}");
    let scene = Scene::parse(&text, Path::new("scenes/ws.toml")).unwrap();
    assert_eq!(scene.workspace.x_max, 0.2);
    assert_eq!(scene.workspace.y_max, Workspace::DEFAULT.y_max);
    let (key, _) = error_of(&format!(
        "[pile]\nradius = 0.05\ncenter = [0.18, 0.0]\n[workspace]\nx = [-0.2, 0.2]\n{ITEM}"
    ));
    assert_eq!(key, "pile.radius");
    let (key, _) = error_of(&format!(
        "[pile]\nradius = 0.05\n[workspace]\nx = [0.2, -0.2]\n{ITEM}"
    ));
    assert_eq!(key, "workspace.x");
}

/// Regression for rapier issue #305: primitive cylinders sink through a thin cuboid table;
/// cylinders are built as convex hulls and must rest on it, upright or lying.
#[test]
fn rapier_305_cylinders_rest_on_the_table() {
    let text = "[pile]\nradius = 0.0\ntumble = false\n[[item]]\nshape = \"cylinder\"\n\
                radius = 0.03\nheight = 0.1\ncolor = [1, 1, 1]\ncount = 2\nmass = 0.5\n";
    let scene = Scene::parse(text, Path::new("inline.toml")).unwrap();
    let (mut world, _) = build(&scene).unwrap();
    let ids: Vec<_> = world.items.iter().map(|it| it.id).collect();
    world.place(ids[0], -0.1, 0.0, 0.0);
    world.place(ids[1], 0.1, 0.0, 0.0);
    // Lay the second one down.
    let body = world.items[1].body;
    let lying = rapier3d::prelude::Pose::from_parts(
        rapier3d::prelude::Vector::new(0.1, 0.0, 0.031),
        rapier3d::prelude::Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
    );
    world.physics.bodies[body].set_position(lying, true);
    world.run(3.0);
    for id in ids {
        assert!(
            world.bottom(id) > -0.001,
            "item {id:?} sank to {}",
            world.bottom(id)
        );
    }
}
