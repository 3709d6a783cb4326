//! Fuzz targets on stable Rust (proptest), one per family of hostile input (issue 13): the
//! grammar, the checker with the interpreter and `--set`, scene TOML, PCD files, grabber
//! frames, likelihood models, robot configurations and ROS 2 image messages.
//!
//! Each target mutates the seed files of `tests/fuzz/corpus/<target>/` (bytes replaced,
//! inserted, deleted, duplicated, hostile tokens spliced in) and feeds the result to the
//! reader; any panic fails the test, with proptest's shrunk input. Errors are the expected
//! answer. CI runs `PILE_FUZZ_CASES` cases per target (default 300: a few seconds each);
//! run longer locally with e.g. `PILE_FUZZ_CASES=100000 cargo test --release --test fuzz`.
//!
//! Why not cargo-fuzz: it needs a nightly toolchain (sanitizer flags), which this project's
//! CI does not have; proptest runs on stable inside `cargo test`.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Tokens that broke readers before: numbers out of range, non-numbers, huge counts.
const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e30",
    "-1",
    "0",
    "4294967297",
    "99999999999999999999",
    "1e400",
    "0deg",
    "-5deg",
    "1000000000",
    "{",
    "}",
    "(",
    ")",
    "\r",
    "\n",
    "#",
    "\"",
    "[",
    "]",
    "=",
    "let x = x\n",
    "def f() = f()\n",
    "\u{1b}[31m",
    "\u{0}",
    "é",
    ".",
    ",",
    "->",
    "POINTS ",
    "DATA binary\n",
    "DATA binary_compressed\n",
    "DATA ascii\n",
    "COUNT 1000000 ",
];

fn cases() -> u32 {
    std::env::var("PILE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300)
}

fn corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flatten()
        .map(|e| e.path())
        .collect();
    files.sort();
    let seeds: Vec<Vec<u8>> = files.iter().map(|p| std::fs::read(p).unwrap()).collect();
    assert!(!seeds.is_empty(), "no seeds in {}", dir.display());
    seeds
}

#[derive(Debug, Clone)]
enum Edit {
    Replace(usize, u8),
    Insert(usize, u8),
    Delete(usize, usize),
    Duplicate(usize, usize),
    Token(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Replace(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Insert(i, b)),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| Edit::Delete(i, n)),
        (any::<usize>(), 1usize..256).prop_map(|(i, n)| Edit::Duplicate(i, n)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, t)| Edit::Token(i, t)),
    ]
}

fn apply(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for e in edits {
        let at = |i: usize, len: usize| if len == 0 { 0 } else { i % (len + 1) };
        match *e {
            Edit::Replace(i, v) if !b.is_empty() => {
                let n = b.len();
                b[i % n] = v;
            }
            Edit::Replace(..) => {}
            Edit::Insert(i, v) => {
                let i = at(i, b.len());
                b.insert(i, v);
            }
            Edit::Delete(i, n) => {
                let i = at(i, b.len());
                let end = (i + n).min(b.len());
                b.drain(i..end);
            }
            Edit::Duplicate(i, n) => {
                let i = at(i, b.len());
                let end = (i + n).min(b.len());
                let chunk: Vec<u8> = b[i..end].to_vec();
                b.splice(i..i, chunk);
            }
            Edit::Token(i, t) => {
                let i = at(i, b.len());
                let token = TOKENS[t % TOKENS.len()].as_bytes();
                b.splice(i..i, token.iter().copied());
            }
        }
    }
    b
}

/// Longest a single case may take before it counts as a hang.
const HANG: std::time::Duration = std::time::Duration::from_secs(10);

