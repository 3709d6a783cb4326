//! The weakest joint of a unit: the straight line across its footprint where it is narrowest
//! for its size or where its height steps, which is where two touching items most likely
//! meet. A split push goes along that line (Hermans, Rehg and Bobick, "Guided pushing for
//! object singulation", IROS 2012: a push along the boundary between two items, on one side
//! of it, moves one and not the other).
//!
//! The unit's points are binned into a height map of square cells on the table plane. For
//! each of [`DIRECTIONS`] line directions, the cells are binned again by their offset across
//! the line; a line's chord is the number of cells in its bin, and the line's narrowness is
//! its chord against the longest chord of that direction. A height step across the line
//! (the mean top height of the cells just before against just after it) makes a joint more
//! likely still: two items seldom have the same height. Lines that leave less than
//! [`MIN_PART`] of the cells on either side are not joints.

use nalgebra::{Point2, Point3, Vector2};

use crate::perception::units::convex_hull;

/// Height-map cell size, metres.
pub const CELL: f64 = 0.005;
/// Line directions tried, evenly over half a turn.
pub const DIRECTIONS: usize = 12;
/// The smaller side of a joint holds at least this fraction of the unit's cells.
pub const MIN_PART: f64 = 0.1;
/// Most cells of a unit's height map (2,000 x 2,000: a footprint 10 m across).
const MAX_GRID: usize = 4_000_000;
/// How far either side of the line the height step looks, metres.
const STEP_BAND: f64 = 0.015;
/// A height step this fraction of the unit's height counts as much as a fully narrow line.
const STEP_WEIGHT: f64 = 1.0;

/// The weakest joint found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// The middle of the line's chord through the unit.
    pub point: Point2<f64>,
    /// Unit direction along the line.
    pub along: Vector2<f64>,
    /// How much narrower the unit is at the line than at its widest along the same
    /// direction, in [0, 1]: 0 for a convex item cut anywhere, near 1 for two items that
    /// barely touch.
    pub neck: f64,
    /// Height step across the line, metres.
    pub step: f64,
    /// The side with fewer cells: its centroid.
    pub smaller: Point2<f64>,
    /// The other side's centroid.
    pub larger: Point2<f64>,
}

impl Joint {
    /// How much this line looks like the meeting of two items, in [0, 2]: its narrowness
    /// plus its height step relative to the unit's height.
    pub fn weakness(&self, height: f64) -> f64 {
        self.neck + STEP_WEIGHT * (self.step / height.max(1e-3)).min(1.0)
    }
}

/// The weakest joint of a unit with these points (table frame, z up from the table), or
/// `None` when it has too few cells to cut (fewer than ten) or spans more than 10 m.
pub fn weakest_joint(points: &[Point3<f64>]) -> Option<Joint> {
    let map = HeightMap::new(points)?;
    if map.cells.len() < 10 {
        return None;
    }
    let height = map.cells.iter().map(|c| c.2).fold(0.0, f64::max);
    let mut best: Option<(f64, Joint)> = None;
    for k in 0..DIRECTIONS {
        let angle = std::f64::consts::PI * k as f64 / DIRECTIONS as f64;
        let along = Vector2::new(angle.cos(), angle.sin());
        if let Some(joint) = weakest_across(&map, along, height) {
            let w = joint.weakness(height);
            // Ties go to the first direction: the result depends on the points alone.
            if best.as_ref().is_none_or(|(b, _)| w > *b + 1e-12) {
                best = Some((w, joint));
            }
        }
    }
    best.map(|(_, j)| j)
}

/// The weakest line along `along`, among lines one cell apart across the unit. `height` is
/// the unit's, for the step's weight.
fn weakest_across(map: &HeightMap, along: Vector2<f64>, height: f64) -> Option<Joint> {
    let normal = Vector2::new(-along.y, along.x);
    let mut offsets: Vec<(f64, usize)> = map
        .cells
        .iter()
        .enumerate()
        .map(|(i, c)| (c.0 * normal.x + c.1 * normal.y, i))
        .collect();
    offsets.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (lo, hi) = (offsets.first()?.0, offsets.last()?.0);
    let total = offsets.len();
    let mut best: Option<(f64, Joint)> = None;
    let mut line = lo + CELL;
    while line < hi {
        let left = offsets.partition_point(|o| o.0 < line - 0.5 * CELL);
        let right = total - offsets.partition_point(|o| o.0 <= line + 0.5 * CELL);
        if (left.min(right) as f64) >= MIN_PART * total as f64 {
            let mean = |a: f64, b: f64| {
                let (i, j) = (
                    offsets.partition_point(|o| o.0 < a),
                    offsets.partition_point(|o| o.0 <= b),
                );
                (j > i).then(|| {
                    offsets[i..j].iter().map(|o| map.cells[o.1].2).sum::<f64>() / (j - i) as f64
                })
            };
            let step = match (mean(line - STEP_BAND, line), mean(line, line + STEP_BAND)) {
                (Some(x), Some(y)) => (x - y).abs(),
                _ => 0.0,
            };
            let (neck, point) = map.neck(normal, along, line);
            let side = |range: &[(f64, usize)]| {
                let n = range.len().max(1) as f64;
                let (x, y) = range.iter().fold((0.0, 0.0), |(x, y), o| {
                    (x + map.cells[o.1].0, y + map.cells[o.1].1)
                });
                Point2::new(x / n, y / n)
            };
            let (l, r) = (side(&offsets[..left]), side(&offsets[total - right..]));
            let (smaller, larger) = if left <= right { (l, r) } else { (r, l) };
            let joint = Joint {
                point,
                along,
                neck,
                step,
                smaller,
                larger,
            };
            let w = joint.weakness(height);
            if best.as_ref().is_none_or(|(b, _)| w > *b + 1e-12) {
                best = Some((w, joint));
            }
        }
        line += CELL;
    }
    best.map(|(_, j)| j)
}

