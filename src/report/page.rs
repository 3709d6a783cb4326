//! The HTML page of one episode: one self-contained file (styles, script, pictures and the
//! plot inline; no network), with the timeline's data as JSON in a `<script>` element.

use std::fmt::Write as _;

use serde::Serialize;

use super::timeline::{Cycle, Timeline};

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One step of the timeline as the page's script reads it.
#[derive(Serialize)]
pub struct Frame<'a> {
    /// The cycle as the trace recorded it.
    pub record: &'a Cycle,
    /// What it did.
    pub decision: String,
    /// Why.
    pub why: String,
    /// Index into the pictures.
    pub picture: Option<usize>,
}

/// The timeline's data, embedded in the page.
#[derive(Serialize)]
pub struct Data<'a> {
    /// Steps, one per cycle.
    pub frames: Vec<Frame<'a>>,
    /// Pictures as `data:` URIs.
    pub pictures: &'a [String],
    /// Outline colours as CSS, indexed by unit id modulo their count.
    pub palette: Vec<String>,
}

/// Everything the page shows.
pub struct Page<'a> {
    /// The episode.
    pub timeline: &'a Timeline,
    /// The timeline's data.
    pub data: Data<'a>,
    /// The settled pile, a `data:` URI.
    pub settled: Option<&'a str>,
    /// The last observation, a `data:` URI.
    pub last: Option<&'a str>,
    /// The arrangement area at the end (simulation), a `data:` URI.
    pub arrangement: Option<&'a str>,
    /// The ratio plot, inline SVG.
    pub plot: String,
    /// How the plot's threshold was chosen.
    pub threshold_note: String,
}

fn figure(out: &mut String, id: &str, uri: Option<&str>, caption: &str) {
    if let Some(uri) = uri {
        let _ = write!(
            out,
            r#"<figure><img id="{id}" class="picture" src="{uri}" alt="{caption}"><figcaption>{caption}</figcaption></figure>"#
        );
    }
}

/// The Table I and Table II rows of the summary, as two HTML tables.
fn summary_tables(t: &Timeline) -> String {
    let Some(s) = &t.summary else {
        return "<p>The episode did not end (no summary in the trace).</p>".into();
    };
    let rows: Vec<(String, String)> = crate::framework::summary_table(s)
        .lines()
        .filter_map(|l| {
            let (k, v) = l.split_once("  ")?;
            Some((k.trim().to_string(), v.trim().to_string()))
        })
        .collect();
    let table = |id: &str, title: &str, pick: &dyn Fn(&str) -> bool| {
        let mut h = format!(r#"<table id="{id}"><tr><th colspan="2">{title}</th></tr>"#);
        for (k, v) in rows.iter().filter(|(k, _)| pick(k)) {
            let _ = write!(h, "<tr><td>{}</td><td>{}</td></tr>", esc(k), esc(v));
        }
        h + "</table>"
    };
    let outcome = |k: &str| k.starts_with('(');
    format!(
        r#"<div class="row">{}{}</div>"#,
        table("table1", "Table I: grasp outcomes (ground truth)", &outcome),
        table("table2", "Table II: the episode", &|k| !outcome(k)),
    )
}

/// The whole page.
pub fn html(p: &Page<'_>) -> String {
    let t = p.timeline;
    let title = format!("{} on {}, seed {}", t.strategy, t.scene, t.seed);
    let json = serde_json::to_string(&p.data)
        .expect("the timeline serialises")
        .replace("</", "<\\/");
    let mut h = String::with_capacity(json.len() + 64 * 1024);
    let _ = write!(
        h,
        r#"<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>pile report: {}</title><link rel="icon" href="data:,"><style>{}</style></head><body>"#,
        esc(&title),
        include_str!("page.css")
    );
    let _ = write!(
        h,
        r#"<h1>pile report: {}</h1><p class="meta">perception {}; params {}; {} cycles</p>"#,
        esc(&title),
        esc(&t.perception),
        esc(&if t.params.is_empty() {
            "none".to_string()
        } else {
            t.params.join(", ")
        }),
        t.cycles.len()
    );
    h.push_str(r#"<h2>The settled pile and the end</h2><div class="row">"#);
    figure(
        &mut h,
        "settled",
        p.settled,
        "the settled pile (cycle 1), units outlined with their ids",
    );
    figure(&mut h, "last", p.last, "the last observation");
    figure(
        &mut h,
        "arrangement",
        p.arrangement,
        "the arrangement area: what was delivered",
    );
    h.push_str("</div>");
    h.push_str(
        r#"<h2>Timeline</h2><div id="controls"><button id="prev" type="button">◀ previous</button><input id="slider" type="range" min="0" max="0" value="0" aria-label="cycle"><button id="next" type="button">next ▶</button><span id="position"></span></div>
<p class="hint">Keys: ← → one cycle, Page Up / Page Down ten, Home / End. Each unit is outlined in its own colour with its id; the target is outlined thick in white and black; a push is the white arrow, a grasp the white closing line with the fingers at its ends.</p>
<div id="caption"><span id="caption-cycle"></span><span id="caption-decision" class="decision"></span><br><span id="caption-why"></span><pre id="explained" class="explained" title="every clause the strategy evaluated, and each part of its condition"></pre></div>
<div class="row"><figure><img id="frame" class="picture" alt="the cycle's observation"></figure><div id="side"><h2>Evidence of the push</h2><table><tbody id="evidence"></tbody></table><h2>Units (legend)</h2><table><thead><tr><th></th><th>id</th><th>area, cm²</th><th>height, cm</th></tr></thead><tbody id="units"></tbody></table><pre id="other" class="other" hidden></pre></div></div>"#,
    );
    let _ = write!(
        h,
        r#"<h2>Cumulative likelihood ratio of every target, per push</h2><p class="hint">{}</p>{}"#,
        esc(&p.threshold_note),
        p.plot
    );
    let _ = write!(h, "<h2>Summary</h2>{}", summary_tables(t));
    let _ = write!(
        h,
        r#"<script type="application/json" id="timeline-data">{json}</script><script>{}</script></body></html>"#,
        include_str!("page.js")
    );
    h
}
