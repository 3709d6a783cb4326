//! `pile run --report FILE.html` and `pile eval --reports`: an episode as one self-contained
//! HTML page. The settled pile; a timeline of cycles (slider and keyboard) with each cycle's
//! picture (units outlined with their ids, the target highlighted, the push arrow or grasp
//! line), its caption (cycle, decision, why) and the evidence of its push; a plot of every
//! target's cumulative ratio with the threshold; and the Table I/II summary.
//!
//! [`Report`] is an observer: it keeps the trace's events ([`timeline`]) and a JPEG of every
//! decision ([`crate::framework::pictures`]); [`Report::html`] puts them on the page
//! ([`page`]). Watching never changes the episode: the trace is the same with or without it.

pub mod caption;
pub mod index;
pub mod page;
pub mod ratio_plot;
pub mod timeline;

use std::collections::BTreeMap;
use std::io;
use std::path::Path;

use base64::Engine as _;
use image::RgbImage;

use crate::framework::pictures::{self, PALETTE};
use crate::framework::{Event, Observer, Perceived, Planned};
use crate::output::OutputError;
use crate::vocab::UnitId;
pub use timeline::Timeline;

/// JPEG quality of the embedded pictures: outlines and labels stay sharp enough, and a
/// 200-cycle episode stays a few megabytes.
const QUALITY: u8 = 85;

/// A picture as a `data:` URI (JPEG).
pub fn data_uri(img: &RgbImage) -> String {
    let mut bytes = Vec::new();
    let mut encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, QUALITY);
    if encoder.encode_image(img).is_err() {
        return String::new();
    }
    format!(
        "data:image/jpeg;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bytes)
    )
}

/// Watches an episode and makes its report.
#[derive(Default)]
pub struct Report {
    timeline: Timeline,
    /// The picture of each cycle that has one: its decision, else its observation.
    pictures: BTreeMap<u32, String>,
    settled: Option<String>,
    last: Option<String>,
}

impl Observer for Report {
    fn event(&mut self, event: &Event) -> io::Result<()> {
        self.timeline.event(event);
        Ok(())
    }

    fn observed(&mut self, cycle: u32, _time: f64, view: &Perceived) {
        let uri = data_uri(&pictures::units(&view.observation, &view.scene));
        if self.settled.is_none() {
            self.settled = Some(uri.clone());
        }
        self.last = Some(uri.clone());
        self.pictures.insert(cycle, uri);
    }

    fn decided(&mut self, cycle: u32, view: &Perceived, target: UnitId, plan: &Planned) {
        let picture = pictures::decision(&view.observation, &view.scene, target, plan);
        self.pictures.insert(cycle, data_uri(&picture));
    }
}

impl Report {
    /// The events so far, as the report reads them.
    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }

    /// The page; `arrangement` is the arrangement area at the end, when there is one.
    pub fn html(&self, arrangement: Option<&RgbImage>) -> String {
        let t = &self.timeline;
        let threshold = caption::threshold(t);
        let uris: Vec<String> = self.pictures.values().cloned().collect();
        let keys: Vec<u32> = self.pictures.keys().copied().collect();
        let frames = t
            .cycles
            .iter()
            .map(|c| page::Frame {
                record: c,
                decision: caption::decision(c),
                why: caption::why(c, threshold.as_ref()),
                // The cycle's own picture, else the last one before it (a cycle that decides
                // again on the same observation after a skip).
                picture: keys.iter().rposition(|&k| k <= c.cycle),
            })
            .collect();
        let palette = PALETTE
            .iter()
            .map(|[r, g, b]| format!("#{r:02x}{g:02x}{b:02x}"))
            .collect();
        let last_cycle = t.cycles.last().map_or(1, |c| c.cycle);
        let series = timeline::ratio_series(t);
        let threshold_note = match &threshold {
            Some((name, x)) => format!(
                "Each line is one target, from its selection to the cycle it was dropped or grasped; a dot is its cumulative ratio after a push (log scale). The dashed line is the strategy's param `{name}` = {x}, which its confident clause compares the ratio with."
            ),
            None => "Each line is one target; a dot is its cumulative ratio after a push (log scale). The strategy has no param named `ratio` or `…threshold…`, so no threshold line is drawn.".into(),
        };
        let arrangement = arrangement.map(data_uri);
        page::html(&page::Page {
            timeline: t,
            data: page::Data {
                frames,
                pictures: &uris,
                palette,
            },
            settled: self.settled.as_deref(),
            last: self.last.as_deref(),
            arrangement: arrangement.as_deref(),
            plot: ratio_plot::svg(&series, threshold.as_ref(), last_cycle),
            threshold_note,
        })
    }

    /// Writes the page to `path` (atomically, never over one of `inputs`).
    pub fn write(
        &self,
        path: &Path,
        arrangement: Option<&RgbImage>,
        inputs: &[&Path],
    ) -> Result<(), OutputError> {
        crate::output::write_atomic(path, self.html(arrangement).as_bytes(), inputs)
    }
}