/// The unit's occupied cells and their convex hull.
struct HeightMap {
    /// The occupied cells, in cell order (x index, then y index).
    cells: Vec<Cell>,
    /// Occupied cells.
    occupied: Grid,
    /// Convex hull of the cell centres.
    hull: Vec<Point2<f64>>,
}

/// Which cells of the footprint's bounding box hold a point: a dense grid, since the neck
/// test looks up every sample of every line (a `BTreeSet` of cells made the joint search
/// most of the decide stage, about 3 ms a cycle on fig8a; issue 14).
struct Grid {
    /// The first cell's indices.
    origin: (i64, i64),
    /// Cells along x and y.
    size: (usize, usize),
    /// Top height of each cell, x index major; `None` when empty.
    top: Vec<Option<f64>>,
}

impl Grid {
    fn index(&self, (i, j): (i64, i64)) -> Option<usize> {
        let (di, dj) = (i.checked_sub(self.origin.0)?, j.checked_sub(self.origin.1)?);
        let (di, dj) = (usize::try_from(di).ok()?, usize::try_from(dj).ok()?);
        (di < self.size.0 && dj < self.size.1).then(|| di * self.size.1 + dj)
    }

    fn contains(&self, cell: (i64, i64)) -> bool {
        self.index(cell).is_some_and(|k| self.top[k].is_some())
    }
}

/// An occupied cell of a height map: (centre x, centre y, top height), metres.
pub(super) type Cell = (f64, f64, f64);

/// The occupied cells of a unit with these points, each as (centre x, centre y, top height),
/// in cell order (x index, then y index): the height map that the weakest joint and the
/// [`layers`](super::layers) read. `None` as for [`HeightMap::new`].
pub(super) fn cell_tops(points: &[Point3<f64>]) -> Option<Vec<Cell>> {
    grid(points).map(|(_, cells)| cells)
}

/// The dense grid of a unit's points and its occupied cells (see [`cell_tops`]).
fn grid(points: &[Point3<f64>]) -> Option<(Grid, Vec<Cell>)> {
    let cells: Vec<((i64, i64), f64)> = points
        .iter()
        .filter(|p| p.x.is_finite() && p.y.is_finite() && p.z.is_finite())
        .map(|p| (cell_of(p.x, p.y), p.z))
        .collect();
    let (lo, hi) = cells.iter().fold(
        ((i64::MAX, i64::MAX), (i64::MIN, i64::MIN)),
        |(lo, hi), &((i, j), _)| ((lo.0.min(i), lo.1.min(j)), (hi.0.max(i), hi.1.max(j))),
    );
    let span = |a: i64, b: i64| usize::try_from(b.checked_sub(a)?.checked_add(1)?).ok();
    let size = if cells.is_empty() {
        (0, 0)
    } else {
        (span(lo.0, hi.0)?, span(lo.1, hi.1)?)
    };
    if size.0.checked_mul(size.1)? > MAX_GRID {
        return None;
    }
    let mut occupied = Grid {
        origin: lo,
        size,
        top: vec![None; size.0 * size.1],
    };
    for (cell, z) in cells {
        let k = occupied.index(cell)?;
        let top = occupied.top[k].get_or_insert(z);
        *top = top.max(z);
    }
    let cells: Vec<_> = (0..occupied.top.len())
        .filter_map(|k| {
            let z = occupied.top[k]?;
            let i = lo.0 + (k / size.1) as i64;
            let j = lo.1 + (k % size.1) as i64;
            Some(((i as f64 + 0.5) * CELL, (j as f64 + 0.5) * CELL, z))
        })
        .collect();
    Some((occupied, cells))
}

