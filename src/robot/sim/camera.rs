//! The Kinect-like head camera: pose, projection and the parallel ray-cast renderer.
//!
//! Each pixel's ray is tested analytically against the table and floor planes and, through
//! per-item BVHs (parry `TriMesh`), against the items whose bounding sphere it enters and
//! whose silhouette's columns of the row contain it (`silhouette.rs`).
//! Colour comes from the item's texture or pattern in its own frame, Lambert shaded; depth
//! gets the Kinect v1 noise model. Rows render in parallel with rayon; every random number
//! is a hash of (seed, frame, pixel), so frames are identical byte for byte.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d::query::{Ray, RayCast};
use rapier3d::prelude::{Pose, Rotation, Vector};
use rayon::prelude::*;

use super::material::albedo;
use super::mesh::RenderMesh;
use super::noise;
use super::scene::CameraSpec;
use super::silhouette::Spans;
use super::truth::InstanceImage;
use super::world::{FLOOR_Z, SimWorld, TABLE_X, TABLE_Y};
use crate::observation::{Intrinsics, Observation};

/// Camera model and placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Pinhole model (Kinect v1 by default).
    pub intrinsics: Intrinsics,
    /// Camera-to-table transform (optical frame: x right, y down, z forward).
    pub pose: Pose,
    /// Whether to add depth noise, quantisation and dropouts.
    pub noise: bool,
}

/// Distance of the Kinect's IR projector from the depth camera along the camera's x axis.
const PROJECTOR_BASELINE: f32 = 0.075;
/// Direction towards the light (unit): above the table, a little behind the camera.
const LIGHT: Vector = Vector::new(-0.350_878, 0.250_627, 0.902_258);
const TABLE_RGB: [f32; 3] = [0.80, 0.76, 0.68];
const FLOOR_RGB: [f32; 3] = [0.30, 0.30, 0.32];

impl Camera {
    /// A PR2-like head camera: behind the table's -x edge, looking down at `spec.target`.
    pub fn from_spec(spec: &CameraSpec) -> Camera {
        let el = (spec.elevation_deg as f32).to_radians();
        let target = Vector::new(spec.target[0] as f32, spec.target[1] as f32, 0.0);
        let forward = Vector::new(el.cos(), 0.0, -el.sin());
        let eye = target - forward * spec.distance as f32;
        let intrinsics = Intrinsics::KINECT_V1.downscaled(spec.downscale.max(1));
        Camera::looking(eye, target, intrinsics, spec.noise)
    }

    /// A camera at `eye` looking at `target` with the table's z axis as up.
    pub fn looking(eye: Vector, target: Vector, intrinsics: Intrinsics, noise: bool) -> Camera {
        let forward = (target - eye).normalize();
        let right = forward.cross(Vector::Z).normalize();
        let down = forward.cross(right);
        let rot = Rotation::from_mat3(&rapier3d::glamx::Mat3::from_cols(right, down, forward));
        Camera {
            intrinsics,
            pose: Pose::from_parts(eye, rot),
            noise,
        }
    }

    /// The camera pose as the nalgebra isometry of [`Observation::camera_pose`].
    pub fn isometry(&self) -> Isometry3<f64> {
        let m = rapier3d::glamx::Mat3::from_quat(self.pose.rotation);
        let cols = m.to_cols_array().map(f64::from);
        let r = Matrix3::from_column_slice(&cols);
        let t = self.pose.translation;
        Isometry3::from_parts(
            Translation3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
        )
    }

    /// Projects a table-frame point to pixel coordinates, `None` behind the camera.
    pub fn project(&self, p: Vector) -> Option<(f64, f64)> {
        let c = self.pose.inverse_transform_point(p);
        self.intrinsics
            .project(&Point3::new(f64::from(c.x), f64::from(c.y), f64::from(c.z)))
    }

    /// True if the table-frame point projects inside the image.
    pub fn sees(&self, p: Vector) -> bool {
        self.project(p).is_some_and(|(u, v)| {
            u >= 0.0
                && v >= 0.0
                && u < f64::from(self.intrinsics.width)
                && v < f64::from(self.intrinsics.height)
        })
    }
}

/// An item prepared for one frame: its pose and its bounding sphere on the screen.
struct Visible<'a> {
    id: u16,
    pose: Pose,
    inverse: Pose,
    mesh: &'a RenderMesh,
    look: &'a super::scene::Look,
    reach: Reach<'a>,
}

