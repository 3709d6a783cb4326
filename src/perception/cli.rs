//! Library side of `pile perceive` and `pile compare`: each returns the text or JSON to
//! print; `src/main.rs` only parses the arguments.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::{Value, json};

use super::error::PerceptionError;
use super::evaluate::{Candidate, EvaluateParams, Evidence, Target, View, evaluate};
use super::io::load_observation;
use super::likelihood::LikelihoodModel;
use super::segment::{SegmentParams, segment};
use super::units::{SceneState, UnitId};
use crate::observation::Observation;

/// `pile perceive INPUT [--json] [--out overlay.png]`: the spatial units of one observation,
/// and optionally a PNG with each unit coloured.
pub fn perceive(
    input: &Path,
    json: bool,
    overlay_out: Option<&Path>,
) -> Result<String, PerceptionError> {
    let obs = load_observation(input)?;
    perceive_observation(&obs, &input.display().to_string(), json, overlay_out)
}

/// [`perceive`] on an observation already read; `name` says where it came from.
pub fn perceive_observation(
    obs: &Observation,
    name: &str,
    json: bool,
    overlay_out: Option<&Path>,
) -> Result<String, PerceptionError> {
    let scene = segment(obs, &SegmentParams::default())?;
    if let Some(out) = overlay_out {
        write_overlay(obs, &scene, out)?;
    }
    let units: Vec<Value> = scene
        .units
        .iter()
        .map(|u| {
            json!({
                "id": u.id.0,
                "points": u.point_count(),
                "centroid": [u.centroid.x, u.centroid.y, u.centroid.z],
                "footprint_area": u.footprint_area,
                "height": u.height,
            })
        })
        .collect();
    if json {
        return Ok(json!({ "units": units }).to_string());
    }
    let mut s = format!("{name}: {} spatial units\n", scene.units.len());
    for u in &scene.units {
        let c = u.centroid;
        let _ = writeln!(
            s,
            "  unit {:>2}: {:>6} points  centroid ({:.3}, {:.3}, {:.3}) m  footprint {:.4} m2  height {:.3} m",
            u.id.0,
            u.point_count(),
            c.x,
            c.y,
            c.z,
            u.footprint_area,
            u.height
        );
    }
    Ok(s)
}

/// Parses `all` or a unit id.
pub fn parse_target(s: &str) -> Result<Target, PerceptionError> {
    if s == "all" {
        return Ok(Target::All);
    }
    s.parse::<u32>()
        .map(|id| Target::Unit(UnitId(id)))
        .map_err(|_| {
            PerceptionError::BadObservation(format!("target must be `all` or a unit id, not `{s}`"))
        })
}

/// `pile compare BEFORE AFTER [--target ID|all] [--json]`: topology, candidate transforms,
/// the best one, its motion class and the single-push likelihood ratio (shipped model).
pub fn compare(
    before: &Path,
    after: &Path,
    target: Target,
    json: bool,
) -> Result<String, PerceptionError> {
    let (bo, ao) = (load_observation(before)?, load_observation(after)?);
    compare_observations(&bo, &ao, target, json)
}

/// [`compare`] on observations already read.
pub fn compare_observations(
    bo: &Observation,
    ao: &Observation,
    target: Target,
    json: bool,
) -> Result<String, PerceptionError> {
    let params = SegmentParams::default();
    // `all` needs no table; a unit target does.
    let scenes = match target {
        Target::All => None,
        Target::Unit(_) => Some((segment(bo, &params)?, segment(ao, &params)?)),
    };
    let empty = SceneState {
        units: Vec::new(),
        table_from_camera: nalgebra::Isometry3::identity(),
        plane: super::plane::Plane {
            normal: nalgebra::Vector3::z(),
            d: 0.0,
        },
        labels: Vec::new(),
    };
    let (bs, as_) = scenes.as_ref().map_or((&empty, &empty), |(b, a)| (b, a));
    let ev = evaluate(
        View {
            observation: bo,
            scene: bs,
        },
        View {
            observation: ao,
            scene: as_,
        },
        target,
        &EvaluateParams::default(),
    )?;
    Ok(report(&ev, &LikelihoodModel::shipped(), json))
}

