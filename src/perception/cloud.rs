//! Point clouds back-projected from an [`Observation`], keeping each point's pixel.

use nalgebra::{Isometry3, Point3};

use crate::observation::Observation;

use super::error::PerceptionError;

/// A set of coloured 3-D points, each remembering the pixel it came from.
///
/// Points are `f32` (a Kinect's depth resolution is millimetres); the frame is whatever the
/// producer says (camera or table frame).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cloud {
    /// Positions in metres.
    pub points: Vec<Point3<f32>>,
    /// Colour of each point.
    pub colors: Vec<[u8; 3]>,
    /// Row-major pixel index of each point in its observation.
    pub pixels: Vec<u32>,
}

impl Cloud {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Every pixel with a finite, positive depth, back-projected to the camera frame.
    pub fn from_observation(obs: &Observation) -> Cloud {
        let w = obs.intrinsics.width as usize;
        let mut cloud = Cloud::default();
        for (i, &z) in obs.depth.iter().enumerate() {
            if z.is_finite() && z > 0.0 {
                cloud.push(camera_point(obs, i % w, i / w, z), obs.rgb[i], i as u32);
            }
        }
        cloud
    }

    /// The given pixels (those with valid depth) back-projected and mapped by `pose`.
    pub fn from_pixels(obs: &Observation, pixels: &[u32], pose: &Isometry3<f64>) -> Cloud {
        let w = obs.intrinsics.width as usize;
        let pose = pose.cast::<f32>();
        let mut cloud = Cloud::default();
        for &p in pixels {
            let i = p as usize;
            let z = obs.depth[i];
            if z.is_finite() && z > 0.0 {
                cloud.push(pose * camera_point(obs, i % w, i / w, z), obs.rgb[i], p);
            }
        }
        cloud
    }

    /// Appends one point.
    pub fn push(&mut self, p: Point3<f32>, color: [u8; 3], pixel: u32) {
        self.points.push(p);
        self.colors.push(color);
        self.pixels.push(pixel);
    }

    /// A copy with every point mapped by `pose`.
    pub fn transformed(&self, pose: &Isometry3<f64>) -> Cloud {
        let pose = pose.cast::<f32>();
        Cloud {
            points: self.points.iter().map(|p| pose * p).collect(),
            colors: self.colors.clone(),
            pixels: self.pixels.clone(),
        }
    }

    /// The points at `indices`, in that order.
    pub fn select(&self, indices: &[u32]) -> Cloud {
        let mut c = Cloud::default();
        for &i in indices {
            let i = i as usize;
            c.push(self.points[i], self.colors[i], self.pixels[i]);
        }
        c
    }

    /// Centroid in `f64`; `None` for an empty cloud.
    pub fn centroid(&self) -> Option<Point3<f64>> {
        if self.is_empty() {
            return None;
        }
        let mut s = nalgebra::Vector3::<f64>::zeros();
        for p in &self.points {
            s += p.coords.cast::<f64>();
        }
        Some(Point3::from(s / self.len() as f64))
    }
}

/// Camera-frame point of pixel (u, v) at depth `z` (computed in `f64`, stored as `f32`:
/// every stage that back-projects must use this one so that points agree bit for bit).
pub(crate) fn camera_point(obs: &Observation, u: usize, v: usize, z: f32) -> Point3<f32> {
    obs.intrinsics
        .back_project(u as f64, v as f64, f64::from(z))
        .cast::<f32>()
}

/// Checks that the buffers of `obs` agree with its intrinsics.
pub fn check_observation(obs: &Observation) -> Result<(), PerceptionError> {
    let n = obs.intrinsics.width as usize * obs.intrinsics.height as usize;
    if obs.rgb.len() != n || obs.depth.len() != n {
        return Err(PerceptionError::BadObservation(format!(
            "{}x{} intrinsics but {} colours and {} depths",
            obs.intrinsics.width,
            obs.intrinsics.height,
            obs.rgb.len(),
            obs.depth.len()
        )));
    }
    if !(obs.intrinsics.fx > 0.0 && obs.intrinsics.fy > 0.0) {
        return Err(PerceptionError::BadObservation(
            "focal lengths must be positive".into(),
        ));
    }
    Ok(())
}