/// Where on the image an item at one pose can be met by a camera or projector ray: its
/// bounding sphere and its silhouette's columns per row (`spans`; `None`: every column of
/// the sphere's rectangle). Shared by the renderer and by the cache's test of what an item
/// that moved can have changed.
#[derive(Debug, Clone, Copy)]
struct Reach<'a> {
    bound: Bound,
    spans: Option<&'a Spans>,
}

impl<'a> Reach<'a> {
    fn new(cam: &Camera, mesh: &RenderMesh, pose: &Pose, spans: Option<&'a Spans>) -> Self {
        Reach {
            bound: Bound::new(cam, mesh, pose),
            spans,
        }
    }

    /// The columns of row `v` the item can cover, `None` when it covers none.
    fn columns(&self, v: usize) -> Option<[i64; 2]> {
        if !self.bound.in_row(v as i64) {
            return None;
        }
        match self.spans {
            Some(spans) => spans.row(v),
            None => Some([self.bound.rect[0], self.bound.rect[2]]),
        }
    }

    /// Where the camera ray of column `u` (direction `dir`) enters the item's sphere, when
    /// the ray can meet the item (`columns`: of the ray's row).
    fn entry(&self, columns: [i64; 2], u: i64, origin: Vector, dir: Vector) -> Option<f32> {
        if u < columns[0] || u > columns[1] {
            return None;
        }
        self.bound.entry(origin, dir)
    }

    /// Whether the item can block the projector ray (from `start` along `d`) of the hit at
    /// `depth` in column `u` (`columns`: of the hit's row).
    fn on_shadow_ray(
        &self,
        columns: [i64; 2],
        (u, depth): (i64, f32),
        fx_baseline: f64,
        (start, d): (Vector, Vector),
    ) -> bool {
        // The projector ray runs along this row towards larger columns, nearer and nearer
        // the camera (silhouette.rs).
        columns[1] >= u
            && self
                .spans
                .is_none_or(|s| s.may_shadow(columns, u, depth, fx_baseline))
            && self.bound.on_shadow_ray(start, d)
    }
}

/// Renders the world from its camera: the observation and the instance-id ground truth.
pub fn render(world: &SimWorld, frame: u64) -> (Observation, InstanceImage) {
    render_cached(world, &mut RenderCache::default(), frame)
}

/// What a pixel's ray found before the sensor's noise: kept from frame to frame by
/// [`RenderCache`].
#[derive(Debug, Clone, Copy)]
struct Traced {
    /// Depth of the hit (`f32::MAX`: nothing).
    best: f32,
    /// |cos| of the angle between the surface normal and the ray.
    cos_inc: f32,
    /// The depth noise's standard deviation there (m): a function of the hit alone, so
    /// kept with it rather than computed again for every frame.
    sigma: f64,
    rgb: [u8; 3],
    id: u16,
    /// Whether the projector's view of the hit is blocked: 0 not yet known, 1 no, 2 yes.
    shadow: u8,
}

/// The previous frame's rays, so that a frame recasts only the pixels an item that moved
/// since can reach: after a push most of the pile sleeps and most rays would find what they
/// found before. The noise is drawn afresh for every frame from the cached hits, so a frame
/// is the same byte for byte as one rendered without the cache (a test checks it).
#[derive(Debug, Clone, Default)]
pub struct RenderCache {
    camera: Option<Camera>,
    /// Pose of every item of the world at the cached frame.
    poses: Vec<Pose>,
    pixels: Vec<Traced>,
    /// Pixels recast in the last frame.
    recast: usize,
    /// Silhouette spans of every item at its cached pose (`None` inside: not projectable).
    spans: Vec<Option<Spans>>,
}

impl RenderCache {
    /// How many pixels the last frame recast (all of them when nothing could be reused).
    pub fn recast(&self) -> usize {
        self.recast
    }
}

/// An item's bounding sphere and screen rectangle at one pose.
#[derive(Debug, Clone, Copy)]
struct Bound {
    centre: Vector,
    radius: f32,
    rect: [i64; 4],
}

impl Bound {
    fn new(cam: &Camera, mesh: &RenderMesh, pose: &Pose) -> Bound {
        Bound {
            centre: pose.translation,
            radius: mesh.radius,
            rect: screen_rect(cam, pose.translation, mesh.radius),
        }
    }