/// Runs `target` on mutations of the corpus of `name`, the seeds themselves first. The
/// target says whether the input was accepted (`true`) or answered with an error; a panic,
/// or a case slower than [`HANG`], fails. Prints one line of counts for the issue's table.
fn fuzz(name: &str, target: impl Fn(&[u8]) -> bool) {
    use std::cell::Cell;
    let seeds = corpus(name);
    let (tried, errors, slowest) = (Cell::new(0u64), Cell::new(0u64), Cell::new(0f64));
    let run = |b: &[u8]| {
        let start = std::time::Instant::now();
        let accepted = target(b);
        let took = start.elapsed();
        tried.set(tried.get() + 1);
        errors.set(errors.get() + u64::from(!accepted));
        slowest.set(slowest.get().max(took.as_secs_f64()));
        took
    };
    for s in &seeds {
        run(s);
    }
    let mut runner = TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = (0..seeds.len(), prop::collection::vec(edit(), 1..8));
    runner
        .run(&strategy, |(i, edits)| {
            let took = run(&apply(&seeds[i], &edits));
            prop_assert!(took < HANG, "a case took {took:?}");
            Ok(())
        })
        .unwrap_or_else(|e| panic!("fuzz target {name}: {e}"));
    eprintln!(
        "fuzz {name}: {} cases, {} clean errors, {} accepted, slowest {:.3} s, 0 panics",
        tried.get(),
        errors.get(),
        tried.get() - errors.get(),
        slowest.get()
    );
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-fuzz-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn fuzz_grammar() {
    let mut sources = pile::source::Sources::new();
    let id = sources.add("fuzz.pile", "");
    fuzz("grammar", |b| {
        let _ = pile::syntax::parse_expr(id, &text(b));
        pile::syntax::parse_file(id, &text(b)).is_ok()
    });
}

#[test]
fn fuzz_checker_and_interpreter() {
    use pile::eval::{ContextSnapshot, Interpreter, LastSnapshot, UnitSnapshot};
    let unit = |id, area| UnitSnapshot {
        id,
        area: Some(area),
        height: Some(0.05),
        width: Some(0.04),
        length: Some(0.06),
        clearance: Some(0.02),
        pushes: 2,
        ratio: Some(7.0),
        ..UnitSnapshot::default()
    };
    let contexts = [
        ContextSnapshot::default(),
        ContextSnapshot {
            units: vec![unit(1, 0.003), unit(2, 0.001)],
            last_target: Some(1),
            last: LastSnapshot {
                action: pile::vocab::ActionKind::Push,
                topology: pile::vocab::Topology::Matched,
                matched: true,
                ratio: f64::INFINITY,
                ..LastSnapshot::default()
            },
            ..ContextSnapshot::default()
        },
    ];
    let handler =
        miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor());
    fuzz("checker", |b| {
        let source = text(b);
        match pile::check::check_source("fuzz.pile", &source) {
            Ok(program) => {
                let mut clean = true;
                for s in &program.strategies {
                    let interp = Interpreter::new(&program, &s.name).expect("checked strategy");
                    for ctx in &contexts {
                        let _ = interp.decide(ctx);
                    }
                    // `--set` with each param's name and a hostile value.
                    let sets: Vec<String> = s
                        .params
                        .iter()
                        .map(|p| format!("{}={}", p.name, source.len() % 7))
                        .collect();
                    clean &= pile::check::parse_overrides(s, &sets).is_ok();
                }
                clean
            }
            Err(diagnostics) => {
                // Rendering is part of the answer: it must not panic either.
                for d in &diagnostics.items {
                    let mut out = String::new();
                    let _ = handler.render_report(&mut out, d as &dyn miette::Diagnostic);
                }
                let _ = diagnostics.to_json();
                false
            }
        }
    });
}

#[test]
fn fuzz_scene_toml() {
    fuzz("scene", |b| {
        pile::robot::sim::Scene::parse(&text(b), Path::new("fuzz.toml")).is_ok()
    });
}

#[test]
fn fuzz_pcd() {
    let path = scratch("pcd").join("cloud.pcd");
    fuzz("pcd", |b| {
        std::fs::write(&path, b).unwrap();
        let cloud = pile::perception::pcd::load_pcd_cloud(&path).is_ok();
        pile::perception::pcd::load_pcd(&path).is_ok() || cloud
    });
}

#[test]
fn fuzz_grabber_frames() {
    let dir = scratch("grabber");
    let xml = dir.join("frame.xml");
    image::RgbImage::from_pixel(8, 6, image::Rgb([90, 120, 30]))
        .save(dir.join("frame_rgb.tiff"))
        .unwrap();
    image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_pixel(8, 6, image::Luma([800]))
        .save(dir.join("frame_depth.tiff"))
        .unwrap();
    fuzz("grabber", |b| {
        std::fs::write(&xml, b).unwrap();
        match pile::perception::io::load_grabber(&xml) {
            Ok(obs) => {
                let _ =
                    pile::perception::segment(&obs, &pile::perception::SegmentParams::default());
                true
            }
            Err(_) => false,
        }
    });
}

