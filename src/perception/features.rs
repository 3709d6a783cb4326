//! Sparse correspondences (paper Sec. V-C): Harris corners (OpenCV `goodFeaturesToTrack`
//! with the Harris score) inside the target's pixels, tracked into the after image by
//! pyramidal Lucas-Kanade flow with a forward-backward check, back-projected to 3-D.

use nalgebra::Point3;
use opencv::core::{
    Mat, Point2f, Size, TermCriteria, TermCriteria_COUNT, TermCriteria_EPS, Vector,
};
use opencv::prelude::*;
use opencv::{imgproc, video};

use crate::observation::Observation;

use super::error::PerceptionError;
use super::rigid::Correspondence;

/// Parameters of corner detection and tracking.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureParams {
    /// At most this many corners.
    pub max_corners: i32,
    /// Corners weaker than this fraction of the strongest are dropped.
    pub quality: f64,
    /// Minimum distance between corners, pixels.
    pub min_distance: f64,
    /// Harris block size.
    pub block_size: i32,
    /// Harris free parameter k.
    pub harris_k: f64,
    /// Lucas-Kanade window side, pixels.
    pub window: i32,
    /// Pyramid levels above the base image.
    pub levels: i32,
    /// A track is kept when tracking back lands within this many pixels of its start.
    pub max_round_trip_px: f32,
    /// `min_distance` and `window` are for an image this many pixels wide and scale with the
    /// observation's width (the same scene texture then yields the same corners at 320 x 240
    /// as at 640 x 480); 0 = pixels as given.
    pub reference_width: u32,
}

impl FeatureParams {
    /// The parameters for an image `width` pixels wide (see `reference_width`).
    pub fn for_width(&self, width: u32) -> FeatureParams {
        if self.reference_width == 0 || width == self.reference_width {
            return self.clone();
        }
        let s = f64::from(width) / f64::from(self.reference_width);
        FeatureParams {
            min_distance: (self.min_distance * s).max(1.0),
            window: ((f64::from(self.window) * s).round() as i32).max(5),
            ..self.clone()
        }
    }
}

impl Default for FeatureParams {
    fn default() -> Self {
        FeatureParams {
            max_corners: 300,
            quality: 0.001,
            min_distance: 4.0,
            block_size: 3,
            harris_k: 0.04,
            window: 21,
            levels: 3,
            max_round_trip_px: 1.0,
            reference_width: 640,
        }
    }
}

/// Tracked features of one target.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tracks {
    /// Corners detected inside the target.
    pub corners: usize,
    /// 3-D correspondences, each point in its own observation's camera frame.
    pub correspondences: Vec<Correspondence>,
    /// Median image motion of the kept tracks, pixels.
    pub median_motion_px: Option<f64>,
}

/// Grey image of an observation as an owned 8-bit Mat.
fn grey(obs: &Observation) -> Result<Mat, PerceptionError> {
    let g: Vec<u8> = obs
        .rgb
        .iter()
        .map(|c| ((77 * u32::from(c[0]) + 150 * u32::from(c[1]) + 29 * u32::from(c[2])) >> 8) as u8)
        .collect();
    let k = obs.intrinsics;
    Ok(Mat::new_rows_cols_with_data(k.height as i32, k.width as i32, &g)?.try_clone()?)
}

/// Detects corners in `pixels` of `before` and tracks them into `after`; a track counts
/// only where both ends have depth and, with `after_mask`, the end lies in the mask.
pub fn track(
    before: &Observation,
    after: &Observation,
    pixels: &[u32],
    after_mask: Option<&[bool]>,
    p: &FeatureParams,
) -> Result<Tracks, PerceptionError> {
    let k = before.intrinsics;
    let p = &p.for_width(k.width);
    let (w, h) = (k.width as usize, k.height as usize);
    let mut inside = vec![0u8; w * h];
    for &px in pixels {
        inside[px as usize] = 255;
    }
    let mask = Mat::new_rows_cols_with_data(h as i32, w as i32, &inside)?;
    let (g0, g1) = (grey(before)?, grey(after)?);
    let mut corners = Vector::<Point2f>::new();
    imgproc::good_features_to_track(
        &g0,
        &mut corners,
        p.max_corners,
        p.quality,
        p.min_distance,
        &mask,
        p.block_size,
        true,
        p.harris_k,
    )?;
    let mut out = Tracks {
        corners: corners.len(),
        ..Tracks::default()
    };
    if corners.is_empty() {
        return Ok(out);
    }
    let criteria = TermCriteria::new(TermCriteria_COUNT + TermCriteria_EPS, 30, 0.01)?;
    let win = Size::new(p.window, p.window);
    let lk = |a: &Mat,
              b: &Mat,
              from: &Vector<Point2f>|
     -> Result<(Vector<Point2f>, Vector<u8>), PerceptionError> {
        let (mut to, mut status, mut err) = (
            Vector::<Point2f>::new(),
            Vector::<u8>::new(),
            Vector::<f32>::new(),
        );
        video::calc_optical_flow_pyr_lk(
            a,
            b,
            from,
            &mut to,
            &mut status,
            &mut err,
            win,
            p.levels,
            criteria,
            0,
            1e-4,
        )?;
        Ok((to, status))
    };
    let (fwd, st_f) = lk(&g0, &g1, &corners)?;
    let (back, st_b) = lk(&g1, &g0, &fwd)?;
    let pixel = |q: Point2f| -> Option<usize> {
        let (x, y) = (q.x.round(), q.y.round());
        (x >= 0.0 && y >= 0.0 && (x as usize) < w && (y as usize) < h)
            .then(|| y as usize * w + x as usize)
    };
    let point = |obs: &Observation, i: usize| -> Option<Point3<f64>> {
        let z = obs.depth[i];
        (z > 0.0).then(|| {
            obs.intrinsics
                .back_project((i % w) as f64, (i / w) as f64, f64::from(z))
        })
    };
    let mut motions = Vec::new();
    for i in 0..corners.len() {
        let (c, f, b) = (corners.get(i)?, fwd.get(i)?, back.get(i)?);
        if st_f.get(i)? == 0 || st_b.get(i)? == 0 {
            continue;
        }
        if ((c.x - b.x).powi(2) + (c.y - b.y).powi(2)).sqrt() > p.max_round_trip_px {
            continue;
        }
        let (Some(i0), Some(i1)) = (pixel(c), pixel(f)) else {
            continue;
        };
        if inside[i0] == 0 || after_mask.is_some_and(|m| !m[i1]) {
            continue;
        }
        let (Some(p0), Some(p1)) = (point(before, i0), point(after, i1)) else {
            continue;
        };
        out.correspondences.push(Correspondence {
            before: p0,
            after: p1,
        });
        motions.push(f64::from(
            ((f.x - c.x).powi(2) + (f.y - c.y).powi(2)).sqrt(),
        ));
    }
    motions.sort_by(f64::total_cmp);
    out.median_motion_px = motions.get(motions.len() / 2).copied();
    Ok(out)
}
