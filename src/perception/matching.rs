//! Spatial unit matching before/after an action (paper Sec. V-B).
//!
//! The camera is assumed stationary, so an after-point is background when the before image
//! has, at the same pixel or next to it, a point at the same place with a similar colour.
//! After-units made mostly of such points did not move and are ignored. Then: no moved unit
//! means the target stayed (`Unmoved`) or vanished, unless a unit covering the target's
//! place, or one with about as many changed points as the target has, also covers another
//! before-unit: then the target was pushed into a much larger unit (`Merged`); one
//! means it is matched, unless it also covers another before-unit (`Merged`); more than one
//! is a topology change (`Split`).

use crate::observation::Observation;

use super::units::{SceneState, UnitId};

/// Outcome of matching the target between the before and after scenes.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Topology {
    /// `Target::All`: the whole observation is the unit.
    Scene,
    /// Exactly one unit moved and it is the target.
    Matched {
        /// The target after the action.
        after: UnitId,
    },
    /// Nothing moved; the target is still where it was.
    Unmoved {
        /// The unit now covering the target's pixels.
        after: UnitId,
    },
    /// Nothing moved and the target is gone.
    Vanished,
    /// Several units moved: the pile split (topology change, the target is reset).
    Split {
        /// The moved units.
        after: Vec<UnitId>,
    },
    /// The moved unit also covers another unit of the before scene (the target is reset).
    Merged {
        /// The merged unit.
        after: UnitId,
    },
}

impl Topology {
    /// True when the target must be reset (no single matched unit to accumulate on).
    pub fn is_reset(&self) -> bool {
        matches!(
            self,
            Topology::Vanished | Topology::Split { .. } | Topology::Merged { .. }
        )
    }

    /// The after unit evaluated against the target, if any.
    pub fn after_unit(&self) -> Option<UnitId> {
        match self {
            Topology::Matched { after } | Topology::Unmoved { after } => Some(*after),
            _ => None,
        }
    }

    /// The language's topology symbol for this outcome (`unmoved` and `scene` are matches).
    pub fn symbol(&self) -> crate::vocab::Topology {
        use crate::vocab::Topology as T;
        match self {
            Topology::Matched { .. } | Topology::Unmoved { .. } | Topology::Scene => T::Matched,
            Topology::Vanished => T::Vanished,
            Topology::Split { .. } => T::Split,
            Topology::Merged { .. } => T::Merged,
        }
    }

    /// Short name: scene, matched, unmoved, vanished, split, merged.
    pub fn name(&self) -> &'static str {
        match self {
            Topology::Scene => "scene",
            Topology::Matched { .. } => "matched",
            Topology::Unmoved { .. } => "unmoved",
            Topology::Vanished => "vanished",
            Topology::Split { .. } => "split",
            Topology::Merged { .. } => "merged",
        }
    }
}

/// Parameters of the background test and the matching.
#[derive(Debug, Clone, PartialEq)]
pub struct MatchParams {
    /// Depth difference (metres) under which a point is unchanged.
    pub depth_tolerance: f32,
    /// Euclidean RGB distance under which a colour is unchanged.
    pub color_tolerance: f32,
    /// A unit moved when more than this fraction of its points changed.
    pub moved_fraction: f64,
    /// A before-unit is covered when this fraction of its pixels lie in the after unit.
    pub covered_fraction: f64,
    /// One moved unit is still a split when another after-unit holds this fraction of
    /// the target's before pixels.
    pub split_fraction: f64,
    /// When no unit moved as a whole, a unit whose changed points number this fraction of
    /// the target's points, and which also covers another before-unit, took the target in
    /// (a merge into a much larger unit).
    pub absorbed_fraction: f64,
}

impl Default for MatchParams {
    fn default() -> Self {
        MatchParams {
            depth_tolerance: 0.01,
            color_tolerance: 45.0,
            moved_fraction: 0.15,
            covered_fraction: 0.5,
            split_fraction: 0.2,
            absorbed_fraction: 0.5,
        }
    }
}

/// Whether pixel `i` of `after` is explained by `before` at the same place (3 x 3 window).
pub fn unchanged(before: &Observation, after: &Observation, i: usize, p: &MatchParams) -> bool {
    let w = after.intrinsics.width as usize;
    let h = after.intrinsics.height as usize;
    let (u, v) = (i % w, i / w);
    let (za, ca) = (after.depth[i], after.rgb[i]);
    for y in v.saturating_sub(1)..=(v + 1).min(h - 1) {
        for x in u.saturating_sub(1)..=(u + 1).min(w - 1) {
            let j = y * w + x;
            let zb = before.depth[j];
            if (zb - za).abs() <= p.depth_tolerance {
                let cb = before.rgb[j];
                let d2: f32 = (0..3)
                    .map(|k| (f32::from(ca[k]) - f32::from(cb[k])).powi(2))
                    .sum();
                if d2 <= p.color_tolerance * p.color_tolerance {
                    return true;
                }
            }
        }
    }
    false
}