impl HeightMap {
    /// `None` when the points span more than [`MAX_GRID`] cells (no unit does: segmentation
    /// bounds a unit at 60 cm, 120 x 120 cells).
    fn new(points: &[Point3<f64>]) -> Option<HeightMap> {
        let (occupied, cells) = grid(points)?;
        let hull = convex_hull(cells.iter().map(|c| Point2::new(c.0, c.1)).collect());
        Some(HeightMap {
            cells,
            occupied,
            hull,
        })
    }

    /// The line `{p : p . normal = offset}`: the share of its chord through the hull that
    /// crosses empty cells, and the middle of the chord.
    fn neck(&self, normal: Vector2<f64>, along: Vector2<f64>, offset: f64) -> (f64, Point2<f64>) {
        let (a, b) = chord(&self.hull, normal, along, offset);
        let point = Point2::from(normal * offset + along * (0.5 * (a + b)));
        // Half a cell beyond either end: the hull runs through the end cells' centres.
        let (a, b) = (a - 0.5 * CELL, b + 0.5 * CELL);
        let samples = (((b - a) / (0.5 * CELL)).ceil() as usize).max(1);
        let empty = (0..samples)
            .filter(|&k| {
                let t = a + (k as f64 + 0.5) * (b - a) / samples as f64;
                let p = normal * offset + along * t;
                !self.occupied.contains(cell_of(p.x, p.y))
            })
            .count();
        (empty as f64 / samples as f64, point)
    }
}

fn cell_of(x: f64, y: f64) -> (i64, i64) {
    ((x / CELL).floor() as i64, (y / CELL).floor() as i64)
}

/// Where the line `{p : p . normal = offset}` enters and leaves the convex polygon `hull`,
/// as coordinates along `along` (equal when it misses).
fn chord(
    hull: &[Point2<f64>],
    normal: Vector2<f64>,
    along: Vector2<f64>,
    offset: f64,
) -> (f64, f64) {
    let n = hull.len();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        let (p, q) = (hull[i], hull[(i + 1) % n]);
        let (sp, sq) = (
            p.coords.dot(&normal) - offset,
            q.coords.dot(&normal) - offset,
        );
        if (sp <= 0.0) != (sq <= 0.0) || sp == 0.0 {
            let t = if (sq - sp).abs() > 1e-15 {
                sp / (sp - sq)
            } else {
                0.0
            };
            let x = (p + (q - p) * t).coords.dot(&along);
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    if hi > lo { (lo, hi) } else { (0.0, 0.0) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points filling an axis-aligned box footprint at height `z`, every 2 mm.
    fn slab(x0: f64, y0: f64, x1: f64, y1: f64, z: f64) -> Vec<Point3<f64>> {
        let mut out = Vec::new();
        let mut x = x0;
        while x < x1 {
            let mut y = y0;
            while y < y1 {
                out.push(Point3::new(x, y, z));
                y += 0.002;
            }
            x += 0.002;
        }
        out
    }

    #[test]
    fn two_boxes_meeting_at_a_neck_are_cut_there() {
        // A 6 x 6 cm box and a 4 x 2 cm bar touching its right side: the neck is at x = 6 cm.
        let mut points = slab(0.0, 0.0, 0.06, 0.06, 0.03);
        points.extend(slab(0.06, 0.02, 0.10, 0.04, 0.03));
        let j = weakest_joint(&points).unwrap();
        assert!(
            j.along.x.abs() < 0.3,
            "the line runs across x: {:?}",
            j.along
        );
        assert!(
            (j.point.x - 0.06).abs() < 0.012,
            "at the neck: {:?}",
            j.point
        );
        assert!(j.neck > 0.5, "narrow there: {}", j.neck);
        assert!(
            j.smaller.x > 0.06,
            "the bar is the smaller side: {:?}",
            j.smaller
        );
    }

    #[test]
    fn a_height_step_marks_two_items_side_by_side() {
        // Two 4 x 4 cm boxes side by side, 2 and 5 cm tall: a rectangle from above.
        let mut points = slab(0.0, 0.0, 0.04, 0.04, 0.02);
        points.extend(slab(0.04, 0.0, 0.08, 0.04, 0.05));
        let j = weakest_joint(&points).unwrap();
        assert!(
            (j.point.x - 0.04).abs() < 0.012,
            "at the step: {:?}",
            j.point
        );
        assert!(j.step > 0.02, "the step: {}", j.step);
    }

    #[test]
    fn a_single_box_has_no_strong_joint() {
        let j = weakest_joint(&slab(0.0, 0.0, 0.08, 0.04, 0.03)).unwrap();
        assert!(j.weakness(0.03) < 0.2, "{j:?}");
    }

    #[test]
    fn too_few_points_have_no_joint() {
        assert_eq!(weakest_joint(&slab(0.0, 0.0, 0.01, 0.01, 0.01)), None);
        assert_eq!(weakest_joint(&[]), None);
    }
}
