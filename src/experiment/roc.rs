//! ROC analysis of a score classifier (paper Fig. 7): a sequence is called "single item" when
//! its cumulative likelihood ratio exceeds a threshold; sweeping the threshold traces the
//! curve of true against false positive rates.

/// One scored example: the classifier's score and whether it is a positive (a single item).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scored {
    /// The score, e.g. a cumulative likelihood ratio.
    pub score: f64,
    /// True for a positive example.
    pub positive: bool,
}

/// The rates of "score > threshold" at one threshold.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RocPoint {
    /// Examples with a score above this are called positive.
    pub threshold: f64,
    /// Positives called positive / positives.
    pub true_positive_rate: f64,
    /// Negatives called positive / negatives.
    pub false_positive_rate: f64,
}

/// A ROC curve: one point per distinct score, from (0, 0) at an infinite threshold to
/// (1, 1) below every score.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Roc {
    /// Points by decreasing threshold, so with non-decreasing rates.
    pub points: Vec<RocPoint>,
    /// Positive examples.
    pub positives: usize,
    /// Negative examples.
    pub negatives: usize,
}

impl Roc {
    /// The curve of `examples`. NaN scores are left out. Without positives (or negatives) the
    /// corresponding rate is 0 everywhere.
    pub fn new(examples: &[Scored]) -> Roc {
        let mut sorted: Vec<Scored> = examples
            .iter()
            .copied()
            .filter(|e| !e.score.is_nan())
            .collect();
        sorted.sort_by(|a, b| b.score.total_cmp(&a.score));
        let positives = sorted.iter().filter(|e| e.positive).count();
        let negatives = sorted.len() - positives;
        let rate = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
        let mut points = vec![RocPoint {
            threshold: f64::INFINITY,
            true_positive_rate: 0.0,
            false_positive_rate: 0.0,
        }];
        let (mut tp, mut fp) = (0, 0);
        let mut i = 0;
        while i < sorted.len() {
            // Ties move together: a threshold cannot separate equal scores.
            let score = sorted[i].score;
            while i < sorted.len() && sorted[i].score == score {
                if sorted[i].positive {
                    tp += 1;
                } else {
                    fp += 1;
                }
                i += 1;
            }
            // "score > threshold" admits everything down to `score` for any threshold just
            // below it: the next lower score, or below everything.
            let threshold = sorted.get(i).map_or(f64::NEG_INFINITY, |e| e.score);
            points.push(RocPoint {
                threshold,
                true_positive_rate: rate(tp, positives),
                false_positive_rate: rate(fp, negatives),
            });
        }
        Roc {
            points,
            positives,
            negatives,
        }
    }

    /// Area under the curve (trapezoids): 1 separates perfectly, 0.5 is chance.
    pub fn auc(&self) -> f64 {
        self.points
            .windows(2)
            .map(|w| {
                (w[1].false_positive_rate - w[0].false_positive_rate)
                    * (w[1].true_positive_rate + w[0].true_positive_rate)
                    / 2.0
            })
            .sum()
    }

    /// The rates of "score > threshold" for one threshold (not necessarily a curve point).
    pub fn at(examples: &[Scored], threshold: f64) -> RocPoint {
        let count = |positive: bool| examples.iter().filter(|e| e.positive == positive).count();
        let above = |positive: bool| {
            examples
                .iter()
                .filter(|e| e.positive == positive && e.score > threshold)
                .count()
        };
        let rate = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
        RocPoint {
            threshold,
            true_positive_rate: rate(above(true), count(true)),
            false_positive_rate: rate(above(false), count(false)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(scores: &[(f64, bool)]) -> Vec<Scored> {
        scores
            .iter()
            .map(|&(score, positive)| Scored { score, positive })
            .collect()
    }

    fn rates(roc: &Roc) -> Vec<(f64, f64)> {
        roc.points
            .iter()
            .map(|p| (p.false_positive_rate, p.true_positive_rate))
            .collect()
    }

    #[test]
    fn a_perfect_classifier_has_area_one() {
        let roc = Roc::new(&set(&[
            (9.0, true),
            (7.0, true),
            (2.0, false),
            (0.5, false),
        ]));
        assert_eq!(
            rates(&roc),
            [(0.0, 0.0), (0.0, 0.5), (0.0, 1.0), (0.5, 1.0), (1.0, 1.0)]
        );
        assert_eq!(roc.auc(), 1.0);
        assert_eq!(roc.points[2].threshold, 2.0);
    }

    #[test]
    fn hand_made_set_gives_known_points_and_area() {
        // Positives 8, 6, 3; negatives 7, 2, 1. Walking down: P(8) N(7) P(6) P(3) N(2) N(1).
        let ex = set(&[
            (8.0, true),
            (7.0, false),
            (6.0, true),
            (3.0, true),
            (2.0, false),
            (1.0, false),
        ]);
        let roc = Roc::new(&ex);
        let t = 1.0 / 3.0;
        let expected = [
            (0.0, 0.0),
            (0.0, t),
            (t, t),
            (t, 2.0 * t),
            (t, 1.0),
            (2.0 * t, 1.0),
            (1.0, 1.0),
        ];
        for (got, want) in rates(&roc).iter().zip(expected) {
            assert!((got.0 - want.0).abs() < 1e-12 && (got.1 - want.1).abs() < 1e-12);
        }
        // Area: 1/3 * 1/3 (second column) + 1/3 * 1 + 1/3 * 1 = 7/9.
        assert!((roc.auc() - 7.0 / 9.0).abs() < 1e-12);
        let at = Roc::at(&ex, 5.0);
        assert!((at.true_positive_rate - 2.0 * t).abs() < 1e-12);
        assert!((at.false_positive_rate - t).abs() < 1e-12);
    }

    #[test]
    fn ties_move_together_and_nan_is_ignored() {
        let roc = Roc::new(&set(&[(1.0, true), (1.0, false), (f64::NAN, true)]));
        assert_eq!(rates(&roc), [(0.0, 0.0), (1.0, 1.0)]);
        assert_eq!(roc.auc(), 0.5);
        assert_eq!((roc.positives, roc.negatives), (1, 1));
        let empty = Roc::new(&[]);
        assert_eq!(empty.auc(), 0.0);
    }
}