    fn on_screen(&self) -> bool {
        self.rect[0] <= self.rect[2] && self.rect[1] <= self.rect[3]
    }

    fn in_row(&self, v: i64) -> bool {
        self.rect[1] <= v && v <= self.rect[3]
    }

    /// Where the ray from `origin` along `dir` enters the sphere, if it does. (Which columns
    /// can meet the item at all is [`Reach::columns`]: the rectangle's, or the tighter spans.)
    fn entry(&self, origin: Vector, dir: Vector) -> Option<f32> {
        let oc = origin - self.centre;
        let b = oc.dot(dir);
        let r = self.radius;
        let dd = dir.length_squared();
        let disc = b * b - dd * (oc.length_squared() - r * r);
        (disc >= 0.0).then(|| (-b - disc.sqrt()) / dd)
    }

    /// Whether the item is a possible blocker of the projector ray from `start` along `d`.
    fn on_shadow_ray(&self, start: Vector, d: Vector) -> bool {
        let oc = start - self.centre;
        let b = oc.dot(d);
        let r = self.radius;
        !(b > r || b * b - (oc.length_squared() - r * r) < 0.0)
    }
}

/// Renders the world from its camera, recasting only the pixels that items moved since the
/// frame `cache` holds can have changed (everything when the camera or the items differ),
/// and leaves this frame in `cache`.
pub fn render_cached(
    world: &SimWorld,
    cache: &mut RenderCache,
    frame: u64,
) -> (Observation, InstanceImage) {
    render_frame(world, cache, frame, true)
}

