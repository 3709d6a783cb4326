//! The plot of every target's cumulative likelihood ratio after each push, against the
//! cycle, on a log scale, with the strategy's threshold as a dashed line: inline SVG (no
//! script, no font files), with a cursor line the page's script moves to the current cycle.

use std::fmt::Write as _;

use super::timeline::RatioSeries;
use crate::framework::pictures::colour_of;

const W: f64 = 900.0;
const H: f64 = 260.0;
const LEFT: f64 = 56.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 14.0;
const BOTTOM: f64 = 34.0;

/// Ratios are clamped to this range of log10 before plotting (a ratio of 0 would be -inf).
const FLOOR: f64 = -3.0;

fn hex([r, g, b]: [u8; 3]) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// The SVG element, for cycles 1..=`cycles`.
pub fn svg(series: &[RatioSeries], threshold: Option<&(String, f64)>, cycles: u32) -> String {
    let cycles = cycles.max(1);
    let log = |r: f64| if r > 0.0 { r.log10().max(FLOOR) } else { FLOOR };
    let values = series
        .iter()
        .flat_map(|s| s.points.iter().map(|&(_, r)| log(r)))
        .chain(threshold.map(|(_, t)| log(*t)));
    let (lo, hi) = values.fold((-1.0f64, 1.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let (lo, hi) = (lo.floor(), hi.ceil().max(lo.floor() + 1.0));
    let dx = (W - LEFT - RIGHT) / f64::from(cycles.saturating_sub(1).max(1));
    let x = |c: u32| LEFT + f64::from(c.saturating_sub(1)) * dx;
    let y = |r: f64| TOP + (hi - log(r)) / (hi - lo) * (H - TOP - BOTTOM);
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg id="ratio-plot" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H}" data-x0="{LEFT}" data-dx="{dx}" role="img" aria-label="cumulative likelihood ratio of every target per push">"##
    );
    let bottom = H - BOTTOM;
    let _ = write!(
        s,
        r##"<rect x="{LEFT}" y="{TOP}" width="{}" height="{}" fill="#fafafa" stroke="#999"/>"##,
        W - LEFT - RIGHT,
        bottom - TOP
    );
    // Decades on the ratio axis.
    for k in (lo as i32)..=(hi as i32) {
        let yy = y(10f64.powi(k));
        let label = match k {
            0 => "1".to_string(),
            k if k > 0 && k < 4 => format!("{}", 10u32.pow(k as u32)),
            k => format!("1e{k}"),
        };
        let _ = write!(
            s,
            r##"<line x1="{LEFT}" x2="{}" y1="{yy:.1}" y2="{yy:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" font-size="11" text-anchor="end">{label}</text>"##,
            W - RIGHT,
            LEFT - 4.0,
            yy + 4.0
        );
    }
    // Cycle ticks: about ten.
    let step = (f64::from(cycles) / 10.0).ceil().max(1.0) as u32;
    for c in (1..=cycles).filter(|c| c % step == 0 || *c == 1) {
        let xx = x(c);
        let _ = write!(
            s,
            r##"<text x="{xx:.1}" y="{:.1}" font-size="11" text-anchor="middle">{c}</text>"##,
            bottom + 14.0
        );
    }
    let _ = write!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">cycle</text><text x="12" y="{:.1}" font-size="12" text-anchor="middle" transform="rotate(-90 12 {:.1})">cumulative ratio</text>"##,
        (LEFT + W - RIGHT) / 2.0,
        H - 4.0,
        (TOP + bottom) / 2.0,
        (TOP + bottom) / 2.0
    );
    if let Some((name, t)) = threshold {
        let yy = y(*t);
        let _ = write!(
            s,
            r##"<line id="threshold" x1="{LEFT}" x2="{}" y1="{yy:.1}" y2="{yy:.1}" stroke="#c00" stroke-width="1.5" stroke-dasharray="6 4"/><text x="{}" y="{:.1}" font-size="11" fill="#c00">threshold {name} = {t}</text>"##,
            W - RIGHT,
            LEFT + 4.0,
            yy - 4.0
        );
    }
    for (k, ser) in series.iter().enumerate() {
        let colour = hex(colour_of(ser.unit));
        let pts: Vec<String> = ser
            .points
            .iter()
            .map(|&(c, r)| format!("{:.1},{:.1}", x(c), y(r)))
            .collect();
        let _ = write!(
            s,
            r##"<g class="series" data-target="{k}"><polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"##,
            pts.join(" ")
        );
        for &(c, r) in &ser.points {
            let _ = write!(
                s,
                r##"<circle cx="{:.1}" cy="{:.1}" r="3.5" fill="{colour}" stroke="#000" stroke-width="0.7"><title>target {} (unit {}), cycle {c}: ratio {r:.3}</title></circle>"##,
                x(c),
                y(r),
                k + 1,
                ser.unit
            );
        }
        if let Some(&(c, r)) = ser.points.last() {
            let _ = write!(
                s,
                r##"<text x="{:.1}" y="{:.1}" font-size="10">u{}</text>"##,
                x(c) + 5.0,
                y(r) - 5.0,
                ser.unit
            );
        }
        s.push_str("</g>");
    }
    let _ = write!(
        s,
        r##"<line id="cursor" x1="{LEFT}" x2="{LEFT}" y1="{TOP}" y2="{bottom}" stroke="#333" stroke-width="1"/></svg>"##
    );
    s
}
