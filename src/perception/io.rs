//! Recorded observations: PCD files, PCL grabber frames and small TOML frame files.
//!
//! * `*.pcd` (pcd-rs; ascii, binary and binary_compressed). An organized cloud (height > 1)
//!   becomes an image: depth is the point's z, the colour its `rgb`/`rgba` field, and the
//!   pinhole intrinsics are recovered from the points by least squares (u = fx x/z + cx).
//!   An unorganized cloud in a camera frame is z-buffered with the Kinect v1 intrinsics;
//!   one that is not (no point with z > 0) is an error: read it with
//!   [`super::pcd::load_pcd_cloud`].
//! * PCL grabber frames: `NAME.xml` (focal lengths, principal point, depth factor) beside
//!   `NAME_rgb.tiff` (8-bit RGB) and `NAME_depth.tiff` (16-bit, 0 = no return).
//! * `NAME.toml`: `rgb`, `depth` (16-bit PNG or TIFF) paths relative to the file,
//!   `depth_scale` (metres per unit), `fx fy cx cy`, optional `camera_pose` as
//!   `translation = [x, y, z]` and `rotation_rpy_deg = [r, p, y]`.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::observation::{Intrinsics, Observation};

use super::error::PerceptionError;

/// Reads an observation from a `.pcd`, grabber `.xml` or `.toml` frame file.
pub fn load_observation(path: &Path) -> Result<Observation, PerceptionError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("pcd") => super::pcd::load_pcd(path),
        Some("xml") => load_grabber(path),
        Some("toml") => load_toml_frame(path),
        _ => Err(PerceptionError::bad_file(
            path,
            "unknown observation format (expected .pcd, grabber .xml or .toml)",
        )),
    }
}

