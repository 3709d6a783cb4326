//! `pile run --images DIR`: a PNG of every decision (units outlined with their ids, the
//! target highlighted, the push or grasp drawn) with the legend and the report's caption
//! (cycle, decision, why), and of the final scene.

use std::io;
use std::path::PathBuf;

use pile::framework::pictures::{annotated, decision};
use pile::framework::{Event, Observer, Perceived, Planned};
use pile::report::{Timeline, caption};
use pile::vocab::UnitId;

/// Writes a picture of every decision into `dir`.
pub struct Pictures {
    pub dir: PathBuf,
    /// The first failure to write one.
    pub error: Option<String>,
    timeline: Timeline,
}

impl Pictures {
    /// Pictures into `dir`.
    pub fn new(dir: PathBuf) -> Pictures {
        Pictures {
            dir,
            error: None,
            timeline: Timeline::default(),
        }
    }

    /// The caption of `cycle` so far: its number, its decision, why.
    fn caption(&self, cycle: u32) -> Vec<String> {
        let threshold = caption::threshold(&self.timeline);
        match self.timeline.cycles.iter().find(|c| c.cycle == cycle) {
            Some(c) => vec![
                format!("cycle {cycle}: {}", caption::decision(c)),
                caption::why(c, threshold.as_ref()),
            ],
            None => vec![format!("cycle {cycle}")],
        }
    }
}

impl Observer for Pictures {
    fn event(&mut self, event: &Event) -> io::Result<()> {
        self.timeline.event(event);
        Ok(())
    }

    fn decided(&mut self, cycle: u32, view: &Perceived, target: UnitId, plan: &Planned) {
        let path = self.dir.join(format!("cycle_{cycle:03}.png"));
        let picture = decision(&view.observation, &view.scene, target, plan);
        let picture = annotated(&picture, &view.scene, Some(target), &self.caption(cycle));
        if let Err(e) = pile::output::save_png(&path, &picture, &[]) {
            self.error.get_or_insert(format!("{}: {e}", path.display()));
        }
    }
}
