//! ROC curves of the cumulative-ratio classifier (paper Fig. 7) and the outlier floor chosen
//! on held-out validation piles.
//!
//! A single push's ratio is bounded below by a floor so that one poor push cannot veto many
//! good ones: with a ceiling near 3 and no floor, one push in a bin below 0.95 (ratio 0.05)
//! cancels two perfect pushes and more. The floor is chosen among candidates on validation
//! sequences only, never on the sequences the histograms were fitted from: the best mean AUC
//! over 1 to N pushes, then the best mean TPR - FPR at the decision threshold, then the higher
//! floor.

use super::roc::{Roc, RocPoint, Scored};
use super::sequences::Sequence;
use crate::perception::LikelihoodModel;

/// The ROC curve of the cumulative ratio after a number of pushes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Curve {
    /// Pushes accumulated.
    pub pushes: usize,
    /// Every sequence with at least that many pushes, scored.
    pub examples: Vec<Scored>,
    /// The curve.
    pub roc: Roc,
    /// Its area.
    pub auc: f64,
    /// The rates at the chosen threshold.
    pub at_threshold: RocPoint,
}

/// Cumulative ratio over the first `k` labelled pushes of a sequence, if it had that many.
pub fn cumulative_ratio(sequence: &Sequence, model: &LikelihoodModel, k: usize) -> Option<f64> {
    (sequence.samples.len() >= k).then(|| {
        sequence.samples[..k]
            .iter()
            .map(|s| model.ratio_of(s.translation, s.match_fraction))
            .product()
    })
}

/// ROC curves of the cumulative ratio after 1 to `max_pushes` pushes.
pub fn curves(
    sequences: &[Sequence],
    model: &LikelihoodModel,
    max_pushes: usize,
    threshold: f64,
) -> Vec<Curve> {
    (1..=max_pushes)
        .map(|k| {
            let examples: Vec<Scored> = sequences
                .iter()
                .filter_map(|s| {
                    cumulative_ratio(s, model, k).map(|score| Scored {
                        score,
                        positive: s.single(),
                    })
                })
                .collect();
            let roc = Roc::new(&examples);
            Curve {
                pushes: k,
                auc: roc.auc(),
                at_threshold: Roc::at(&examples, threshold),
                roc,
                examples,
            }
        })
        .collect()
}

/// One candidate floor and how it did on the validation sequences.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FloorScore {
    /// The floor: the lowest ratio one push can have.
    pub floor: f64,
    /// Mean AUC over the curves with both labels.
    pub mean_auc: f64,
    /// Mean TPR - FPR at the threshold over the same curves.
    pub mean_youden: f64,
    /// The curves.
    pub curves: Vec<Curve>,
}

/// `model` with its ratios bounded below by `floor`.
pub fn with_floor(model: &LikelihoodModel, floor: f64) -> LikelihoodModel {
    let mut m = model.clone();
    m.ratio_min = floor;
    m
}

