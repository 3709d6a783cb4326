//! Dense evaluation of a candidate motion (paper Sec. V-C): the fraction of the target's
//! before-points that, moved by the transform, land next to an after-point of similar colour.
//!
//! The after-cloud is an organized image, so the neighbourhood of a moved point is found by
//! projecting it into the after image and scanning the pixel window that covers the ball
//! of radius `radius` around it: exact, and with no tree to build per frame.
//!
//! With [`VisibilityParams::enabled`], an unmatched point the after camera cannot see
//! (occluded by another unit, facing away, outside the image, on a pixel without depth)
//! leaves the denominator (see [`super::visibility`]).

use nalgebra::{Isometry3, Point3, Vector3};

use crate::observation::{Intrinsics, Observation};

use super::cloud::Cloud;
use super::visibility::{VisibilityParams, faces_camera};

/// Parameters of the dense match.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseParams {
    /// Neighbourhood radius in metres.
    pub radius: f32,
    /// The radius is at least this many after-image pixels at the moved point's depth, so
    /// that the ball holds an after-point however coarse the camera (320 x 240 samples a
    /// surface half as densely as 640 x 480); 0 = `radius` alone.
    pub min_radius_px: f32,
    /// Largest Euclidean RGB distance of "similar colour" (0-441), after the brightness
    /// scaling of `shading` when it is given.
    pub color_tolerance: f32,
    /// A surface that turns towards or away from the light changes brightness, not hue: the
    /// before colour may be scaled by a factor in `[1 / shading, shading]` to match (`None`:
    /// plain RGB distance, the paper's). Without it a ball that rolls, or a box that tips,
    /// fails the colour test on the very points its true motion maps right.
    pub shading: Option<f32>,
    /// The before-cloud is subsampled (deterministic stride) to at most this many points.
    pub max_points: usize,
    /// Points the after view cannot see leave the denominator.
    pub visibility: VisibilityParams,
}

impl Default for DenseParams {
    fn default() -> Self {
        DenseParams {
            radius: 0.006,
            min_radius_px: 3.0,
            color_tolerance: 50.0,
            shading: Some(SHADING),
            max_points: 3000,
            visibility: VisibilityParams::default(),
        }
    }
}

impl DenseParams {
    /// The same match without its colour test: a moved point matches when any after-point
    /// lies within the radius (no two RGB colours are more than 441.7 apart).
    pub fn without_colour(&self) -> DenseParams {
        DenseParams {
            color_tolerance: 442.0,
            shading: None,
            ..self.clone()
        }
    }
}

/// Largest brightness change of a surface point between two views that the colour test
/// allows by default: the simulator's Lambert shading (0.35 + 0.65 cos) changes a point's
/// brightness by up to 1.6 times when it turns by 50 degrees, the roll of a 4.4 cm ball
/// pushed 2 cm.
pub const SHADING: f32 = 2.0;

/// The after side of a dense match: its observation, how its camera frame maps to the
/// evaluation frame, and which pixels belong to the after target (all when `None`).
#[derive(Debug, Clone, Copy)]
pub struct AfterView<'a> {
    /// The after observation.
    pub observation: &'a Observation,
    /// Camera frame of the after observation to the evaluation frame.
    pub eval_from_camera: Isometry3<f64>,
    /// Per pixel: part of the after target.
    pub mask: Option<&'a [bool]>,
    /// Per pixel: part of something that can hide the target (another unit of the after
    /// scene); `None`: any pixel outside `mask`.
    pub occluders: Option<&'a [bool]>,
}

/// The outcome of one dense match.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseMatch {
    /// Before-points evaluated.
    pub points: usize,
    /// Of them, matched by an after-point.
    pub matched: usize,
    /// Of them, visible from the after camera (matched ones included); `points` without
    /// the visibility test.
    pub visible: usize,
    /// `matched / max(visible, min_visible * points)`; 0 for no points.
    pub fraction: f64,
    /// `matched / points`, the paper's fraction; 0 for no points.
    pub plain_fraction: f64,
}

/// Every `step`-th point so that at most `max` remain.
pub fn subsample(cloud: &Cloud, max: usize) -> Cloud {
    let step = cloud.len().div_ceil(max.max(1)).max(1);
    let idx: Vec<u32> = (0..cloud.len() as u32).step_by(step).collect();
    cloud.select(&idx)
}

