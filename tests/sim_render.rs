//! `render_command`: writes the three PNGs of the settled pile and reports the item count.

use std::path::Path;

use pile::robot::sim::{Scene, render_command};

#[test]
fn render_command_writes_rgb_depth_and_instances() {
    let out = std::env::temp_dir().join(format!("pile-render-{}", std::process::id()));
    let report = render_command(Path::new("scenes/demo.toml"), Some(3), &out).unwrap();
    assert_eq!(report.seed, 3);
    assert_eq!(
        report.items,
        Scene::load("scenes/demo.toml").unwrap().item_count()
    );
    assert!(report.settled);
    let names: Vec<_> = report
        .files
        .iter()
        .map(|p| p.file_name().unwrap().to_owned())
        .collect();
    assert_eq!(names, ["rgb.png", "depth.png", "instances.png"]);
    let mut colours = Vec::new();
    for f in &report.files {
        let img = image::open(f).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (640, 480));
        let mut distinct: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
        distinct.sort();
        distinct.dedup();
        colours.push(distinct.len());
    }
    // Instances: black background plus one colour per visible item.
    assert_eq!(colours[2], report.items + 1, "{colours:?}");
    assert!(colours[0] > 100 && colours[1] > 50, "{colours:?}");
    let text = report.to_string();
    assert!(
        text.contains(&format!("{} items", report.items)) && text.contains("render"),
        "{text}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn render_command_names_a_missing_scene_file() {
    let err =
        render_command(Path::new("scenes/nope.toml"), None, Path::new("target/x")).unwrap_err();
    assert!(err.to_string().contains("scenes/nope.toml"), "{err}");
}
