//! `evaluate`: the evidence a before/after pair gives about the pushed target (paper
//! Sec. V-B/C, DESIGN section 4 steps 3-6).

use nalgebra::{Isometry3, Point3};

use crate::observation::Observation;

use super::cloud::{Cloud, check_observation};
use super::dense::{AfterView, DenseParams, PreparedAfter, dense_match_beating, subsample};
use super::error::PerceptionError;
use super::features::{FeatureParams, track};
use super::matching::{MatchParams, Topology, match_target};
use super::refine::refine;
use super::rigid::{RigidParams, cascaded_ransac};
use super::shape::{ShapeParams, shape_candidates};
use super::sphere::{RoundParams, resting_ball};
use super::units::{SceneState, UnitId};
use super::visibility::camera_normals;

/// One observation and its segmentation.
#[derive(Debug, Clone, Copy)]
pub struct View<'a> {
    /// The RGB-D frame.
    pub observation: &'a Observation,
    /// Its spatial units.
    pub scene: &'a SceneState,
}

/// What is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Every valid point of the observation is one unit (measures scene or camera motion;
    /// evaluated in the camera frame).
    All,
    /// One spatial unit of the before scene (evaluated in its table frame).
    Unit(UnitId),
}

/// Which candidate generator to use (the strategy language's `perception` clause).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Module {
    /// Harris corners, Lucas-Kanade flow and cascaded RANSAC (Sec. V-C).
    Sparse,
    /// Centroid and principal-axes alignment with random perturbations (Sec. VI-D).
    Shape,
}

/// Where a candidate motion came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// Sparse correspondences and cascaded RANSAC.
    Sparse,
    /// Shape-based alignment.
    Shape,
    /// The best of the others, refined by ICP steps ([`super::refine`]).
    Refined,
}

/// When [`Module::Sparse`] also evaluates the shape-based candidates; the best of both is
/// kept.
///
/// The default is `WhenNone`: on the training piles, adding shape candidates below a match
/// of 0.9 or 0.95 raised multi-item matches (median 0.81 to 0.87) as well as single ones, at
/// three times the cost; in the loop on the design heaps it saved pushes but lowered the
/// singulation rate (see `docs/evidence.md`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ShapeFallback {
    /// Sparse candidates only (the paper).
    Never,
    /// When the sparse module finds no candidate (textureless and tiny items).
    #[default]
    WhenNone,
    /// When the sparse module finds none or its best match fraction is below this.
    Below(f64),
}

/// Parameters of [`evaluate`].
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluateParams {
    /// Candidate generator.
    pub module: Module,
    /// Unit matching.
    pub matching: MatchParams,
    /// Corners and flow.
    pub features: FeatureParams,
    /// Cascaded RANSAC.
    pub rigid: RigidParams,
    /// Shape-based candidates.
    pub shape: ShapeParams,
    /// Dense match.
    pub dense: DenseParams,
    /// A target with fewer points gives no evidence.
    pub min_target_points: usize,
    /// When the sparse module adds the shape module's candidates (never for an unmoved
    /// target); default [`ShapeFallback::WhenNone`].
    pub shape_fallback: ShapeFallback,
    /// ICP steps that refine the best candidate of a moved unit (0 = none, the paper).
    pub refine: usize,
    /// When a target that is one resting ball before and after is matched by shape alone.
    pub round: RoundParams,
    /// Stop a candidate's dense match as soon as it cannot beat the best one before it
    /// (`Candidate::stopped`): the same best candidate and evidence for less work. Off by
    /// default, so that `pile compare` reports every candidate's own fraction; the loop
    /// turns it on.
    pub stop_losers: bool,
    /// Candidate motions that turn the unit by more than this (degrees) are not evaluated,
    /// except for a resting ball, which rolls. A push of a few centimetres turns no unit
    /// over or around; such candidates came mostly from the shape module's principal-axes
    /// alignments, and they let the two parts of a pair that a push had parted match through
    /// a half-turn (`docs/results.md`, issue 12). 180 evaluates every candidate.
    pub max_turn_deg: f64,
}

impl Default for EvaluateParams {
    fn default() -> Self {
        EvaluateParams {
            module: Module::Sparse,
            matching: MatchParams::default(),
            features: FeatureParams::default(),
            rigid: RigidParams::default(),
            shape: ShapeParams::default(),
            dense: DenseParams::default(),
            min_target_points: 20,
            shape_fallback: ShapeFallback::default(),
            refine: 3,
            round: RoundParams::default(),
            stop_losers: false,
            max_turn_deg: 90.0,
        }
    }
}