/// [`render_cached`], with the silhouette spans (`use_spans`) or without them (every item is
/// cast wherever its sphere is: the renderer as it was before them, for the test that they
/// change no pixel).
fn render_frame(
    world: &SimWorld,
    cache: &mut RenderCache,
    frame: u64,
    use_spans: bool,
) -> (Observation, InstanceImage) {
    let cam = &world.camera;
    let k = cam.intrinsics;
    let (w, h) = (k.width as usize, k.height as usize);
    let poses: Vec<Pose> = world
        .items
        .iter()
        .map(|it| *world.physics.bodies[it.body].position())
        .collect();
    let reusable = cache.camera == Some(*cam)
        && cache.poses.len() == poses.len()
        && cache.pixels.len() == w * h
        && cache.spans.len() == poses.len();
    // Spans of the items that did not move are the cached ones; the old spans of those
    // that did stay in `old_spans` for the test of what they can have changed.
    let mut old_spans = std::mem::take(&mut cache.spans);
    let spans: Vec<Option<Spans>> = (0..poses.len())
        .map(|i| {
            if reusable && poses[i] == cache.poses[i] {
                old_spans[i].take()
            } else if use_spans {
                Spans::new(cam, &world.items[i].mesh, &poses[i])
            } else {
                None
            }
        })
        .collect();
    let visible: Vec<Visible<'_>> = world
        .items
        .iter()
        .zip(&poses)
        .zip(&spans)
        .map(|((it, &pose), spans)| Visible {
            id: it.id.0 + 1,
            pose,
            inverse: pose.inverse(),
            mesh: &it.mesh,
            look: &it.look,
            reach: Reach::new(cam, &it.mesh, &pose, spans.as_ref()),
        })
        .filter(|v| v.reach.bound.on_screen())
        .collect();
    // The items that moved, at their old and new poses; `None`: recast every pixel.
    let moved: Option<Vec<Reach<'_>>> = reusable.then(|| {
        (0..poses.len())
            .filter(|&i| poses[i] != cache.poses[i])
            .flat_map(|i| {
                let mesh = &world.items[i].mesh;
                [
                    Reach::new(cam, mesh, &cache.poses[i], old_spans[i].as_ref()),
                    Reach::new(cam, mesh, &poses[i], spans[i].as_ref()),
                ]
            })
            .filter(|r| r.bound.on_screen())
            .collect()
    });
    if !reusable {
        cache.pixels = vec![
            Traced {
                best: f32::MAX,
                cos_inc: 0.0,
                sigma: 0.0,
                rgb: [0; 3],
                id: 0,
                shadow: 0,
            };
            w * h
        ];
    }
    let mut rgb = vec![[0u8; 3]; w * h];
    let mut depth = vec![f32::NAN; w * h];
    let mut ids = vec![0u16; w * h];
    let seed = noise::mix(world.seed ^ noise::mix(frame));
    let quantiser = cam.noise.then(|| noise::Quantiser::new(k.fx));
    // Ray directions with unit optical-axis component (so the hit parameter is the depth z),
    // built from the camera axes in the table frame: no rotation per pixel.
    let axes = [Vector::X, Vector::Y, Vector::Z].map(|a| cam.pose.rotation * a);
    let column: Vec<f32> = (0..w).map(|u| ((u as f64 - k.cx) / k.fx) as f32).collect();
    let projector = axes[0] * PROJECTOR_BASELINE;
    let fx_baseline = k.fx * f64::from(PROJECTOR_BASELINE);
    let origin = cam.pose.translation;
    let recast = rgb
        .par_chunks_mut(w)
        .zip(depth.par_chunks_mut(w))
        .zip(ids.par_chunks_mut(w))
        .zip(cache.pixels.par_chunks_mut(w))
        .enumerate()
        .map(|(v, (((rgb_row, depth_row), id_row), traced_row))| {
            let row: Vec<(&Visible<'_>, [i64; 2])> = visible
                .iter()
                .filter_map(|it| Some((it, it.reach.columns(v)?)))
                .collect();
            // Moved items this row's camera or projector rays can reach; `None`: all.
            let moved_here: Option<Vec<(&Reach<'_>, [i64; 2])>> = moved
                .as_ref()
                .map(|m| m.iter().filter_map(|r| Some((r, r.columns(v)?))).collect());
            let mut candidates = Vec::with_capacity(row.len());
            let row_dir = axes[2] + axes[1] * ((v as f64 - k.cy) / k.fy) as f32;
            let mut recast = 0;
            for u in 0..w {
                let hash = seed ^ noise::mix((v * w + u) as u64);
                let dir = row_dir + axes[0] * column[u];
                let cached = &mut traced_row[u];
                let stale = moved_here.as_ref().is_none_or(|m| {
                    let shadow_ray = (!m.is_empty() && cached.best < f32::MAX)
                        .then(|| shadow_start(origin + dir * cached.best, origin + projector));
                    m.iter().any(|&(r, columns)| {
                        r.entry(columns, u as i64, origin, dir).is_some()
                            || shadow_ray.is_some_and(|(start, d, _)| {
                                let at = (u as i64, cached.best);
                                r.on_shadow_ray(columns, at, fx_baseline, (start, d))
                            })
                    })
                });
                if stale {
                    *cached = trace_pixel(cam, &row, u, dir, &mut candidates);
                    recast += 1;
                }
                let best = cached.best;
                let px = sense(quantiser.as_ref(), cached, hash, || {
                    let at = (u as i64, best);
                    in_projector_shadow(
                        at,
                        fx_baseline,
                        origin + dir * best,
                        origin + projector,
                        &row,
                    )
                });
                rgb_row[u] = px.0;
                depth_row[u] = px.1;
                id_row[u] = px.2;
            }
            recast
        })
        .sum();
    cache.camera = Some(*cam);
    cache.poses = poses;
    cache.spans = spans;
    cache.recast = recast;
    let obs = Observation {
        intrinsics: k,
        rgb,
        depth,
        camera_pose: Some(cam.isometry()),
        stamp: world.time,
    };
    (
        obs,
        InstanceImage {
            width: k.width,
            height: k.height,
            ids,
        },
    )
}

/// Conservative pixel rectangle of a bounding sphere; the whole image if it straddles the
/// camera plane.
fn screen_rect(cam: &Camera, centre: Vector, radius: f32) -> [i64; 4] {
    let k = cam.intrinsics;
    let full = [0, 0, i64::from(k.width) - 1, i64::from(k.height) - 1];
    let c = cam.pose.inverse_transform_point(centre);
    if c.z - radius < 0.02 {
        return full;
    }
    let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
    for corner in 0..8 {
        let d = |bit: u32| {
            if corner & (1 << bit) != 0 {
                radius
            } else {
                -radius
            }
        };
        let p = c + Vector::new(d(0), d(1), d(2));
        let Some((u, v)) = k.project(&Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z)))
        else {
            return full;
        };
        lo = (lo.0.min(u), lo.1.min(v));
        hi = (hi.0.max(u), hi.1.max(v));
    }
    [
        (lo.0.floor() as i64).max(0),
        (lo.1.floor() as i64).max(0),
        (hi.0.ceil() as i64).min(full[2]),
        (hi.1.ceil() as i64).min(full[3]),
    ]
}