fn candidate_json(c: &Candidate, ev: &Evidence) -> Value {
    let t = c.transform.translation.vector;
    let shift = ev.centroid.map(|p| (c.transform * p - p).norm());
    json!({
        "translation": [t.x, t.y, t.z],
        "rotation_deg": c.transform.rotation.angle().to_degrees(),
        "centroid_shift": shift,
        "inliers": c.inliers,
        "match_fraction": c.match_fraction,
    })
}

/// Renders evidence as text or JSON.
pub fn report(ev: &Evidence, model: &LikelihoodModel, json: bool) -> String {
    let assessed = model.assess(ev);
    if json {
        return json!({
            "topology": ev.topology.name(),
            "transforms": ev.candidates.iter().map(|c| candidate_json(c, ev)).collect::<Vec<_>>(),
            "best": ev.best().map(|c| candidate_json(c, ev)),
            "motion_class": assessed.map(|(m, _)| m),
            "likelihood_ratio": assessed.map(|(_, r)| r),
            "features": ev.features.0,
            "correspondences": ev.features.1,
            "image_motion_px": ev.image_motion_px,
            "tracked_motion_px": ev.tracked_motion_px,
            "round_radius": ev.round,
        })
        .to_string();
    }
    let mut s = format!("topology: {}\n", ev.topology.name());
    if let Some(r) = ev.round {
        let _ = writeln!(
            s,
            "round: one ball of radius {:.1} cm before and after, matched by shape alone",
            r * 100.0
        );
    }
    let _ = writeln!(
        s,
        "features: {} corners, {} correspondences; image motion: tracked median {}, best transform mean {}",
        ev.features.0,
        ev.features.1,
        ev.tracked_motion_px
            .map_or("-".into(), |m| format!("{m:.1} px")),
        ev.image_motion_px
            .map_or("-".into(), |m| format!("{m:.1} px"))
    );
    for (i, c) in ev.candidates.iter().enumerate() {
        let t = c.transform.translation.vector;
        let _ = writeln!(
            s,
            "  transform {i}: translation ({:.4}, {:.4}, {:.4}) m, rotation {:.2} deg, {} inliers, match {:.3}{}",
            t.x,
            t.y,
            t.z,
            c.transform.rotation.angle().to_degrees(),
            c.inliers,
            c.match_fraction,
            if ev.best == Some(i) { "  <- best" } else { "" }
        );
    }
    match assessed {
        Some((m, r)) => {
            let _ = writeln!(
                s,
                "motion class: {m:?}; single-push likelihood ratio {r:.3}"
            );
        }
        None => s.push_str("no evidence\n"),
    }
    s
}

/// Writes the observation darkened, with each unit in a distinct colour.
pub fn write_overlay(
    obs: &Observation,
    scene: &SceneState,
    out: &Path,
) -> Result<(), PerceptionError> {
    const PALETTE: [[u8; 3]; 8] = [
        [230, 25, 75],
        [60, 180, 75],
        [255, 225, 25],
        [0, 130, 200],
        [245, 130, 48],
        [145, 30, 180],
        [70, 240, 240],
        [240, 50, 230],
    ];
    let k = obs.intrinsics;
    let mut img = image::RgbImage::new(k.width, k.height);
    for (i, px) in img.pixels_mut().enumerate() {
        let c = obs.rgb[i];
        px.0 = match scene.labels.get(i) {
            Some(&l) if l != u32::MAX => PALETTE[l as usize % PALETTE.len()],
            _ => c.map(|x| x / 3),
        };
    }
    crate::output::save_png(out, &img, &[])
        .map_err(|e| PerceptionError::bad_file(out, format!("cannot write the overlay: {e}")))
}