/// The after view's points that a moved before-point can match, prepared once for every
/// candidate of an evaluation: the shape module scores about a hundred candidates against
/// the same view, and recomputing each window pixel's 3-D point (two divisions) and mask
/// test for each of them cost two thirds of an evaluation.
///
/// Rows of the image's band that holds usable pixels, each with the columns `[lo, hi]`
/// between its first and last usable pixel and the camera-frame point and colour of each;
/// an unusable pixel inside the span (outside the mask, no depth) has `z = NaN`, which no
/// distance test passes. The points are computed by the same expression as before, so a
/// match is decided on the same floats.
#[derive(Debug, Clone)]
pub struct PreparedAfter<'a> {
    view: AfterView<'a>,
    /// First image row of `rows`.
    first_row: i64,
    rows: Vec<Span>,
    points: Vec<AfterPoint>,
}

/// Usable columns of one row: `points[start..]` holds columns `lo..=hi`.
#[derive(Debug, Clone, Copy)]
struct Span {
    lo: i64,
    hi: i64,
    start: usize,
}

#[derive(Debug, Clone, Copy)]
struct AfterPoint {
    p: [f32; 3],
    rgb: [u8; 3],
}

impl<'a> PreparedAfter<'a> {
    /// Prepares `view` (its mask, or every pixel with depth when it has none).
    pub fn new(view: AfterView<'a>) -> PreparedAfter<'a> {
        let obs = view.observation;
        let k = obs.intrinsics;
        let w = k.width as usize;
        let usable = |i: usize| {
            let z = obs.depth[i];
            view.mask.is_none_or(|m| m[i]) && !z.is_nan() && z > 0.0
        };
        let (cx, cy, fx, fy) = (k.cx as f32, k.cy as f32, k.fx as f32, k.fy as f32);
        let mut out = PreparedAfter {
            view,
            first_row: 0,
            rows: Vec::new(),
            points: Vec::new(),
        };
        let spans: Vec<Option<(usize, usize)>> = obs
            .depth
            .chunks(w.max(1))
            .enumerate()
            .map(|(y, row)| {
                let lo = (0..row.len()).find(|&x| usable(y * w + x))?;
                let hi = (lo..row.len()).rev().find(|&x| usable(y * w + x))?;
                Some((lo, hi))
            })
            .collect();
        let Some(first) = spans.iter().position(Option::is_some) else {
            return out;
        };
        let last = spans.iter().rposition(Option::is_some).unwrap_or(first);
        out.first_row = first as i64;
        for (y, span) in spans.iter().enumerate().take(last + 1).skip(first) {
            let (lo, hi) = span.unwrap_or((1, 0));
            out.rows.push(Span {
                lo: lo as i64,
                hi: hi as i64,
                start: out.points.len(),
            });
            for x in lo..=hi {
                let i = y * w + x;
                let z = if usable(i) { obs.depth[i] } else { f32::NAN };
                out.points.push(AfterPoint {
                    p: [(x as f32 - cx) * z / fx, (y as f32 - cy) * z / fy, z],
                    rgb: obs.rgb[i],
                });
            }
        }
        out
    }

    /// The view it was prepared from.
    pub fn view(&self) -> &AfterView<'a> {
        &self.view
    }

    /// Rows of `rows` that hold prepared points, clipped to them; `None` when none do.
    fn clip_rows(&self, (y0, y1): (i64, i64)) -> Option<(i64, i64)> {
        let (y0, y1) = (
            y0.max(self.first_row),
            y1.min(self.first_row + self.rows.len() as i64 - 1),
        );
        (y0 <= y1).then_some((y0, y1))
    }

    /// The prepared points of row `y` (inside the prepared band) in columns `x0..=x1`.
    fn row(&self, y: i64, columns: (i64, i64)) -> &[AfterPoint] {
        self.row_from(y, columns).1
    }

