//! PCD files (via pcd-rs) as observations.

use std::path::Path;

use pcd_rs::Field;

use nalgebra::Point3;

use crate::observation::{Intrinsics, Observation};

use super::cloud::Cloud;

use super::error::PerceptionError;

/// Reads a PCD file with `x y z` and optionally `rgb`/`rgba` fields as an observation.
/// An unorganized cloud must be in a camera frame (z forward) to be imaged.
pub fn load_pcd(path: &Path) -> Result<Observation, PerceptionError> {
    let (width, height, xyz, rgb) = read(path)?;
    if height > 1 {
        return organized(path, width, height, &xyz, rgb);
    }
    let obs = projected(&xyz, &rgb);
    if obs.depth.iter().all(|z| z.is_nan()) {
        return Err(PerceptionError::bad_file(
            path,
            "unorganized cloud with no point in front of a camera (z > 0); read it with load_pcd_cloud",
        ));
    }
    Ok(obs)
}

/// Reads the finite points of any PCD file as a cloud (pixel = point index).
pub fn load_pcd_cloud(path: &Path) -> Result<Cloud, PerceptionError> {
    let (_, _, xyz, rgb) = read(path)?;
    let mut cloud = Cloud::default();
    for (i, (p, c)) in xyz.iter().zip(rgb).enumerate() {
        if p.iter().all(|v| v.is_finite()) {
            cloud.push(Point3::new(p[0], p[1], p[2]), c, i as u32);
        }
    }
    Ok(cloud)
}

type Raw = (u32, u32, Vec<[f32; 3]>, Vec<[u8; 3]>);

/// Most points a PCD file may hold (a Kinect v1 frame has 307,200).
pub const MAX_PCD_POINTS: u64 = 10_000_000;

/// Largest PCD file read, in bytes.
pub const MAX_PCD_BYTES: u64 = 1 << 30;

/// Reads at most [`MAX_PCD_BYTES`] of a regular file, naming the file in every error.
pub(crate) fn read_bounded(
    path: &Path,
    limit: u64,
    what: &str,
) -> Result<Vec<u8>, PerceptionError> {
    use std::io::Read;
    let io = |source| PerceptionError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(PerceptionError::bad_file(
            path,
            format!("not a regular file; a {what} must be one"),
        ));
    }
    if meta.len() > limit {
        return Err(PerceptionError::bad_file(
            path,
            format!(
                "{} bytes, over the limit of {limit} bytes for a {what}",
                meta.len()
            ),
        ));
    }
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(PerceptionError::bad_file(
            path,
            format!("over the limit of {limit} bytes for a {what}"),
        ));
    }
    Ok(bytes)
}

/// Checks the header against the data that follows it, before anything is allocated for
/// the points: a header can claim any number of them.
fn check_header(meta: &pcd_rs::PcdMeta, data: &[u8]) -> Result<(), String> {
    let points = meta.num_points;
    if meta.width.checked_mul(meta.height) != Some(points) {
        return Err(format!(
            "POINTS {points} but WIDTH x HEIGHT = {} x {}",
            meta.width, meta.height
        ));
    }
    if points > MAX_PCD_POINTS {
        return Err(format!(
            "POINTS {points} is over the limit of {MAX_PCD_POINTS} points"
        ));
    }
    let mut record = 0u64;
    let mut values = 0u64;
    for f in meta.field_defs.iter() {
        record = f
            .count
            .checked_mul(f.kind.byte_size() as u64)
            .and_then(|b| record.checked_add(b))
            .ok_or("field COUNTs overflow")?;
        values = values.checked_add(f.count).ok_or("field COUNTs overflow")?;
    }
    if values > 4096 {
        return Err(format!("{values} values per point, over the limit of 4096"));
    }
    let needed = points * record; // both bounded above
    let have = data.len() as u64;
    match meta.data {
        pcd_rs::DataKind::Binary if have < needed => Err(format!(
            "POINTS {points} of {record} bytes need {needed} bytes of binary data, the file has {have}"
        )),
        pcd_rs::DataKind::BinaryCompressed => {
            let word = |i: usize| {
                data.get(i..i + 4)
                    .map(|b| u64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])))
            };
            let (Some(compressed), Some(uncompressed)) = (word(0), word(4)) else {
                return Err("binary_compressed data without its sizes".into());
            };
            if compressed > have - 8 {
                return Err(format!(
                    "{compressed} bytes of compressed data announced, the file has {}",
                    have - 8
                ));
            }
            if uncompressed != needed && !(compressed == 0 && uncompressed == 0 && points == 0) {
                return Err(format!(
                    "POINTS {points} of {record} bytes need {needed} bytes, the compressed data holds {uncompressed}"
                ));
            }
            Ok(())
        }
        // Every ASCII value takes a character and a separator.
        pcd_rs::DataKind::Ascii if points * values > have.div_ceil(2) => Err(format!(
            "POINTS {points} of {values} values cannot fit in {have} bytes of ASCII data"
        )),
        _ => Ok(()),
    }
}

fn read(path: &Path) -> Result<Raw, PerceptionError> {
    let bad = |m: String| PerceptionError::bad_file(path, m);
    let bytes = read_bounded(path, MAX_PCD_BYTES, "PCD file")?;
    let mut header = std::io::Cursor::new(&bytes[..]);
    let meta = pcd_rs::PcdMeta::from_reader(&mut header)
        .map_err(|e| bad(format!("not a readable PCD: {e}")))?;
    check_header(&meta, &bytes[header.position() as usize..]).map_err(bad)?;
    // The header agrees with the data; pcd-rs is still kept from taking the process down
    // on input it does not expect.
    std::panic::catch_unwind(|| decode(&bytes, &meta))
        .unwrap_or_else(|_| Err("point data pcd-rs cannot decode".into()))
        .map_err(bad)
}

