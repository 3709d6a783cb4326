//! Issue 13, "Hostile input": each test pins one way a wrong strategy, scene, recording or
//! model used to crash, hang or mislead pile, and the clean error that answers it now.

mod common;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use pile::check::check_source;
use pile::check::parse_overrides;
use pile::diagnostic::Diagnostics;
use pile::eval::{ContextSnapshot, Interpreter, UnitSnapshot};

const CLAUSES: &str = "incomplete when scene.units.count > 0
    select min_by(scene.units, u -> u.area)
    confident when target.pushes >= 2
    complete grasp(target)
    test push(target)";

fn codes(d: &Diagnostics) -> Vec<String> {
    d.items
        .iter()
        .filter_map(|l| l.inner().code().map(|c| c.to_string()))
        .collect()
}

/// Runs `f` on a thread with a 2 MiB stack, as rayon's evaluation threads have.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(f)
        .expect("thread")
        .join()
        .expect("no stack overflow")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

// ---- 1. stack depth of calls, lets and blocks ----------------------------------------------

#[test]
fn item1_a_chain_of_3000_defs_is_too_deep_not_a_stack_overflow() {
    // Each def calls the next, so checking the first follows the whole chain.
    let mut text = String::new();
    for i in 0..2999 {
        text.push_str(&format!("def f{i}() -> number = f{}() + 1.0\n", i + 1));
    }
    text.push_str("def f2999() -> number = 1.0\n");
    text.push_str(&format!("strategy s {{ let k = f0() {CLAUSES} }}"));
    let d = on_small_stack(move || check_source("defs.pile", &text).expect_err("rejected"));
    assert!(
        codes(&d).contains(&"pile::check::too_deep".to_string()),
        "{:?}",
        codes(&d)
    );
}

#[test]
fn item1_12000_chained_lets_are_rejected_by_check() {
    let mut text = String::from("strategy s {\n let l0 = 1.0\n");
    for i in 1..12_000 {
        text.push_str(&format!(" let l{i} = l{} + 1.0\n", i - 1));
    }
    text.push_str(&format!(
        " confident when l11999 > 0.0\n {}\n}}",
        CLAUSES.replace("confident when target.pushes >= 2", "")
    ));
    let d = on_small_stack(move || check_source("lets.pile", &text).expect_err("rejected"));
    assert!(codes(&d).contains(&"pile::check::too_deep".to_string()));
}

#[test]
fn item1_lets_nested_just_within_the_limit_decide_on_a_small_stack() {
    // Each let adds two levels (the `+` and the use of the previous let).
    let n = pile::check::MAX_EVAL_DEPTH / 2 - 4;
    let mut text = String::from("strategy s {\n let l0 = 1.0\n");
    for i in 1..n {
        text.push_str(&format!(" let l{i} = l{} + 1.0\n", i - 1));
    }
    text.push_str(&format!(
        " confident when l{} > 0.0\n {}\n}}",
        n - 1,
        CLAUSES.replace("confident when target.pushes >= 2", "")
    ));
    on_small_stack(move || {
        let program = common::program("lets.pile", &text);
        let interp = Interpreter::new(&program, "s").unwrap();
        let ctx = ContextSnapshot {
            units: vec![UnitSnapshot {
                id: 1,
                area: Some(0.001),
                ..UnitSnapshot::default()
            }],
            ..ContextSnapshot::default()
        };
        interp.decide(&ctx).expect("decides");
    });
}

#[test]
fn item1_a_block_of_thousands_of_lets_is_too_deep() {
    let lets: String = (0..5000).map(|i| format!("let x{i} = 1 ")).collect();
    let text = format!("strategy s {{ param a = 1 let v = {{ {lets} x0 }} {CLAUSES} }}");
    let d = on_small_stack(move || check_source("block.pile", &text).expect_err("rejected"));
    assert_eq!(codes(&d), ["pile::syntax::too_deep"]);
}