fn read_text(path: &Path) -> Result<String, PerceptionError> {
    std::fs::read_to_string(path).map_err(|source| PerceptionError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Value of the first `<tag>` inside `<section>` of a grabber XML file.
fn xml_number(text: &str, section: &str, tag: &str) -> Option<f64> {
    let body = text.split(&format!("<{section}>")).nth(1)?;
    let body = body.split(&format!("</{section}>")).next()?;
    let v = body.split(&format!("<{tag}>")).nth(1)?;
    v.split(&format!("</{tag}>")).next()?.trim().parse().ok()
}

/// Reads a PCL grabber frame given its `.xml` file.
pub fn load_grabber(xml: &Path) -> Result<Observation, PerceptionError> {
    let text = read_text(xml)?;
    let num = |tag: &str| {
        xml_number(&text, "depth", tag)
            .ok_or_else(|| PerceptionError::bad_file(xml, format!("missing <depth><{tag}>")))
    };
    let (fx, fy, cx, cy) = (
        num("focal_length_x")?,
        num("focal_length_y")?,
        num("principal_point_x")?,
        num("principal_point_y")?,
    );
    let scale = xml_number(&text, "depth", "z_multiplication_factor").unwrap_or(0.001);
    let stem = xml.with_extension("");
    let stem = stem.to_string_lossy();
    let rgb = PathBuf::from(format!("{stem}_rgb.tiff"));
    let depth = PathBuf::from(format!("{stem}_depth.tiff"));
    assemble(&rgb, &depth, scale, (fx, fy, cx, cy), None)
}

#[derive(serde::Deserialize)]
struct TomlFrame {
    rgb: PathBuf,
    depth: PathBuf,
    depth_scale: f64,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    camera_pose: Option<TomlPose>,
}

#[derive(serde::Deserialize)]
struct TomlPose {
    translation: [f64; 3],
    rotation_rpy_deg: [f64; 3],
}

/// Reads a TOML frame file (see the module docs).
pub fn load_toml_frame(path: &Path) -> Result<Observation, PerceptionError> {
    let text = read_text(path)?;
    let f: TomlFrame =
        toml::from_str(&text).map_err(|e| PerceptionError::bad_file(path, e.to_string()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let pose = f.camera_pose.map(|p| {
        let [r, pi, y] = p.rotation_rpy_deg.map(f64::to_radians);
        Isometry3::from_parts(
            Translation3::from(p.translation),
            UnitQuaternion::from_euler_angles(r, pi, y),
        )
    });
    assemble(
        &dir.join(&f.rgb),
        &dir.join(&f.depth),
        f.depth_scale,
        (f.fx, f.fy, f.cx, f.cy),
        pose,
    )
}

/// Builds an observation from a colour image and a 16-bit depth image.
fn assemble(
    rgb_path: &Path,
    depth_path: &Path,
    scale: f64,
    (fx, fy, cx, cy): (f64, f64, f64, f64),
    camera_pose: Option<Isometry3<f64>>,
) -> Result<Observation, PerceptionError> {
    let open = |p: &Path| {
        image::open(p).map_err(|e| PerceptionError::bad_file(p, format!("cannot decode: {e}")))
    };
    let rgb = open(rgb_path)?.to_rgb8();
    let depth_img = open(depth_path)?;
    let depth16 = match &depth_img {
        image::DynamicImage::ImageLuma16(d) => d.clone(),
        other => {
            return Err(PerceptionError::bad_file(
                depth_path,
                format!("depth must be 16-bit grey, found {:?}", other.color()),
            ));
        }
    };
    if rgb.dimensions() != depth16.dimensions() {
        return Err(PerceptionError::bad_file(
            depth_path,
            format!(
                "depth is {:?} but the colour image {} is {:?}",
                depth16.dimensions(),
                rgb_path.display(),
                rgb.dimensions()
            ),
        ));
    }
    let sane = scale > 0.0
        && fx > 0.0
        && fy > 0.0
        && [scale, fx, fy, cx, cy].iter().all(|v| v.is_finite());
    if !sane {
        return Err(PerceptionError::bad_file(
            rgb_path,
            format!(
                "the camera needs a finite positive focal length and depth scale and a finite principal point, not fx {fx} fy {fy} cx {cx} cy {cy} scale {scale}"
            ),
        ));
    }
    let (width, height) = rgb.dimensions();
    Ok(Observation {
        intrinsics: Intrinsics {
            width,
            height,
            fx,
            fy,
            cx,
            cy,
        },
        rgb: rgb.pixels().map(|p| p.0).collect(),
        depth: depth16
            .pixels()
            .map(|p| {
                if p.0[0] == 0 {
                    f32::NAN
                } else {
                    (f64::from(p.0[0]) * scale) as f32
                }
            })
            .collect(),
        camera_pose,
        stamp: 0.0,
    })
}

/// Writes `obs` as a TOML frame `dir/NAME.toml` with `NAME_rgb.png` and a 16-bit
/// `NAME_depth.png` in millimetres (0 = no return); [`load_toml_frame`] reads it back.
pub fn save_toml_frame(
    obs: &Observation,
    dir: &Path,
    name: &str,
) -> Result<PathBuf, PerceptionError> {
    let k = obs.intrinsics;
    let rgb_name = format!("{name}_rgb.png");
    let depth_name = format!("{name}_depth.png");
    let mut rgb = image::RgbImage::new(k.width, k.height);
    for (px, c) in rgb.pixels_mut().zip(&obs.rgb) {
        px.0 = *c;
    }
    let mut depth = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::new(k.width, k.height);
    for (px, z) in depth.pixels_mut().zip(&obs.depth) {
        px.0 = [if z.is_finite() && *z > 0.0 {
            (z * 1000.0).round().min(65535.0) as u16
        } else {
            0
        }];
    }
    let save_err =
        |p: PathBuf| move |e: image::ImageError| PerceptionError::bad_file(p, e.to_string());
    rgb.save(dir.join(&rgb_name))
        .map_err(save_err(dir.join(&rgb_name)))?;
    depth
        .save(dir.join(&depth_name))
        .map_err(save_err(dir.join(&depth_name)))?;
    let mut text = format!(
        "rgb = \"{rgb_name}\"\ndepth = \"{depth_name}\"\ndepth_scale = 0.001\nfx = {}\nfy = {}\ncx = {}\ncy = {}\n",
        k.fx, k.fy, k.cx, k.cy
    );
    if let Some(pose) = obs.camera_pose {
        let (r, p, y) = pose.rotation.euler_angles();
        let t = pose.translation.vector;
        text += &format!(
            "\n[camera_pose]\ntranslation = [{}, {}, {}]\nrotation_rpy_deg = [{}, {}, {}]\n",
            t.x,
            t.y,
            t.z,
            r.to_degrees(),
            p.to_degrees(),
            y.to_degrees()
        );
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).map_err(|source| PerceptionError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}
