//! Drawing primitives on an RGB image: thick lines, unit outlines from pixel masks, and text
//! in the embedded font (through plotters' bitmap backend on the image's own buffer).

use image::{Rgb, RgbImage};
use plotters::prelude::*;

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

/// Text of `size` px with its top-left corner at `at`, in `color`, on a filled box of
/// `background` when given. Returns the box's size. Without a usable font, draws nothing.
pub fn text(
    img: &mut RgbImage,
    at: (i32, i32),
    s: &str,
    size: u32,
    color: [u8; 3],
    background: Option<[u8; 3]>,
) -> (u32, u32) {
    if crate::font::register().is_err() {
        return (0, 0);
    }
    let (w, h) = img.dimensions();
    let root = BitMapBackend::with_buffer(img, (w, h)).into_drawing_area();
    let font = (crate::font::FONT, f64::from(size)).into_font();
    let (tw, th) = root
        .estimate_text_size(s, &TextStyle::from(font.clone()))
        .unwrap_or((0, size));
    let pad = 2;
    let (bw, bh) = (tw + 2 * pad, th + 2 * pad);
    if let Some([r, g, b]) = background {
        let _ = root.draw(&Rectangle::new(
            [at, (at.0 + bw as i32, at.1 + bh as i32)],
            RGBColor(r, g, b).filled(),
        ));
    }
    let [r, g, b] = color;
    let style = font.color(&RGBColor(r, g, b));
    let _ = root.draw(&Text::new(
        s.to_string(),
        (at.0 + pad as i32, at.1 + pad as i32),
        style,
    ));
    let _ = root.present();
    (bw, bh)
}

/// The size `text` would draw `s` at.
pub fn text_size(s: &str, size: u32) -> (u32, u32) {
    if crate::font::register().is_err() {
        return (0, 0);
    }
    let mut probe = RgbImage::new(1, 1);
    let root = BitMapBackend::with_buffer(&mut probe, (1, 1)).into_drawing_area();
    let font = (crate::font::FONT, f64::from(size)).into_font();
    let (tw, th) = root
        .estimate_text_size(s, &TextStyle::from(font.clone()))
        .unwrap_or((0, size));
    (tw + 4, th + 4)
}