fn decode(bytes: &[u8], meta: &pcd_rs::PcdMeta) -> Result<Raw, String> {
    let reader =
        pcd_rs::DynReader::from_bytes(bytes).map_err(|e| format!("not a readable PCD: {e}"))?;
    let names: Vec<&str> = meta.field_defs.iter().map(|f| f.name.as_str()).collect();
    let find = |n: &str| names.iter().position(|&x| x == n);
    let (Some(ix), Some(iy), Some(iz)) = (find("x"), find("y"), find("z")) else {
        return Err(format!("needs x y z fields, has {names:?}"));
    };
    let icol = find("rgba").or_else(|| find("rgb"));
    let mut xyz = Vec::with_capacity(meta.num_points as usize);
    let mut rgb = Vec::with_capacity(meta.num_points as usize);
    for rec in reader {
        let rec = rec.map_err(|e| format!("corrupt point data: {e}"))?;
        let f = |i: usize| match rec.0.get(i) {
            Some(Field::F32(v)) => v.first().copied(),
            Some(Field::F64(v)) => v.first().map(|&x| x as f32),
            _ => None,
        };
        let (Some(x), Some(y), Some(z)) = (f(ix), f(iy), f(iz)) else {
            return Err("x y z must be F 4 or F 8".into());
        };
        xyz.push([x, y, z]);
        let packed = match icol.and_then(|i| rec.0.get(i)) {
            Some(Field::U32(v)) => v.first().copied().unwrap_or(0),
            Some(Field::F32(v)) => v.first().map_or(0, |c| c.to_bits()),
            Some(Field::I32(v)) => v.first().map_or(0, |&c| c as u32),
            _ => 0x808080,
        };
        rgb.push([(packed >> 16) as u8, (packed >> 8) as u8, packed as u8]);
        if xyz.len() as u64 > meta.num_points {
            break;
        }
    }
    if xyz.len() as u64 != meta.width * meta.height {
        return Err(format!(
            "{} points but WIDTH x HEIGHT = {} x {}",
            xyz.len(),
            meta.width,
            meta.height
        ));
    }
    Ok((meta.width as u32, meta.height as u32, xyz, rgb))
}

/// An organized cloud: pixel i is point i; intrinsics recovered from the points.
fn organized(
    path: &Path,
    width: u32,
    height: u32,
    xyz: &[[f32; 3]],
    rgb: Vec<[u8; 3]>,
) -> Result<Observation, PerceptionError> {
    // Least squares of u against x/z and of v against y/z over the valid points.
    let (mut su, mut sv) = ([0f64; 5], [0f64; 5]);
    let acc = |s: &mut [f64; 5], a: f64, b: f64| {
        s[0] += 1.0;
        s[1] += a;
        s[2] += b;
        s[3] += a * a;
        s[4] += a * b;
    };
    for (i, p) in xyz.iter().enumerate() {
        if p.iter().all(|c| c.is_finite()) && p[2] > 0.0 {
            let (u, v) = ((i as u32 % width) as f64, (i as u32 / width) as f64);
            acc(&mut su, f64::from(p[0] / p[2]), u);
            acc(&mut sv, f64::from(p[1] / p[2]), v);
        }
    }
    let fit = |s: &[f64; 5]| {
        let den = s[0] * s[3] - s[1] * s[1];
        let f = (s[0] * s[4] - s[1] * s[2]) / den;
        (f, (s[2] - f * s[1]) / s[0])
    };
    let ((fx, cx), (fy, cy)) = (fit(&su), fit(&sv));
    if !(su[0] >= 10.0 && fx > 0.0 && fy > 0.0 && fx.is_finite() && fy.is_finite()) {
        return Err(PerceptionError::bad_file(
            path,
            "organized cloud with too few valid points to recover the camera",
        ));
    }
    Ok(Observation {
        intrinsics: Intrinsics {
            width,
            height,
            fx,
            fy,
            cx,
            cy,
        },
        rgb,
        depth: xyz
            .iter()
            .map(|p| {
                if p[2].is_finite() && p[2] > 0.0 {
                    p[2]
                } else {
                    f32::NAN
                }
            })
            .collect(),
        camera_pose: None,
        stamp: 0.0,
    })
}

/// An unorganized cloud, z-buffered into a Kinect v1 image.
fn projected(xyz: &[[f32; 3]], rgb: &[[u8; 3]]) -> Observation {
    let k = Intrinsics::KINECT_V1;
    let mut obs = Observation::blank(k);
    for (p, c) in xyz.iter().zip(rgb) {
        let q = nalgebra::Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        let Some((u, v)) = k.project(&q) else {
            continue;
        };
        let (u, v) = (u.round(), v.round());
        if u < 0.0 || v < 0.0 || u >= f64::from(k.width) || v >= f64::from(k.height) {
            continue;
        }
        let i = obs.index(u as u32, v as u32);
        if obs.depth[i].is_nan() || obs.depth[i] > p[2] {
            obs.depth[i] = p[2];
            obs.rgb[i] = *c;
        }
    }
    obs
}