/// A candidate motion with its sparse and dense support.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Maps before-points of the target to after-points (evaluation frame).
    pub transform: Isometry3<f64>,
    /// Supporting sparse correspondences (0 for shape-based candidates).
    pub inliers: usize,
    /// Dense colour-aware match fraction in [0, 1], over the points the after view can see
    /// when [`super::visibility::VisibilityParams::enabled`].
    pub match_fraction: f64,
    /// The paper's fraction: matched over every evaluated before-point.
    pub plain_fraction: f64,
    /// Evaluated before-points the after view can see under this motion.
    pub visible: usize,
    /// Which module proposed it.
    pub source: Source,
    /// Its match stopped early, as soon as it could not beat the best candidate before it
    /// ([`EvaluateParams::stop_losers`]): it is never the best, and its fractions are that
    /// best's (an upper bound of its own), its `visible` 0.
    pub stopped: bool,
}

/// The evidence of one action on its target.
#[derive(Debug, Clone, PartialEq)]
pub struct Evidence {
    /// Unit matching outcome.
    pub topology: Topology,
    /// Candidate motions in the order they were generated.
    pub candidates: Vec<Candidate>,
    /// Index in `candidates` of the best (highest match fraction); `None` = no evidence.
    pub best: Option<usize>,
    /// Target centroid before, evaluation frame.
    pub centroid: Option<Point3<f64>>,
    /// Corners found in the target, and those tracked to a 3-D correspondence.
    pub features: (usize, usize),
    /// Median image motion of the tracked corners, pixels.
    pub tracked_motion_px: Option<f64>,
    /// Mean image motion of the target's points under the best transform, pixels.
    pub image_motion_px: Option<f64>,
    /// Before-points the dense match evaluated (after subsampling).
    pub dense_points: usize,
    /// Camera resolution `[width, height]` of the pair (selects the likelihood model fitted
    /// at it, see [`super::LikelihoodModel::for_resolution`]); `None` without evaluation.
    pub resolution: Option<[u32; 2]>,
    /// The radius of the ball the target is, before and after, when the dense match left
    /// out its colour test (see [`EvaluateParams::round`]).
    pub round: Option<f64>,
}

impl Evidence {
    /// The best candidate, if any.
    pub fn best(&self) -> Option<&Candidate> {
        self.best.map(|i| &self.candidates[i])
    }

    /// How far the best transform moves the target's centroid (metres): the motion
    /// magnitude that selects the likelihood model's motion class.
    pub fn translation(&self) -> Option<f64> {
        let (b, c) = (self.best()?, self.centroid?);
        Some((b.transform * c - c).norm())
    }

    /// Rotation angle of the best transform in degrees.
    pub fn rotation_deg(&self) -> Option<f64> {
        Some(self.best()?.transform.rotation.angle().to_degrees())
    }

    /// How many candidates came from `source`.
    pub fn candidates_from(&self, source: Source) -> usize {
        self.candidates
            .iter()
            .filter(|c| c.source == source)
            .count()
    }

    /// No evidence: the topology alone.
    pub fn none(topology: Topology) -> Evidence {
        Evidence {
            topology,
            candidates: Vec::new(),
            best: None,
            centroid: None,
            features: (0, 0),
            tracked_motion_px: None,
            image_motion_px: None,
            dense_points: 0,
            resolution: None,
            round: None,
        }
    }
}