    /// [`row`](Self::row) with the column of its first point.
    fn row_from(&self, y: i64, (x0, x1): (i64, i64)) -> (i64, &[AfterPoint]) {
        let span = self.rows[(y - self.first_row) as usize];
        let (a, b) = (x0.max(span.lo), x1.min(span.hi));
        if a > b {
            return (a, &[]);
        }
        let base = span.start as i64 - span.lo;
        (a, &self.points[(base + a) as usize..=(base + b) as usize])
    }

    /// Whether a usable pixel of `win` holds a point within the window's radius of `q`
    /// whose colour is within `c2` of `color`. Rows are tried from the point's own row
    /// outwards: a matched point is most often found near its own pixel.
    fn any_near(
        &self,
        win: &Window,
        q: &Point3<f32>,
        color: &[u8; 3],
        c2: f32,
        shading: Option<f32>,
    ) -> bool {
        let Some((y0, y1)) = self.clip_rows(win.rows) else {
            return false;
        };
        let centre = win.centre.1.clamp(y0, y1);
        let bound = RowBound::new(q, win.r2, &self.view.observation.intrinsics);
        outwards(centre, (y0, y1)).any(|y| {
            !bound.beyond(y, win.r2)
                && self.row(y, win.columns).iter().any(|pt| {
                    pt.distance2(q) <= win.r2 && color_distance2(color, &pt.rgb, shading) <= c2
                })
        })
    }

    /// The point of `win` nearest to `q` (camera frame) among those that would match it:
    /// within the window's radius and of a colour within `c2` of `color`.
    pub(super) fn nearest(
        &self,
        win: &Window,
        q: &Point3<f32>,
        color: &[u8; 3],
        c2: f32,
        shading: Option<f32>,
    ) -> Option<Point3<f32>> {
        let (y0, y1) = self.clip_rows(win.rows)?;
        // The nearest by distance, the first in row-major order among equals (as a scan of
        // the window in that order finds it). Rows are taken from the point's own outwards,
        // and a row none of whose points can come as near as the best so far is skipped.
        let mut best: Option<(f32, (i64, i64), [f32; 3])> = None;
        let centre = win.centre.1.clamp(y0, y1);
        let bound = RowBound::new(q, win.r2, &self.view.observation.intrinsics);
        for y in outwards(centre, (y0, y1)) {
            if best.is_some_and(|(b, _, _)| bound.beyond(y, b)) {
                continue;
            }
            let (first, row) = self.row_from(y, win.columns);
            for (x, pt) in (first..).zip(row) {
                let d2 = pt.distance2(q);
                if d2 <= win.r2
                    && best.is_none_or(|(b, at, _)| d2 < b || (d2 == b && (y, x) < at))
                    && color_distance2(color, &pt.rgb, shading) <= c2
                {
                    best = Some((d2, (y, x), pt.p));
                }
            }
        }
        best.map(|(_, _, [x, y, z])| Point3::new(x, y, z))
    }
}

/// Rows `y0..=y1` from `centre` outwards: `centre`, then `centre + 1` and `centre - 1`,
/// then `centre + 2` and `centre - 2`, and so on.
fn outwards(centre: i64, (y0, y1): (i64, i64)) -> impl Iterator<Item = i64> {
    (0..=(centre - y0).max(y1 - centre)).flat_map(move |d| {
        let above = (centre + d <= y1).then_some(centre + d);
        let below = (d > 0 && centre - d >= y0).then(|| centre - d);
        above.into_iter().chain(below)
    })
}

/// A lower bound of the squared distance from a point to the prepared points of an image
/// row that could match it: such a point lies within the match radius in depth, so its
/// camera-frame `y` lies between the row's `y` at the nearest and at the farthest such
/// depth.
struct RowBound {
    q: Point3<f32>,
    z: (f32, f32),
    cy: f32,
    fy: f32,
}

impl RowBound {
    fn new(q: &Point3<f32>, r2: f32, k: &Intrinsics) -> RowBound {
        let r = r2.max(0.0).sqrt();
        RowBound {
            q: *q,
            z: ((q.z - r).max(0.0), q.z + r),
            cy: k.cy as f32,
            fy: k.fy as f32,
        }
    }

