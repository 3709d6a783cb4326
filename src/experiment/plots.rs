//! Figures, each written as PNG and SVG: the ROC curves of training (Fig. 7) with the chosen
//! threshold marked, the match-fraction histograms, and bar charts of an evaluation with the
//! spread over seeds.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::ExperimentError;
use super::report::Spread;
use super::train::Curve;
use crate::perception::LikelihoodModel;

use crate::font::{FONT, register as register_font};

/// Colours of the series, in order (colour-blind friendly, Wong 2011).
const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

fn colour(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

type Drawn = Result<(), String>;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Draws one figure with `draw` into `base.png` and `base.svg`; returns both paths.
macro_rules! both {
    ($base:expr, $size:expr, $draw:expr) => {{
        let base: &Path = $base;
        let (w, h): (u32, u32) = $size;
        register_font().map_err(|problem| ExperimentError::BadFile {
            path: base.to_path_buf(),
            problem,
        })?;
        let fail = |path: &Path, problem: String| ExperimentError::BadFile {
            path: path.to_path_buf(),
            problem,
        };
        let png = base.with_extension("png");
        let svg = base.with_extension("svg");
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            $draw(root).map_err(|p| fail(&png, p))?;
        }
        let picture = image::RgbImage::from_raw(w, h, buf).expect("a buffer of the figure's size");
        crate::output::save_png(&png, &picture, &[])?;
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
            $draw(root).map_err(|p| fail(&svg, p))?;
        }
        crate::output::write_atomic(&svg, text.as_bytes(), &[])?;
        Ok::<[PathBuf; 2], ExperimentError>([png, svg])
    }};
}

/// Fig. 7: ROC curves of the cumulative-ratio classifier for 1, 2, ... pushes, each with the
/// point of `threshold` marked.
pub fn roc_curves(
    curves: &[Curve],
    threshold: f64,
    base: &Path,
) -> Result<[PathBuf; 2], ExperimentError> {
    roc_curves_of(curves, threshold, "", base)
}

/// [`roc_curves`] of one set of sequences, named in the caption (`"validation"`).
pub fn roc_curves_of(
    curves: &[Curve],
    threshold: f64,
    set: &str,
    base: &Path,
) -> Result<[PathBuf; 2], ExperimentError> {
    both!(base, (640, 520), |root| draw_roc(
        root, curves, threshold, set
    ))
}