/// Matches `target` of the before scene among the units of the after scene.
/// Both observations must come from the same, stationary camera (same image size).
pub fn match_target(
    before: (&Observation, &SceneState),
    after: (&Observation, &SceneState),
    target: UnitId,
    p: &MatchParams,
) -> Topology {
    let (bo, bs) = before;
    let (ao, as_) = after;
    // Changed points of every after unit.
    let changed: Vec<(UnitId, usize)> = as_
        .units
        .iter()
        .map(|u| {
            let n = u
                .cloud
                .pixels
                .iter()
                .filter(|&&px| !unchanged(bo, ao, px as usize, p))
                .count();
            (u.id, n)
        })
        .collect();
    let moved: Vec<UnitId> = changed
        .iter()
        .filter(|&&(id, n)| {
            let points = as_.unit(id).map_or(0, |u| u.point_count());
            n as f64 > p.moved_fraction * points as f64
        })
        .map(|&(id, _)| id)
        .collect();
    let target_points = bs.unit(target).map_or(0, |u| u.point_count());
    // The after unit covering most of a before unit's pixels, with its share.
    let cover = |b: UnitId| -> Option<(UnitId, f64)> {
        let unit = bs.unit(b)?;
        let mut counts = std::collections::BTreeMap::<u32, usize>::new();
        for &px in &unit.cloud.pixels {
            let l = as_.labels[px as usize];
            if l != u32::MAX {
                *counts.entry(l).or_default() += 1;
            }
        }
        let (&l, &n) = counts
            .iter()
            .max_by_key(|&(l, n)| (*n, std::cmp::Reverse(*l)))?;
        Some((UnitId(l), n as f64 / unit.point_count().max(1) as f64))
    };
    // Whether after unit `a` covers a before unit other than the target: a merge.
    let swallows = |a: UnitId| {
        bs.units.iter().any(|u| {
            u.id != target
                && cover(u.id).is_some_and(|(c, share)| c == a && share >= p.covered_fraction)
        })
    };
    match moved.as_slice() {
        // Nothing moved by the fraction test, but a target pushed into a much larger unit
        // changes only a small fraction of that unit's points: it is a merge, not a
        // target that stayed where it was.
        [] => {
            let covering = cover(target).filter(|&(_, share)| share >= p.covered_fraction);
            let absorbing = changed
                .iter()
                .filter(|&&(_, n)| n as f64 >= p.absorbed_fraction * target_points as f64)
                .max_by_key(|&&(id, n)| (n, std::cmp::Reverse(id)))
                .map(|&(id, _)| id)
                .filter(|&id| swallows(id));
            match (covering, absorbing) {
                (Some((a, _)), _) if swallows(a) => Topology::Merged { after: a },
                (Some((a, _)), _) => Topology::Unmoved { after: a },
                (None, Some(a)) => Topology::Merged { after: a },
                (None, None) => Topology::Vanished,
            }
        }
        [m] => {
            // A piece of the target left behind is a split too.
            if let Some(rest) = left_behind(bs, as_, target, *m, p.split_fraction) {
                return Topology::Split {
                    after: vec![*m, rest],
                };
            }
            if swallows(*m) {
                Topology::Merged { after: *m }
            } else {
                Topology::Matched { after: *m }
            }
        }
        _ => Topology::Split { after: moved },
    }
}

/// An after unit other than `moved` holding at least `share` of the target's pixels.
fn left_behind(
    bs: &SceneState,
    as_: &SceneState,
    target: UnitId,
    moved: UnitId,
    share: f64,
) -> Option<UnitId> {
    let unit = bs.unit(target)?;
    let mut counts = std::collections::BTreeMap::<u32, usize>::new();
    for &px in &unit.cloud.pixels {
        let l = as_.labels[px as usize];
        if l != u32::MAX && l != moved.0 {
            *counts.entry(l).or_default() += 1;
        }
    }
    counts
        .into_iter()
        .find(|&(_, n)| n as f64 >= share * unit.point_count().max(1) as f64)
        .map(|(l, _)| UnitId(l))
}