    /// Whether every matching point of row `y` is farther than `d2` (squared) from the
    /// point: with a margin of a thousandth, so that rounding never skips a row that holds
    /// an equal (which the row-major order may prefer).
    fn beyond(&self, y: i64, d2: f32) -> bool {
        let scale = (y as f32 - self.cy) / self.fy;
        let (a, b) = (scale * self.z.0, scale * self.z.1);
        let (lo, hi) = (a.min(b), a.max(b));
        let gap = (lo - self.q.y).max(self.q.y - hi).max(0.0);
        gap * gap > d2 * 1.001 + 1e-12
    }
}

impl AfterPoint {
    /// Squared distance to `q`, camera frame.
    fn distance2(&self, q: &Point3<f32>) -> f32 {
        let [px, py, z] = self.p;
        (px - q.x).powi(2) + (py - q.y).powi(2) + (z - q.z).powi(2)
    }
}

/// The after-image pixels that can hold a point within the match radius of a moved point.
pub(super) struct Window {
    /// The moved point's own pixel.
    centre: (i64, i64),
    /// First and last column, clipped to the image (first > last: none).
    columns: (i64, i64),
    /// First and last row, clipped likewise.
    rows: (i64, i64),
    /// The squared match radius at the point's depth.
    r2: f32,
}

impl Window {
    /// The window of `q` (camera frame, in front of the camera) in an image of `k`.
    pub(super) fn around(q: &Point3<f32>, k: &Intrinsics, params: &DenseParams) -> Window {
        let fx = k.fx as f32;
        let u = fx * q.x / q.z + k.cx as f32;
        let v = k.fy as f32 * q.y / q.z + k.cy as f32;
        let radius = params.radius.max(params.min_radius_px * q.z / fx);
        // Half-size of the window covering the ball's projection (+1 for rounding).
        let half = ((radius * fx / (q.z - radius).max(1e-3)).ceil() as i64 + 1).min(12);
        let (uc, vc) = (u.round() as i64, v.round() as i64);
        let (w, h) = (i64::from(k.width), i64::from(k.height));
        Window {
            centre: (uc, vc),
            columns: ((uc - half).max(0), (uc + half).min(w - 1)),
            rows: ((vc - half).max(0), (vc + half).min(h - 1)),
            r2: radius * radius,
        }
    }
}

/// Fraction of `before` (evaluation frame, already subsampled) matched under `transform`,
/// every point counted (the paper's fraction). 0 for an empty cloud.
pub fn match_fraction(
    before: &Cloud,
    transform: &Isometry3<f64>,
    after: &AfterView<'_>,
    params: &DenseParams,
) -> f64 {
    let plain = DenseParams {
        visibility: VisibilityParams {
            enabled: false,
            ..params.visibility.clone()
        },
        ..params.clone()
    };
    let after = PreparedAfter::new(*after);
    dense_match(before, None, transform, &after, &plain).fraction
}

/// Dense match of `before` (evaluation frame, already subsampled) under `transform`.
/// `normals` (evaluation frame, one per point, zero = unknown) enable the facing test of
/// the visibility check; without them only occlusion, the image border and missing depth
/// hide a point.
pub fn dense_match(
    before: &Cloud,
    normals: Option<&[Vector3<f32>]>,
    transform: &Isometry3<f64>,
    prepared: &PreparedAfter<'_>,
    params: &DenseParams,
) -> DenseMatch {
    dense_match_beating(
        before,
        normals,
        transform,
        prepared,
        params,
        f64::NEG_INFINITY,
    )
    .expect("every match beats minus infinity")
}

/// How many points [`dense_match_beating`] takes between two looks at its bound: a look
/// costs a division, a point's search about fifty distance tests.
const BOUND_EVERY: usize = 32;

