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
    let sum: f64 = (0..4)
        .map(|i| ((h >> (16 * i)) & 0xFFFF) as f64 / 65536.0)
        .sum();
    (sum - 2.0) * 3.0f64.sqrt()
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
/// disparity steps: the depth step grows with z squared (about 2 mm at 0.8 m).
pub fn quantise(z: f64, fx: f64) -> f64 {
    let k = fx * 0.075 * 8.0;
    let d = (k / z).round();
    if d <= 0.0 { f64::NAN } else { k / d }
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
