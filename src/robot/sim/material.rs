//! Surface colour: textures, procedural patterns on the item's own coordinates, and the
//! colour of a ray hit (texture moves with the object because it is looked up in item space).

use std::path::Path;

use parry3d::math::Vector;

use super::SimError;
use super::mesh::{RenderMesh, Surface};
use super::scene::{Look, Pattern};

/// An RGB image used as a texture (linear 0-1 values).
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Row-major texels, top row first.
    pub texels: Vec<[f32; 3]>,
}

impl Texture {
    /// Loads a PNG or JPEG.
    pub fn load(path: &Path) -> Result<Texture, SimError> {
        let img = image::open(path)
            .map_err(|e| SimError::Asset {
                path: path.to_path_buf(),
                problem: e.to_string(),
            })?
            .to_rgb8();
        Ok(Texture {
            width: img.width(),
            height: img.height(),
            texels: img
                .pixels()
                .map(|p| p.0.map(|c| f32::from(c) / 255.0))
                .collect(),
        })
    }

    /// Nearest texel at texture coordinates (wrapping; v = 0 is the bottom row as in OBJ).
    pub fn sample(&self, uv: [f32; 2]) -> [f32; 3] {
        let fu = uv[0] - uv[0].floor();
        let fv = uv[1] - uv[1].floor();
        let x = ((fu * self.width as f32) as u32).min(self.width - 1);
        let y = (((1.0 - fv) * self.height as f32) as u32).min(self.height - 1);
        self.texels[(y * self.width + x) as usize]
    }
}

/// Converts a 0-255 colour to 0-1.
pub fn unit_color(c: [u8; 3]) -> [f32; 3] {
    c.map(|x| f32::from(x) / 255.0)
}

/// Albedo of `mesh` at a hit on triangle `tri` with barycentric weights `(w0, w1, w2)` at the
/// local point `p`, after the item's `look` (colour override and pattern).
pub fn albedo(mesh: &RenderMesh, tri: usize, bary: [f32; 3], p: Vector, look: &Look) -> [f32; 3] {
    let base = match look.color {
        Some(c) => unit_color(c),
        None => match &mesh.surfaces[mesh.triangle_surface[tri] as usize] {
            Surface::Color(c) => *c,
            Surface::Texture { image, tint } => {
                let [a, b, c] = mesh.triangles[tri].map(|i| mesh.uvs[i as usize]);
                let uv = [
                    a[0] * bary[0] + b[0] * bary[1] + c[0] * bary[2],
                    a[1] * bary[0] + b[1] * bary[1] + c[1] * bary[2],
                ];
                let t = image.sample(uv);
                [t[0] * tint[0], t[1] * tint[1], t[2] * tint[2]]
            }
        },
    };
    if pattern_on(look.pattern, p, look.pattern_scale as f32) {
        unit_color(look.pattern_color)
    } else {
        base
    }
}

/// Whether the local point `p` lies on the pattern's second colour.
fn pattern_on(pattern: Pattern, p: Vector, scale: f32) -> bool {
    let q = p / scale;
    match pattern {
        Pattern::Plain => false,
        Pattern::Checker => {
            let s = q.x.floor() as i64 + q.y.floor() as i64 + q.z.floor() as i64;
            s.rem_euclid(2) == 1
        }
        Pattern::Stripes => (q.x.floor() as i64).rem_euclid(2) == 1,
        Pattern::Dots => {
            let f = q - q.round();
            f.length() < 0.3
        }
        Pattern::Noise => value_noise(q * 0.7) > 0.55,
    }
}

/// Smooth 3-D value noise in [0, 1], a pure function of the point (deterministic).
fn value_noise(q: Vector) -> f32 {
    let cell = q.floor();
    let f = q - cell;
    let s = f * f * (Vector::splat(3.0) - 2.0 * f);
    let corner = |dx: f32, dy: f32, dz: f32| {
        let (x, y, z) = (cell.x + dx, cell.y + dy, cell.z + dz);
        let h = super::noise::hash3(x as i64, y as i64, z as i64);
        (h >> 40) as f32 / (1u64 << 24) as f32
    };
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let x00 = lerp(corner(0.0, 0.0, 0.0), corner(1.0, 0.0, 0.0), s.x);
    let x10 = lerp(corner(0.0, 1.0, 0.0), corner(1.0, 1.0, 0.0), s.x);
    let x01 = lerp(corner(0.0, 0.0, 1.0), corner(1.0, 0.0, 1.0), s.x);
    let x11 = lerp(corner(0.0, 1.0, 1.0), corner(1.0, 1.0, 1.0), s.x);
    lerp(lerp(x00, x10, s.y), lerp(x01, x11, s.y), s.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texture_rows_follow_obj_convention() {
        let t = Texture {
            width: 1,
            height: 2,
            texels: vec![[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        };
        assert_eq!(
            t.sample([0.5, 0.9]),
            [1.0, 0.0, 0.0],
            "v near 1 is the top row"
        );
        assert_eq!(t.sample([0.5, 0.1]), [0.0, 0.0, 1.0]);
    }

    #[test]
    fn checker_alternates() {
        let a = pattern_on(Pattern::Checker, Vector::new(0.005, 0.005, 0.005), 0.01);
        let b = pattern_on(Pattern::Checker, Vector::new(0.015, 0.005, 0.005), 0.01);
        assert_ne!(a, b);
    }
}
