//! Loading meshes from `assets/`: OBJ + MTL + PNG/JPEG textures (tobj, image), scaled,
//! rotated into the table's z-up convention and centred on their bounding box.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parry3d::math::{Rotation, Vector};

use super::SimError;
use super::material::Texture;
use super::mesh::{RenderMesh, Surface};

/// A mesh file with its scale bits, rotation in millidegrees and collision file.
type MeshKey = (PathBuf, [u32; 3], [i32; 3], Option<PathBuf>);

/// Caches loaded meshes and textures by path so that repeated items share them.
#[derive(Default)]
pub struct AssetCache {
    meshes: HashMap<MeshKey, Arc<RenderMesh>>,
    textures: HashMap<PathBuf, Arc<Texture>>,
}

impl AssetCache {
    /// Loads (or reuses) the OBJ at `path`, scaled per axis then rotated by `rotate_deg`
    /// (degrees about x, then y, then z), translated so its bounding box is centred at 0;
    /// `collision` optionally names its convex decomposition, transformed the same way.
    pub fn mesh(
        &mut self,
        path: &Path,
        scale: [f64; 3],
        rotate_deg: [f64; 3],
        collision: Option<&Path>,
    ) -> Result<Arc<RenderMesh>, SimError> {
        let key = (
            path.to_path_buf(),
            scale.map(|s| (s as f32).to_bits()),
            rotate_deg.map(|r| (r * 1000.0) as i32),
            collision.map(Path::to_path_buf),
        );
        if let Some(m) = self.meshes.get(&key) {
            return Ok(m.clone());
        }
        let (mut mesh, transform) = self.load_obj(path, scale, rotate_deg)?;
        if let Some(c) = collision {
            mesh.collision_parts = load_parts(c, &transform)?;
        }
        let mesh = Arc::new(mesh);
        self.meshes.insert(key, mesh.clone());
        Ok(mesh)
    }

    fn texture(&mut self, path: &Path) -> Result<Arc<Texture>, SimError> {
        if let Some(t) = self.textures.get(path) {
            return Ok(t.clone());
        }
        let t = Arc::new(Texture::load(path)?);
        self.textures.insert(path.to_path_buf(), t.clone());
        Ok(t)
    }

    fn load_obj(
        &mut self,
        path: &Path,
        scale: [f64; 3],
        rotate_deg: [f64; 3],
    ) -> Result<(RenderMesh, Transform), SimError> {
        let asset_err = |problem: String| SimError::Asset {
            path: path.to_path_buf(),
            problem,
        };
        let options = tobj::LoadOptions {
            single_index: true,
            triangulate: true,
            ignore_points: true,
            ignore_lines: true,
        };
        let (models, materials) = load_obj_checked(path, &options)?;
        // A missing or broken MTL leaves the mesh grey rather than failing the scene.
        let materials = materials.unwrap_or_default();
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut surfaces: Vec<Surface> = Vec::new();
        for m in &materials {
            let tint = m.diffuse.unwrap_or([0.8, 0.8, 0.8]);
            let surface = match &m.diffuse_texture {
                Some(t) => {
                    let file = find_texture(dir, t).ok_or_else(|| {
                        asset_err(format!("texture `{t}` of material `{}` not found", m.name))
                    })?;
                    // Textures carry their own colour; the MTL's Kd of 0.8 would only darken.
                    let _ = tint;
                    Surface::Texture {
                        image: self.texture(&file)?,
                        tint: [1.0, 1.0, 1.0],
                    }
                }
                None => Surface::Color(tint),
            };
            surfaces.push(surface);
        }
        let default_surface = surfaces.len() as u16;
        surfaces.push(Surface::Color([0.7, 0.7, 0.7]));

        let rot = Rotation::from_euler(
            parry3d::glamx::EulerRot::ZYX,
            rotate_deg[2].to_radians() as f32,
            rotate_deg[1].to_radians() as f32,
            rotate_deg[0].to_radians() as f32,
        );
        let s = Vector::new(scale[0] as f32, scale[1] as f32, scale[2] as f32);
        let (mut positions, mut normals, mut uvs, mut triangles, mut tri_surface) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for model in &models {
            let m = &model.mesh;
            let base = positions.len() as u32;
            let n = m.positions.len() / 3;
            for i in 0..n {
                let p = Vector::new(
                    m.positions[3 * i],
                    m.positions[3 * i + 1],
                    m.positions[3 * i + 2],
                );
                positions.push(rot * (p * s));
                if m.normals.len() == m.positions.len() {
                    let q =
                        Vector::new(m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]);
                    // Normals transform with the inverse scale.
                    normals.push((rot * (q / s)).normalize_or_zero());
                }
                if m.texcoords.len() >= 2 * n {
                    uvs.push([m.texcoords[2 * i], m.texcoords[2 * i + 1]]);
                } else {
                    uvs.push([0.0, 0.0]);
                }
            }
            let surface = m
                .material_id
                .filter(|&id| id < materials.len())
                .map_or(default_surface, |id| id as u16);
            for t in m.indices.chunks_exact(3) {
                triangles.push([base + t[0], base + t[1], base + t[2]]);
                tri_surface.push(surface);
            }
        }
        if triangles.is_empty() {
            return Err(asset_err("the OBJ has no triangles".into()));
        }
        let (lo, hi) = positions.iter().fold(
            (Vector::splat(f32::MAX), Vector::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let centre = (lo + hi) / 2.0;
        for p in &mut positions {
            *p -= centre;
        }
        if normals.len() != positions.len() {
            normals.clear();
        }
        let mesh = RenderMesh::new(positions, normals, uvs, triangles, tri_surface, surfaces)
            .map_err(asset_err)?;
        Ok((
            mesh,
            Transform {
                scale: s,
                rot,
                centre,
            },
        ))
    }
}

/// The scale, rotation and re-centring applied to a mesh file's coordinates.
struct Transform {
    scale: Vector,
    rot: Rotation,
    centre: Vector,
}

/// Loads a convex decomposition: each OBJ object is one convex part.
fn load_parts(path: &Path, t: &Transform) -> Result<Vec<Vec<Vector>>, SimError> {
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _) = load_obj_checked(path, &options)?;
    let parts: Vec<Vec<Vector>> = models
        .iter()
        .map(|m| {
            m.mesh
                .positions
                .chunks_exact(3)
                .map(|p| t.rot * (Vector::new(p[0], p[1], p[2]) * t.scale) - t.centre)
                .collect::<Vec<_>>()
        })
        .filter(|p| p.len() >= 4)
        .collect();
    if parts.is_empty() {
        return Err(SimError::Asset {
            path: path.to_path_buf(),
            problem: "the convex decomposition has no parts".into(),
        });
    }
    Ok(parts)
}