#[test]
fn item1_a_flat_chain_of_200000_operators_is_too_deep_not_a_stack_overflow() {
    for op in [" + ", " and "] {
        let term = if op == " + " { "1" } else { "true" };
        let chain = vec![term; 200_000].join(op);
        let text = format!("strategy s {{ let a = {chain} {CLAUSES} }}");
        let d = on_small_stack(move || check_source("chain.pile", &text).expect_err("rejected"));
        assert_eq!(codes(&d), ["pile::syntax::too_deep"]);
    }
}

#[test]
fn item1_checking_24000_lets_takes_linear_time() {
    let mut text = String::from("strategy s {\n");
    for i in 0..24_000 {
        text.push_str(&format!(" let l{i} = {i}.5\n"));
    }
    text.push_str(CLAUSES);
    text.push('}');
    let start = Instant::now();
    check_source("many.pile", &text).expect("checks");
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "took {:?}",
        start.elapsed()
    );
}

// ---- 2. diagnostics past column 65,535 ---------------------------------------------------

#[test]
fn item2_a_diagnostic_past_column_65535_renders_and_names_its_place() {
    let text = format!("strategy s {{ {} oops {CLAUSES} }}", " ".repeat(70_000));
    let d = check_source("wide.pile", &text).expect_err("rejected");
    let out = common::render_diagnostics(&d);
    assert!(out.contains("wide.pile:1:70015"), "{out}");
    assert!(out.contains("too long to show"), "{out}");
}

// ---- 3. PCD headers against their data ----------------------------------------------------

