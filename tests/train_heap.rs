//! Training on the population the loop meets (issue 12): pushes labelled by ground truth on a
//! hand-made heap, the floor bounding every ratio of a trained model, and validation scenes
//! that never enter the fit.

use std::path::{Path, PathBuf};

use pile::experiment::TrainOptions;
use pile::experiment::sequences::{Pick, RecordOptions, record_on};
use pile::experiment::train::train;
use pile::robot::sim::{ItemId, Scene, SimRobot};

/// Three plain-looking but textured boxes: one alone, two side by side touching.
const SCENE: &str = r#"
name = "label_check"
seed = 5
[pile]
center = [0.0, 0.0]
radius = 0.05
[[item]]
name = "lone box"
shape = "box"
size = [0.04, 0.03, 0.03]
color = [200, 40, 40]
pattern = "checker"
pattern_color = [240, 240, 240]
pattern_scale = 0.008
[[item]]
name = "pair box"
shape = "box"
size = [0.07, 0.05, 0.04]
color = [40, 90, 200]
pattern = "noise"
pattern_color = [250, 230, 60]
pattern_scale = 0.008
count = 2
mass = 0.3
"#;

#[test]
fn a_unit_of_one_moved_item_is_labelled_single_and_of_two_items_multiple() {
    let scene = Scene::parse(SCENE, Path::new("tests/label_check.toml")).unwrap();
    let mut robot = SimRobot::new(scene).unwrap();
    let world = robot.world_mut();
    world.place(ItemId(0), 0.12, 0.05, 0.0);
    world.place(ItemId(1), -0.06, -0.02, 0.0);
    world.place(ItemId(2), -0.06, 0.0301, 0.0);
    world.settle(2.0);
    let options = RecordOptions {
        heap_pushes: 6,
        target_pushes: 3,
        ..RecordOptions::default()
    };
    let start: Vec<[f64; 3]> = robot.items().iter().map(|i| i.position).collect();
    let sequences = record_on(&mut robot, 11, Pick::Smallest, &options).unwrap();
    // The smallest unit is the lone box, then the pair.
    let lone = &sequences[0];
    assert_eq!(lone.items, 1, "{sequences:#?}");
    assert!(!lone.samples.is_empty(), "{lone:#?}");
    assert!(lone.samples.iter().all(|s| s.single && s.items == 1));
    assert!(lone.single());
    let moved = robot.items()[0].position;
    let d = ((moved[0] - start[0][0]).powi(2) + (moved[1] - start[0][1]).powi(2)).sqrt();
    assert!(d > 0.005, "the lone box moved {d} m");
    let pair = sequences
        .iter()
        .find(|s| s.items == 2)
        .unwrap_or_else(|| panic!("no sequence on the pair: {sequences:#?}"));
    assert!(!pair.single());
    assert!(
        pair.samples.iter().all(|s| !s.single && s.items == 2),
        "{pair:#?}"
    );
}

fn tiny(validation: &[&str]) -> TrainOptions {
    let mut o = TrainOptions {
        scenes: vec![
            PathBuf::from("scenes/train_single_1.toml"),
            PathBuf::from("scenes/train_multi_2.toml"),
        ],
        heaps: vec![PathBuf::from("scenes/train_heap_5.toml")],
        validation: validation.iter().map(PathBuf::from).collect(),
        repeats: 1,
        heap_repeats: 1,
        min_per_label: 2,
        seed: 3,
        jobs: 2,
        ..TrainOptions::default()
    };
    o.record.downscale = Some(2);
    o.record.heap_pushes = 8;
    o
}

#[test]
fn validation_scenes_never_enter_the_fit_and_the_floor_bounds_every_ratio() {
    let a = train(&tiny(&["scenes/val_heap_1.toml"]), &|_| {}).unwrap();
    let b = train(&tiny(&["scenes/val_heap_2.toml"]), &|_| {}).unwrap();
    assert_ne!(a.validation, b.validation, "different validation piles");
    assert!(!a.validation.is_empty() && !b.validation.is_empty());
    assert_eq!(
        a.sequences, b.sequences,
        "the training sequences do not move"
    );
    assert_eq!(
        (&a.model.edges, &a.model.small, &a.model.large),
        (&b.model.edges, &b.model.small, &b.model.large),
        "the histograms are fitted without the validation sequences"
    );
    for t in [&a, &b] {
        let m = &t.model;
        assert!(t.options.floors.contains(&m.ratio_min), "{}", m.ratio_min);
        for k in 0..=200 {
            for x in [0.0, 0.02] {
                let r = m.ratio_of(x, f64::from(k) / 200.0);
                assert!(r >= m.ratio_min, "{r} below the floor {}", m.ratio_min);
            }
        }
        let record = m.training.as_ref().unwrap();
        assert_eq!(record.validation_sequences as usize, t.validation.len());
        assert_eq!(record.floors, t.options.floors);
        assert_eq!(record.validation_auc.len(), 5);
    }
    // Without validation scenes there is nothing to choose a floor on: the default bound.
    let c = train(&tiny(&[]), &|_| {}).unwrap();
    assert!(c.validation.is_empty() && c.floors.is_empty());
    assert_eq!(c.model.ratio_min, TrainOptions::default().ratio_clamp.0);
    assert_eq!(
        (&c.model.small, &c.model.large),
        (&a.model.small, &a.model.large)
    );
}
