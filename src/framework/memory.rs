//! What the loop remembers of every spatial unit while it can follow the unit from one
//! observation to the next: pushes, grasps and the cumulative ratio since it was last chosen,
//! how often the strategy gave up on it, and its last evidence.
//!
//! Units are renumbered by every observation. The target follows perception's matching (the
//! unit it became, or nothing after a split, merge or vanishing). Every other unit follows
//! its pixels: a unit of the next observation that covers most of its pixels, and is mostly
//! made of them, is the same unit (the camera does not move and the push did not touch it).
//! A unit that cannot be followed that way (it moved, split or merged) starts with no memory.

use std::collections::BTreeMap;

use nalgebra::Vector2;

use crate::perception::{Accumulated, SceneState};
use crate::vocab::UnitId;

/// One unit's memory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UnitMemory {
    /// Pushes on it since it was last chosen as the target.
    pub pushes: u32,
    /// Grasp attempts on it since it was last chosen.
    pub grasps: u32,
    /// Pushes since its last grasp attempt.
    pub pushes_since_grasp: u32,
    /// Cumulative likelihood ratio of its pushes since it was last chosen.
    pub ratio: Accumulated,
    /// Times the strategy dropped it as a target (`keep target when` turned false) while it
    /// could still be followed: given up when above 0.
    pub drops: u32,
    /// Pushes in a row that left it where it was or moved it less than perception can
    /// measure (the likelihood model's small motion class).
    pub unmoved: u32,
    /// The match fraction of its last push with evidence (0 without).
    pub last_match: f64,
    /// Unit directions of its pushes since it was last chosen, in order.
    pub directions: Vec<Vector2<f64>>,
    /// Single-push likelihood ratios of its pushes with evidence since it was last chosen.
    pub ratios: Vec<f64>,
    /// Candidate transforms its last push found.
    pub candidates: u32,
    /// Grasps of it the loop refused because it was too wide for the gripper, while it could
    /// be followed (kept when it is chosen afresh, like `drops`).
    pub refused: u32,
}

impl UnitMemory {
    /// Whether the strategy gave up on it.
    pub fn given_up(&self) -> bool {
        self.drops > 0
    }

    /// The product of the last two single-push ratios (1 without).
    pub fn trend(&self) -> f64 {
        self.ratios.iter().rev().take(2).product()
    }
}

impl UnitMemory {
    /// Chosen as the target afresh: its evidence starts again, what the strategy and the
    /// loop decided about it stays.
    pub fn start_afresh(&mut self) {
        *self = UnitMemory {
            drops: self.drops,
            refused: self.refused,
            ..UnitMemory::default()
        };
    }
}

/// The memory of the units of the current observation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Memory {
    units: BTreeMap<UnitId, UnitMemory>,
}

/// A unit of the next observation is the same unit when it holds at least this fraction of
/// the unit's pixels and they make up at least this fraction of its own.
const SAME_UNIT: f64 = 0.8;

impl Memory {
    /// The memory of `unit` (empty when it has none).
    pub fn get(&self, unit: UnitId) -> UnitMemory {
        self.units.get(&unit).cloned().unwrap_or_default()
    }

    /// The memory of `unit`, to change.
    pub fn of(&mut self, unit: UnitId) -> &mut UnitMemory {
        self.units.entry(unit).or_default()
    }

    /// Forgets `unit` (it split, merged, vanished or left the table).
    pub fn forget(&mut self, unit: UnitId) {
        self.units.remove(&unit);
    }

    /// Carries the memory from `before`'s units to `after`'s. `target` is perception's
    /// answer for the unit acted on: `Some((before, Some(after)))` when it was matched,
    /// `Some((before, None))` when it was not (its memory is dropped).
    pub fn follow(
        &mut self,
        before: &SceneState,
        after: &SceneState,
        target: Option<(UnitId, Option<UnitId>)>,
    ) {
        let mut next = BTreeMap::new();
        if let Some((from, Some(to))) = target
            && let Some(m) = self.units.remove(&from)
        {
            next.insert(to, m);
        }
        if let Some((from, None)) = target {
            self.units.remove(&from);
        }
        for (unit, memory) in std::mem::take(&mut self.units) {
            let Some(b) = before.unit(unit) else { continue };
            let Some(a) = same_unit(&b.cloud.pixels, after) else {
                continue;
            };
            // Two units cannot become one: the first keeps it (the target before all), the
            // other is forgotten.
            next.entry(a).or_insert(memory);
        }
        self.units = next;
    }
}

