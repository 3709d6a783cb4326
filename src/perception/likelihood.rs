//! Likelihood of a single item (paper Sec. V-D): per motion class, histograms of the best
//! transform's dense match fraction for single- and multiple-item targets; one push gives
//! P(fraction | single) / P(fraction | multiple), and the ratios multiply over the pushes on
//! one target.
//!
//! A model may say which camera resolution it was fitted at (`resolution = [640, 480]`) and
//! carry models fitted at other resolutions (`[[at_resolution]]` tables, each a complete
//! model with its own `resolution`): [`LikelihoodModel::assess`] judges evidence with the
//! model of the evidence's resolution, or the top-level one when none matches. Files without
//! either key read as before.

use std::path::Path;

use super::error::PerceptionError;
use super::evaluate::Evidence;
use super::matching::Topology;

/// Motion class of a push: how far the best transform moved the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionClass {
    /// Translation below the model's `small_motion_max`.
    Small,
    /// Anything larger.
    Large,
}

/// Match-fraction histograms of one motion class, as probabilities per bin.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassHistograms {
    /// P(bin | single item).
    pub single: Vec<f64>,
    /// P(bin | several items).
    pub multiple: Vec<f64>,
}

/// Why `edges` cannot be a model's histogram bin edges over the match fraction, if they
/// cannot: they must increase (no NaN), have at least two entries and at most 1001, and lie
/// in [0, 1].
pub fn check_edges(edges: &[f64]) -> Result<(), &'static str> {
    let n = edges.len();
    if n < 2
        || edges
            .windows(2)
            .any(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less))
    {
        return Err("edges must increase and have at least two entries");
    }
    if edges[0] < 0.0 || edges[n - 1] > 1.0 {
        return Err("edges are match fractions: they must lie in [0, 1]");
    }
    if n > 1001 {
        return Err("edges: at most 1000 bins");
    }
    Ok(())
}

/// A likelihood model, as stored in TOML (see `models/likelihood.toml`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LikelihoodModel {
    /// Centroid translation (metres) separating small from large motions.
    pub small_motion_max: f64,
    /// Bin edges over the match fraction, increasing, from 0 to 1.
    pub edges: Vec<f64>,
    /// Single-push ratios are clamped to `[ratio_min, ratio_max]`.
    pub ratio_min: f64,
    /// See `ratio_min`.
    pub ratio_max: f64,
    /// The camera resolution `[width, height]` the model was fitted at; `None`: unknown, used
    /// for any resolution without a model of its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution: Option<[u32; 2]>,
    /// Histograms for small motions.
    pub small: ClassHistograms,
    /// Histograms for large motions.
    pub large: ClassHistograms,
    /// How the model was made, when `pile train` made it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub training: Option<TrainingRecord>,
    /// Models fitted at other camera resolutions, each with its `resolution` set and none
    /// of its own; see [`LikelihoodModel::for_resolution`].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub at_resolution: Vec<LikelihoodModel>,
}

/// What `pile train` records in the model file about its own run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingRecord {
    /// The command line that made the model.
    pub command: String,
    /// Its seed.
    pub seed: u64,
    /// The training pile files (pushed on their largest unit).
    pub scenes: Vec<String>,
    /// The training heap files (pushed smallest unit first).
    #[serde(default)]
    pub heaps: Vec<String>,
    /// The validation heap files: recorded like the heaps, never fitted.
    #[serde(default)]
    pub validation: Vec<String>,
    /// Push sequences recorded for the fit.
    pub sequences: u32,
    /// Pushes with evidence the histograms were fitted from.
    pub pushes: u32,
    /// How many of them were on single items.
    pub single_pushes: u32,
    /// Validation sequences.
    #[serde(default)]
    pub validation_sequences: u32,
    /// Validation pushes with evidence.
    #[serde(default)]
    pub validation_pushes: u32,
    /// How many of them were on single items.
    #[serde(default)]
    pub validation_single_pushes: u32,
    /// The decision threshold marked on the ROC curves.
    pub threshold: f64,
    /// Area under the ROC curve of the cumulative ratio after 1, 2, ... pushes, on the
    /// training sequences.
    pub auc: Vec<f64>,
    /// The same on the validation sequences.
    #[serde(default)]
    pub validation_auc: Vec<f64>,
    /// Candidate floors of a push's ratio; the chosen one is `ratio_min`.
    #[serde(default)]
    pub floors: Vec<f64>,
    /// Each candidate's mean validation AUC over 1, 2, ... pushes.
    #[serde(default)]
    pub floor_mean_auc: Vec<f64>,
}

