//! Drawing primitives on an RGB image: thick lines, unit outlines from pixel masks, and text
//! in the embedded font (laid out and rasterised with `ab_glyph`: plotters' bitmap text puts
//! every glyph's top on one line, so that a full stop floats at mid height).

use std::sync::OnceLock;

use ab_glyph::{Font as _, FontRef, PxScale, ScaleFont as _};
use image::{Rgb, RgbImage};

/// Paints a square of half-width `r` around `(x, y)`, clipped to the image.
fn dab(img: &mut RgbImage, x: i64, y: i64, r: i64, color: [u8; 3]) {
    for v in (y - r)..=(y + r) {
        for u in (x - r)..=(x + r) {
            if u >= 0 && v >= 0 && (u as u32) < img.width() && (v as u32) < img.height() {
                img.put_pixel(u as u32, v as u32, Rgb(color));
            }
        }
    }
}

/// A line from `a` to `b` (pixels) of half-width `r`.
pub fn line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), r: i64, color: [u8; 3]) {
    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) * 2.0)
        .ceil()
        .max(1.0) as usize;
    for i in 0..=steps {
        let t = i as f64 / steps as f64;
        let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        dab(img, x.round() as i64, y.round() as i64, r, color);
    }
}

/// A white line with a black border, readable on any background.
pub fn bordered_line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), r: i64) {
    line(img, a, b, r + 1, [0, 0, 0]);
    line(img, a, b, r, [255, 255, 255]);
}

/// The pixels of a mask (indices `v * width + u`) that touch a pixel outside it.
pub fn boundary(width: u32, height: u32, pixels: &[u32]) -> Vec<(u32, u32)> {
    let n = (width * height) as usize;
    let mut inside = vec![false; n];
    for &p in pixels {
        if (p as usize) < n {
            inside[p as usize] = true;
        }
    }
    let at = |u: i64, v: i64| {
        u >= 0
            && v >= 0
            && u < i64::from(width)
            && v < i64::from(height)
            && inside[(v * i64::from(width) + u) as usize]
    };
    pixels
        .iter()
        .filter(|&&p| (p as usize) < n)
        .map(|&p| (p % width, p / width))
        .filter(|&(u, v)| {
            let (u, v) = (i64::from(u), i64::from(v));
            !(at(u - 1, v) && at(u + 1, v) && at(u, v - 1) && at(u, v + 1))
        })
        .collect()
}

/// Paints every boundary pixel with half-width `r`.
pub fn outline(img: &mut RgbImage, edge: &[(u32, u32)], r: i64, color: [u8; 3]) {
    for &(u, v) in edge {
        dab(img, i64::from(u), i64::from(v), r, color);
    }
}

/// Black or white, whichever reads better on `background`.
pub fn ink_on(background: [u8; 3]) -> [u8; 3] {
    let [r, g, b] = background.map(f64::from);
    if 0.299 * r + 0.587 * g + 0.114 * b > 140.0 {
        [0, 0, 0]
    } else {
        [255, 255, 255]
    }
}

/// The embedded font, parsed once.
fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(crate::font::DEJAVU_SANS).ok())
        .as_ref()
}

/// Lays `s` out at `size` px from the pen position (x, baseline); calls `ink` for every
/// covered pixel with its coverage, and gives the advance width and the line height.
fn layout(
    s: &str,
    size: u32,
    origin: (f32, f32),
    mut ink: impl FnMut(i32, i32, f32),
) -> (u32, u32) {
    let Some(font) = font() else {
        return (0, 0);
    };
    let scaled = font.as_scaled(PxScale::from(size as f32));
    let (mut x, mut last) = (origin.0, None);
    for ch in s.chars() {
        let id = scaled.glyph_id(ch);
        if let Some(prev) = last {
            x += scaled.kern(prev, id);
        }
        let glyph = id.with_scale_and_position(size as f32, ab_glyph::point(x, origin.1));
        if let Some(outlined) = font.outline_glyph(glyph) {
            let b = outlined.px_bounds();
            outlined
                .draw(|gx, gy, c| ink(b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32, c));
        }
        x += scaled.h_advance(id);
        last = Some(id);
    }
    let height = (scaled.ascent() - scaled.descent()).ceil() as u32;
    ((x - origin.0).ceil() as u32, height)
}

/// Text of `size` px with its top-left corner at `at`, in `color`, on a filled box of
/// `background` when given (padded by 2 px). Returns the box's size. Glyphs sit on one
/// baseline, kerned, anti-aliased into the picture. Without a usable font, draws nothing.
pub fn text(
    img: &mut RgbImage,
    at: (i32, i32),
    s: &str,
    size: u32,
    color: [u8; 3],
    background: Option<[u8; 3]>,
) -> (u32, u32) {
    let (bw, bh) = text_size(s, size);
    if bw == 0 {
        return (0, 0);
    }
    if let Some(bg) = background {
        for v in at.1..at.1 + bh as i32 {
            for u in at.0..at.0 + bw as i32 {
                if u >= 0 && v >= 0 && (u as u32) < img.width() && (v as u32) < img.height() {
                    img.put_pixel(u as u32, v as u32, Rgb(bg));
                }
            }
        }
    }
    let ascent = font().map_or(0.0, |f| f.as_scaled(PxScale::from(size as f32)).ascent());
    let origin = (at.0 as f32 + 2.0, at.1 as f32 + 2.0 + ascent);
    let (w, h) = img.dimensions();
    layout(s, size, origin, |u, v, c| {
        if u >= 0 && v >= 0 && (u as u32) < w && (v as u32) < h {
            let px = img.get_pixel_mut(u as u32, v as u32);
            for (channel, &ink) in px.0.iter_mut().zip(&color) {
                *channel = (f32::from(*channel) * (1.0 - c) + f32::from(ink) * c).round() as u8;
            }
        }
    });
    (bw, bh)
}

/// The size `text` would draw `s` at (with its padding).
pub fn text_size(s: &str, size: u32) -> (u32, u32) {
    let (w, h) = layout(s, size, (0.0, 0.0), |_, _, _| {});
    if w == 0 { (0, 0) } else { (w + 4, h + 4) }
}
