//! Conversions between [`Observation`] and `sensor_msgs` images, camera info and poses.
//!
//! Colour is `rgb8` or `bgr8`; depth is `32FC1` in metres (NaN = no return, bit-exact) or
//! `16UC1` in millimetres (0 = no return), the two encodings ROS 2 depth drivers publish.

use nalgebra::{Isometry3, Quaternion as NaQuaternion, Translation3, UnitQuaternion};

use super::Ros2Error;
use super::msgs::{CameraInfo, Header, Image, Point, Pose, Quaternion, RegionOfInterest, Time};
use crate::observation::{Intrinsics, Observation};

/// Encodes the colour image of `obs`, stamped `stamp`, in frame `frame`.
pub fn rgb_image(obs: &Observation, stamp: Time, frame: &str) -> Image {
    let i = obs.intrinsics;
    Image {
        header: header(stamp, frame),
        height: i.height,
        width: i.width,
        encoding: "rgb8".into(),
        is_bigendian: 0,
        step: 3 * i.width,
        data: obs.rgb.iter().flatten().copied().collect(),
    }
}

/// Encodes the depth image of `obs` as `32FC1` metres, little-endian.
pub fn depth_image(obs: &Observation, stamp: Time, frame: &str) -> Image {
    let i = obs.intrinsics;
    Image {
        header: header(stamp, frame),
        height: i.height,
        width: i.width,
        encoding: "32FC1".into(),
        is_bigendian: 0,
        step: 4 * i.width,
        data: obs.depth.iter().flat_map(|d| d.to_le_bytes()).collect(),
    }
}

/// A pinhole camera info without distortion for `intr`.
pub fn camera_info(intr: &Intrinsics, stamp: Time, frame: &str) -> CameraInfo {
    let (fx, fy, cx, cy) = (intr.fx, intr.fy, intr.cx, intr.cy);
    CameraInfo {
        header: header(stamp, frame),
        height: intr.height,
        width: intr.width,
        distortion_model: "plumb_bob".into(),
        d: vec![0.0; 5],
        k: [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
        r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
        binning_x: 0,
        binning_y: 0,
        roi: RegionOfInterest::default(),
    }
}

/// Intrinsics from a camera info (`k`, width and height).
pub fn intrinsics(info: &CameraInfo) -> Result<Intrinsics, Ros2Error> {
    let k = info.k;
    let calibrated = [k[0], k[4]].iter().all(|f| f.is_finite() && *f > 0.0)
        && [k[2], k[5]].iter().all(|c| c.is_finite());
    // At most 16384 pixels a side, so that sizes never overflow.
    if info.width == 0
        || info.height == 0
        || info.width > 16384
        || info.height > 16384
        || !calibrated
    {
        return Err(Ros2Error::BadMessage(format!(
            "camera info {}x{} with fx {} fy {} is not a calibrated camera",
            info.width, info.height, k[0], k[4]
        )));
    }
    Ok(Intrinsics {
        width: info.width,
        height: info.height,
        fx: k[0],
        fy: k[4],
        cx: k[2],
        cy: k[5],
    })
}

/// Decodes a colour image of the size `intr` gives.
pub fn decode_rgb(img: &Image, intr: &Intrinsics) -> Result<Vec<[u8; 3]>, Ros2Error> {
    check_size(img, intr, 3)?;
    let swap = match img.encoding.as_str() {
        "rgb8" => false,
        "bgr8" => true,
        other => return Err(bad_encoding("colour", other)),
    };
    let mut out = Vec::with_capacity((intr.width * intr.height) as usize);
    for row in img.data.chunks_exact(img.step as usize) {
        for px in row[..3 * intr.width as usize].chunks_exact(3) {
            out.push(if swap {
                [px[2], px[1], px[0]]
            } else {
                [px[0], px[1], px[2]]
            });
        }
    }
    Ok(out)
}

/// Decodes a depth image into metres, NaN where there was no return.
pub fn decode_depth(img: &Image, intr: &Intrinsics) -> Result<Vec<f32>, Ros2Error> {
    let bytes = match img.encoding.as_str() {
        "32FC1" => 4,
        "16UC1" | "mono16" => 2,
        other => return Err(bad_encoding("depth", other)),
    };
    check_size(img, intr, bytes)?;
    let big = img.is_bigendian != 0;
    let mut out = Vec::with_capacity((intr.width * intr.height) as usize);
    for row in img.data.chunks_exact(img.step as usize) {
        for px in row[..bytes * intr.width as usize].chunks_exact(bytes) {
            out.push(if bytes == 4 {
                let b = [px[0], px[1], px[2], px[3]];
                if big {
                    f32::from_be_bytes(b)
                } else {
                    f32::from_le_bytes(b)
                }
            } else {
                let b = [px[0], px[1]];
                let mm = if big {
                    u16::from_be_bytes(b)
                } else {
                    u16::from_le_bytes(b)
                };
                if mm == 0 {
                    f32::NAN
                } else {
                    f32::from(mm) * 1e-3
                }
            });
        }
    }
    Ok(out)
}

/// The camera-to-table transform as a `geometry_msgs/Pose`.
pub fn pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose {
        position: Point {
            x: t.x,
            y: t.y,
            z: t.z,
        },
        orientation: Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        },
    }
}

