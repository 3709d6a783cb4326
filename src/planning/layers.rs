//! Two height layers in one unit: an item lying on or in another (a dowel on a block, a card
//! on a tray, a ball in it). Fingertips at the usual height push the lower item, which
//! carries the upper one, so that the pair moves as one rigid body push after push and is
//! grasped as one item. Fingertips just above the lower layer meet only the upper item.
//!
//! The unit's points are binned into the weakest joint's height map of 5 mm cells
//! ([`cell_tops`]), each cell the height of its highest point. The cells' heights are split in two by Otsu's threshold (the split
//! with the largest between-class variance). The unit has two layers when the upper class
//! holds a part of the footprint, not most of it nor a speck ([`UPPER_SHARE`]), and stands
//! clearly above the lower one ([`MIN_GAP`]).

use nalgebra::{Point2, Point3};

use super::joint::cell_tops;

/// The share of the unit's cells the upper layer holds, inclusive.
pub const UPPER_SHARE: (f64, f64) = (0.1, 0.7);
/// How far the upper layer's mean height stands above the lower layer's top, at least,
/// metres.
pub const MIN_GAP: f64 = 0.01;
/// How far above the lower layer's top the fingertips go, metres.
pub const CLEARANCE: f64 = 0.005;
/// How much of the upper layer's middle height the fingertips stay under, metres, so that
/// they meet the upper item rather than graze its top.
const UNDER_MIDDLE: f64 = 0.003;
/// Fewest cells of a unit worth splitting.
const MIN_CELLS: usize = 20;

/// The two layers of a unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layers {
    /// Fingertip height that passes over the lower layer and meets the upper one: the lower
    /// layer's top (its cells' 90th percentile) plus `CLEARANCE` (5 mm).
    pub over_lower: f64,
    /// The centre of the upper layer's cells on the table plane.
    pub upper: Point2<f64>,
    /// The centre of the lower layer's cells.
    pub lower: Point2<f64>,
}

/// The two layers of a unit with these points (table frame, z up from the table), `None`
/// when its heights do not split so (one item, or items side by side at about one height).
pub fn layers(points: &[Point3<f64>]) -> Option<Layers> {
    // Cells in cell order, so that sums run the same way every time.
    let cells = cell_tops(points)?;
    if cells.len() < MIN_CELLS {
        return None;
    }
    let mut heights: Vec<f64> = cells.iter().map(|c| c.2).collect();
    heights.sort_by(f64::total_cmp);
    let split = otsu(&heights);
    let (low, high) = heights.split_at(split);
    let share = high.len() as f64 / heights.len() as f64;
    if !(UPPER_SHARE.0..=UPPER_SHARE.1).contains(&share) {
        return None;
    }
    let low_top = low[(low.len() * 9 / 10).min(low.len() - 1)];
    let high_mean = high.iter().sum::<f64>() / high.len() as f64;
    let over_lower = low_top + CLEARANCE;
    if high_mean - low_top < MIN_GAP || over_lower > high[high.len() / 2] - UNDER_MIDDLE {
        return None;
    }
    let threshold = high[0];
    let centre = |upper: bool| {
        let side: Vec<_> = cells
            .iter()
            .filter(|c| (c.2 >= threshold) == upper)
            .collect();
        let n = side.len().max(1) as f64;
        let (x, y) = side.iter().fold((0.0, 0.0), |(x, y), c| (x + c.0, y + c.1));
        Point2::new(x / n, y / n)
    };
    Some(Layers {
        over_lower,
        upper: centre(true),
        lower: centre(false),
    })
}

/// Otsu's split of sorted values: the count of the lower class (1..len) that maximises the
/// between-class variance. Written out: it is a dozen lines over one sorted vector.
fn otsu(sorted: &[f64]) -> usize {
    let n = sorted.len();
    let total: f64 = sorted.iter().sum();
    let (mut best, mut split, mut sum) = (f64::NEG_INFINITY, 1, 0.0);
    for i in 1..n {
        sum += sorted[i - 1];
        let (w0, w1) = (i as f64, (n - i) as f64);
        let d = sum / w0 - (total - sum) / w1;
        let between = w0 * w1 * d * d;
        if between > best {
            (best, split) = (between, i);
        }
    }
    split
}

/// A box's top surface sampled every 2 mm: `size` across, at height `top`.
#[cfg(test)]
pub(crate) fn slab(centre: (f64, f64), size: (f64, f64), top: f64) -> Vec<Point3<f64>> {
    let mut points = Vec::new();
    let (nx, ny) = ((size.0 / 0.002) as i32, (size.1 / 0.002) as i32);
    for i in 0..=nx {
        for j in 0..=ny {
            points.push(Point3::new(
                centre.0 - 0.5 * size.0 + f64::from(i) * 0.002,
                centre.1 - 0.5 * size.1 + f64::from(j) * 0.002,
                top,
            ));
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dowel_on_a_block_is_two_layers() {
        // A 6 x 4 cm block 3 cm tall with a 1.2 cm dowel lying on it along its left side.
        let mut points = slab((0.0, 0.0), (0.06, 0.04), 0.03);
        points.retain(|p| p.x > -0.015);
        points.extend(slab((-0.022, 0.0), (0.015, 0.045), 0.042));
        let l = layers(&points).expect("two layers");
        assert!(
            (l.over_lower - 0.035).abs() < 1e-9,
            "5 mm over the block: {l:?}"
        );
        assert!(l.upper.x < -0.015 && l.lower.x > 0.0, "{l:?}");
    }

    #[test]
    fn one_box_or_two_alike_side_by_side_are_one_layer() {
        assert_eq!(layers(&slab((0.0, 0.0), (0.06, 0.04), 0.03)), None);
        let mut pair = slab((0.0, 0.0), (0.04, 0.04), 0.03);
        pair.extend(slab((0.04, 0.0), (0.04, 0.04), 0.034));
        assert_eq!(layers(&pair), None, "4 mm apart in height is not a layer");
    }

    #[test]
    fn a_tall_item_beside_a_short_one_is_two_layers_only_with_room_above_the_short_one() {
        // A 2 cm puck beside a 10 cm can: the fingertips go at 2.5 cm, under the can's top.
        let mut points = slab((0.0, 0.0), (0.04, 0.04), 0.02);
        points.extend(slab((0.045, 0.0), (0.05, 0.05), 0.10));
        let l = layers(&points).expect("two layers");
        assert!((l.over_lower - 0.025).abs() < 1e-9, "{l:?}");
        // The upper layer would be most of the unit: a speck of low points at its edge is
        // not a lower item.
        let mut mostly_high = slab((0.0, 0.0), (0.01, 0.01), 0.02);
        mostly_high.extend(slab((0.04, 0.0), (0.06, 0.06), 0.10));
        assert_eq!(layers(&mostly_high), None);
    }
}