/// One labelled training push: motion magnitude, match fraction, single item or not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainingPush {
    /// Translation of the best transform's centroid, metres.
    pub translation: f64,
    /// Best match fraction.
    pub match_fraction: f64,
    /// True for a single-item target.
    pub single: bool,
}

impl LikelihoodModel {
    /// Reads and validates a TOML model file.
    pub fn load(path: &Path) -> Result<LikelihoodModel, PerceptionError> {
        let text = std::fs::read_to_string(path).map_err(|source| PerceptionError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text).map_err(|e| PerceptionError::bad_file(path, e.to_string()))
    }

    /// Parses and validates a TOML model.
    pub fn from_toml(text: &str) -> Result<LikelihoodModel, PerceptionError> {
        let m: LikelihoodModel =
            toml::from_str(text).map_err(|e| PerceptionError::BadModel(e.to_string()))?;
        m.validate()?;
        Ok(m)
    }

    /// The model shipped in `models/likelihood.toml`.
    pub fn shipped() -> LikelihoodModel {
        Self::from_toml(include_str!("../../models/likelihood.toml"))
            .expect("the shipped likelihood model is valid (checked by a test)")
    }

    /// Serialises the model to TOML (comments are not kept).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    fn validate(&self) -> Result<(), PerceptionError> {
        let bad = |m: &str| Err(PerceptionError::BadModel(m.into()));
        let n = self.edges.len();
        check_edges(&self.edges).map_err(|m| PerceptionError::BadModel(m.into()))?;
        if !(self.small_motion_max.is_finite() && self.small_motion_max > 0.0) {
            return bad("small_motion_max must be a positive number of metres");
        }
        for (name, h) in [("small", &self.small), ("large", &self.large)] {
            for v in [&h.single, &h.multiple] {
                if v.len() != n - 1 || v.iter().any(|&p| !p.is_finite() || p <= 0.0) {
                    return Err(PerceptionError::BadModel(format!(
                        "[{name}] needs {} positive probabilities per label",
                        n - 1
                    )));
                }
            }
        }
        if !(self.ratio_min > 0.0 && self.ratio_min <= 1.0 && self.ratio_max >= 1.0) {
            return bad("need 0 < ratio_min <= 1 <= ratio_max");
        }
        // A cumulative ratio of many pushes must stay a finite number in the trace.
        if self.ratio_max.is_nan() || self.ratio_max > 1e6 {
            return bad("ratio_max must be finite, at most 1e6");
        }
        let mut seen = vec![self.resolution];
        for m in &self.at_resolution {
            if m.resolution.is_none() || seen.contains(&m.resolution) {
                return bad("every [[at_resolution]] model needs its own, distinct resolution");
            }
            if !m.at_resolution.is_empty() {
                return bad("an [[at_resolution]] model cannot nest further models");
            }
            seen.push(m.resolution);
            m.validate()?;
        }
        Ok(())
    }

    /// The model for evidence from a `[width, height]` camera: the `[[at_resolution]]` model
    /// fitted at it, else this one.
    pub fn for_resolution(&self, resolution: [u32; 2]) -> &LikelihoodModel {
        self.at_resolution
            .iter()
            .find(|m| m.resolution == Some(resolution))
            .unwrap_or(self)
    }

    /// Adds (or replaces) the model fitted at `other.resolution`, which must be set and
    /// differ from this model's own.
    pub fn with_resolution_model(
        mut self,
        mut other: LikelihoodModel,
    ) -> Result<LikelihoodModel, PerceptionError> {
        other.at_resolution.clear();
        self.at_resolution
            .retain(|m| m.resolution != other.resolution);
        self.at_resolution.push(other);
        self.validate()?;
        Ok(self)
    }

    /// Motion class of a centroid translation.
    pub fn class_of(&self, translation: f64) -> MotionClass {
        if translation < self.small_motion_max {
            MotionClass::Small
        } else {
            MotionClass::Large
        }
    }

    /// Clamped single-push likelihood ratio of one (translation, match fraction).
    pub fn ratio_of(&self, translation: f64, fraction: f64) -> f64 {
        let h = match self.class_of(translation) {
            MotionClass::Small => &self.small,
            MotionClass::Large => &self.large,
        };
        let bins = self.edges.len() - 1;
        let b = self.edges[1..bins]
            .iter()
            .take_while(|&&e| fraction >= e)
            .count();
        (h.single[b] / h.multiple[b]).clamp(self.ratio_min, self.ratio_max)
    }

    /// Motion class and ratio of an evaluation; `None` without evidence (a reset topology,
    /// no candidate motion, or a push that moved nothing: an unmoved pile says nothing about
    /// how many items it holds), which leaves an accumulated ratio unchanged.
    pub fn assess(&self, ev: &Evidence) -> Option<(MotionClass, f64)> {
        if matches!(ev.topology, Topology::Unmoved { .. }) {
            return None;
        }
        let m = ev.resolution.map_or(self, |r| self.for_resolution(r));
        let t = ev.translation()?;
        let f = ev.best()?.match_fraction;
        Some((m.class_of(t), m.ratio_of(t, f)))
    }

    /// Fits histograms of `bins` equal bins from labelled pushes with add-`smoothing`
    /// (Laplace) counts.
    pub fn fit(
        pushes: &[TrainingPush],
        small_motion_max: f64,
        bins: usize,
        smoothing: f64,
        clamp: (f64, f64),
    ) -> Result<LikelihoodModel, PerceptionError> {
        let bins = bins.max(1);
        let edges: Vec<f64> = (0..=bins).map(|k| k as f64 / bins as f64).collect();
        Self::fit_edges(pushes, small_motion_max, &edges, smoothing, clamp)
    }

    /// Fits histograms over the bins between `edges` (increasing, from 0 to 1) from labelled
    /// pushes with add-`smoothing` (Laplace) counts.
    pub fn fit_edges(
        pushes: &[TrainingPush],
        small_motion_max: f64,
        edges: &[f64],
        smoothing: f64,
        (ratio_min, ratio_max): (f64, f64),
    ) -> Result<LikelihoodModel, PerceptionError> {
        let bins = edges.len().saturating_sub(1).max(1);
        let edges = edges.to_vec();
        let bin_of = |f: f64| edges[1..bins].iter().take_while(|&&e| f >= e).count();
        let hist = |small: bool, single: bool| {
            let mut c = vec![smoothing; bins];
            for p in pushes {
                if (p.translation < small_motion_max) == small && p.single == single {
                    c[bin_of(p.match_fraction)] += 1.0;
                }
            }
            let total: f64 = c.iter().sum();
            c.into_iter().map(|x| x / total).collect::<Vec<f64>>()
        };
        let m = LikelihoodModel {
            small_motion_max,
            edges: edges.clone(),
            ratio_min,
            ratio_max,
            small: ClassHistograms {
                single: hist(true, true),
                multiple: hist(true, false),
            },
            large: ClassHistograms {
                single: hist(false, true),
                multiple: hist(false, false),
            },
            training: None,
            resolution: None,
            at_resolution: Vec::new(),
        };
        m.validate()?;
        Ok(m)
    }
}