/// What the ray of the pixel in column `u` (direction `dir`) hits, before the noise.
fn trace_pixel<'a>(
    cam: &Camera,
    row: &[(&'a Visible<'a>, [i64; 2])],
    u: usize,
    dir: Vector,
    candidates: &mut Vec<(f32, &'a Visible<'a>)>,
) -> Traced {
    let origin = cam.pose.translation;
    let mut best = f32::MAX;
    let mut plane = None;
    for (i, (z, x, y)) in [(0.0, TABLE_X, TABLE_Y), (FLOOR_Z, [-9.0, 9.0], [-9.0, 9.0])]
        .into_iter()
        .enumerate()
    {
        // The floor lies below the table: where the table is hit, the floor is farther.
        if dir.z < 0.0 && plane.is_none() {
            let t = (z - origin.z) / dir.z;
            let p = origin + dir * t;
            if t < best && (x[0]..=x[1]).contains(&p.x) && (y[0]..=y[1]).contains(&p.y) {
                best = t;
                plane = Some(i);
            }
        }
    }
    // Candidates whose bounding sphere the ray enters, nearest entry first: once a hit is
    // nearer than the next entry, the items behind cannot be seen and are never cast.
    candidates.clear();
    candidates.extend(
        row.iter().filter_map(|&(it, columns)| {
            Some((it.reach.entry(columns, u as i64, origin, dir)?, it))
        }),
    );
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut hit_item = None;
    for &(entry, it) in candidates.iter() {
        if entry >= best {
            break;
        }
        let ray = Ray::new(it.inverse * origin, it.inverse.rotation * dir);
        if let Some(hit) = it.mesh.bvh.cast_local_ray_and_get_normal(&ray, best, true)
            && hit.time_of_impact < best
        {
            best = hit.time_of_impact;
            hit_item = Some((it, ray, hit.subshape as usize));
        }
    }
    let Some((it, ray, tri)) = hit_item else {
        return match plane {
            Some(i) => Traced::hit(
                best,
                Vector::Z.dot(-dir.normalize()).abs(),
                PLANE_SHADED[i],
                0,
            ),
            None => Traced::hit(best, 0.0, [0; 3], 0),
        };
    };
    let p = ray.origin + ray.dir * best;
    let m = it.mesh;
    let [a, b, c] = m.triangles[tri].map(|i| m.positions[i as usize]);
    let bary = barycentric(p, a, b, c);
    let [na, nb, nc] = m.triangles[tri].map(|i| m.normals[i as usize]);
    let mut n = (na * bary[0] + nb * bary[1] + nc * bary[2]).normalize_or_zero();
    if n == Vector::ZERO {
        n = (b - a).cross(c - a).normalize_or_zero();
    }
    if n.dot(ray.dir) > 0.0 {
        n = -n;
    }
    let normal = it.pose.rotation * n;
    Traced::hit(
        best,
        normal.dot(-dir.normalize()).abs(),
        shade(albedo(m, tri, bary, p, it.look), normal),
        it.id,
    )
}

impl Traced {
    /// A hit at depth `best` (`f32::MAX`: none) whose normal makes `cos_inc` with the ray.
    fn hit(best: f32, cos_inc: f32, rgb: [u8; 3], id: u16) -> Traced {
        Traced {
            best,
            cos_inc,
            sigma: noise::axial_sigma(f64::from(best), f64::from(cos_inc)),
            rgb,
            id,
            shadow: 0,
        }
    }
}

/// The table's and the floor's colour as shaded: both face up, so they are the same in
/// every pixel and are shaded once.
static PLANE_SHADED: std::sync::LazyLock<[[u8; 3]; 2]> =
    std::sync::LazyLock::new(|| [TABLE_RGB, FLOOR_RGB].map(|c| shade(c, Vector::Z)));

/// Lambert shading of albedo `color` on a surface with unit `normal`, as 8-bit RGB.
fn shade(color: [f32; 3], normal: Vector) -> [u8; 3] {
    let lambert = 0.35 + 0.65 * normal.dot(LIGHT).max(0.0);
    color.map(|c| noise::round_f32(c * lambert * 255.0).clamp(0.0, 255.0) as u8)
}

