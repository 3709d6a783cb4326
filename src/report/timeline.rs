//! The episode as the report shows it: one record per cycle, gathered from the trace's
//! events. Events and fields the report does not know (a later trace format, another
//! helper's additions) are kept as JSON in [`Cycle::other`], so the page still shows them.

use serde::Serialize;

use crate::framework::Summary;
use crate::framework::trace::{ActRow, EvaluationRow, Event, TargetReason, UnitRow};
use crate::vocab::UnitId;

/// The target of a cycle and why it is the one it is.
#[derive(Debug, Clone, Serialize)]
pub struct TargetRow {
    /// Its unit.
    pub unit: UnitId,
    /// Kept from the last cycle, or selected.
    pub reason: TargetReason,
}

/// A finished grasp.
#[derive(Debug, Clone, Serialize)]
pub struct GraspRow {
    /// The robot counted an item.
    pub counted: bool,
    /// Table I class by ground truth, when there is one.
    pub outcome: Option<String>,
}

/// Everything that happened in one cycle.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Cycle {
    /// Cycle number, from 1.
    pub cycle: u32,
    /// Robot time at the observation, s.
    pub time: f64,
    /// The units seen.
    pub units: Vec<UnitRow>,
    /// The target.
    pub target: Option<TargetRow>,
    /// ConfidentOfSingulation, when an action was decided.
    pub confident: Option<bool>,
    /// The action and its plan.
    pub act: Option<ActRow>,
    /// The strategy's grasp was refused: the unit's width and the gripper's opening, m.
    pub refused: Option<[f64; 2]>,
    /// Perception's evaluation of this cycle's push.
    pub evaluation: Option<EvaluationRow>,
    /// This cycle's grasp.
    pub grasp: Option<GraspRow>,
    /// Items lost in this cycle.
    pub lost: Vec<u32>,
    /// The error that ended the episode in this cycle.
    pub error: Option<String>,
    /// The decision explained clause by clause (`pile run --explain`'s lines), from the
    /// cycle's last `decide` event.
    pub explained: Vec<String>,
    /// Events of this cycle the report does not know, as the trace writes them.
    pub other: Vec<serde_json::Value>,
}

/// The whole episode.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Timeline {
    /// Strategy name.
    pub strategy: String,
    /// Scene name.
    pub scene: String,
    /// Seed.
    pub seed: u64,
    /// Param values, `name=value`.
    pub params: Vec<String>,
    /// Perception module.
    pub perception: String,
    /// The cycles, in order.
    pub cycles: Vec<Cycle>,
    /// The Table II rows, once the episode ended.
    pub summary: Option<Summary>,
}

impl Timeline {
    /// The record of `cycle`, created (after the last) when new.
    fn at(&mut self, cycle: u32) -> &mut Cycle {
        if self.cycles.last().is_none_or(|c| c.cycle != cycle) {
            if let Some(k) = self.cycles.iter().position(|c| c.cycle == cycle) {
                return &mut self.cycles[k];
            }
            self.cycles.push(Cycle {
                cycle,
                ..Cycle::default()
            });
        }
        self.cycles.last_mut().expect("just pushed")
    }

    /// Takes in one trace event.
    pub fn event(&mut self, event: &Event) {
        match event {
            Event::Start {
                strategy,
                scene,
                seed,
                params,
                perception,
                ..
            } => {
                self.strategy = strategy.clone();
                self.scene = scene.clone();
                self.seed = *seed;
                self.params = params.clone();
                self.perception = perception.to_string();
            }
            Event::Observe {
                cycle, time, units, ..
            } => {
                let c = self.at(*cycle);
                c.time = *time;
                c.units = units.clone();
            }
            Event::Target {
                cycle,
                unit,
                reason,
                ..
            } => {
                self.at(*cycle).target = Some(TargetRow {
                    unit: *unit,
                    reason: reason.clone(),
                });
            }
            Event::Act {
                cycle,
                confident,
                act,
                ..
            } => {
                let c = self.at(*cycle);
                c.confident = Some(*confident);
                c.act = Some(act.clone());
            }
            Event::GraspRefused {
                cycle,
                width,
                max_opening,
                ..
            } => self.at(*cycle).refused = Some([*width, *max_opening]),
            Event::Evaluate {
                cycle, evaluation, ..
            } => self.at(*cycle).evaluation = Some(evaluation.clone()),
            Event::Grasp {
                cycle,
                counted,
                truth,
                ..
            } => {
                self.at(*cycle).grasp = Some(GraspRow {
                    counted: *counted,
                    outcome: truth.as_ref().map(|t| t.outcome.label().to_string()),
                });
            }
            Event::Lost { cycle, items, .. } => self.at(*cycle).lost.extend(items),
            Event::Error { cycle, message, .. } => {
                self.at(*cycle).error = Some(message.trim_end().to_string())
            }
            Event::End { summary, .. } => self.summary = Some(summary.clone()),
            // The context the strategy read is left out: the units and evidence are shown
            // from their own events.
            Event::Decide {
                cycle, explanation, ..
            } => self.at(*cycle).explained = explanation.lines(""),
            #[allow(unreachable_patterns)]
            other => self.unknown(other),
        }
    }