impl LikelihoodModel {
    /// Makes every motion class with fewer than `min` pushes of either label uninformative:
    /// both labels get the class's pooled histogram, so its ratio is 1. Too few pushes of
    /// one label say nothing about that label (isolated single items, for one, always slide
    /// the whole push, so training sees no small motions of single items); smoothing alone
    /// would read the empty label as uniform and bias every ratio. Returns the classes
    /// changed.
    pub fn uninformative_below(&mut self, pushes: &[TrainingPush], min: usize) -> Vec<MotionClass> {
        let bins = self.edges.len() - 1;
        let mut changed = Vec::new();
        for class in [MotionClass::Small, MotionClass::Large] {
            let of_class: Vec<&TrainingPush> = pushes
                .iter()
                .filter(|p| self.class_of(p.translation) == class)
                .collect();
            let singles = of_class.iter().filter(|p| p.single).count();
            if singles >= min && of_class.len() - singles >= min {
                continue;
            }
            let mut pooled = vec![1.0; bins];
            for p in &of_class {
                let b = self.edges[1..bins]
                    .iter()
                    .take_while(|&&e| p.match_fraction >= e)
                    .count();
                pooled[b] += 1.0;
            }
            let total: f64 = pooled.iter().sum();
            let pooled: Vec<f64> = pooled.into_iter().map(|x| x / total).collect();
            let h = match class {
                MotionClass::Small => &mut self.small,
                MotionClass::Large => &mut self.large,
            };
            h.single = pooled.clone();
            h.multiple = pooled;
            changed.push(class);
        }
        changed
    }
}