/// [`dense_match`], or `None` as soon as its fraction cannot exceed `beat`: the match stops
/// when even every point left matching would leave the fraction at or below it. A caller
/// that keeps the earlier of equal candidates (as the evaluation does) picks the same best
/// candidate as with every match measured in full, at a fraction of the cost for the
/// candidates that lose by much.
///
/// The bound: with `m` matched and `h` hidden of the points so far and `r` left, the
/// fraction is at most `(m + r) / max(n - h, floor, 1)` (`n - h` replaced by `n` without
/// the visibility test): a point left that is hidden instead of matched lowers the
/// numerator by one and the denominator by at most one, which never raises a fraction of
/// at most 1. Rounding keeps the order: the final fraction is rounded from a value at most
/// the bound's, so it is at most the rounded bound.
pub fn dense_match_beating(
    before: &Cloud,
    normals: Option<&[Vector3<f32>]>,
    transform: &Isometry3<f64>,
    prepared: &PreparedAfter<'_>,
    params: &DenseParams,
    beat: f64,
) -> Option<DenseMatch> {
    let n = before.len();
    let mut out = DenseMatch {
        points: n,
        matched: 0,
        visible: 0,
        fraction: 0.0,
        plain_fraction: 0.0,
    };
    if n == 0 {
        return (out.fraction > beat).then_some(out);
    }
    let after = prepared.view();
    let vis = &params.visibility;
    let floor = (vis.min_visible.clamp(0.0, 1.0) * n as f64).ceil() as usize;
    let obs = after.observation;
    let k = obs.intrinsics;
    let (w, h) = (k.width as i64, k.height as i64);
    let to_camera = (after.eval_from_camera.inverse() * transform).cast::<f32>();
    let c2 = params.color_tolerance * params.color_tolerance;
    let (mut matched, mut hidden) = (0usize, 0usize);
    for (j, (p, color)) in before.points.iter().zip(&before.colors).enumerate() {
        if j % BOUND_EVERY == 0 && j > 0 {
            let left = n - j;
            let seen = if vis.enabled { n - hidden } else { n };
            let most = (matched + left) as f64 / seen.max(floor).max(1) as f64;
            if most <= beat {
                return None;
            }
        }
        let q: Point3<f32> = to_camera * p;
        if q.z <= 0.0 {
            hidden += 1;
            continue;
        }
        let win = Window::around(&q, &k, params);
        let (uc, vc) = win.centre;
        let hit = prepared.any_near(&win, &q, color, c2, params.shading);
        if hit {
            matched += 1;
        } else if vis.enabled {
            let normal = normals.map_or_else(Vector3::zeros, |v| to_camera.rotation * v[j]);
            let inside = uc >= 0 && vc >= 0 && uc < w && vc < h;
            let seen = inside && faces_camera(&q, &normal, vis) && {
                let i = (vc * w + uc) as usize;
                let z = obs.depth[i];
                let other = match after.occluders {
                    Some(o) => o[i],
                    None => !after.mask.is_some_and(|m| m[i]),
                };
                z.is_finite() && z > 0.0 && !(other && z < q.z - vis.occlusion_margin)
            };
            hidden += usize::from(!seen);
        }
    }
    out.matched = matched;
    out.visible = if vis.enabled { n - hidden } else { n };
    out.fraction = matched as f64 / out.visible.max(floor).max(1) as f64;
    out.plain_fraction = matched as f64 / n as f64;
    (out.fraction > beat).then_some(out)
}

/// Squared RGB distance from `a` to `b`; with `shading`, from `a` scaled by the factor in
/// `[1 / shading, shading]` that brings it closest to `b` (a change of brightness only).
fn color_distance2(a: &[u8; 3], b: &[u8; 3], shading: Option<f32>) -> f32 {
    let (a, b) = (a.map(f32::from), b.map(f32::from));
    let scale = shading.map_or(1.0, |limit| {
        let aa: f32 = a.iter().map(|x| x * x).sum();
        let ab: f32 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        if aa < 1.0 {
            1.0
        } else {
            (ab / aa).clamp(1.0 / limit, limit)
        }
    });
    (0..3).map(|k| (scale * a[k] - b[k]).powi(2)).sum()
}

#[cfg(test)]
mod color_tests {
    use super::color_distance2;

    #[test]
    fn shading_forgives_brightness_not_hue() {
        let lit = [200, 230, 60];
        let shaded = [130, 150, 39]; // the same surface at 0.65 of the light
        let white = [160, 160, 160];
        assert!(color_distance2(&lit, &shaded, None).sqrt() > 50.0);
        assert!(color_distance2(&lit, &shaded, Some(2.0)).sqrt() < 5.0);
        assert!(color_distance2(&lit, &white, Some(2.0)).sqrt() > 50.0);
        // Brighter than the limit allows: still different.
        assert!(color_distance2(&[40, 40, 40], &[200, 200, 200], Some(2.0)).sqrt() > 50.0);
        assert_eq!(color_distance2(&[0, 0, 0], &[3, 4, 0], Some(2.0)), 25.0);
    }
}