fn pcd(name: &str, header_points: &str, data: &str, body: &[u8]) -> PathBuf {
    let path = scratch(name);
    let mut bytes = format!(
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {header_points}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {header_points}\nDATA {data}\n"
    )
    .into_bytes();
    bytes.extend_from_slice(body);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn pcd_problem(path: &std::path::Path) -> String {
    let e = pile::perception::pcd::load_pcd_cloud(path).expect_err("rejected");
    let text = e.to_string();
    assert!(text.contains(&path.display().to_string()), "{text}");
    text
}

#[test]
fn item3_a_pcd_header_claiming_a_trillion_points_is_refused_before_allocating() {
    let path = pcd("huge.pcd", "1000000000000", "binary", &[0; 48]);
    assert!(pcd_problem(&path).contains("over the limit"));
}

#[test]
fn item3_a_binary_pcd_shorter_than_its_points_is_refused() {
    let path = pcd("short.pcd", "100", "binary", &[0; 48]);
    assert!(pcd_problem(&path).contains("need 1200 bytes"));
}

#[test]
fn item3_an_ascii_pcd_with_too_few_values_is_refused() {
    let path = pcd("ascii.pcd", "5000000", "ascii", b"1 2 3\n");
    assert!(pcd_problem(&path).contains("cannot fit"));
}

#[test]
fn item3_a_compressed_pcd_whose_points_exceed_its_data_is_refused() {
    // Four points announced, the compressed block holds three (36 bytes, as literals).
    let mut body = Vec::new();
    let raw = [0u8; 36];
    body.extend_from_slice(&(37u32).to_le_bytes());
    body.extend_from_slice(&(36u32).to_le_bytes());
    body.push(31);
    body.extend_from_slice(&raw[..32]);
    body.push(3);
    body.extend_from_slice(&raw[32..]);
    let path = pcd("compressed.pcd", "4", "binary_compressed", &body);
    assert!(pcd_problem(&path).contains("the compressed data holds 36"));
}

#[test]
fn item3_a_device_is_not_read_as_a_pcd() {
    let e = pile::perception::pcd::load_pcd_cloud(std::path::Path::new("/dev/zero")).unwrap_err();
    assert!(e.to_string().contains("not a regular file"), "{e}");
}

#[test]
fn item3_the_milk_cloud_with_one_point_too_many_is_an_error() {
    let Some(dir) = common::real_data("item3 milk") else {
        return;
    };
    let milk = dir.join("pcl/milk_cartoon_all_small_clorox.pcd");
    let Ok(bytes) = std::fs::read(&milk) else {
        eprintln!("skipping: no {}", milk.display());
        return;
    };
    let at = bytes
        .windows(13)
        .position(|w| w == b"POINTS 307200")
        .unwrap();
    let mut changed = bytes.clone();
    changed.splice(at..at + 13, b"POINTS 307201".iter().copied());
    let path = scratch("milk_307201.pcd");
    std::fs::write(&path, changed).unwrap();
    assert!(pcd_problem(&path).contains("POINTS 307201"));
}

// ---- 4. perception option ranges ----------------------------------------------------------

fn shape(options: &str, params: &str) -> Result<pile::check::Program, Diagnostics> {
    check_source(
        "shape.pile",
        &format!("strategy s {{ {params} perception shape {{ {options} }} {CLAUSES} }}"),
    )
}

#[test]
fn item4_shape_options_out_of_range_are_check_errors() {
    for options in [
        "max_rotation = 0deg",
        "max_rotation = -5deg",
        "max_rotation = 400deg",
        "rotations = 1000000000",
        "match_radius = 0mm",
        "refine = 21",
        "refine = -1",
        "refine = 1.5",
    ] {
        let d = shape(options, "")
            .err()
            .unwrap_or_else(|| panic!("{options} accepted"));
        assert!(
            codes(&d).iter().any(|c| c.contains("option_range")
                || c.contains("bad_count")
                || c.contains("type")),
            "{options}: {:?}",
            codes(&d)
        );
    }
    shape("max_rotation = 10deg, rotations = 20", "").expect("in range");
    // No refinement (the paper's evaluation) is a count of 0.
    shape("refine = 0", "").expect("refine = 0 accepted");
    shape("refine = 20", "").expect("refine = 20 accepted");
}

#[test]
fn item4_a_param_feeding_an_option_is_checked_by_default_and_after_set() {
    let d = shape("rotations = t", "param t = 0").expect_err("default 0 rejected");
    assert_eq!(codes(&d), ["pile::check::option_range"]);
    let program = shape("rotations = t", "param t = 5").unwrap();
    let s = program.strategy("s").unwrap();
    let d = parse_overrides(s, &["t=0".into()]).expect_err("--set t=0 rejected");
    assert_eq!(codes(&d), ["pile::check::option_range"]);
    parse_overrides(s, &["t=7".into()]).expect("in range");
}

// ---- 7. the literal rule ----------------------------------------------------------------

#[test]
fn item7_a_param_written_with_a_decimal_point_is_a_number() {
    let program = pile::check::check_source("adaptive.pile", pile::strategies::ADAPTIVE).unwrap();
    let s = &program.strategies[0];
    parse_overrides(s, &["ratio=4.5".into()]).expect("a number param takes 4.5");
    let d = parse_overrides(s, &["min_pushes=2.5".into()]).expect_err("a count does not");
    assert_eq!(codes(&d), ["pile::check::type_mismatch"]);
}

// ---- 9. likelihood models ---------------------------------------------------------------

#[test]
fn item9_likelihood_models_are_checked_field_by_field() {
    let good = include_str!("../models/likelihood.toml");
    pile::perception::LikelihoodModel::from_toml(good).expect("shipped");
    let cases = [
        good.replacen("\nratio_min = ", "\nratio_mxa = 3\nratio_min = ", 1),
        good.replacen("small_motion_max = 0.01", "small_motion_max = nan", 1),
        good.replacen("small_motion_max = 0.01", "small_motion_max = -0.01", 1),
        good.replacen("edges = [0.0,", "edges = [-0.5,", 1),
        good.replacen(", 1.0]", ", 1.5]", 1),
        good.replacen("ratio_max = 20.0", "ratio_max = inf", 1),
    ];
    for text in cases {
        assert_ne!(text, good);
        assert!(
            pile::perception::LikelihoodModel::from_toml(&text).is_err(),
            "accepted:\n{}",
            &text[..text.len().min(1200)]
        );
    }
}

// ---- 10. time, not only steps -----------------------------------------------------------

#[test]
fn item10_a_context_of_200000_units_decides_quickly_or_hits_the_step_limit() {
    let ctx = ContextSnapshot {
        units: (1..=200_000)
            .map(|id| UnitSnapshot {
                id,
                area: Some(f64::from(id)),
                ..UnitSnapshot::default()
            })
            .collect(),
        ..ContextSnapshot::default()
    };
    let program = common::program("s.pile", &format!("strategy s {{ {CLAUSES} }}"));
    let interp = Interpreter::new(&program, "s").unwrap();
    let start = Instant::now();
    let _ = interp.decide(&ctx);
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
}

// ---- 11. smaller ------------------------------------------------------------------------

#[test]
fn item11_a_comment_ends_at_a_lone_carriage_return() {
    let text = format!(
        "# a strategy\rstrategy s {{\r{}\r}}\r",
        CLAUSES.replace('\n', "\r")
    );
    let program = check_source("cr.pile", &text).expect("checks");
    assert_eq!(program.strategies.len(), 1);
}

// ---- 6. one failing episode does not lose the evaluation ---------------------------------

#[test]
fn item6_a_failed_episode_is_recorded_and_the_others_finish() {
    use pile::experiment::{EvalOptions, eval, report};
    let program = common::program("g.pile", pile::strategies::GRASP_ONLY);
    let interp = Interpreter::new(&program, &program.strategies[0].name).unwrap();
    let out = scratch("eval_out");
    // Seed 2's trace cannot be created: a directory stands at its path.
    let name = &program.strategies[0].name;
    std::fs::create_dir_all(out.join(format!("traces/{name}-green_box-2.jsonl"))).unwrap();
    let options = EvalOptions {
        scenes: vec!["tests/scenes/green_box.toml".into()],
        seeds: vec![1, 2],
        jobs: 1,
        max_cycles: 3,
        downscale: Some(4),
        model: None,
        out: Some(out.clone()),
        shard: None,
        reports: false,
    };
    let results = eval::run_all(&[interp], &options, &|_| {}).expect("the evaluation finishes");
    assert_eq!(results.episodes.len(), 2);
    assert!(results.episodes[0].error.is_none());
    let failed = &results.episodes[1];
    assert_eq!(failed.summary.end, pile::vocab::EndReason::Failed);
    assert!(
        failed
            .error
            .as_deref()
            .unwrap()
            .contains("green_box-2.jsonl"),
        "{failed:?}"
    );
    let table = report::table2(&results);
    assert!(table.contains("1 failed episode(s)"), "{table}");
    assert!(table.contains("seed 2:"), "{table}");
    // The JSON keeps the error and reads back.
    let back: eval::Results = serde_json::from_str(&report::json(&results)).unwrap();
    assert_eq!(back, results);
}

// ---- 8. outputs ---------------------------------------------------------------------------

fn pile_cmd(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_pile"))
        .args(args)
        .output()
        .expect("runs")
}

const RUN: [&str; 8] = [
    "run",
    "strategies/grasp_only.pile",
    "--scene",
    "tests/scenes/green_box.toml",
    "--downscale",
    "4",
    "--max-cycles",
    "2",
];

#[test]
fn item8_a_trace_never_replaces_the_strategy_or_the_scene() {
    let copy = scratch("strategy_copy.pile");
    std::fs::copy("strategies/grasp_only.pile", &copy).unwrap();
    let mut args = RUN.to_vec();
    args[1] = copy.to_str().unwrap();
    for target in [copy.to_str().unwrap(), "tests/scenes/green_box.toml"] {
        let o = pile_cmd(&[&args[..], &["--quiet", "--trace", target]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("an input of this run"), "{err}");
    }
    assert_eq!(
        std::fs::read_to_string(&copy).unwrap(),
        std::fs::read_to_string("strategies/grasp_only.pile").unwrap()
    );
}

#[test]
fn item8_an_evaluation_never_replaces_its_inputs_and_says_so_before_it_runs() {
    let dir = scratch("eval_over_input");
    std::fs::create_dir_all(&dir).unwrap();
    // A scene saved under the name of one of the evaluation's outputs.
    let scene = dir.join("results.json");
    std::fs::copy("tests/scenes/green_box.toml", &scene).unwrap();
    let o = pile_cmd(&[
        "eval",
        "--strategies",
        "strategies/grasp_only.pile",
        "--scenes",
        scene.to_str().unwrap(),
        "--seeds",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("an input of this run"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&scene).unwrap(),
        std::fs::read_to_string("tests/scenes/green_box.toml").unwrap()
    );
    assert!(!dir.join("traces").exists(), "no episode ran");
}

#[test]
fn item8_a_trace_under_a_file_says_which_file_is_in_the_way() {
    let file = scratch("a_file");
    std::fs::write(&file, "x").unwrap();
    let trace = file.join("t.jsonl");
    let o = pile_cmd(&[&RUN[..], &["--quiet", "--trace", trace.to_str().unwrap()]].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("is a file"), "{err}");
}

#[test]
fn item8_a_failed_run_leaves_the_old_trace() {
    let old = scratch("old.jsonl");
    std::fs::write(&old, "old trace\n").unwrap();
    let blocker = scratch("images_blocker");
    std::fs::write(&blocker, "x").unwrap();
    let images = blocker.join("pictures");
    let o = pile_cmd(
        &[
            &RUN[..],
            &[
                "--quiet",
                "--trace",
                old.to_str().unwrap(),
                "--images",
                images.to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&old).unwrap(), "old trace\n");
}

#[test]
fn item8_sigterm_ends_the_run_with_an_interrupted_event() {
    use std::io::{BufRead, BufReader};
    let trace = scratch("interrupted.jsonl");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_pile"))
        .args([
            "run",
            "strategies/adaptive.pile",
            "--scene",
            "scenes/demo.toml",
        ])
        .args(["--downscale", "4", "--max-cycles", "200", "--trace"])
        .arg(&trace)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    // Wait for the first cycle, then ask the process to stop.
    for line in lines.by_ref() {
        if line.unwrap().contains("observe") {
            break;
        }
    }
    let status = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    for _ in lines {}
    let code = child.wait().unwrap();
    assert_eq!(code.code(), Some(1));
    let text = std::fs::read_to_string(&trace).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert_eq!(last["event"], "end", "{last}");
    assert!(last.to_string().contains("interrupted"), "{last}");
}

// ---- 5. scenes and meshes ---------------------------------------------------------------

const TETRAHEDRON: &str = "mtllib m.mtl\nusemtl red\nv 0 0 0\nv 0.04 0 0\nv 0 0.04 0\nv 0 0 0.04\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

fn mesh_scene(dir: &str, obj: &str, mtl: &str, item: &str) -> PathBuf {
    let d = scratch(dir);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("m.obj"), obj).unwrap();
    std::fs::write(d.join("m.mtl"), mtl).unwrap();
    let scene = d.join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "name = \"mesh\"\n[pile]\ncenter = [0.0, 0.0]\nradius = 0.0\n[[item]]\nname = \"t\"\nshape = \"mesh\"\nmass = 0.05\n{item}\n"
        ),
    )
    .unwrap();
    scene
}

#[test]
fn item5_a_short_kd_line_leaves_the_mesh_grey() {
    let scene = mesh_scene(
        "kd",
        TETRAHEDRON,
        "newmtl red\nKd 0.5 0.5\n",
        "path = \"m.obj\"",
    );
    pile::robot::sim::SimRobot::from_file(&scene, None).expect("a broken MTL is not fatal");
}

#[test]
fn item5_meshes_that_are_devices_or_not_finite_are_errors() {
    let scene = mesh_scene("dev", TETRAHEDRON, "", "path = \"/dev/zero\"");
    let e = pile::robot::sim::SimRobot::from_file(&scene, None)
        .err()
        .expect("refused");
    assert!(e.to_string().contains("not a regular file"), "{e}");
    let nan = TETRAHEDRON.replace("v 0.04 0 0", "v nan 0 0");
    let scene = mesh_scene("nan", &nan, "", "path = \"m.obj\"");
    let e = pile::robot::sim::SimRobot::from_file(&scene, None)
        .err()
        .expect("refused");
    assert!(e.to_string().contains("finite"), "{e}");
}

#[test]
fn item5_scene_values_out_of_range_are_errors() {
    use pile::robot::sim::Scene;
    let base = "name = \"s\"\n[pile]\ncenter = [0.0, 0.0]\nradius = 0.05\n";
    let mesh = "[[item]]\nname = \"t\"\nshape = \"mesh\"\npath = \"m.obj\"\nmass = 0.05\n";
    let cube = "[[item]]\nname = \"b\"\nshape = \"box\"\nsize = [0.05, 0.05, 0.05]\ncolor = [200, 50, 50]\nmass = 0.05\n";
    for (text, expect) in [
        (format!("{base}{mesh}scale = inf\n"), "scale"),
        (format!("{base}{mesh}scale = 1e30\n"), "scale"),
        (
            format!("{base}[camera]\ndownscale = 4294967297\n{cube}"),
            "downscale",
        ),
        (
            format!("{base}{}", cube.repeat(201)),
            "over the limit of 200",
        ),
        (
            format!(
                "name = \"a\\u001b[31mred\"\n[pile]\ncenter = [0.0, 0.0]\nradius = 0.05\n{cube}"
            ),
            "control",
        ),
        (
            format!("{base}{cube}size = [0.05, 0.05\n"),
            "at line 11, column 19",
        ),
    ] {
        let e = Scene::parse(&text, std::path::Path::new("s.toml")).expect_err(&text);
        assert!(e.to_string().contains(expect), "{text}\n=> {e}");
        assert!(e.to_string().contains("s.toml"), "{e}");
    }
}

// ---- 11. the rest -------------------------------------------------------------------------

#[test]
fn item11_pile_builtins_into_a_closed_pipe_does_not_panic() {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_pile"))
        .arg("builtins")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn item11_a_context_must_be_an_object() {
    assert!(ContextSnapshot::from_json("[]").is_err());
    assert!(ContextSnapshot::from_json("{\"units\": []}").is_ok());
}

#[test]
fn item11_a_robot_config_pair_with_three_values_is_an_error() {
    let e =
        pile::robot::ros2::Ros2Config::from_toml("[workspace]\nx = [0.1, 0.2, 0.3]\n", "r.toml")
            .expect_err("three values");
    assert!(e.to_string().contains("r.toml"), "{e}");
}

#[test]
fn item11_a_frame_with_nan_intrinsics_names_its_file() {
    let d = scratch("nan_frame");
    std::fs::create_dir_all(&d).unwrap();
    image::RgbImage::from_pixel(4, 3, image::Rgb([1, 2, 3]))
        .save(d.join("f_rgb.tiff"))
        .unwrap();
    image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_pixel(4, 3, image::Luma([900]))
        .save(d.join("f_depth.tiff"))
        .unwrap();
    let xml = d.join("f.xml");
    std::fs::write(&xml, "<depth><focal_length_x>525</focal_length_x><focal_length_y>525</focal_length_y><principal_point_x>nan</principal_point_x><principal_point_y>1</principal_point_y></depth>").unwrap();
    let e = pile::perception::io::load_grabber(&xml).expect_err("NaN refused");
    assert!(
        e.to_string().contains("f_rgb.tiff") && e.to_string().contains("finite"),
        "{e}"
    );
}
