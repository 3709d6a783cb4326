//! One RGB-D observation of the table: what a robot backend gives perception.
//!
//! Shared by every backend (the simulator, ROS 2, recorded files) and by perception. Frames:
//! the camera frame is the optical frame (x right, y down, z forward); the table frame has its
//! origin on the table top, z up. `camera_pose` maps camera-frame points to the table frame.

use nalgebra::{Isometry3, Point3};

/// Pinhole intrinsics of a depth camera, in pixels.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Intrinsics {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Focal length along x.
    pub fx: f64,
    /// Focal length along y.
    pub fy: f64,
    /// Principal point, x.
    pub cx: f64,
    /// Principal point, y.
    pub cy: f64,
}

impl Intrinsics {
    /// The Kinect v1 at 640 x 480 (fx = fy = 525, cx = 319.5, cy = 239.5).
    pub const KINECT_V1: Intrinsics = Intrinsics {
        width: 640,
        height: 480,
        fx: 525.0,
        fy: 525.0,
        cx: 319.5,
        cy: 239.5,
    };

    /// The same camera at a reduced resolution (`factor` = 2 gives 320 x 240).
    pub fn downscaled(&self, factor: u32) -> Intrinsics {
        let f = f64::from(factor);
        Intrinsics {
            width: self.width / factor,
            height: self.height / factor,
            fx: self.fx / f,
            fy: self.fy / f,
            cx: (self.cx + 0.5) / f - 0.5,
            cy: (self.cy + 0.5) / f - 0.5,
        }
    }

    /// Projects a camera-frame point to pixel coordinates (u right, v down).
    /// `None` for points at or behind the camera.
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64)> {
        (p.z > 0.0).then(|| (self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy))
    }

    /// Back-projects pixel (u, v) at depth `z` metres to a camera-frame point.
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> Point3<f64> {
        Point3::new((u - self.cx) * z / self.fx, (v - self.cy) * z / self.fy, z)
    }
}

/// An RGB-D frame with its camera model and pose.
#[derive(Debug, Clone)]
pub struct Observation {
    /// Camera model; `rgb` and `depth` have `width * height` entries, row-major.
    pub intrinsics: Intrinsics,
    /// Colour per pixel.
    pub rgb: Vec<[u8; 3]>,
    /// Depth along the optical axis in metres; `f32::NAN` where the sensor had no return.
    pub depth: Vec<f32>,
    /// Camera-to-table transform, when known (simulator, calibrated robot).
    pub camera_pose: Option<Isometry3<f64>>,
    /// Capture time in seconds (simulated robot time or sensor stamp).
    pub stamp: f64,
}

impl Observation {
    /// A frame of this camera with no return on any pixel (black, depth `NaN`), without a
    /// pose, taken at time 0: what a frame is filled in from.
    pub fn blank(intrinsics: Intrinsics) -> Observation {
        let n = (intrinsics.width * intrinsics.height) as usize;
        Observation {
            intrinsics,
            rgb: vec![[0; 3]; n],
            depth: vec![f32::NAN; n],
            camera_pose: None,
            stamp: 0.0,
        }
    }

    /// Pixel index of (u, v).
    pub fn index(&self, u: u32, v: u32) -> usize {
        (v * self.intrinsics.width + u) as usize
    }
}
