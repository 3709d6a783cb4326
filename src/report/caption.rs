//! The caption of a cycle: what was decided, and why. [`why`] is the one place that explains
//! a decision; it says what the trace records (the target's reason, the evidence so far, the
//! threshold), and is where an explanation recorded by the loop belongs when there is one.

use crate::framework::trace::{ActRow, TargetReason};

use super::timeline::{Cycle, Timeline};

/// The likelihood-ratio threshold the strategy compares the cumulative ratio with: the param
/// named `ratio` (as in `confident when ... target.ratio > ratio`), else the first param whose
/// name contains `threshold`; `None` when the strategy has neither (e.g. a fixed number of
/// pushes), and the plot then draws no threshold line.
pub fn threshold(timeline: &Timeline) -> Option<(String, f64)> {
    let params: Vec<(&str, f64)> = timeline
        .params
        .iter()
        .filter_map(|p| {
            let (name, value) = p.split_once('=')?;
            Some((name, value.parse().ok()?))
        })
        .collect();
    params
        .iter()
        .find(|(n, _)| *n == "ratio")
        .or_else(|| params.iter().find(|(n, _)| n.contains("threshold")))
        .map(|&(n, v)| (n.to_string(), v))
}

/// What the cycle did, in a few words: "push unit 3 toward 90°, 4.0 cm".
pub fn decision(c: &Cycle) -> String {
    let unit = c.target.as_ref().map(|t| t.unit.to_string());
    let unit = unit.as_deref().unwrap_or("?");
    match &c.act {
        Some(ActRow::Push(p)) => format!(
            "push unit {unit} toward {:.0}°, {:.1} cm{}",
            p.direction_deg,
            p.length * 100.0,
            if p.boxed_in { " (boxed in)" } else { "" }
        ),
        Some(ActRow::Grasp(g)) => format!(
            "grasp unit {unit}, closing along {:.0}°, opening {:.1} cm",
            g.yaw_deg,
            g.opening * 100.0
        ),
        Some(ActRow::Skip { unit, .. }) => format!("skip unit {unit}: no push fits"),
        None if c.error.is_some() => "stopped on an error".into(),
        None if c.units.is_empty() => "nothing left on the table: done".into(),
        None => "no action".into(),
    }
}

/// Why the cycle did what it did, from what the trace records of it.
pub fn why(c: &Cycle, threshold: Option<&(String, f64)>) -> String {
    let mut parts = Vec::new();
    if let Some(t) = &c.target {
        parts.push(match t.reason {
            TargetReason::Kept { pushes, ratio, .. } => format!(
                "unit {} kept as the target ({pushes} push{} so far, cumulative ratio {ratio:.2})",
                t.unit,
                if pushes == 1 { "" } else { "es" }
            ),
            TargetReason::Selected { area, units, .. } => format!(
                "unit {} selected among {units} units ({:.1} cm²)",
                t.unit,
                area * 1e4
            ),
        });
    }
    let ratio = match &c.target {
        Some(t) => match t.reason {
            TargetReason::Kept { ratio, .. } => Some(ratio),
            TargetReason::Selected { .. } => None,
        },
        None => None,
    };
    let against = |r: f64| match threshold {
        Some((name, x)) => {
            let cmp = if r > *x { ">" } else { "≤" };
            format!("ratio {r:.2} {cmp} {name} = {x}")
        }
        None => format!("ratio {r:.2}"),
    };
    match (c.confident, &c.act) {
        (Some(true), Some(ActRow::Push(_))) if let Some([width, opening]) = c.refused => parts
            .push(format!(
                "confident of singulation, but the unit is {:.1} cm wide and the gripper opens \
                 {:.1} cm: the test push instead",
                width * 100.0,
                opening * 100.0
            )),
        (Some(true), Some(ActRow::Grasp(_))) => parts.push(match ratio {
            Some(r) => format!("confident of singulation ({}): grasp", against(r)),
            None => "confident of singulation: grasp".into(),
        }),
        (Some(false), Some(ActRow::Push(_))) => parts.push(match ratio {
            Some(r) => format!("not confident ({}): push to test", against(r)),
            None => "not confident: push to test".into(),
        }),
        (Some(true), Some(ActRow::Push(_))) => {
            parts.push("confident, yet the strategy pushes".into())
        }
        (Some(false), Some(ActRow::Grasp(_))) => {
            parts.push("not confident, yet the strategy grasps".into())
        }
        (_, Some(ActRow::Skip { reason, .. })) => parts.push(reason.clone()),
        _ => {}
    }
    if let Some(e) = &c.error {
        parts.push(e.lines().next().unwrap_or_default().to_string());
    }
    parts.join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_params(params: &[&str]) -> Timeline {
        Timeline {
            params: params.iter().map(|p| p.to_string()).collect(),
            ..Timeline::default()
        }
    }

    #[test]
    fn the_threshold_is_the_ratio_param_else_a_threshold_param_else_none() {
        let t = with_params(&["min_pushes=2", "ratio=6", "max_pushes=10"]);
        assert_eq!(threshold(&t), Some(("ratio".into(), 6.0)));
        let t = with_params(&["ratio_threshold=4.5", "min_pushes=2"]);
        assert_eq!(threshold(&t), Some(("ratio_threshold".into(), 4.5)));
        let t = with_params(&["pushes_before_grasp=2", "max_pushes=10"]);
        assert_eq!(threshold(&t), None);
    }
}