fn draw_roc<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    curves: &[Curve],
    threshold: f64,
    set: &str,
) -> Drawn {
    root.fill(&WHITE).map_err(err)?;
    let set = if set.is_empty() {
        String::new()
    } else {
        format!(", {set}")
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Singulation detection (cumulative ratio > {threshold}{set})"),
            (FONT, 20),
        )
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(54)
        .build_cartesian_2d(-0.01f64..1.01, -0.01f64..1.01)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("false positive rate (multiple items called single)")
        .y_desc("true positive rate")
        .label_style((FONT, 13))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            [(0.0, 0.0), (1.0, 1.0)],
            BLACK.mix(0.3).stroke_width(1),
        ))
        .map_err(err)?;
    for (k, c) in curves.iter().enumerate() {
        let col = colour(k);
        let points: Vec<(f64, f64)> = c
            .roc
            .points
            .iter()
            .map(|p| (p.false_positive_rate, p.true_positive_rate))
            .collect();
        chart
            .draw_series(LineSeries::new(points, col.stroke_width(2)))
            .map_err(err)?
            .label(format!(
                "{} push{} ({} seq., AUC {:.2})",
                c.pushes,
                if c.pushes == 1 { "" } else { "es" },
                c.examples.len(),
                c.auc
            ))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
        let t = c.at_threshold;
        chart
            .draw_series(std::iter::once(Circle::new(
                (t.false_positive_rate, t.true_positive_rate),
                6,
                col.filled(),
            )))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// The model's match-fraction histograms, small and large motions side by side.
pub fn histograms(model: &LikelihoodModel, base: &Path) -> Result<[PathBuf; 2], ExperimentError> {
    both!(base, (900, 420), |root| draw_histograms(root, model))
}

fn draw_histograms<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    model: &LikelihoodModel,
) -> Drawn {
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((1, 2));
    let classes = [
        (
            format!("small motions (< {:.0} cm)", model.small_motion_max * 100.0),
            &model.small,
        ),
        (
            format!(
                "large motions (>= {:.0} cm)",
                model.small_motion_max * 100.0
            ),
            &model.large,
        ),
    ];
    for (panel, (title, h)) in panels.iter().zip(classes) {
        let top = h
            .single
            .iter()
            .chain(&h.multiple)
            .copied()
            .fold(0.0, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(panel)
            .caption(title, (FONT, 17))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0f64..1f64, 0f64..top.max(0.05))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("best match fraction")
            .y_desc("P(bin | label)")
            .label_style((FONT, 12))
            .light_line_style(BLACK.mix(0.04))
            .draw()
            .map_err(err)?;
        let edges = &model.edges;
        for (k, (label, probs)) in [("single item", &h.single), ("multiple items", &h.multiple)]
            .into_iter()
            .enumerate()
        {
            let col = colour(k);
            let bars = probs.iter().enumerate().map(|(b, &p)| {
                let (x0, x1) = (edges[b], edges[b + 1]);
                let w = (x1 - x0) / 2.0;
                let left = x0 + w * k as f64;
                Rectangle::new([(left + 0.002, 0.0), (left + w - 0.002, p)], col.filled())
            });
            chart
                .draw_series(bars)
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], col.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT, 12))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)
}

/// A bar chart of one value per strategy and scene: the mean over seeds, with a whisker
/// from the lowest to the highest seed.
pub struct Bars<'a> {
    /// Title.
    pub title: &'a str,
    /// Y axis label.
    pub y_label: &'a str,
    /// Strategies (series), in legend order.
    pub strategies: &'a [&'a str],
    /// Scenes (groups), left to right.
    pub scenes: &'a [&'a str],
    /// `(strategy, scene, spread)`, as `report::spreads` gives it.
    pub values: &'a [(String, String, Option<Spread>)],
}

/// Draws `bars` into `base.png` and `base.svg`.
pub fn bar_chart(bars: &Bars<'_>, base: &Path) -> Result<[PathBuf; 2], ExperimentError> {
    both!(base, (820, 460), |root| draw_bars(root, bars))
}

