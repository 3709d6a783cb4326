//! Sparse correspondences (paper Sec. V-C): Harris corners (OpenCV `goodFeaturesToTrack`
//! with the Harris score) inside the target's pixels, tracked into the after image by
//! pyramidal Lucas-Kanade flow with a forward-backward check, back-projected to 3-D.

use nalgebra::Point3;
use opencv::core::{
    BORDER_CONSTANT, BORDER_REFLECT_101, Mat, Point2f, Size, TermCriteria, TermCriteria_COUNT,
    TermCriteria_EPS, ToInputArray, Vector,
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

/// Rows and columns of image around the target's pixels that corner detection reads:
/// beyond the Harris window (Sobel and block, a pixel each) and the non-maximum suppression's
/// 3 x 3 dilation, so that every response inside the target is what the whole image gives.
const CORNER_MARGIN: usize = 8;

/// `goodFeaturesToTrack` with the Harris score on the pixels of `grey` (`w` x `h`) where
/// `inside` is set, run on the target's bounding box widened by [`CORNER_MARGIN`] instead
/// of the whole image: the same corners in the same order (the strongest response and the
/// threshold are taken inside the mask, the minimum distance is checked between corners
/// whatever the grid's origin), for a fraction of the pixels.
fn corners_inside(
    grey: &Mat,
    inside: &[u8],
    (w, h): (usize, usize),
    pixels: &[u32],
    p: &FeatureParams,
) -> Result<Vector<Point2f>, PerceptionError> {
    let Some((x0, y0, x1, y1)) = pixels.iter().fold(None, |b, &px| {
        let (x, y) = (px as usize % w, px as usize / w);
        Some(match b {
            None => (x, y, x, y),
            Some((a, b, c, d)) => (x.min(a), y.min(b), x.max(c), y.max(d)),
        })
    }) else {
        return Ok(Vector::new());
    };
    let (x0, y0) = (
        x0.saturating_sub(CORNER_MARGIN),
        y0.saturating_sub(CORNER_MARGIN),
    );
    let (x1, y1) = (
        (x1 + CORNER_MARGIN).min(w - 1),
        (y1 + CORNER_MARGIN).min(h - 1),
    );
    let (cw, ch) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut image = Vec::with_capacity(cw * ch);
    let mut mask = Vec::with_capacity(cw * ch);
    let data = grey.data_bytes()?;
    for y in y0..=y1 {
        image.extend_from_slice(&data[y * w + x0..=y * w + x1]);
        mask.extend_from_slice(&inside[y * w + x0..=y * w + x1]);
    }
    let image = Mat::new_rows_cols_with_data(ch as i32, cw as i32, &image)?;
    let mask = Mat::new_rows_cols_with_data(ch as i32, cw as i32, &mask)?;
    Ok(harris(&image, &mask, p)?
        .iter()
        .map(|c| Point2f::new(c.x + x0 as f32, c.y + y0 as f32))
        .collect())
}

/// OpenCV's `goodFeaturesToTrack` with the Harris score on the pixels of `image` where
/// `mask` is set.
fn harris(
    image: &impl ToInputArray,
    mask: &impl ToInputArray,
    p: &FeatureParams,
) -> Result<Vector<Point2f>, PerceptionError> {
    let mut corners = Vector::<Point2f>::new();
    imgproc::good_features_to_track(
        image,
        &mut corners,
        p.max_corners,
        p.quality,
        p.min_distance,
        mask,
        p.block_size,
        true,
        p.harris_k,
    )?;
    Ok(corners)
}

/// The image pyramid `calcOpticalFlowPyrLK` builds for `grey` (the same levels and
/// borders, no derivatives), so that one pyramid serves both directions of a round trip
/// with the same tracks.
fn pyramid(grey: &Mat, p: &FeatureParams) -> Result<Vector<Mat>, PerceptionError> {
    let mut levels = Vector::<Mat>::new();
    video::build_optical_flow_pyramid(
        grey,
        &mut levels,
        Size::new(p.window, p.window),
        p.levels,
        false,
        BORDER_REFLECT_101,
        BORDER_CONSTANT,
        true,
    )?;
    Ok(levels)
}

/// Pyramidal Lucas-Kanade flow of the points `from` of `a` into `b` (images or their
/// [`pyramid`]s): where they went and whether each was found.
fn lk(
    a: &impl ToInputArray,
    b: &impl ToInputArray,
    from: &Vector<Point2f>,
    p: &FeatureParams,
) -> Result<(Vector<Point2f>, Vector<u8>), PerceptionError> {
    let criteria = TermCriteria::new(TermCriteria_COUNT + TermCriteria_EPS, 30, 0.01)?;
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
        Size::new(p.window, p.window),
        p.levels,
        criteria,
        0,
        1e-4,
    )?;
    Ok((to, status))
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
    let (g0, g1) = (grey(before)?, grey(after)?);
    let corners = corners_inside(&g0, &inside, (w, h), pixels, p)?;
    let mut out = Tracks {
        corners: corners.len(),
        ..Tracks::default()
    };
    if corners.is_empty() {
        return Ok(out);
    }
    // Each image's pyramid is built once for both directions of the round trip.
    let (p0, p1) = (pyramid(&g0, p)?, pyramid(&g1, p)?);
    let (fwd, st_f) = lk(&p0, &p1, &corners, p)?;
    let (back, st_b) = lk(&p1, &p0, &fwd, p)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A 160 x 120 grey image of blocks of pseudo-random brightness (corners everywhere),
    /// and a mask: an L-shaped region that touches the image's left edge.
    fn textured() -> (Mat, Vec<u8>, Vec<u32>) {
        let (w, h) = (160usize, 120usize);
        let mut g = vec![0u8; w * h];
        for y in 0..h {
            for x in 0..w {
                let cell = (x / 4 * 7919 + y / 4 * 104_729) as u64;
                let z = (cell ^ (cell >> 7)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                g[y * w + x] = ((z ^ (z >> 29)) >> 56) as u8;
            }
        }
        let mut inside = vec![0u8; w * h];
        let mut pixels = Vec::new();
        for y in 20..90 {
            for x in 0..70 {
                if x < 30 || y > 60 {
                    inside[y * w + x] = 255;
                    pixels.push((y * w + x) as u32);
                }
            }
        }
        let image = Mat::new_rows_cols_with_data(h as i32, w as i32, &g)
            .unwrap()
            .try_clone()
            .unwrap();
        (image, inside, pixels)
    }

    #[test]
    fn corners_on_the_target_box_are_the_corners_on_the_whole_image() {
        let (image, inside, pixels) = textured();
        for width in [640, 320] {
            let p = FeatureParams::default().for_width(width);
            let mask = Mat::new_rows_cols_with_data(120, 160, &inside).unwrap();
            let whole = harris(&image, &mask, &p).unwrap();
            let cropped = corners_inside(&image, &inside, (160, 120), &pixels, &p).unwrap();
            assert!(
                whole.len() > 20,
                "a textured target has corners: {}",
                whole.len()
            );
            assert_eq!(
                whole.to_vec(),
                cropped.to_vec(),
                "at reference width {width}"
            );
        }
        let none = corners_inside(&image, &inside, (160, 120), &[], &FeatureParams::default());
        assert!(none.unwrap().is_empty());
    }

    /// The same image moved 3 pixels right and 2 down (the left and top edges new).
    fn shifted(image: &Mat) -> Mat {
        let (w, h) = (160usize, 120usize);
        let data = image.data_bytes().unwrap();
        let mut g = vec![0u8; w * h];
        for y in 0..h {
            for x in 0..w {
                let (sx, sy) = (x.saturating_sub(3), y.saturating_sub(2));
                g[y * w + x] = data[sy * w + sx];
            }
        }
        Mat::new_rows_cols_with_data(h as i32, w as i32, &g)
            .unwrap()
            .try_clone()
            .unwrap()
    }

    #[test]
    fn one_pyramid_for_both_directions_tracks_as_the_images_do() {
        let (image, inside, pixels) = textured();
        let moved = shifted(&image);
        for width in [640, 320] {
            let p = FeatureParams::default().for_width(width);
            let corners = corners_inside(&image, &inside, (160, 120), &pixels, &p).unwrap();
            let (a, b) = (pyramid(&image, &p).unwrap(), pyramid(&moved, &p).unwrap());
            let (fwd, found) = lk(&image, &moved, &corners, &p).unwrap();
            assert_eq!(
                (fwd.to_vec(), found.to_vec()),
                {
                    let (f, s) = lk(&a, &b, &corners, &p).unwrap();
                    (f.to_vec(), s.to_vec())
                },
                "forward at reference width {width}"
            );
            let (back, _) = lk(&moved, &image, &fwd, &p).unwrap();
            let (back_pyr, _) = lk(&b, &a, &fwd, &p).unwrap();
            assert_eq!(back.to_vec(), back_pyr.to_vec(), "back at {width}");
            // The flow is real: most corners moved by the shift.
            let moved_right = (0..corners.len())
                .filter(|&i| {
                    let (c, f) = (corners.get(i).unwrap(), fwd.get(i).unwrap());
                    found.get(i).unwrap() == 1
                        && ((f.x - c.x - 3.0).abs() < 0.5 && (f.y - c.y - 2.0).abs() < 0.5)
                })
                .count();
            assert!(
                moved_right * 2 > corners.len(),
                "{moved_right} of {}",
                corners.len()
            );
        }
    }
}
