//! What `pile bench` reports: per-stage figures per scene and on the real clouds, as JSON
//! (`--json`) or as a table.

use std::fmt::Write;
use std::path::Path;

use super::samples::{Measure, Samples};

/// The figures of one measure: milliseconds, over `samples` calls (`null` when none ran).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Figure {
    /// The measure's name (`settle`, `render`, a stage, `cycle`).
    pub stage: String,
    /// How many calls were timed.
    pub samples: usize,
    /// Median wall time, milliseconds.
    pub median_ms: Option<f64>,
    /// Fastest call, milliseconds.
    pub min_ms: Option<f64>,
    /// Slowest call, milliseconds.
    pub max_ms: Option<f64>,
}

impl Figure {
    /// The figures of `samples`.
    pub fn of(stage: &str, samples: &Samples) -> Figure {
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        let range = samples.range();
        Figure {
            stage: stage.to_string(),
            samples: samples.0.len(),
            median_ms: samples.median().map(ms),
            min_ms: range.map(|r| ms(r.0)),
            max_ms: range.map(|r| ms(r.1)),
        }
    }
}

/// One short benchmark episode.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeBench {
    /// Seed of the pile and of the episode.
    pub seed: u64,
    /// Cycles run.
    pub cycles: u32,
    /// Why it ended (`cycle_limit` normally: the benchmark stops it).
    pub end: String,
    /// Wall time of the episode, milliseconds.
    pub wall_ms: f64,
}

/// The figures of one scene.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SceneBench {
    /// Scene name.
    pub scene: String,
    /// Items in the pile.
    pub items: usize,
    /// Camera image width, pixels.
    pub width: u32,
    /// Camera image height, pixels.
    pub height: u32,
    /// One figure per measure, in [`Measure::all`] order.
    pub figures: Vec<Figure>,
    /// The episodes.
    pub episodes: Vec<EpisodeBench>,
}

/// Segmentation of one real cloud.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CloudBench {
    /// File name below `pcl/`.
    pub cloud: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Spatial units found.
    pub units: Option<usize>,
    /// Wall time of `segment`.
    pub segment: Figure,
    /// Why it was not measured (the file is not there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub missing: Option<String>,
}

impl CloudBench {
    /// A cloud that is not in the real data.
    pub fn missing(name: &str, path: &Path) -> CloudBench {
        CloudBench {
            cloud: name.to_string(),
            width: 0,
            height: 0,
            units: None,
            segment: Figure::of("segment", &Samples::default()),
            missing: Some(format!("{} not found", path.display())),
        }
    }
}

/// Segmentation on the real clouds, or why it was not measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RealBench {
    /// The real data directory.
    pub dir: Option<String>,
    /// Why nothing was measured (no real data).
    pub absent: Option<String>,
    /// The clouds.
    pub clouds: Vec<CloudBench>,
}

impl RealBench {
    /// No real data.
    pub fn absent(why: &str) -> RealBench {
        RealBench {
            dir: None,
            absent: Some(why.to_string()),
            clouds: Vec::new(),
        }
    }
}

/// Everything `pile bench` measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BenchReport {
    /// The strategy of the episodes.
    pub strategy: String,
    /// Rayon worker threads (the renderer's).
    pub threads: usize,
    /// OpenCV threads (optical flow, corners).
    pub opencv_threads: i32,
    /// Seeds per scene, renders per seed, segmentations per real cloud.
    pub repeats: u32,
    /// Cycles per episode.
    pub cycles: u32,
    /// The machine's load averages (1, 5, 15 min) before and after, from /proc/loadavg
    /// where there is one: wall times above about the core count's load are inflated.
    pub load: [Option<[f64; 3]>; 2],
    /// Per scene.
    pub scenes: Vec<SceneBench>,
    /// The real clouds.
    pub real: RealBench,
}

impl BenchReport {
    /// The readable table: one row per measure, one column group per scene.
    pub fn table(&self) -> String {
        let cell = |f: Option<&Figure>| match f {
            Some(Figure {
                median_ms: Some(m),
                samples,
                min_ms: Some(lo),
                ..
            }) => format!("{m:>8.1} ({lo:>6.1}, {samples:>3})"),
            _ => format!("{:>8} ({:>6}, {:>3})", "-", "-", 0),
        };
        let mut out = format!(
            "pile bench: strategy {}, {} seed(s) x {} cycle(s) per scene, {} rayon thread(s), {} OpenCV thread(s)\n\
             median wall time in ms (fastest, samples); load average before {}, after {}\n\n",
            self.strategy,
            self.repeats,
            self.cycles,
            self.threads,
            self.opencv_threads,
            load(self.load[0]),
            load(self.load[1])
        );
        let _ = write!(out, "{:<10}", "stage");
        for s in &self.scenes {
            let head = format!("{} ({} items, {}x{})", s.scene, s.items, s.width, s.height);
            let _ = write!(out, " {head:>28}");
        }
        out.push_str("  what\n");
        for m in Measure::all() {
            let _ = write!(out, "{:<10}", m.name());
            for s in &self.scenes {
                let f = s.figures.iter().find(|f| f.stage == m.name());
                let _ = write!(out, " {:>28}", cell(f));
            }
            let _ = writeln!(out, "  {}", m.meaning());
        }
        for s in &self.scenes {
            let eps: Vec<String> = s
                .episodes
                .iter()
                .map(|e| {
                    format!(
                        "seed {} {} cycles {} {:.1} s",
                        e.seed,
                        e.cycles,
                        e.end,
                        e.wall_ms / 1e3
                    )
                })
                .collect();
            let _ = writeln!(out, "\n{} episodes: {}", s.scene, eps.join("; "));
        }
        out.push_str("\nsegment on the real clouds:\n");
        match &self.real.absent {
            Some(why) => {
                let _ = writeln!(out, "  not measured: {why}");
            }
            None => {
                for c in &self.real.clouds {
                    match &c.missing {
                        Some(why) => {
                            let _ = writeln!(out, "  {:<40} not measured: {why}", c.cloud);
                        }
                        None => {
                            let _ = writeln!(
                                out,
                                "  {:<40} {} ms ({} units, {}x{})",
                                c.cloud,
                                cell(Some(&c.segment)).trim(),
                                c.units.unwrap_or(0),
                                c.width,
                                c.height
                            );
                        }
                    }
                }
            }
        }
        out
    }
}

/// Load averages as text.
fn load(l: Option<[f64; 3]>) -> String {
    l.map_or("unknown".into(), |[a, b, c]| {
        format!("{a:.2} {b:.2} {c:.2}")
    })
}

/// The load averages of /proc/loadavg, if the system has it.
pub fn load_average() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut it = text.split_whitespace().map(|w| w.parse::<f64>().ok());
    Some([it.next()??, it.next()??, it.next()??])
}