fn draw_bars<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, bars: &Bars<'_>) -> Drawn {
    root.fill(&WHITE).map_err(err)?;
    let groups = bars.scenes.len().max(1);
    let series = bars.strategies.len().max(1);
    let top = bars
        .values
        .iter()
        .filter_map(|(_, _, s)| s.map(|s| s.max))
        .fold(0.0, f64::max);
    let top = if top > 0.0 { top * 1.15 } else { 1.0 };
    let mut chart = ChartBuilder::on(&root)
        .caption(bars.title, (FONT, 19))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(54)
        .build_cartesian_2d(-0.5f64..(groups as f64 - 0.5), 0f64..top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .x_labels(0)
        .y_desc(bars.y_label)
        .label_style((FONT, 13))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(err)?;
    let width = 0.8 / series as f64;
    for (k, strategy) in bars.strategies.iter().enumerate() {
        let col = colour(k);
        let mut rects = Vec::new();
        let mut whiskers = Vec::new();
        for (g, scene) in bars.scenes.iter().enumerate() {
            let Some(Some(s)) = bars
                .values
                .iter()
                .find(|(st, sc, _)| st == strategy && sc == scene)
                .map(|(_, _, s)| *s)
            else {
                continue;
            };
            let left = g as f64 - 0.4 + width * k as f64;
            rects.push(Rectangle::new(
                [(left + 0.01, 0.0), (left + width - 0.01, s.mean)],
                col.filled(),
            ));
            whiskers.push(ErrorBar::new_vertical(
                left + width / 2.0,
                s.min,
                s.mean,
                s.max,
                BLACK.stroke_width(1),
                8,
            ));
        }
        chart
            .draw_series(rects)
            .map_err(err)?
            .label(*strategy)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], col.filled()));
        chart.draw_series(whiskers).map_err(err)?;
    }
    // Scene names under their groups, in pixel coordinates below the plotting area.
    let style =
        TextStyle::from((FONT, 14).into_font()).pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Top,
        ));
    for (g, scene) in bars.scenes.iter().enumerate() {
        let (x, y) = chart.backend_coord(&(g as f64, 0.0));
        root.draw(&Text::new(scene.to_string(), (x, y + 8), style.clone()))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// Fig. 8: the final arrangements of one seed in a grid, one row per strategy and one column
/// per scene, each cell the `arrangements/STRATEGY-SCENE-SEED.png` an evaluation wrote.
/// Cells whose picture is missing stay blank. Written as PNG only (it is a photo montage).
pub fn arrangement_grid(
    dir: &Path,
    strategies: &[&str],
    scenes: &[&str],
    seed: u64,
    out: &Path,
) -> Result<PathBuf, ExperimentError> {
    register_font().map_err(|problem| ExperimentError::BadFile {
        path: out.to_path_buf(),
        problem,
    })?;
    let mut pictures = Vec::new();
    let (mut cw, mut ch) = (1u32, 1u32);
    for s in strategies {
        for sc in scenes {
            let path = dir.join(format!("{s}-{sc}-{seed}.png"));
            let picture = match image::open(&path) {
                Ok(p) => Some(p.to_rgb8()),
                Err(image::ImageError::IoError(e)) if e.kind() == std::io::ErrorKind::NotFound => {
                    None
                }
                Err(e) => {
                    return Err(ExperimentError::BadFile {
                        path,
                        problem: e.to_string(),
                    });
                }
            };
            if let Some(p) = &picture {
                cw = cw.max(p.width());
                ch = ch.max(p.height());
            }
            pictures.push(picture);
        }
    }
    let (left, head, gap) = (130u32, 30u32, 6u32);
    let cols = scenes.len().max(1) as u32;
    let rows = strategies.len().max(1) as u32;
    let (w, h) = (left + cols * (cw + gap), head + rows * (ch + gap));
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let text = |root: &DrawingArea<BitMapBackend, Shift>, s: &str, at: (i32, i32)| {
            root.draw(&Text::new(s.to_string(), at, (FONT, 16).into_font()))
                .map_err(err)
        };
        let fail = |problem| ExperimentError::BadFile {
            path: out.to_path_buf(),
            problem,
        };
        root.fill(&WHITE).map_err(|e| fail(err(e)))?;
        for (c, sc) in scenes.iter().enumerate() {
            let x = (left + c as u32 * (cw + gap) + cw / 2) as i32 - 20;
            text(&root, sc, (x, 6)).map_err(fail)?;
        }
        for (r, s) in strategies.iter().enumerate() {
            let y = (head + r as u32 * (ch + gap) + ch / 2) as i32 - 8;
            text(&root, s, (8, y)).map_err(fail)?;
        }
        root.present().map_err(|e| fail(err(e)))?;
    }
    let mut canvas = image::RgbImage::from_raw(w, h, buf).expect("a buffer of the grid's size");
    for (k, picture) in pictures.iter().enumerate() {
        if let Some(p) = picture {
            let (r, c) = (k as u32 / cols, k as u32 % cols);
            let x = left + c * (cw + gap);
            let y = head + r * (ch + gap);
            image::imageops::replace(&mut canvas, p, i64::from(x), i64::from(y));
        }
    }
    crate::output::save_png(out, &canvas, &[])?;
    Ok(out.to_path_buf())
}