/// A `geometry_msgs/Pose` as an isometry; a quaternion far from unit norm is normalised.
pub fn isometry(p: &Pose) -> Result<Isometry3<f64>, Ros2Error> {
    let o = p.orientation;
    let q = NaQuaternion::new(o.w, o.x, o.y, o.z);
    if q.norm().is_nan()
        || q.norm() <= 1e-6
        || ![p.position.x, p.position.y, p.position.z]
            .iter()
            .all(|v| v.is_finite())
    {
        return Err(Ros2Error::BadMessage(
            "camera pose is not a rigid transform".into(),
        ));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(p.position.x, p.position.y, p.position.z),
        // A quaternion already of unit norm (to f32 precision) is kept as sent, bit for bit.
        if (q.norm() - 1.0).abs() < 1e-6 {
            UnitQuaternion::new_unchecked(q)
        } else {
            UnitQuaternion::from_quaternion(q)
        },
    ))
}

fn header(stamp: Time, frame: &str) -> Header {
    Header {
        stamp,
        frame_id: frame.to_string(),
    }
}

fn check_size(img: &Image, intr: &Intrinsics, bytes: usize) -> Result<(), Ros2Error> {
    let row = bytes * img.width as usize;
    if img.width != intr.width
        || img.height != intr.height
        || (img.step as usize) < row
        || img.data.len() < img.step as usize * img.height as usize
    {
        return Err(Ros2Error::BadMessage(format!(
            "{} image {}x{} (step {}, {} bytes) does not match the camera info {}x{}",
            img.encoding,
            img.width,
            img.height,
            img.step,
            img.data.len(),
            intr.width,
            intr.height
        )));
    }
    Ok(())
}

fn bad_encoding(what: &str, encoding: &str) -> Ros2Error {
    Ros2Error::BadMessage(format!("unsupported {what} encoding `{encoding}`"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_round_trip_bit_exactly() {
        let intr = Intrinsics::KINECT_V1.downscaled(80);
        let n = (intr.width * intr.height) as usize;
        let obs = Observation {
            intrinsics: intr,
            rgb: (0..n).map(|i| [i as u8, (2 * i) as u8, 7]).collect(),
            depth: (0..n)
                .map(|i| {
                    if i % 3 == 0 {
                        f32::NAN
                    } else {
                        0.5 + i as f32 * 1e-3
                    }
                })
                .collect(),
            camera_pose: None,
            stamp: 0.0,
        };
        let t = Time::from_seconds(3.0);
        let info = camera_info(&intr, t, "cam");
        assert_eq!(intrinsics(&info).unwrap(), intr);
        assert_eq!(
            decode_rgb(&rgb_image(&obs, t, "cam"), &intr).unwrap(),
            obs.rgb
        );
        let d = decode_depth(&depth_image(&obs, t, "cam"), &intr).unwrap();
        let bits = |v: &[f32]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&d), bits(&obs.depth));
    }

    #[test]
    fn millimetre_depth_and_bgr_are_decoded() {
        let intr = Intrinsics {
            width: 2,
            height: 1,
            fx: 1.0,
            fy: 1.0,
            cx: 0.5,
            cy: 0.0,
        };
        let depth = Image {
            header: Header::default(),
            height: 1,
            width: 2,
            encoding: "16UC1".into(),
            is_bigendian: 0,
            step: 6, // padded rows are allowed
            data: vec![0xe8, 0x03, 0, 0, 9, 9],
        };
        let d = decode_depth(&depth, &intr).unwrap();
        assert_eq!(d[0], 1.0);
        assert!(d[1].is_nan());
        let bgr = Image {
            encoding: "bgr8".into(),
            step: 6,
            data: vec![1, 2, 3, 4, 5, 6],
            ..depth.clone()
        };
        assert_eq!(decode_rgb(&bgr, &intr).unwrap(), vec![[3, 2, 1], [6, 5, 4]]);
        let small = Image { width: 1, ..bgr };
        assert!(matches!(
            decode_rgb(&small, &intr),
            Err(Ros2Error::BadMessage(_))
        ));
    }
}
