//! Deterministic per-pixel randomness and the Kinect v1 depth error model.
//!
//! Randomness is a pure hash of (seed, frame, pixel), so a frame is identical whatever the
//! number of threads that render it.

/// SplitMix64 finaliser: a well-mixed 64-bit hash of `x`.
pub fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// Hash of a 3-D lattice point.
pub fn hash3(x: i64, y: i64, z: i64) -> u64 {
    mix(mix(mix(x as u64) ^ y as u64) ^ z as u64)
}

/// A uniform number in [0, 1) from a hash.
pub fn unit(h: u64) -> f64 {
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// An approximately standard normal sample from a hash: the Irwin-Hall sum of four 16-bit
/// uniforms, rescaled to unit variance (bounded at +-3.46; cheap enough for every pixel).
pub fn gaussian(h: u64) -> f64 {
    let h = mix(h);
    // The four uniforms summed as integers: each k / 65536 and every partial sum is exact
    // in f64, so this is the sum of the four quotients, bit for bit, with one conversion.
    let sum = (h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48);
    (sum as f64 / 65536.0 - 2.0) * 3.0f64.sqrt()
}

/// `x.round()` (halves away from zero), bit for bit, without the libm call that `round`
/// is on baseline x86-64 (the renderer rounds three colour channels and a disparity per
/// pixel), and without a branch on the fraction (random from pixel to pixel, so half its
/// branches were mispredicted). Truncation through an integer is exact below 2^52, and so
/// is `x - trunc(x)`; the result has the sign of `x` (also a zero: -0.3 rounds to -0.0).
pub fn round(x: f64) -> f64 {
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 {
        return x.round();
    }
    let t = (x as i64) as f64;
    let f = x - t;
    let up = f64::from(u8::from(f >= 0.5));
    let down = f64::from(u8::from(f <= -0.5));
    (t + up - down).copysign(x)
}

/// [`round`] for `f32`: an `f32` is exact in `f64`, and its rounding is an integer an
/// `f32` holds (below 2^23) or the value itself.
pub fn round_f32(x: f32) -> f32 {
    round(f64::from(x)) as f32
}

/// Kinect v1 axial noise: sigma(z) = 1.2 mm + 1.9 mm * (z - 0.4 m)^2 for surfaces facing the
/// camera (Nguyen, Izadi & Lovell, 3DIMPVT 2012), growing near grazing angles.
pub fn axial_sigma(z: f64, cos_incidence: f64) -> f64 {
    let base = 0.0012 + 0.0019 * (z - 0.4).powi(2);
    // The published angular term theta^2 / (pi/2 - theta)^2, approximated by tan^2(theta):
    // equal at 45 degrees, 25-40 % lower at 60-70 degrees, and no acos per pixel.
    let c2 = (cos_incidence * cos_incidence).max(0.03);
    base + 0.0001 * (1.0 - c2) / c2
}

/// Disparity quantisation of a structured-light sensor with 7.5 cm baseline and 1/8-pixel
/// disparity steps: the depth step grows with z squared (about 2 mm at 0.8 m). The
/// renderer uses [`Quantiser`], which gives the same bits; this is its definition.
pub fn quantise(z: f64, fx: f64) -> f64 {
    let k = disparity_scale(fx);
    let d = round(k / z);
    if d <= 0.0 { f64::NAN } else { k / d }
}

/// Depth (m) times disparity (in 1/8 pixels) for focal length `fx` (px): the baseline
/// (7.5 cm) times `fx` times the 8 steps of a pixel.
fn disparity_scale(fx: f64) -> f64 {
    fx * 0.075 * 8.0
}

/// [`quantise`] for one focal length, with the depths of the first [`Quantiser::STEPS`]
/// disparities computed once (the same quotient, so the same bits) instead of for every
/// pixel: one division a pixel fewer.
#[derive(Debug, Clone)]
pub struct Quantiser {
    k: f64,
    depths: Vec<f64>,
}

impl Quantiser {
    /// Disparities with a precomputed depth: 1/8-pixel steps down to k / 2048, about 15 cm
    /// at the Kinect's focal length, nearer than it measures.
    pub const STEPS: usize = 2048;

    /// The quantiser of a camera with focal length `fx` (px).
    pub fn new(fx: f64) -> Quantiser {
        let k = disparity_scale(fx);
        Quantiser {
            k,
            depths: (0..Self::STEPS).map(|d| k / d as f64).collect(),
        }
    }

    /// `quantise(z, fx)`, bit for bit.
    pub fn quantise(&self, z: f64) -> f64 {
        let d = round(self.k / z);
        if d <= 0.0 {
            f64::NAN
        } else if d < Self::STEPS as f64 {
            self.depths[d as usize]
        } else {
            self.k / d
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_grows_with_distance_and_quantisation_with_z_squared() {
        assert!(axial_sigma(1.2, 1.0) > axial_sigma(0.8, 1.0));
        assert!(axial_sigma(0.8, 0.2) > axial_sigma(0.8, 1.0));
        let near = (0..50)
            .map(|i| quantise(0.6 + i as f64 * 1e-4, 525.0))
            .collect::<Vec<_>>();
        assert!(
            near.windows(2).any(|w| w[0] == w[1]),
            "depths are quantised"
        );
        assert!((quantise(0.8, 525.0) - 0.8).abs() < 0.002);
    }

    #[test]
    fn the_inline_rounding_is_the_standard_rounding_bit_for_bit() {
        let mut cases: Vec<f64> = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            -2.5,
            0.499_999_999_999_999_94,
        ];
        cases.push(f64::from(0.499_999_97f32));
        cases.extend([
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            4.5e15,
            -4.5e15,
            1e300,
        ]);
        cases.extend((0..200_000).map(|i| {
            let x = (mix(i) >> 11) as f64 / (1u64 << 53) as f64;
            (x - 0.5) * [2.0, 600.0, 1e6, 1e16][(i % 4) as usize]
        }));
        cases.extend((-2000..2000).map(|i| f64::from(i) * 0.25));
        for x in cases {
            assert_eq!(round(x).to_bits(), x.round().to_bits(), "{x}");
            let y = x as f32;
            assert_eq!(round_f32(y).to_bits(), y.round().to_bits(), "{y}");
            let next = f32::from_bits(y.to_bits().wrapping_add(1));
            assert_eq!(round_f32(next).to_bits(), next.round().to_bits(), "{next}");
        }
    }

    #[test]
    fn the_quantiser_is_quantise_bit_for_bit() {
        for fx in [525.0, 262.5, 131.25, 600.3] {
            let q = Quantiser::new(fx);
            let random = (0..100_000u64).map(|i| unit(mix(i)) * 6.0 - 0.5);
            let special = [
                0.0,
                -0.0,
                1e-9,
                f64::NAN,
                f64::INFINITY,
                0.1,
                0.15,
                0.16,
                100.0,
            ];
            for z in random.chain(special) {
                assert_eq!(
                    q.quantise(z).to_bits(),
                    quantise(z, fx).to_bits(),
                    "{fx} {z}"
                );
            }
        }
    }

    #[test]
    fn gaussian_has_unit_spread() {
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|i| gaussian(mix(i))).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }
}