/// Colour, depth and instance id the sensor reports for a traced pixel: the Kinect's depth
/// noise, quantisation and dropouts (`quantiser`: the camera's; `None` when it has no
/// noise). `shadowed` is asked, and its answer kept in `traced`, only when no cheaper cause
/// drops the depth first.
fn sense(
    quantiser: Option<&noise::Quantiser>,
    traced: &mut Traced,
    hash: u64,
    shadowed: impl FnOnce() -> bool,
) -> ([u8; 3], f32, u16) {
    let (rgb, id, best) = (traced.rgb, traced.id, traced.best);
    if best == f32::MAX {
        return ([0, 0, 0], f32::NAN, 0);
    }
    let mut z = f64::from(best);
    if let Some(quantiser) = quantiser {
        let cos_inc = f64::from(traced.cos_inc);
        let shadow = || {
            if traced.shadow == 0 {
                traced.shadow = if shadowed() { 2 } else { 1 };
            }
            traced.shadow == 2
        };
        if cos_inc < 0.12 || noise::unit(hash) < 0.002 || shadow() {
            return (rgb, f32::NAN, id);
        }
        z += traced.sigma * noise::gaussian(hash);
        z = quantiser.quantise(z);
    }
    if !(0.4..=4.0).contains(&z) {
        return (rgb, f32::NAN, id);
    }
    (rgb, z as f32, id)
}