    /// An event the report has no place for: kept as JSON in its cycle (or the last one).
    fn unknown(&mut self, event: &Event) {
        let Ok(value) = serde_json::to_value(event) else {
            return;
        };
        let cycle = value.get("cycle").and_then(serde_json::Value::as_u64);
        let c = match cycle {
            Some(n) => self.at(n as u32),
            None => match self.cycles.last_mut() {
                Some(c) => c,
                None => return,
            },
        };
        c.other.push(value);
    }
}

/// One target's evidence: from its selection to the cycle it was dropped or grasped.
#[derive(Debug, Clone, Serialize)]
pub struct RatioSeries {
    /// Its unit when it was selected.
    pub unit: UnitId,
    /// (cycle, cumulative ratio) after each evaluated push.
    pub points: Vec<(u32, f64)>,
}

/// Every target's cumulative ratio per push: a new series at every `select`.
pub fn ratio_series(timeline: &Timeline) -> Vec<RatioSeries> {
    let mut series: Vec<RatioSeries> = Vec::new();
    for c in &timeline.cycles {
        if let Some(t) = &c.target
            && (matches!(t.reason, TargetReason::Selected { .. }) || series.is_empty())
        {
            series.push(RatioSeries {
                unit: t.unit,
                points: Vec::new(),
            });
        }
        if let (Some(e), Some(s)) = (&c.evaluation, series.last_mut()) {
            s.points.push((c.cycle, e.cumulative_ratio));
        }
    }
    series.retain(|s| !s.points.is_empty());
    series
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocab::{Motion, Topology};

    fn evaluate(cycle: u32, cumulative_ratio: f64) -> Event {
        Event::Evaluate {
            cycle,
            evaluation: EvaluationRow {
                topology: Topology::Matched,
                matched_unit: Some(UnitId(1)),
                translation: Some(0.02),
                rotation_deg: Some(1.0),
                match_fraction: Some(0.9),
                candidates: 3,
                source: None,
                round: false,
                motion: Motion::Large,
                ratio: 2.0,
                cumulative_ratio,
            },
        }
    }

    fn target(cycle: u32, unit: u32, kept: bool) -> Event {
        let reason = if kept {
            TargetReason::Kept {
                pushes: 1,
                ratio: 2.0,
            }
        } else {
            TargetReason::Selected {
                area: 0.002,
                units: 3,
            }
        };
        Event::Target {
            cycle,
            unit: UnitId(unit),
            kept,
            reason,
        }
    }

    #[test]
    fn every_selection_starts_a_new_ratio_series() {
        let mut t = Timeline::default();
        for e in [
            target(1, 4, false),
            evaluate(1, 2.0),
            target(2, 5, true),
            evaluate(2, 7.0),
            target(3, 2, false),
            evaluate(3, 0.5),
        ] {
            t.event(&e);
        }
        assert_eq!(t.cycles.len(), 3);
        let s = ratio_series(&t);
        assert_eq!(s.len(), 2);
        assert_eq!(
            (s[0].unit, s[0].points.clone()),
            (UnitId(4), vec![(1, 2.0), (2, 7.0)])
        );
        assert_eq!(
            (s[1].unit, s[1].points.clone()),
            (UnitId(2), vec![(3, 0.5)])
        );
    }
}