#[cfg(test)]
mod prepared_tests {
    use nalgebra::{Isometry3, Point3, Vector3};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::observation::{Intrinsics, Observation};

    /// The scan `PreparedAfter` replaced: every pixel of the window, tested in place.
    fn window_scan(
        before: &Cloud,
        t: &Isometry3<f64>,
        after: &AfterView<'_>,
        p: &DenseParams,
    ) -> usize {
        let obs = after.observation;
        let k = obs.intrinsics;
        let w = k.width as i64;
        let to_camera = (after.eval_from_camera.inverse() * t).cast::<f32>();
        let c2 = p.color_tolerance * p.color_tolerance;
        let mut matched = 0;
        for (q, color) in before.points.iter().zip(&before.colors) {
            let q: Point3<f32> = to_camera * q;
            if q.z <= 0.0 {
                continue;
            }
            let win = Window::around(&q, &k, p);
            let hit = (win.rows.0..=win.rows.1).any(|y| {
                (win.columns.0..=win.columns.1).any(|x| {
                    let i = (y * w + x) as usize;
                    let z = obs.depth[i];
                    if after.mask.is_some_and(|m| !m[i]) || z.is_nan() || z <= 0.0 {
                        return false;
                    }
                    let px = (x as f32 - k.cx as f32) * z / k.fx as f32;
                    let py = (y as f32 - k.cy as f32) * z / k.fy as f32;
                    let d2 = (px - q.x).powi(2) + (py - q.y).powi(2) + (z - q.z).powi(2);
                    d2 <= win.r2 && color_distance2(color, &obs.rgb[i], p.shading) <= c2
                })
            });
            matched += usize::from(hit);
        }
        matched
    }

    /// A bumpy, two-coloured surface with holes and a ragged mask, 80 x 60 pixels: the
    /// after view, every third masked pixel as the before cloud, and the mask.
    fn surface(rng: &mut ChaCha8Rng) -> (Observation, Cloud, Vec<bool>) {
        let k = Intrinsics {
            width: 80,
            height: 60,
            fx: 70.0,
            fy: 70.0,
            cx: 39.5,
            cy: 29.5,
        };
        let n = 80 * 60;
        let mut obs = Observation::blank(k);
        let mut before = Cloud::default();
        let mut mask = vec![false; n];
        for (i, in_mask) in mask.iter_mut().enumerate() {
            let (x, y) = ((i % 80) as f32, (i / 80) as f32);
            if rng.random_bool(0.1) {
                continue;
            }
            let z = 0.8 + 0.01 * (x * 0.3).sin() + 0.004 * rng.random::<f32>();
            obs.depth[i] = z;
            obs.rgb[i] = if (x as i32 / 10 + y as i32 / 10) % 2 == 0 {
                [200, 40, 40]
            } else {
                [40, 40, 200]
            };
            *in_mask =
                (20.0..60.0).contains(&x) && (10.0..50.0).contains(&y) && rng.random_bool(0.9);
            if *in_mask && i % 3 == 0 {
                let p = Point3::new((x - 39.5) * z / 70.0, (y - 29.5) * z / 70.0, z);
                before.push(p, obs.rgb[i], i as u32);
            }
        }
        (obs, before, mask)
    }

    /// The after view of `obs` inside `mask`, in the camera frame.
    fn masked<'a>(obs: &'a Observation, mask: &'a [bool]) -> AfterView<'a> {
        AfterView {
            observation: obs,
            eval_from_camera: Isometry3::identity(),
            mask: Some(mask),
            occluders: None,
        }
    }

