//! Helpers shared by the integration tests: the `pile` binary run as a user runs it,
//! diagnostics rendered as a user sees them, real-data paths, and a small analytic RGB-D
//! renderer of boxes on a table.
#![allow(dead_code)]

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use pile::observation::{Intrinsics, Observation};

/// Runs the `pile` binary that cargo built for this test, without colours.
pub fn pile(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_pile"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("run pile")
}

/// The fenced code blocks of a Markdown file, as (info string, body), in order.
pub fn fenced_blocks(path: impl AsRef<std::path::Path>) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = Vec::new();
    let mut current: Option<(String, String)> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start().strip_prefix("```")) {
            (None, Some(tag)) => current = Some((tag.trim().to_string(), String::new())),
            (Some(_), Some(_)) => out.push(current.take().unwrap()),
            (Some((_, body)), None) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) => {}
        }
    }
    out
}

/// The standard output of a run that must have succeeded (else its output, in the panic).
pub fn ok(o: &std::process::Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The real recorded data folder, or `None` after printing why the test is skipped.
pub fn real_data(test: &str) -> Option<std::path::PathBuf> {
    let dir = pile::perception::real_data_dir();
    if dir.is_none() {
        eprintln!("skipping {test}: no real data (set PILE_REAL_DATA or provide ../shared/data)");
    }
    dir
}

/// A box standing on the table.
#[derive(Debug, Clone, Copy)]
pub struct Item {
    /// Centre of the footprint on the table (metres).
    pub x: f64,
    /// See `x`.
    pub y: f64,
    /// Turn about the vertical, radians.
    pub yaw: f64,
    /// Full sizes along its own x, y, z.
    pub size: [f64; 3],
    /// `Some(seed)`: random colour patches of 8 mm; `None`: uniform green.
    pub texture: Option<u64>,
}

impl Item {
    pub fn textured(x: f64, y: f64, size: [f64; 3], seed: u64) -> Item {
        Item {
            x,
            y,
            yaw: 0.0,
            size,
            texture: Some(seed),
        }
    }

    /// The same item pushed by (dx, dy) and turned by `dyaw`.
    pub fn pushed(self, dx: f64, dy: f64, dyaw: f64) -> Item {
        Item {
            x: self.x + dx,
            y: self.y + dy,
            yaw: self.yaw + dyaw,
            ..self
        }
    }

    fn table_from_item(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x, self.y, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw),
        )
    }
}

/// The camera 0.75 m above the table, 0.45 m behind the origin, looking down 55 degrees.
pub fn camera_pose() -> Isometry3<f64> {
    // Optical frame: z forward, x right, y down. Build the table-from-camera rotation from
    // the camera axes expressed in the table frame.
    let pitch = 55f64.to_radians();
    let fwd = Vector3::new(0.0, pitch.cos(), -pitch.sin());
    let right = Vector3::new(1.0, 0.0, 0.0);
    let down = fwd.cross(&right);
    let m = nalgebra::Matrix3::from_columns(&[right, down, fwd]);
    let rot = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(m));
    Isometry3::from_parts(Translation3::new(0.0, -0.45, 0.75), rot)
}

fn hash(mut x: u64) -> u64 {
    x ^= x >> 33;
    x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
    x ^= x >> 33;
    x = x.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    x ^ (x >> 33)
}

fn patch_color(seed: u64, a: f64, b: f64, face: u64) -> [u8; 3] {
    let (i, j) = (
        (a / 0.008).floor() as i64 as u64,
        (b / 0.008).floor() as i64 as u64,
    );
    let h = hash(seed ^ hash(i.wrapping_mul(73_856_093) ^ j.wrapping_mul(19_349_663) ^ face << 40));
    [
        (h & 0xff) as u8,
        (h >> 8 & 0xff) as u8,
        (h >> 16 & 0xff) as u8,
    ]
}