/// Scores every candidate floor on `validation` and returns the scores (in the order given)
/// with the index of the chosen one. `None` without candidates.
pub fn choose_floor(
    model: &LikelihoodModel,
    candidates: &[f64],
    validation: &[Sequence],
    max_pushes: usize,
    threshold: f64,
) -> Option<(Vec<FloorScore>, usize)> {
    let scores: Vec<FloorScore> = candidates
        .iter()
        .map(|&floor| {
            let curves = curves(validation, &with_floor(model, floor), max_pushes, threshold);
            let both: Vec<&Curve> = curves
                .iter()
                .filter(|c| c.roc.positives > 0 && c.roc.negatives > 0)
                .collect();
            let mean = |f: &dyn Fn(&Curve) -> f64| {
                if both.is_empty() {
                    0.0
                } else {
                    both.iter().map(|c| f(c)).sum::<f64>() / both.len() as f64
                }
            };
            FloorScore {
                floor,
                mean_auc: mean(&|c| c.auc),
                mean_youden: mean(&|c| {
                    c.at_threshold.true_positive_rate - c.at_threshold.false_positive_rate
                }),
                curves,
            }
        })
        .collect();
    // Compared at 4 decimals, so that rounding noise does not decide.
    let key = |s: &FloorScore| {
        (
            (s.mean_auc * 1e4).round() as i64,
            (s.mean_youden * 1e4).round() as i64,
        )
    };
    // When validation cannot tell floors apart, the lower one: a poor push then counts
    // more against its unit, and on the design heaps the loop made fewer multiple-item
    // grasps with it in both such ties measured (docs/evidence.md).
    let best = (0..scores.len()).max_by(|&a, &b| {
        key(&scores[a])
            .cmp(&key(&scores[b]))
            .then(scores[b].floor.total_cmp(&scores[a].floor))
    })?;
    Some((scores, best))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::sequences::{Pick, PushSample, SequenceEnd};
    use crate::perception::likelihood::TrainingPush;

    fn sequence(single: bool, fractions: &[f64]) -> Sequence {
        Sequence {
            scene: "s".into(),
            seed: 0,
            pick: Pick::Smallest,
            rank: 0,
            items: if single { 1 } else { 2 },
            planned: fractions.len() as u32,
            made: fractions.len() as u32,
            unmoved: 0,
            no_evidence: 0,
            samples: fractions
                .iter()
                .map(|&f| PushSample {
                    translation: 0.03,
                    rotation_deg: 0.0,
                    match_fraction: f,
                    items: if single { 1 } else { 2 },
                    single,
                })
                .collect(),
            end: SequenceEnd::Complete,
        }
    }

    fn model() -> LikelihoodModel {
        let mut pushes = Vec::new();
        for k in 0..40 {
            pushes.push(TrainingPush {
                translation: 0.03,
                match_fraction: 0.99,
                single: true,
            });
            pushes.push(TrainingPush {
                translation: 0.03,
                match_fraction: 0.3 + 0.015 * f64::from(k),
                single: false,
            });
        }
        let edges = [0.0, 0.5, 0.9, 0.98, 1.0];
        LikelihoodModel::fit_edges(&pushes, 0.01, &edges, 1.0, (0.01, 3.0)).unwrap()
    }

    #[test]
    fn the_floor_bounds_every_ratio() {
        let m = model();
        assert!(m.ratio_of(0.03, 0.2) < 0.1, "the unfloored model vetoes");
        for floor in [0.2, 0.3, 0.5] {
            let f = with_floor(&m, floor);
            for k in 0..=100 {
                let x = f64::from(k) / 100.0;
                for t in [0.0, 0.005, 0.03] {
                    let r = f.ratio_of(t, x);
                    assert!(r >= floor, "ratio {r} below floor {floor} at {x}");
                    assert_eq!(r, m.ratio_of(t, x).max(floor));
                }
            }
        }
    }

    #[test]
    fn a_floor_keeps_one_poor_push_from_vetoing_good_ones() {
        let m = model();
        // Single items: perfect pushes and one poor one; piles: pushes that say nothing.
        let mut validation = vec![
            sequence(true, &[0.99, 0.2, 0.99, 0.99, 0.99]),
            sequence(true, &[0.99, 0.99, 0.99, 0.99, 0.99]),
            sequence(true, &[0.2, 0.99, 0.99, 0.99, 0.99]),
        ];
        for _ in 0..3 {
            validation.push(sequence(false, &[0.95; 5]));
        }
        let (scores, best) = choose_floor(&m, &[0.01, 0.5], &validation, 5, 6.0).unwrap();
        assert_eq!(scores.len(), 2);
        assert!(scores[1].mean_auc > scores[0].mean_auc, "{scores:?}");
        assert_eq!(scores[best].floor, 0.5);
        // Equal scores choose the lower floor.
        let (_, best) = choose_floor(&m, &[0.3, 0.2], &validation[1..2], 5, 6.0).unwrap();
        assert_eq!(best, 1);
    }
}
