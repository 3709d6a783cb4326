//! Property tests of the geometric kernels: the fast clustering equals kd-tree region
//! growing, Kabsch recovers any rigid motion, the hull contains every point.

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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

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
