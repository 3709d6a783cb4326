//! Whether a unit is one ball resting on the table, from its points alone.
//!
//! A ball that is pushed rolls, and its texture turns with it: its colour match is poor under
//! even its true motion when the texture is as fine as the match radius (docs/evidence.md).
//! Its shape, though, is kept by any motion of one ball, and two items that touch are not one
//! sphere. A unit whose visible points lie on a sphere that rests on the table is judged by
//! shape (see `EvaluateParams::round`).

use nalgebra::{Matrix4, Point3, Vector4};

/// A sphere fitted to points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereFit {
    /// Centre (the points' frame).
    pub centre: Point3<f64>,
    /// Radius in metres.
    pub radius: f64,
    /// Root mean square of the points' distances from the surface, metres.
    pub rms: f64,
    /// Share of the points within `RoundParams::tolerance` of the surface.
    pub inside: f64,
}

/// When a unit counts as one resting ball (table frame: z is the height above the table).
#[derive(Debug, Clone, PartialEq)]
pub struct RoundParams {
    /// Judge round units by shape at all.
    pub enabled: bool,
    /// Fewest points to fit.
    pub min_points: usize,
    /// Radius range, metres: a marble to the widest ball the gripper holds.
    pub radius: (f64, f64),
    /// Largest root mean square distance from the surface, metres.
    pub max_rms: f64,
    /// A point is on the surface within this distance, metres.
    pub tolerance: f64,
    /// Smallest share of the points on the surface.
    pub min_inside: f64,
    /// Largest difference between the centre's height and the radius, metres (a resting
    /// ball touches the table).
    pub rest: f64,
}

impl Default for RoundParams {
    fn default() -> Self {
        RoundParams {
            enabled: true,
            min_points: 30,
            radius: (0.008, 0.045),
            max_rms: 0.002,
            tolerance: 0.004,
            min_inside: 0.95,
            rest: 0.005,
        }
    }
}

/// The least-squares sphere through `points` (algebraic fit: `|p|^2 = 2 c.p + d`, on
/// points centred on their mean for conditioning); `None` for fewer than four points or
/// points on a plane or a line.
pub fn fit_sphere(points: &[Point3<f32>], tolerance: f64) -> Option<SphereFit> {
    if points.len() < 4 {
        return None;
    }
    let n = points.len() as f64;
    let mean = points.iter().fold(nalgebra::Vector3::zeros(), |s, p| {
        s + p.coords.cast::<f64>()
    }) / n;
    let mut ata = Matrix4::<f64>::zeros();
    let mut atb = Vector4::<f64>::zeros();
    for p in points {
        let q = p.coords.cast::<f64>() - mean;
        let row = Vector4::new(2.0 * q.x, 2.0 * q.y, 2.0 * q.z, 1.0);
        ata += row * row.transpose();
        atb += row * q.norm_squared();
    }
    let x = ata.try_inverse()? * atb;
    let c = nalgebra::Vector3::new(x[0], x[1], x[2]);
    let r2 = x[3] + c.norm_squared();
    if !(r2.is_finite() && r2 > 0.0) {
        return None;
    }
    let radius = r2.sqrt();
    let (mut sum2, mut inside) = (0.0, 0usize);
    for p in points {
        let d = ((p.coords.cast::<f64>() - mean) - c).norm() - radius;
        sum2 += d * d;
        inside += usize::from(d.abs() <= tolerance);
    }
    Some(SphereFit {
        centre: Point3::from(c + mean),
        radius,
        rms: (sum2 / n).sqrt(),
        inside: inside as f64 / n,
    })
}

/// The fitted sphere when the table-frame `points` are one ball resting on the table.
pub fn resting_ball(points: &[Point3<f32>], params: &RoundParams) -> Option<SphereFit> {
    if !params.enabled || points.len() < params.min_points {
        return None;
    }
    let fit = fit_sphere(points, params.tolerance)?;
    let ok = (params.radius.0..=params.radius.1).contains(&fit.radius)
        && fit.rms <= params.max_rms
        && fit.inside >= params.min_inside
        && (fit.centre.z - fit.radius).abs() <= params.rest;
    ok.then_some(fit)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The upper part of a ball of radius `r` at (x, y), seen from above, with a ripple of
    /// `noise` metres on the radius.
    fn cap(x: f64, y: f64, r: f64, noise: f64) -> Vec<Point3<f32>> {
        let mut out = Vec::new();
        for i in 0..20 {
            for j in 0..40 {
                let polar = 1.4 * i as f64 / 19.0; // 0 to 80 degrees from the top
                let azimuth = std::f64::consts::TAU * j as f64 / 40.0;
                let rr = r + noise * ((i * 7 + j * 3) % 5) as f64 / 4.0 - noise / 2.0;
                out.push(Point3::new(
                    (x + rr * polar.sin() * azimuth.cos()) as f32,
                    (y + rr * polar.sin() * azimuth.sin()) as f32,
                    (r + rr * polar.cos()) as f32,
                ));
            }
        }
        out
    }

    #[test]
    fn a_resting_ball_is_found_with_its_radius() {
        let fit =
            resting_ball(&cap(0.1, -0.2, 0.025, 0.002), &RoundParams::default()).expect("a ball");
        assert!((fit.radius - 0.025).abs() < 1e-3, "{fit:?}");
        assert!((fit.centre.x - 0.1).abs() < 1e-3 && (fit.centre.y + 0.2).abs() < 1e-3);
    }

    #[test]
    fn two_balls_a_box_top_and_a_lifted_ball_are_not_one_resting_ball() {
        let p = RoundParams::default();
        let mut two = cap(0.0, 0.0, 0.025, 0.0);
        two.extend(cap(0.05, 0.0, 0.025, 0.0));
        assert_eq!(resting_ball(&two, &p), None);
        let top: Vec<Point3<f32>> = (0..400)
            .map(|k| Point3::new((k % 20) as f32 * 0.003, (k / 20) as f32 * 0.003, 0.05))
            .collect();
        assert_eq!(resting_ball(&top, &p), None);
        let lifted: Vec<Point3<f32>> = cap(0.0, 0.0, 0.025, 0.0)
            .into_iter()
            .map(|q| Point3::new(q.x, q.y, q.z + 0.03))
            .collect();
        assert_eq!(resting_ball(&lifted, &p), None);
        let mut ball_and_pencil = cap(0.0, 0.0, 0.025, 0.0);
        ball_and_pencil
            .extend((0..120).map(|k| Point3::new(0.03, -0.06 + k as f32 * 0.001, 0.006)));
        assert_eq!(resting_ball(&ball_and_pencil, &p), None);
    }
}
