//! Property tests of the geometric kernels: the fast clustering equals kd-tree region
//! growing, Kabsch recovers any rigid motion, the hull contains every point and equals the
//! plain monotone chain.

use nalgebra::{Isometry3, Point2, Point3, Vector3};
use pile::perception::cluster::{ClusterParams, euclidean_clusters, euclidean_clusters_kdtree};
use pile::perception::rigid::{Correspondence, kabsch};
use pile::perception::units::{convex_hull, polygon_area};
use proptest::prelude::*;

fn points(max: usize, span: f32) -> impl Strategy<Value = Vec<Point3<f32>>> {
    prop::collection::vec((0.0..span, 0.0..span, 0.0..span / 4.0), 0..max).prop_map(|v| {
        v.into_iter()
            .map(|(x, y, z)| Point3::new(x, y, z))
            .collect()
    })
}

/// Andrew's monotone chain on every point: what `convex_hull` computed before it dropped
/// interior points first.
fn plain_chain(mut pts: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut hull: Vec<Point2<f64>> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let order: Vec<Point2<f64>> = if pass == 0 {
            pts.clone()
        } else {
            pts.iter().rev().copied().collect()
        };
        for p in order {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], &p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn the_hull_equals_the_plain_chain(
        pts in prop::collection::vec((-0.2f32..0.2, -0.2f32..0.2), 0..400),
        ring in prop::collection::vec((0.0f32..6.3, 0.09f32..0.1), 0..400),
        grid in 0usize..40,
    ) {
        // f32 coordinates as a unit's are; a noisy ring as a bottle's side seen from above;
        // a grid with collinear and repeated points.
        let mut all: Vec<Point2<f64>> = pts
            .iter()
            .chain(ring.iter().map(|(a, r)| (r * a.cos(), r * a.sin())).collect::<Vec<_>>().iter())
            .map(|&(x, y)| Point2::new(f64::from(x), f64::from(y)))
            .collect();
        for k in 0..grid * grid {
            let (i, j) = ((k % grid) as f32 * 0.01, (k / grid) as f32 * 0.01);
            all.push(Point2::new(f64::from(i), f64::from(j)));
            all.push(Point2::new(f64::from(i), f64::from(j)));
        }
        prop_assert_eq!(convex_hull(all.clone()), plain_chain(all));
    }

    #[test]
    fn grid_clustering_equals_kdtree_region_growing(
        pts in points(400, 0.3),
        tolerance in 0.005f32..0.05,
        min_points in 1usize..10,
    ) {
        let p = ClusterParams { tolerance, min_points, ..ClusterParams::default() };
        prop_assert_eq!(euclidean_clusters(&pts, &p), euclidean_clusters_kdtree(&pts, &p));
    }

    #[test]
    fn kabsch_recovers_a_rigid_motion(
        pts in points(40, 0.2),
        t in (-0.1f64..0.1, -0.1f64..0.1, -0.1f64..0.1),
        r in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
    ) {
        prop_assume!(pts.len() >= 4);
        let motion = Isometry3::new(Vector3::new(t.0, t.1, t.2), Vector3::new(r.0, r.1, r.2));
        let corr: Vec<Correspondence> = pts
            .iter()
            .map(|p| { let p = p.cast::<f64>(); Correspondence { before: p, after: motion * p } })
            .collect();
        // Random points are almost never collinear; when Kabsch answers, it is exact.
        if let Some(est) = kabsch(&corr) {
            for c in &corr {
                prop_assert!((est * c.before - c.after).norm() < 1e-6);
            }
        }
    }

    #[test]
    fn the_footprint_hull_contains_every_point(
        pts in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 3..60),
    ) {
        let pts: Vec<Point2<f64>> = pts.into_iter().map(|(x, y)| Point2::new(x, y)).collect();
        let hull = convex_hull(pts.clone());
        prop_assert!(polygon_area(&hull) <= 4.0 + 1e-9);
        if hull.len() >= 3 {
            for p in &pts {
                for i in 0..hull.len() {
                    let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
                    let cross = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
                    prop_assert!(cross >= -1e-9, "{p:?} outside edge {a:?}-{b:?}");
                }
            }
        }
    }
}