#[test]
fn fuzz_likelihood_models() {
    fuzz("likelihood", |b| {
        match pile::perception::LikelihoodModel::from_toml(&text(b)) {
            Ok(m) => {
                // An accepted model round-trips through its own TOML.
                pile::perception::LikelihoodModel::from_toml(&m.to_toml()).expect("round trip");
                true
            }
            Err(_) => false,
        }
    });
}

#[test]
fn fuzz_robot_configs() {
    fuzz("robot_config", |b| {
        pile::robot::ros2::Ros2Config::from_toml(&text(b), "fuzz.toml").is_ok()
    });
}

/// Image messages built field by field (sizes, steps, encodings, intrinsics chosen to
/// disagree), besides the mutated JSON of the corpus.
#[test]
fn fuzz_ros2_image_fields() {
    use pile::robot::ros2::image::{decode_depth, decode_rgb, intrinsics};
    use pile::robot::ros2::msgs::{CameraInfo, Image};
    let seed: serde_json::Value =
        serde_json::from_slice(&corpus("ros2_image")[0]).expect("seed frame");
    let info: CameraInfo = serde_json::from_value(seed["info"].clone()).unwrap();
    let image: Image = serde_json::from_value(seed["rgb"].clone()).unwrap();
    let number = prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(-1.0),
        Just(0.0),
        Just(525.0),
        Just(1e300)
    ];
    let size = prop_oneof![0u32..8, Just(u32::MAX), Just(65536u32), Just(16385u32)];
    let encoding = prop_oneof![
        Just("rgb8"),
        Just("bgr8"),
        Just("32FC1"),
        Just("16UC1"),
        Just("mono16"),
        Just("yuv422")
    ];
    let strategy = (
        (size.clone(), size.clone(), size.clone(), size),
        (number.clone(), number.clone(), number.clone(), number),
        (
            encoding,
            any::<u8>(),
            0u32..64,
            prop::collection::vec(any::<u8>(), 0..512),
        ),
        any::<bool>(),
    );
    let mut runner = TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    });
    let (tried, errors) = (std::cell::Cell::new(0u64), std::cell::Cell::new(0u64));
    runner
        .run(
            &strategy,
            |((iw, ih, w, h), (fx, fy, cx, cy), (enc, big, step, data), consistent)| {
                let mut info = info.clone();
                (info.width, info.height) = (iw, ih);
                (info.k[0], info.k[4], info.k[2], info.k[5]) = (fx, fy, cx, cy);
                let mut img = image.clone();
                (img.width, img.height, img.step, img.is_bigendian) = (w, h, step, big);
                img.encoding = enc.to_string();
                img.data = data;
                if consistent && w < 64 && h < 64 {
                    // Sizes that agree, so that decoding runs on the values.
                    (info.width, info.height) = (w, h);
                    img.step = w * if enc.starts_with("32") { 4 } else { 3 };
                    img.data.resize((img.step * h) as usize, 7);
                }
                tried.set(tried.get() + 1);
                let ok = match intrinsics(&info) {
                    Ok(intr) => {
                        let rgb = decode_rgb(&img, &intr).is_ok();
                        decode_depth(&img, &intr).is_ok() || rgb
                    }
                    Err(_) => false,
                };
                errors.set(errors.get() + u64::from(!ok));
                Ok(())
            },
        )
        .unwrap_or_else(|e| panic!("fuzz target ros2_image_fields: {e}"));
    eprintln!(
        "fuzz ros2_image_fields: {} cases, {} clean errors, {} accepted, 0 panics",
        tried.get(),
        errors.get(),
        tried.get() - errors.get()
    );
}

#[test]
fn fuzz_ros2_image_messages() {
    use pile::robot::ros2::image::{decode_depth, decode_rgb, intrinsics};
    use pile::robot::ros2::msgs::{CameraInfo, Image};
    #[derive(serde::Deserialize)]
    struct Frame {
        info: CameraInfo,
        rgb: Image,
        depth: Image,
    }
    fuzz("ros2_image", |b| {
        let Ok(frame) = serde_json::from_slice::<Frame>(b) else {
            return false;
        };
        match intrinsics(&frame.info) {
            Ok(intr) => {
                let rgb = decode_rgb(&frame.rgb, &intr).is_ok();
                decode_depth(&frame.depth, &intr).is_ok() && rgb
            }
            Err(_) => false,
        }
    });
}
