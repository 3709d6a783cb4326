//! `pile render`: build a scene's settled pile and write its RGB, depth and instance images.

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::{InstanceImage, Scene, SimError, noise, pile};
use crate::observation::Observation;

/// What `render_command` did, for the CLI to print.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderReport {
    /// Scene name.
    pub scene: String,
    /// Seed used.
    pub seed: u64,
    /// Items in the pile.
    pub items: usize,
    /// Optional items skipped (mesh not present).
    pub skipped: Vec<String>,
    /// Whether the pile came to rest.
    pub settled: bool,
    /// Wall time to load, drop and settle, milliseconds.
    pub build_ms: f64,
    /// Wall time of the render, milliseconds.
    pub render_ms: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl fmt::Display for RenderReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "scene {} (seed {}): {} items",
            self.scene, self.seed, self.items
        )?;
        if !self.skipped.is_empty() {
            writeln!(
                f,
                "skipped (assets not present): {}",
                self.skipped.join(", ")
            )?;
        }
        writeln!(
            f,
            "pile {}; build {:.0} ms, render {:.1} ms",
            if self.settled {
                "settled"
            } else {
                "still moving"
            },
            self.build_ms,
            self.render_ms
        )?;
        for p in &self.files {
            writeln!(f, "wrote {}", p.display())?;
        }
        Ok(())
    }
}

/// Builds the scene at `scene_path` (with `seed` instead of the file's seed, if given),
/// renders it and writes `rgb.png`, `depth.png` (colour-mapped) and `instances.png` to
/// `out_dir`, which is created if needed.
pub fn render_command(
    scene_path: &Path,
    seed: Option<u64>,
    out_dir: &Path,
) -> Result<RenderReport, SimError> {
    let t0 = Instant::now();
    let mut scene = Scene::load(scene_path)?;
    if let Some(s) = seed {
        scene.seed = s;
    }
    let (mut world, report) = pile::build(&scene)?;
    let build_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    let (obs, ids) = world.render_with_truth();
    let render_ms = t1.elapsed().as_secs_f64() * 1e3;
    std::fs::create_dir_all(out_dir).map_err(|source| SimError::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let files = write_images(&obs, &ids, out_dir)?;
    Ok(RenderReport {
        scene: scene.name,
        seed: scene.seed,
        items: report.dropped,
        skipped: report.skipped,
        settled: report.settled,
        build_ms,
        render_ms,
        files,
    })
}

/// Writes the three PNGs of a frame; returns their paths.
pub fn write_images(
    obs: &Observation,
    ids: &InstanceImage,
    dir: &Path,
) -> Result<Vec<PathBuf>, SimError> {
    let (w, h) = (obs.intrinsics.width, obs.intrinsics.height);
    let rgb: Vec<u8> = obs.rgb.iter().flatten().copied().collect();
    let depth = colour_map_depth(&obs.depth);
    let inst: Vec<u8> = ids.ids.iter().flat_map(|&k| instance_colour(k)).collect();
    let mut files = Vec::new();
    for (name, data) in [
        ("rgb.png", rgb),
        ("depth.png", depth),
        ("instances.png", inst),
    ] {
        let path = dir.join(name);
        image::save_buffer(&path, &data, w, h, image::ExtendedColorType::Rgb8).map_err(|e| {
            SimError::Image {
                path: path.clone(),
                problem: e.to_string(),
            }
        })?;
        files.push(path);
    }
    Ok(files)
}

/// Near = warm, far = cool over the frame's 1st-85th depth percentiles (so the floor beyond
/// the table does not flatten the table's gradient); no return = black.
fn colour_map_depth(depth: &[f32]) -> Vec<u8> {
    let mut valid: Vec<f32> = depth.iter().copied().filter(|d| d.is_finite()).collect();
    valid.sort_by(f32::total_cmp);
    let at = |q: f32| {
        valid
            .get(((valid.len() as f32 - 1.0) * q) as usize)
            .copied()
    };
    let (lo, hi) = (at(0.01).unwrap_or(0.0), at(0.85).unwrap_or(1.0));
    let span = (hi - lo).max(1e-6);
    depth
        .iter()
        .flat_map(|&d| {
            if !d.is_finite() {
                return [0, 0, 0];
            }
            let t = ((d - lo) / span).clamp(0.0, 1.0);
            // A compact jet-like ramp: red (near) -> yellow -> green -> cyan -> blue (far).
            let r = (1.5 - (4.0 * t - 0.5).abs()).clamp(0.0, 1.0);
            let g = (1.5 - (4.0 * t - 2.0).abs()).clamp(0.0, 1.0);
            let b = (1.5 - (4.0 * t - 3.5).abs()).clamp(0.0, 1.0);
            [r, g, b].map(|c| (c * 255.0) as u8)
        })
        .collect()
}

/// A distinct, stable colour per instance id (0 = black).
fn instance_colour(k: u16) -> [u8; 3] {
    if k == 0 {
        return [0, 0, 0];
    }
    let h = noise::mix(u64::from(k));
    [
        (h & 0xff) as u8 | 0x40,
        ((h >> 8) & 0xff) as u8 | 0x40,
        ((h >> 16) & 0xff) as u8 | 0x40,
    ]
}