/// Largest OBJ or MTL file read, in bytes.
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// Most vertices one OBJ file may have.
pub const MAX_MESH_VERTICES: usize = 4_000_000;

/// Reads a regular file of at most [`MAX_MESH_BYTES`] (a device such as `/dev/zero` is
/// refused, not read until memory runs out).
fn read_mesh_file(path: &Path) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let meta = file.metadata().map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    if meta.len() > MAX_MESH_BYTES {
        return Err(format!(
            "{} bytes, over the limit of {MAX_MESH_BYTES} bytes for a mesh file",
            meta.len()
        ));
    }
    let mut bytes = Vec::new();
    file.take(MAX_MESH_BYTES)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    Ok(bytes)
}

/// Whether every colour line of an MTL file has its three numbers (tobj indexes them
/// without checking and panics on `Kd 0.5 0.5`).
fn mtl_colours_complete(text: &str) -> bool {
    text.lines().all(|line| {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("Ka" | "Kd" | "Ks" | "Ke" | "Tf") => {
                let values: Vec<&str> = words.collect();
                values.len() >= 3 && values[..3].iter().all(|v| v.parse::<f32>().is_ok())
            }
            _ => true,
        }
    })
}

/// An OBJ's models and, unless its MTL was missing or broken, its materials.
type Loaded = (
    Vec<tobj::Model>,
    Result<Vec<tobj::Material>, tobj::LoadError>,
);

/// Loads an OBJ (and its MTLs) read with [`read_mesh_file`], every vertex finite, tobj kept
/// from taking the process down on input it does not expect. A broken MTL is an `Err` in
/// the materials (the mesh stays grey); a broken OBJ is an error naming the file.
fn load_obj_checked(path: &Path, options: &tobj::LoadOptions) -> Result<Loaded, SimError> {
    let err = |problem: String| SimError::Asset {
        path: path.to_path_buf(),
        problem,
    };
    let bytes = read_mesh_file(path).map_err(err)?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let materials = |mtl: &Path| -> tobj::MTLLoadResult {
        let bytes = read_mesh_file(&dir.join(mtl)).map_err(|_| tobj::LoadError::OpenFileFailed)?;
        if !mtl_colours_complete(&String::from_utf8_lossy(&bytes)) {
            return Err(tobj::LoadError::ColorParseError);
        }
        std::panic::catch_unwind(|| tobj::load_mtl_buf(&mut &bytes[..]))
            .unwrap_or(Err(tobj::LoadError::MaterialParseError))
    };
    let loaded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut &bytes[..], options, materials)
    }))
    .map_err(|_| err("not an OBJ file tobj can read".into()))?
    .map_err(|e| err(e.to_string()))?;
    let vertices: usize = loaded.0.iter().map(|m| m.mesh.positions.len() / 3).sum();
    if vertices > MAX_MESH_VERTICES {
        return Err(err(format!(
            "{vertices} vertices, over the limit of {MAX_MESH_VERTICES}"
        )));
    }
    if loaded
        .0
        .iter()
        .any(|m| m.mesh.positions.iter().any(|v| !v.is_finite()))
    {
        return Err(err("a vertex that is not a finite number".into()));
    }
    Ok(loaded)
}

/// Resolves an MTL texture reference: as written, then next to the OBJ, then in a
/// `textures/` folder beside or above it (the robosuite layout).
fn find_texture(dir: &Path, name: &str) -> Option<PathBuf> {
    let file = Path::new(name).file_name()?;
    [
        dir.join(name),
        dir.join(file),
        dir.join("textures").join(file),
        dir.join("..").join("textures").join(file),
    ]
    .into_iter()
    .find(|p| p.is_file())
}
