//! What `pile train` prints and draws: counts per label, the floor and its validation
//! scores, the ROC curves of both sets, the ratio of every histogram bin, and the figures.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::error::ExperimentError;
use super::plots;
use super::sequences::Pick;
use super::train::{Curve, Training, training_pushes};

impl Training {
    /// The summary `pile train` prints after the model is written.
    pub fn summary(&self) -> String {
        let mut out = String::new();
        for (set, seqs) in [
            ("training", &self.sequences),
            ("validation", &self.validation),
        ] {
            let pushes = training_pushes(seqs);
            let single = pushes.iter().filter(|p| p.single).count();
            let picks = |p: Pick| seqs.iter().filter(|s| s.pick == p).count();
            let _ = writeln!(
                out,
                "{set}: {} sequences ({} on the largest unit, {} smallest first), {} labelled \
                 pushes: {single} single, {} multiple",
                seqs.len(),
                picks(Pick::Largest),
                picks(Pick::Smallest),
                pushes.len(),
                pushes.len() - single
            );
        }
        if !self.floors.is_empty() {
            let _ = writeln!(
                out,
                "floor of a push's ratio, chosen on validation: {}",
                self.model.ratio_min
            );
            for f in &self.floors {
                let _ = writeln!(
                    out,
                    "  floor {:<4}  mean AUC {:.3}  mean TPR-FPR at r = {}: {:.3}  (AUC per \
                     push count: {})",
                    f.floor,
                    f.mean_auc,
                    self.options.threshold,
                    f.mean_youden,
                    aucs(&f.curves)
                );
            }
        }
        for (set, curves) in [
            ("validation", &self.validation_curves),
            ("training", &self.curves),
        ] {
            let _ = writeln!(out, "ROC on {set} (Fig. 7):");
            for c in curves.iter() {
                let _ = writeln!(
                    out,
                    "  {} push{}: {:>3} sequences  AUC {:.3}  at r = {}: TPR {:.2} FPR {:.2}",
                    c.pushes,
                    if c.pushes == 1 { " " } else { "es" },
                    c.examples.len(),
                    c.auc,
                    self.options.threshold,
                    c.at_threshold.true_positive_rate,
                    c.at_threshold.false_positive_rate
                );
            }
        }
        let m = &self.model;
        let _ = writeln!(
            out,
            "ratio per bin, as fitted and as used (floored at {}, capped at {}):",
            m.ratio_min, m.ratio_max
        );
        for (class, h, t) in [("small", &m.small, 0.0), ("large", &m.large, 1.0)] {
            let fitted: Vec<String> = h
                .single
                .iter()
                .zip(&h.multiple)
                .map(|(s, m)| format!("{:.2}", s / m))
                .collect();
            let used: Vec<String> = m
                .edges
                .windows(2)
                .map(|w| format!("{:.2}", m.ratio_of(t, (w[0] + w[1]) / 2.0)))
                .collect();
            let _ = writeln!(out, "  {class} fitted: {}", fitted.join(" "));
            let _ = writeln!(out, "  {class} used:   {}", used.join(" "));
        }
        let _ = writeln!(out, "  edges: {:?}", m.edges);
        out
    }

    /// Writes `roc.png/.svg` (validation, Fig. 7), `roc_training.png/.svg`,
    /// `histograms.png/.svg` and `sequences.json` into `dir`.
    pub fn write_plots(&self, dir: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
        let t = self.options.threshold;
        let mut written = Vec::new();
        if !self.validation.is_empty() {
            written.extend(plots::roc_curves_of(
                &self.validation_curves,
                t,
                "validation",
                &dir.join("roc"),
            )?);
        }
        written.extend(plots::roc_curves_of(
            &self.curves,
            t,
            "training",
            &dir.join(if self.validation.is_empty() {
                "roc"
            } else {
                "roc_training"
            }),
        )?);
        written.extend(plots::histograms(&self.model, &dir.join("histograms"))?);
        let seq = dir.join("sequences.json");
        std::fs::write(&seq, self.sequences_json()).map_err(|e| ExperimentError::io(&seq, e))?;
        written.push(seq);
        Ok(written)
    }
}

fn aucs(curves: &[Curve]) -> String {
    curves
        .iter()
        .map(|c| format!("{:.3}", c.auc))
        .collect::<Vec<_>>()
        .join(" ")
}