/// Evaluates the action between `before` and `after` on `target`.
///
/// Returns "no evidence" (`best == None`) for a reset topology, an empty target, or when
/// no candidate motion can be generated; errors only for inconsistent input.
pub fn evaluate(
    before: View<'_>,
    after: View<'_>,
    target: Target,
    params: &EvaluateParams,
) -> Result<Evidence, PerceptionError> {
    check_observation(before.observation)?;
    check_observation(after.observation)?;
    let (kb, ka) = (before.observation.intrinsics, after.observation.intrinsics);
    if (kb.width, kb.height) != (ka.width, ka.height) {
        return Err(PerceptionError::BadObservation(format!(
            "before is {}x{} but after is {}x{}",
            kb.width, kb.height, ka.width, ka.height
        )));
    }
    let (bo, ao) = (before.observation, after.observation);
    // Evaluation frame, target cloud, target pixels and after mask.
    let (topology, eval_from_before, eval_from_after, cloud, mask, occluders, round) = match target
    {
        Target::All => {
            let c = Cloud::from_observation(bo);
            (
                Topology::Scene,
                Isometry3::identity(),
                Isometry3::identity(),
                c,
                None,
                None,
                None,
            )
        }
        Target::Unit(id) => {
            check_scene(bo, before.scene, "before")?;
            check_scene(ao, after.scene, "after")?;
            let unit = before
                .scene
                .unit(id)
                .ok_or(PerceptionError::NoSuchUnit(id.0))?;
            let topo = match_target((bo, before.scene), (ao, after.scene), id, &params.matching);
            let Some(a) = topo.after_unit() else {
                return Ok(Evidence::none(topo));
            };
            let eb = before.scene.table_from_camera;
            // A static camera without a known pose: one table frame for both frames.
            let ea = match (bo.camera_pose, ao.camera_pose) {
                (Some(_), Some(_)) => after.scene.table_from_camera,
                _ => eb,
            };
            let after_unit = after.scene.unit(a);
            let mut m = vec![false; ao.depth.len()];
            if let Some(u) = after_unit {
                for &px in &u.cloud.pixels {
                    m[px as usize] = true;
                }
            }
            // Another unit can hide the target; the table cannot (a point under it is wrong).
            let o: Vec<bool> = after
                .scene
                .labels
                .iter()
                .map(|&l| l != u32::MAX && l != a.0)
                .collect();
            // One ball before and after: it rolled, and its texture turned with it.
            let round = resting_ball(&unit.cloud.points, &params.round).filter(|_| {
                after_unit.is_some_and(|u| resting_ball(&u.cloud.points, &params.round).is_some())
            });
            (topo, eb, ea, unit.cloud.clone(), Some(m), Some(o), round)
        }
    };
    let mut ev = Evidence::none(topology);
    ev.resolution = Some([kb.width, kb.height]);
    ev.round = round.map(|f| f.radius);
    ev.centroid = cloud.centroid();
    if cloud.len() < params.min_target_points.max(3) {
        return Ok(ev);
    }
    let view = AfterView {
        observation: ao,
        eval_from_camera: eval_from_after,
        mask: mask.as_deref(),
        occluders: occluders.as_deref(),
    };
    // Built at the first candidate: most pushes of the sparse module find few or none.
    let prepared = std::cell::OnceCell::new();
    let shape = |ev: &Evidence| -> Vec<(Isometry3<f64>, usize, Source)> {
        let after_cloud = match target {
            Target::All => Cloud::from_observation(ao),
            Target::Unit(_) => after
                .scene
                .unit(ev.topology.after_unit().unwrap_or(UnitId(u32::MAX)))
                .map(|u| Cloud::from_pixels(ao, &u.cloud.pixels, &eval_from_after))
                .unwrap_or_default(),
        };
        shape_candidates(&cloud, &after_cloud, &params.shape)
            .into_iter()
            .map(|t| (t, 0, Source::Shape))
            .collect()
    };
    let transforms: Vec<(Isometry3<f64>, usize, Source)> = match params.module {
        Module::Sparse => {
            let t = track(bo, ao, &cloud.pixels, mask.as_deref(), &params.features)?;
            ev.features = (t.corners, t.correspondences.len());
            ev.tracked_motion_px = t.median_motion_px;
            let corr: Vec<_> = t
                .correspondences
                .iter()
                .map(|c| super::rigid::Correspondence {
                    before: eval_from_before * c.before,
                    after: eval_from_after * c.after,
                })
                .collect();
            cascaded_ransac(&corr, &params.rigid)
                .into_iter()
                .map(|c| (c.transform, c.inliers, Source::Sparse))
                .collect()
        }
        Module::Shape => shape(&ev),
    };
    let sample = subsample(&cloud, params.dense.max_points);
    ev.dense_points = sample.len();
    // The whole observation as the unit (a camera or scene motion): nothing else can hide
    // it, and two unrelated scenes must not "match" over what they happen to hide; the
    // paper's fraction.
    let mut dense_params = params.dense.clone();
    if target == Target::All {
        dense_params.visibility.enabled = false;
    }
    // A ball's texture turns as it rolls, and a speckle as fine as the match radius fails
    // the colour test under even its true motion (docs/evidence.md); its shape does not.
    if round.is_some() {
        dense_params = dense_params.without_colour();
    }
    let dense_params = &dense_params;
    // Normals of the before view, evaluation frame, for the facing test.
    let normals = dense_params.visibility.enabled.then(|| {
        let r = eval_from_before.rotation.cast::<f32>();
        camera_normals(bo, &sample.pixels, &params.dense.visibility)
            .into_iter()
            .map(|n| r * n)
            .collect::<Vec<_>>()
    });
    // A ball rolls, so any turn is possible for it.
    let max_turn = match round {
        Some(_) => f64::INFINITY,
        None => params.max_turn_deg.to_radians(),
    };
    let run = |ev: &mut Evidence, transforms: Vec<(Isometry3<f64>, usize, Source)>| {
        let plausible = transforms
            .into_iter()
            .filter(|(t, _, _)| t.rotation.angle() <= max_turn);
        for (transform, inliers, source) in plausible {
            let prepared = prepared.get_or_init(|| PreparedAfter::new(view));
            // A candidate that cannot beat the best before it stops early (the earlier of
            // equals is kept, so the best is the same as with every match in full).
            let beat = match (params.stop_losers, ev.best()) {
                (true, Some(b)) => b.match_fraction,
                _ => f64::NEG_INFINITY,
            };
            let m = dense_match_beating(
                &sample,
                normals.as_deref(),
                &transform,
                prepared,
                dense_params,
                beat,
            );
            // The best is the candidate with the highest match fraction; among equals the
            // earlier (better supported, or sparse before shape).
            if let Some(m) = &m
                && ev
                    .best()
                    .is_none_or(|b| m.fraction.total_cmp(&b.match_fraction).is_gt())
            {
                ev.best = Some(ev.candidates.len());
            }
            // A stopped match reports the fraction it could not beat (see `Candidate::stopped`).
            let (match_fraction, plain_fraction, visible) =
                m.as_ref().map_or((beat, beat, 0), |m| {
                    (m.fraction, m.plain_fraction, m.visible)
                });
            ev.candidates.push(Candidate {
                transform,
                inliers,
                match_fraction,
                plain_fraction,
                visible,
                source,
                stopped: m.is_none(),
            });
        }
    };
    run(&mut ev, transforms);
    // An unmoved target is no evidence whatever the motion (see `LikelihoodModel::assess`):
    // no shape candidates for it.
    let moved = !matches!(ev.topology, Topology::Unmoved { .. });
    if params.module == Module::Sparse && moved {
        let best = ev.best().map(|b| b.match_fraction);
        let more = match params.shape_fallback {
            ShapeFallback::Never => false,
            ShapeFallback::WhenNone => best.is_none(),
            ShapeFallback::Below(f) => best.is_none_or(|b| b < f),
        };
        if more {
            let extra = shape(&ev);
            run(&mut ev, extra);
        }
    }
    // The best motion, refined: kept as one more candidate, so it counts only when it
    // matches better.
    let unit = matches!(target, Target::Unit(_));
    if let Some(best) = ev
        .best()
        .filter(|b| unit && moved && b.match_fraction < 1.0)
    {
        let (start, inliers) = (best.transform, best.inliers);
        let prepared = prepared.get_or_init(|| PreparedAfter::new(view));
        if let Some(t) = refine(&sample, &start, prepared, dense_params, params.refine) {
            run(&mut ev, vec![(t, inliers, Source::Refined)]);
        }
    }
    ev.image_motion_px = ev.best().and_then(|b| {
        image_motion(
            &sample,
            &b.transform,
            &eval_from_before,
            &eval_from_after,
            bo,
            ao,
        )
    });
    Ok(ev)
}

