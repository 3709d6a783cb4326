//! The index page of `pile eval --reports`: one row per episode, linking its report.

use std::fmt::Write as _;

use super::page::esc;
use crate::experiment::EpisodeRecord;

/// The report file of an episode, relative to the reports directory.
pub fn file_name(strategy: &str, scene: &str, seed: u64) -> String {
    format!("{strategy}-{scene}-{seed}.html")
}

/// The index of `episodes`' reports.
pub fn html(episodes: &[EpisodeRecord]) -> String {
    let mut h = String::from(
        r#"<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>pile reports</title><link rel="icon" href="data:,"><style>body{font-family:system-ui,sans-serif;margin:1.2em auto;max-width:1000px}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 8px}th{background:#eee}</style></head><body><h1>pile reports</h1><table id="episodes"><tr><th>strategy</th><th>scene</th><th>seed</th><th>counted</th><th>grasps</th><th>pushes</th><th>cycles</th><th>ended</th><th>report</th></tr>"#,
    );
    for e in episodes {
        let s = &e.summary;
        let link = match &e.error {
            Some(err) => format!("failed: {}", esc(err)),
            None => {
                let f = esc(&file_name(&e.strategy, &e.scene, e.seed));
                format!(r#"<a href="{f}">{f}</a>"#)
            }
        };
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}/{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{link}</td></tr>",
            esc(&e.strategy),
            esc(&e.scene),
            e.seed,
            s.counted,
            s.items,
            s.grasp_attempts,
            s.pushes,
            s.cycles,
            s.end,
        );
    }
    h.push_str("</table></body></html>");
    h
}