/// Whether an item blocks the structured-light projector's view of `hit`: the Kinect then
/// has no depth there (the shadow beside object edges). The projector sits beside the camera
/// along its x axis, so epipolar lines are image rows and only items in this row can occlude.
fn in_projector_shadow(
    at: (i64, f32),
    fx_baseline: f64,
    hit: Vector,
    projector: Vector,
    row: &[(&Visible<'_>, [i64; 2])],
) -> bool {
    let (start, d, length) = shadow_start(hit, projector);
    row.iter().any(|&(it, columns)| {
        if !it.reach.on_shadow_ray(columns, at, fx_baseline, (start, d)) {
            return false;
        }
        let ray = Ray::new(it.inverse * start, it.inverse.rotation * d);
        it.mesh.bvh.cast_local_ray(&ray, length, true).is_some()
    })
}

/// The projector ray of `hit`: its start 1 mm off the surface (so that a surface facing the
/// projector does not hit itself), its direction and the distance to the projector.
fn shadow_start(hit: Vector, projector: Vector) -> (Vector, Vector, f32) {
    let to_projector = projector - hit;
    let length = to_projector.length();
    let d = to_projector / length;
    (hit + d * 0.001, d, length)
}

/// Barycentric weights of `p` in triangle (a, b, c), clamped to the triangle.
fn barycentric(p: Vector, a: Vector, b: Vector, c: Vector) -> [f32; 3] {
    let (v0, v1, v2) = (b - a, c - a, p - a);
    let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
    let (d20, d21) = (v2.dot(v0), v2.dot(v1));
    let den = d00 * d11 - d01 * d01;
    if den.abs() < 1e-20 {
        return [1.0, 0.0, 0.0];
    }
    let v = ((d11 * d20 - d01 * d21) / den).clamp(0.0, 1.0);
    let w = ((d00 * d21 - d01 * d20) / den).clamp(0.0, 1.0 - v);
    [1.0 - v - w, v, w]
}

/// Camera-frame coordinates of a table-frame point, as nalgebra (for tests and perception).
pub fn to_camera(cam: &Camera, p: Vector3<f64>) -> Point3<f64> {
    cam.isometry().inverse_transform_point(&Point3::from(p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Workspace;

    #[test]
    fn default_head_camera_sees_the_whole_workspace_at_a_pr2_like_angle() {
        let cam = Camera::from_spec(&CameraSpec::default());
        let w = Workspace::DEFAULT;
        for (x, y) in [
            (w.x_min, w.y_min),
            (w.x_min, w.y_max),
            (w.x_max, w.y_min),
            (w.x_max, w.y_max),
        ] {
            assert!(
                cam.sees(Vector::new(x as f32, y as f32, 0.0)),
                "corner ({x}, {y})"
            );
        }
        let forward = cam.pose.rotation * Vector::Z;
        let depression = (-forward.z).asin().to_degrees();
        assert!((45.0..=60.0).contains(&depression), "{depression}");
        let distance = cam.pose.translation.length();
        assert!((0.7..=1.0).contains(&distance), "{distance}");
    }

    #[test]
    fn a_frame_rendered_from_the_cache_is_the_frame_rendered_afresh() {
        use crate::robot::sim::{Scene, SimRobot};
        use crate::robot::{PushCommand, Robot};
        use nalgebra::{Point2, Vector2};

        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/demo.toml");
        let mut robot = SimRobot::new(Scene::load(path).unwrap()).unwrap();
        let first = robot.world_mut().render_with_truth();
        let pixels = first.0.depth.len();
        assert_eq!(robot.world().render_cache.recast(), pixels);
        for (i, dx) in [(0, 1.0), (1, -1.0), (2, 1.0)] {
            // Push item i from beside it: the pushed items move, the others sleep.
            let p = robot.items()[i].position;
            robot
                .push(&PushCommand {
                    start: Point2::new(p[0] - 0.07 * dx, p[1]),
                    direction: Vector2::new(dx, 0.0),
                    length: 0.04,
                    height: 0.015,
                })
                .unwrap();
            let frame = robot.world().frame;
            let (fresh, fresh_ids) = render(robot.world(), frame);
            let (cached, cached_ids) = robot.world_mut().render_with_truth();
            assert_eq!(cached.rgb, fresh.rgb);
            let bits = |d: &[f32]| d.iter().map(|z| z.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&cached.depth), bits(&fresh.depth));
            assert_eq!(cached_ids.ids, fresh_ids.ids);
            let recast = robot.world().render_cache.recast();
            assert!(
                recast > 0 && recast < pixels / 2,
                "push {i}: {recast} of {pixels}"
            );
        }
        // A frame with nothing moved recasts nothing, and its noise is still new.
        let bits = |d: &[f32]| d.iter().map(|z| z.to_bits()).collect::<Vec<_>>();
        let again = robot.world_mut().render_with_truth().0;
        assert_eq!(robot.world().render_cache.recast(), 0);
        let next = robot.world_mut().render_with_truth().0;
        assert_ne!(bits(&again.depth), bits(&next.depth));
    }

    #[test]
    fn silhouette_spans_change_no_pixel() {
        use crate::robot::sim::{Scene, SimRobot};
        use crate::robot::{PushCommand, Robot};
        use nalgebra::{Point2, Vector2};

        let bits = |d: &[f32]| d.iter().map(|z| z.to_bits()).collect::<Vec<_>>();
        for name in ["demo", "train_heap_1"] {
            let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
            let mut robot = SimRobot::new(Scene::load(&path).unwrap()).unwrap();
            let (mut with, mut without) = (RenderCache::default(), RenderCache::default());
            for push in 0..3 {
                let world = robot.world();
                let (a, a_ids) = render_frame(world, &mut with, world.frame, true);
                let (b, b_ids) = render_frame(world, &mut without, world.frame, false);
                assert_eq!(a.rgb, b.rgb, "{name}, after {push} pushes");
                assert_eq!(
                    bits(&a.depth),
                    bits(&b.depth),
                    "{name}, after {push} pushes"
                );
                assert_eq!(a_ids.ids, b_ids.ids);
                // Projector shadows are in the frames being compared.
                let shadowed = with.pixels.iter().filter(|t| t.shadow == 2).count();
                assert!(shadowed > 100, "{name}: {shadowed} pixels in shadow");
                let p = robot.items()[push].position;
                robot
                    .push(&PushCommand {
                        start: Point2::new(p[0] - 0.07, p[1]),
                        direction: Vector2::new(1.0, 0.0),
                        length: 0.05,
                        height: 0.015,
                    })
                    .unwrap();
            }
        }
    }

    #[test]
    fn isometry_matches_the_glam_pose() {
        let cam = Camera::from_spec(&CameraSpec::default());
        let p = Vector::new(0.1, -0.2, 0.05);
        let a = cam.pose.inverse_transform_point(p);
        let b = to_camera(&cam, Vector3::new(0.1, -0.2, 0.05));
        assert!((f64::from(a.x) - b.x).abs() < 1e-5 && (f64::from(a.z) - b.z).abs() < 1e-5);
    }
}