/// Mean pixel displacement of `points` (evaluation frame) between where the before camera
/// saw them and where the after camera sees them moved by `t`.
fn image_motion(
    points: &Cloud,
    t: &Isometry3<f64>,
    eval_from_before: &Isometry3<f64>,
    eval_from_after: &Isometry3<f64>,
    bo: &Observation,
    ao: &Observation,
) -> Option<f64> {
    let (cb, ca) = (eval_from_before.inverse(), eval_from_after.inverse());
    let (mut sum, mut n) = (0.0, 0usize);
    for p in &points.points {
        let p = p.cast::<f64>();
        let (Some(u0), Some(u1)) = (
            bo.intrinsics.project(&(cb * p)),
            ao.intrinsics.project(&(ca * (t * p))),
        ) else {
            continue;
        };
        sum += ((u1.0 - u0.0).powi(2) + (u1.1 - u0.1).powi(2)).sqrt();
        n += 1;
    }
    (n > 0).then(|| sum / n as f64)
}

/// A scene must come from an observation of its size: labels per pixel, unit pixels inside.
fn check_scene(obs: &Observation, scene: &SceneState, which: &str) -> Result<(), PerceptionError> {
    let n = obs.depth.len();
    let inside = scene
        .units
        .iter()
        .all(|u| u.cloud.pixels.iter().all(|&p| (p as usize) < n));
    if scene.labels.len() != n || !inside {
        return Err(PerceptionError::BadObservation(format!(
            "the {which} scene was not segmented from an observation of {n} pixels"
        )));
    }
    Ok(())
}