/// The ratio accumulated over the pushes on one target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accumulated {
    /// Product of the single-push ratios since the last reset.
    pub ratio: f64,
    /// Pushes that contributed.
    pub pushes: u32,
}

impl Default for Accumulated {
    fn default() -> Self {
        Accumulated {
            ratio: 1.0,
            pushes: 0,
        }
    }
}

impl Accumulated {
    /// Multiplies in one push's ratio. The product stays within `[1e-300, 1e300]` so that
    /// it is a number in every trace (JSON has no infinity); far past any threshold.
    pub fn push(&mut self, ratio: f64) {
        self.ratio = (self.ratio * ratio).clamp(1e-300, 1e300);
        self.pushes += 1;
    }

    /// Starts over (new target or topology change).
    pub fn reset(&mut self) {
        *self = Accumulated::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pushes() -> Vec<TrainingPush> {
        let mut v = Vec::new();
        for k in 0..20 {
            let t = if k % 2 == 0 { 0.005 } else { 0.03 };
            v.push(TrainingPush {
                translation: t,
                match_fraction: 0.95,
                single: true,
            });
            v.push(TrainingPush {
                translation: t,
                match_fraction: 0.55 + 0.01 * k as f64,
                single: false,
            });
        }
        v.push(TrainingPush {
            translation: 0.03,
            match_fraction: 1.0,
            single: false,
        });
        v
    }

    #[test]
    fn fitted_ratios_favour_single_items_at_high_match_and_are_clamped() {
        let m = LikelihoodModel::fit(&pushes(), 0.01, 10, 1.0, (0.1, 5.0)).unwrap();
        assert_eq!(m.class_of(0.005), MotionClass::Small);
        assert_eq!(m.class_of(0.03), MotionClass::Large);
        // Large motions, bin 0.9-1.0: (10 + 1) / 20 single vs (1 + 1) / 21 multiple = 5.8.
        assert_eq!(m.ratio_of(0.03, 0.97), 5.0);
        assert!(m.ratio_of(0.005, 0.97) > 3.0);
        let low = m.ratio_of(0.03, 0.6);
        assert!(low < 0.5, "{low}");
        // An empty bin holds only the smoothing: (0 + 1) / 20 single vs (0 + 1) / 21.
        assert!((m.ratio_of(0.03, 0.05) - 21.0 / 20.0).abs() < 1e-9);
        assert_eq!(LikelihoodModel::from_toml(&m.to_toml()).unwrap(), m);
    }

    #[test]
    fn a_class_with_too_few_pushes_of_a_label_says_nothing() {
        let mut v = pushes();
        // Only large motions of single items: small motions have no single-item data.
        v.retain(|p| !(p.single && p.translation < 0.01));
        let mut m = LikelihoodModel::fit(&v, 0.01, 10, 1.0, (0.1, 5.0)).unwrap();
        assert!(
            m.ratio_of(0.005, 0.6) < 1.0,
            "the uniform guess biases the ratio"
        );
        assert_eq!(m.uninformative_below(&v, 5), vec![MotionClass::Small]);
        for f in [0.05, 0.55, 0.97] {
            assert_eq!(m.ratio_of(0.005, f), 1.0);
        }
        assert_eq!(
            m.ratio_of(0.03, 0.97),
            5.0,
            "large motions keep their evidence"
        );
    }

    #[test]
    fn evidence_is_judged_by_the_model_of_its_resolution() {
        let full = LikelihoodModel {
            resolution: Some([640, 480]),
            ..LikelihoodModel::fit(&pushes(), 0.01, 10, 1.0, (0.1, 5.0)).unwrap()
        };
        // The same pushes with every match 0.1 lower, as a coarser camera might see them.
        let lower: Vec<TrainingPush> = pushes()
            .into_iter()
            .map(|p| TrainingPush {
                match_fraction: p.match_fraction - 0.1,
                ..p
            })
            .collect();
        let half = LikelihoodModel {
            resolution: Some([320, 240]),
            ..LikelihoodModel::fit(&lower, 0.01, 10, 1.0, (0.1, 5.0)).unwrap()
        };
        let both = full.clone().with_resolution_model(half.clone()).unwrap();
        assert_eq!(both.for_resolution([320, 240]), &half);
        assert_eq!(both.for_resolution([640, 480]), &both);
        assert_eq!(
            both.for_resolution([160, 120]),
            &both,
            "none of its own: the top level"
        );
        let text = both.to_toml();
        assert!(text.contains("[[at_resolution]]"), "{text}");
        assert_eq!(LikelihoodModel::from_toml(&text).unwrap(), both);
        let mut ev = Evidence::none(Topology::Matched {
            after: crate::perception::UnitId(0),
        });
        ev.centroid = Some(nalgebra::Point3::origin());
        ev.candidates.push(crate::perception::Candidate {
            transform: nalgebra::Isometry3::translation(0.03, 0.0, 0.0),
            inliers: 10,
            match_fraction: 0.86,
            plain_fraction: 0.86,
            visible: 100,
            source: crate::perception::Source::Sparse,
            stopped: false,
        });
        ev.best = Some(0);
        ev.resolution = Some([320, 240]);
        assert_eq!(both.assess(&ev).unwrap().1, half.ratio_of(0.03, 0.86));
        assert!(half.ratio_of(0.03, 0.86) > 2.0 * full.ratio_of(0.03, 0.86));
        ev.resolution = Some([640, 480]);
        assert_eq!(both.assess(&ev).unwrap().1, full.ratio_of(0.03, 0.86));
        // A second model of the same resolution replaces the first; one of the top level's
        // own resolution is refused.
        let again = both.clone().with_resolution_model(half.clone()).unwrap();
        assert_eq!(again.at_resolution.len(), 1);
        assert!(both.with_resolution_model(full).is_err());
    }

    #[test]
    fn the_shipped_model_is_valid_and_ratios_accumulate() {
        let m = LikelihoodModel::shipped();
        assert!(m.ratio_of(0.02, 0.99) > 1.0 && m.ratio_of(0.02, 0.6) < 1.0);
        let mut acc = Accumulated::default();
        acc.push(m.ratio_of(0.02, 0.99));
        acc.push(m.ratio_of(0.02, 0.99));
        assert!((acc.ratio - m.ratio_of(0.02, 0.99).powi(2)).abs() < 1e-12);
        assert_eq!(acc.pushes, 2);
        acc.reset();
        assert_eq!(acc, Accumulated::default());
    }
}
