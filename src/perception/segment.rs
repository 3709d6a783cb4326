//! `segment`: an observation to spatial units (paper Sec. IV, DESIGN section 4 steps 1-2).

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::observation::Observation;

use super::cloud::check_observation;
use super::cluster::ClusterParams;
use super::crop::{CropParams, crop, strided_points};
use super::error::PerceptionError;
use super::organised::{Organised, organised_clusters};
use super::plane::{Plane, PlaneParams, fit_plane};
use super::units::{SceneState, SpatialUnit, UnitId};

/// Where the table plane comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlaneSource {
    /// The known plane z = 0 of the table frame when the observation has a camera pose,
    /// otherwise a RANSAC fit.
    Auto,
    /// Always fit with RANSAC (in the camera frame).
    Fit,
    /// Always the plane z = 0 of the camera pose; an observation without one is an error.
    Known,
}

/// Parameters of [`segment`].
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentParams {
    /// Known plane or fit.
    pub plane_source: PlaneSource,
    /// RANSAC parameters. Its `axis` is in the camera frame: by default the camera's up
    /// (-y), so a wall facing the camera is never taken for the table.
    pub plane: PlaneParams,
    /// Euclidean clustering parameters.
    pub cluster: ClusterParams,
    /// Points lower than this above the table are table (metres); defaults to the plane
    /// threshold.
    pub min_height: f32,
    /// Points higher than this above the table are outside the workspace.
    pub max_height: f32,
    /// Points farther than this from the camera are outside the workspace.
    pub max_range: f32,
    /// Optional table-frame box `[x_min, y_min, x_max, y_max]` of the workspace.
    pub workspace: Option<[f32; 4]>,
    /// A cluster whose footprint is longer than this (metres) is scene structure, such as
    /// the foot of a wall, not a pile.
    pub max_unit_extent: f64,
    /// The plane is fitted on at most this many evenly strided points.
    pub fit_points: usize,
}

impl Default for SegmentParams {
    fn default() -> Self {
        SegmentParams {
            plane_source: PlaneSource::Auto,
            plane: PlaneParams {
                axis: Some(Vector3::new(0.0, -1.0, 0.0)),
                max_tilt_deg: 60.0,
                ..PlaneParams::default()
            },
            cluster: ClusterParams::default(),
            min_height: 0.01,
            max_height: 0.5,
            max_range: 3.0,
            workspace: None,
            max_unit_extent: 0.6,
            fit_points: 40_000,
        }
    }
}

/// Back-projects `obs`, finds and removes the table, crops to the workspace and clusters
/// the rest into spatial units (ids in order of their first pixel).
///
/// An observation with no valid depth and a known plane gives a scene without units; one
/// where no table plane can be fitted gives [`PerceptionError::NoTable`].
pub fn segment(obs: &Observation, params: &SegmentParams) -> Result<SceneState, PerceptionError> {
    check_observation(obs)?;
    let (plane, table_from_camera) = table(obs, params)?;
    let kept = crop(obs, &table_from_camera, &params.crop());
    let organised = Organised {
        points: &kept.cloud.points,
        pixels: &kept.cloud.pixels,
        intrinsics: &obs.intrinsics,
        min_depth: kept.min_depth,
    };
    let mut units = Vec::new();
    let mut labels = vec![u32::MAX; obs.depth.len()];
    for members in organised_clusters(&organised, &params.cluster) {
        let id = UnitId(units.len() as u32);
        let Some(unit) = SpatialUnit::from_cloud(id, kept.cloud.select(&members)) else {
            continue;
        };
        if extent(&unit) > params.max_unit_extent {
            continue;
        }
        for &px in &unit.cloud.pixels {
            labels[px as usize] = id.0;
        }
        units.push(unit);
    }
    Ok(SceneState {
        units,
        table_from_camera,
        plane,
        labels,
    })
}

impl SegmentParams {
    /// The crop part of the parameters.
    pub fn crop(&self) -> CropParams {
        CropParams {
            min_height: self.min_height,
            max_height: self.max_height,
            max_range: self.max_range,
            workspace: self.workspace,
        }
    }
}

/// Longest side of the footprint's axis-aligned box.
fn extent(u: &SpatialUnit) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &u.footprint {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (hi[0] - lo[0]).max(hi[1] - lo[1])
}

/// The table plane (camera frame) and the camera-to-table transform.
///
/// The plane is fitted and refined on an evenly strided subset of the valid pixels: the
/// inlier test itself is the height crop, so nothing needs every point's plane distance.
pub fn table(
    obs: &Observation,
    params: &SegmentParams,
) -> Result<(Plane, Isometry3<f64>), PerceptionError> {
    let known = match params.plane_source {
        PlaneSource::Fit => None,
        PlaneSource::Auto => obs.camera_pose,
        PlaneSource::Known => Some(obs.camera_pose.ok_or_else(|| {
            PerceptionError::NoTable("a known plane needs the camera pose".into())
        })?),
    };
    if let Some(pose) = known {
        // The table plane z = 0 expressed in the camera frame.
        let inv = pose.inverse();
        let normal = (inv.rotation * Vector3::z()).cast::<f32>();
        let origin = (inv * Point3::origin()).cast::<f32>();
        let plane = Plane {
            normal,
            d: -normal.dot(&origin.coords),
        };
        return Ok((plane, pose));
    }
    let camera = strided_points(obs, params.fit_points);
    let (plane, _) = fit_plane(&camera, &params.plane).ok_or_else(|| {
        PerceptionError::NoTable(format!(
            "no plane within {:.0} degrees of the camera's up axis among {} valid points",
            params.plane.max_tilt_deg,
            camera.len()
        ))
    })?;
    let plane = plane.facing(&Point3::origin());
    Ok((plane, frame_of(&plane)))
}

/// A table frame for a fitted plane: z along the normal, x along the camera's x projected
/// on the plane, origin below the camera.
pub fn frame_of(plane: &Plane) -> Isometry3<f64> {
    let n = plane.normal.cast::<f64>();
    let ex = Vector3::x();
    let x = (ex - n * n.dot(&ex))
        .try_normalize(1e-9)
        .unwrap_or_else(|| {
            let ey = Vector3::y();
            (ey - n * n.dot(&ey)).normalize()
        });
    let y = n.cross(&x);
    // Rows x, y, n: camera coordinates to table coordinates.
    let r = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_rows(&[
        x.transpose(),
        y.transpose(),
        n.transpose(),
    ]));
    let origin = -n * f64::from(plane.d);
    let rot = UnitQuaternion::from_rotation_matrix(&r);
    Isometry3::from_parts(Translation3::from(-(rot * origin)), rot)
}
