//! The one font of every figure and picture, embedded (DejaVu Sans, `assets/fonts/`), so
//! that text renders the same on every machine and needs no system fonts.

use std::sync::OnceLock;

use plotters::style::FontStyle;

/// The font file (DejaVu Sans), for the pictures' own text rendering.
pub const DEJAVU_SANS: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// The family name figures and pictures draw text in.
pub const FONT: &str = "sans-serif";

/// Registers the embedded font with plotters (once; later calls return the first answer).
pub fn register() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU_SANS)
            .map_err(|_| "the embedded font is not a valid TrueType font".to_string())
    })
    .clone()
}