    /// A random motion of up to 5 cm and about half a radian.
    fn motion(rng: &mut ChaCha8Rng) -> Isometry3<f64> {
        Isometry3::new(
            Vector3::new(
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.02..0.02),
            ),
            Vector3::new(
                0.0,
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.5..0.5),
            ),
        )
    }

    #[test]
    fn the_prepared_view_matches_exactly_the_points_the_window_scan_does() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (obs, before, mask) = surface(&mut rng);
        let params = DenseParams {
            radius: 0.012,
            ..DenseParams::default()
        };
        for masked in [true, false] {
            let view = AfterView {
                observation: &obs,
                eval_from_camera: Isometry3::identity(),
                mask: masked.then_some(mask.as_slice()),
                occluders: None,
            };
            let prepared = PreparedAfter::new(view);
            let mut seen = [0usize; 2];
            for _ in 0..40 {
                let t = motion(&mut rng);
                let m = dense_match(&before, None, &t, &prepared, &params);
                assert_eq!(m.matched, window_scan(&before, &t, &view, &params));
                seen[usize::from(m.matched * 2 > m.points)] += 1;
            }
            // Both good and poor transforms were compared.
            assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
        }
    }

    /// The search `nearest` replaced: every point of the window in row-major order, the
    /// first of the nearest kept.
    fn nearest_by_scan(
        after: &PreparedAfter<'_>,
        win: &Window,
        q: &Point3<f32>,
        color: &[u8; 3],
        c2: f32,
    ) -> Option<Point3<f32>> {
        let (y0, y1) = after.clip_rows(win.rows)?;
        let mut best: Option<(f32, [f32; 3])> = None;
        for pt in (y0..=y1).flat_map(|y| after.row(y, win.columns)) {
            let d2 = pt.distance2(q);
            if d2 <= win.r2
                && best.is_none_or(|(b, _)| d2 < b)
                && color_distance2(color, &pt.rgb, None) <= c2
            {
                best = Some((d2, pt.p));
            }
        }
        best.map(|(_, [x, y, z])| Point3::new(x, y, z))
    }

    /// The nearest matching point is the one the whole window's scan finds, bit for bit,
    /// for every point of good and poor motions (rows skipped by their bound included).
    #[test]
    fn the_nearest_point_is_the_one_a_scan_of_the_whole_window_finds() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (obs, before, mask) = surface(&mut rng);
        let prepared = PreparedAfter::new(masked(&obs, &mask));
        let params = DenseParams {
            radius: 0.012,
            shading: None,
            ..DenseParams::default()
        };
        let c2 = params.color_tolerance * params.color_tolerance;
        let (mut found, mut none) = (0, 0);
        for _ in 0..20 {
            let t = motion(&mut rng).cast::<f32>();
            for (p, color) in before.points.iter().zip(&before.colors) {
                let q = t * p;
                let win = Window::around(&q, &obs.intrinsics, &params);
                let near = prepared.nearest(&win, &q, color, c2, None);
                assert_eq!(near, nearest_by_scan(&prepared, &win, &q, color, c2));
                if near.is_some() {
                    found += 1;
                } else {
                    none += 1;
                }
            }
        }
        assert!(found > 100 && none > 100, "{found} found, {none} without");
    }

    /// The match that stops once it cannot beat a fraction gives up exactly when the full
    /// match would not exceed it, and otherwise the full match itself: with and without the
    /// visibility test and its floor, for fractions just below, at and above each match's.
    #[test]
    fn a_match_stopped_at_its_bound_is_none_exactly_when_it_cannot_beat() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (obs, before, mask) = surface(&mut rng);
        let prepared = PreparedAfter::new(masked(&obs, &mask));
        let mut stopped = 0;
        for (enabled, min_visible) in [(true, 0.0), (true, 0.6), (false, 0.0)] {
            let params = DenseParams {
                radius: 0.012,
                visibility: VisibilityParams {
                    enabled,
                    min_visible,
                    ..VisibilityParams::default()
                },
                ..DenseParams::default()
            };
            for _ in 0..30 {
                let t = motion(&mut rng);
                let full = dense_match(&before, None, &t, &prepared, &params);
                let f = full.fraction;
                for beat in [f - 0.2, f - 1e-9, f, f + 1e-9, f + 0.2, rng.random::<f64>()] {
                    let m = dense_match_beating(&before, None, &t, &prepared, &params, beat);
                    assert_eq!(m, (f > beat).then_some(full), "fraction {f}, beat {beat}");
                    stopped += usize::from(m.is_none());
                }
            }
        }
        assert!(stopped > 0);
    }
}