/// Ray-casts the table (a grey-brown plane with a faint 5 cm grid) and the items.
pub fn render(items: &[Item]) -> Observation {
    let k = Intrinsics::KINECT_V1;
    let pose = camera_pose();
    let origin = pose * Point3::origin();
    let n = (k.width * k.height) as usize;
    let mut rgb = vec![[0u8; 3]; n];
    let mut depth = vec![f32::NAN; n];
    let frames: Vec<Isometry3<f64>> = items
        .iter()
        .map(|it| it.table_from_item().inverse())
        .collect();
    for v in 0..k.height {
        for u in 0..k.width {
            let i = (v * k.width + u) as usize;
            let dir_cam = k.back_project(f64::from(u), f64::from(v), 1.0).coords; // z = 1
            let dir = pose.rotation * dir_cam;
            let mut best = f64::INFINITY;
            let mut color = [0u8; 3];
            if dir.z < 0.0 {
                let s = -origin.z / dir.z;
                let p = origin + dir * s;
                if p.x.abs() < 0.6 && p.y > -0.2 && p.y < 0.8 {
                    best = s;
                    let line =
                        (p.x / 0.05).fract().abs() < 0.04 || (p.y / 0.05).fract().abs() < 0.04;
                    color = if line {
                        [120, 100, 80]
                    } else {
                        [150, 130, 105]
                    };
                }
            }
            for (it, inv) in items.iter().zip(&frames) {
                let o = inv * origin;
                let d = inv.rotation * dir;
                let half = [it.size[0] / 2.0, it.size[1] / 2.0, it.size[2] / 2.0];
                let lo = [-half[0], -half[1], 0.0];
                let hi = [half[0], half[1], it.size[2]];
                let (mut t0, mut t1, mut axis) = (0.0f64, f64::INFINITY, 0usize);
                let mut ok = true;
                for a in 0..3 {
                    if d[a].abs() < 1e-12 {
                        if o[a] < lo[a] || o[a] > hi[a] {
                            ok = false;
                        }
                        continue;
                    }
                    let (mut ta, mut tb) = ((lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]);
                    if ta > tb {
                        std::mem::swap(&mut ta, &mut tb);
                    }
                    if ta > t0 {
                        t0 = ta;
                        axis = a;
                    }
                    t1 = t1.min(tb);
                }
                if ok && t0 <= t1 && t0 > 0.0 && t0 < best {
                    best = t0;
                    let p = o + d * t0;
                    let (a, b) = match axis {
                        0 => (p.y, p.z),
                        1 => (p.x, p.z),
                        _ => (p.x, p.y),
                    };
                    color = match it.texture {
                        Some(seed) => {
                            let c = patch_color(seed, a, b, axis as u64);
                            if axis == 2 { c } else { c.map(|x| x / 2 + 20) }
                        }
                        None => {
                            if axis == 2 {
                                [40, 170, 60]
                            } else {
                                [30, 130, 45]
                            }
                        }
                    };
                }
            }
            if best.is_finite() {
                // Depth along the optical axis: dir_cam has z = 1, so depth = s.
                depth[i] = best as f32;
                rgb[i] = color;
            }
        }
    }
    Observation {
        intrinsics: k,
        rgb,
        depth,
        camera_pose: Some(pose),
        stamp: 0.0,
    }
}

/// Kinect-like depth noise: Gaussian, sigma = 1.5 mm x z^2 (z in metres), seeded.
pub fn with_noise(mut obs: Observation, seed: u64) -> Observation {
    for (i, z) in obs.depth.iter_mut().enumerate() {
        if z.is_finite() {
            let h = hash(seed ^ hash(i as u64));
            let (u1, u2) = (
                ((h >> 11) as f64 + 1.0) / (1u64 << 53) as f64,
                (h & 0x7ff) as f64 / 2048.0,
            );
            let g = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            *z += (0.0015 * f64::from(*z).powi(2) * g) as f32;
        }
    }
    obs
}

// ---- diagnostics ----

use miette::{Diagnostic, GraphicalReportHandler, GraphicalTheme};

use pile::diagnostic::Diagnostics;

/// Renders diagnostics as a user sees them, without colour, at width 80.
pub fn render_diagnostics(diagnostics: &Diagnostics) -> String {
    let handler =
        GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor()).with_width(80);
    let mut out = String::new();
    for d in &diagnostics.items {
        handler
            .render_report(&mut out, d as &dyn Diagnostic)
            .expect("render");
    }
    out
}

/// Checks a program from text, panicking with the rendered diagnostics on failure.
pub fn program(name: &str, text: &str) -> pile::check::Program {
    pile::check::check_source(name, text).unwrap_or_else(|d| panic!("{}", render_diagnostics(&d)))
}

/// A fresh scratch directory for one test (under the system's temp dir).
pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Writes `files` (relative path, text) under `dir`, creating directories.
pub fn write_files(dir: &std::path::Path, files: &[(&str, &str)]) {
    for (path, text) in files {
        let path = dir.join(path);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }
}

/// Runs `pile` in directory `dir` with extra environment variables.
pub fn pile_in(dir: &std::path::Path, args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_pile"));
    command
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .env_remove("PILE_LIB");
    for (k, v) in env {
        command.env(k, v);
    }
    command.output().expect("run pile")
}