/// The unit of `after` that is the unit made of `pixels`, if one is.
/// Segmentation's per-pixel labels say which unit owns each pixel.
fn same_unit(pixels: &[u32], after: &SceneState) -> Option<UnitId> {
    let mut counts: BTreeMap<UnitId, usize> = BTreeMap::new();
    for &p in pixels {
        match after.labels.get(p as usize) {
            Some(&label) if label != u32::MAX => *counts.entry(UnitId(label)).or_default() += 1,
            _ => {}
        }
    }
    let (unit, shared) = counts
        .into_iter()
        .max_by_key(|&(u, n)| (n, std::cmp::Reverse(u)))?;
    let own = after.unit(unit)?.cloud.pixels.len();
    let shared = shared as f64;
    (shared >= SAME_UNIT * pixels.len() as f64 && shared >= SAME_UNIT * own as f64).then_some(unit)
}

#[cfg(test)]
pub(crate) mod tests {
    use nalgebra::{Isometry3, Point3, Vector3};

    use super::*;
    use crate::perception::plane::Plane;
    use crate::perception::{Cloud, SpatialUnit};

    /// A scene of units each made of these pixel ranges (a 100-pixel-wide image).
    pub(crate) fn scene(units: &[std::ops::Range<u32>]) -> SceneState {
        let mut labels = vec![u32::MAX; 100 * 100];
        for (i, pixels) in units.iter().enumerate() {
            for p in pixels.clone() {
                labels[p as usize] = i as u32;
            }
        }
        let units = units
            .iter()
            .enumerate()
            .map(|(i, pixels)| {
                let mut cloud = Cloud::default();
                for p in pixels.clone() {
                    let (x, y) = (f32::from((p % 100) as u16), f32::from((p / 100) as u16));
                    cloud.push(Point3::new(x * 0.002, y * 0.002, 0.02), [200, 0, 0], p);
                }
                SpatialUnit::from_cloud(UnitId(i as u32), cloud).expect("a unit")
            })
            .collect();
        SceneState {
            units,
            table_from_camera: Isometry3::identity(),
            plane: Plane {
                normal: Vector3::z(),
                d: 0.0,
            },
            labels,
        }
    }

    #[test]
    fn memory_follows_untouched_units_and_the_matched_target() {
        let before = scene(&[0..300, 1000..1300, 5000..5300]);
        // The target (unit 0) moved and is now unit 2; unit 1 is unit 0 now; unit 2 became
        // two units (a split): its memory is dropped.
        let after = scene(&[1000..1300, 5000..5150, 7000..7300, 5150..5300]);
        let mut memory = Memory::default();
        memory.of(UnitId(0)).pushes = 3;
        memory.of(UnitId(1)).drops = 1;
        memory.of(UnitId(2)).pushes = 7;
        memory.follow(&before, &after, Some((UnitId(0), Some(UnitId(2)))));
        assert_eq!(
            memory.get(UnitId(2)).pushes,
            3,
            "the target went with its match"
        );
        assert!(
            memory.get(UnitId(0)).given_up(),
            "the untouched unit kept its memory"
        );
        assert_eq!(
            memory.get(UnitId(1)),
            UnitMemory::default(),
            "a part starts afresh"
        );
        assert_eq!(memory.get(UnitId(3)), UnitMemory::default());
    }

    #[test]
    fn a_target_that_was_not_matched_is_forgotten() {
        let before = scene(&[0..300, 1000..1300]);
        let after = scene(&[0..300, 1000..1300]);
        let mut memory = Memory::default();
        memory.of(UnitId(0)).pushes = 4;
        memory.follow(&before, &after, Some((UnitId(0), None)));
        assert_eq!(memory.get(UnitId(0)), UnitMemory::default());
    }

    #[test]
    fn starting_afresh_keeps_only_the_strategys_verdict() {
        let mut m = UnitMemory {
            pushes: 11,
            drops: 2,
            unmoved: 2,
            ..UnitMemory::default()
        };
        m.ratio.push(0.01);
        m.start_afresh();
        assert_eq!(
            m,
            UnitMemory {
                drops: 2,
                ..UnitMemory::default()
            }
        );
    }
}
