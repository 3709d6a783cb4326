//! Scene files (TOML): which items make the pile, how it is dropped, camera and timing.
//!
//! ```toml
//! name = "demo"
//! seed = 7
//! [pile]
//! center = [0.0, 0.0]   # table frame, metres
//! radius = 0.05         # items are dropped inside this disc
//! [[item]]
//! shape = "box"         # box | cylinder | sphere | capsule | mesh
//! size = [0.06, 0.04, 0.03]
//! color = [200, 40, 40]
//! pattern = "checker"   # plain | checker | stripes | dots | noise
//! count = 2
//! ```
//! Optional tables: `[camera]` (distance, elevation, target, noise, downscale), `[timing]` (observe,
//! push, grasp_and_place seconds) and `[workspace]` (x = [min, max], y = [min, max], z_max;
//! on the table and clear of the arrangement area at y < -0.33 m).
//! Every key is checked: a wrong type, a value out of range, a missing required key or an
//! unknown key gives [`SimError::Scene`] naming the file and the key.

use std::path::{Path, PathBuf};

use super::scene_reader::Reader;
use super::{ActionTimes, SimError};
use crate::robot::Workspace;

/// A parsed, validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Short name (defaults to the file stem).
    pub name: String,
    /// Free text.
    pub description: String,
    /// Seed for the drop, the camera noise and every other random choice.
    pub seed: u64,
    /// How the pile is made.
    pub pile: PileSpec,
    /// Camera placement and sensor model.
    pub camera: CameraSpec,
    /// Simulated robot time per action.
    pub timing: ActionTimes,
    /// The workspace the guard enforces (and outside of which items count as lost).
    pub workspace: Workspace,
    /// Item kinds; each is instantiated `count` times.
    pub items: Vec<ItemSpec>,
    /// The file the scene came from (mesh paths are relative to its folder).
    pub source: PathBuf,
}

/// The drop procedure: items fall one by one into a disc and the pile then settles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PileSpec {
    /// Centre of the drop disc in the table frame, metres.
    pub center: [f64; 2],
    /// Radius of the drop disc, metres.
    pub radius: f64,
    /// Clearance between an item's lowest point and the current pile top when released.
    pub drop_clearance: f64,
    /// Simulated seconds between two drops.
    pub interval: f64,
    /// Longest final settling, seconds (settling stops earlier when everything rests).
    pub settle: f64,
    /// Random orientations in 3-D (true) or only a random yaw with the item upright.
    pub tumble: bool,
}

/// Where the Kinect-like head camera sits and how noisy it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraSpec {
    /// Distance from the optical centre to the look-at point, metres.
    pub distance: f64,
    /// Angle of the optical axis below the horizontal, degrees.
    pub elevation_deg: f64,
    /// Look-at point on the table, table frame.
    pub target: [f64; 2],
    /// Whether depth noise, quantisation and dropouts are simulated.
    pub noise: bool,
    /// Resolution divisor of the 640 x 480 Kinect image: 1, 2 (320 x 240) or 4 (160 x 120).
    pub downscale: u32,
}

impl Default for CameraSpec {
    fn default() -> Self {
        CameraSpec {
            distance: 0.85,
            elevation_deg: 55.0,
            target: [0.0, 0.0],
            noise: true,
            downscale: 1,
        }
    }
}

/// One kind of item in a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ItemSpec {
    /// Display name; instances are numbered after it.
    pub name: String,
    /// Geometry.
    pub shape: ShapeSpec,
    /// Colour and surface pattern (for meshes without a texture, or overriding it).
    pub look: Look,
    /// How many instances.
    pub count: u32,
    /// Mass of one instance, kg.
    pub mass: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
}

/// Item geometry, in metres.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeSpec {
    /// A box with full side lengths.
    Box {
        /// Side lengths along x, y, z.
        size: [f64; 3],
    },
    /// An upright cylinder (collision shape: a convex hull, see rapier issue #305).
    Cylinder {
        /// Radius.
        radius: f64,
        /// Height.
        height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A capsule along z.
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the straight part.
        length: f64,
    },
    /// A triangle mesh (OBJ + MTL + texture); collision from its convex hull.
    Mesh {
        /// Resolved path of the OBJ file.
        path: PathBuf,
        /// Scale per axis applied to the file's coordinates.
        scale: [f64; 3],
        /// Base rotation (degrees about x, y, z) applied after scaling, e.g. y-up to z-up.
        rotate_deg: [f64; 3],
        /// Skip the item (instead of failing) when the file is absent, for non-vendored sets.
        optional: bool,
        /// A convex decomposition (OBJ, one object per convex part, same coordinates as
        /// `path`) for the collision shape instead of the render mesh's hull.
        collision: Option<PathBuf>,
    },
}

/// A surface look.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Look {
    /// Base colour, or `None` to use the mesh's texture / material colour.
    pub color: Option<[u8; 3]>,
    /// Procedural pattern, evaluated on the item's own coordinates so it moves with it.
    pub pattern: Pattern,
    /// Second colour of the pattern.
    pub pattern_color: [u8; 3],
    /// Period of the pattern, metres.
    pub pattern_scale: f64,
}

/// Procedural surface patterns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pattern {
    /// Uniform colour: textureless (Fig. 9 of the paper).
    Plain,
    /// 3-D checkerboard.
    Checker,
    /// Stripes along the item's x axis.
    Stripes,
    /// Dots on a lattice.
    Dots,
    /// Value noise blotches.
    Noise,
}

/// Most items a scene may drop (the paper's piles have 10-12).
pub const MAX_ITEMS: usize = 200;

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SimError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Scene::parse(&text, path)
    }

    /// Parses scene text; `path` names the file in errors and anchors relative mesh paths.
    pub fn parse(text: &str, path: &Path) -> Result<Scene, SimError> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let at = match e.span() {
                Some(span) => {
                    let before = &text[..span.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                    format!(" at line {line}, column {column}")
                }
                None => String::new(),
            };
            SimError::Scene {
                file: path.to_path_buf(),
                key: "(file)".into(),
                problem: format!("not valid TOML{at}: {}", e.message()),
            }
        })?;
        let mut r = Reader::new(path, String::new(), &table);
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        let name = r
            .opt_str("name")?
            .map(str::to_string)
            .or(stem)
            .unwrap_or_default();
        let description = r.opt_str("description")?.unwrap_or("").to_string();
        // Names and descriptions reach terminals and file names: no control characters.
        for (key, value) in [("name", &name), ("description", &description)] {
            if value.chars().any(char::is_control) {
                return Err(r.error(key, "must not contain control characters"));
            }
        }
        let seed = r.u64_or("seed", 0)?;
        let pile = match r.opt_table("pile")? {
            Some(p) => parse_pile(p)?,
            None => return Err(r.error("pile", "missing (required table)")),
        };
        let camera = r
            .opt_table("camera")?
            .map(parse_camera)
            .transpose()?
            .unwrap_or_default();
        let timing = r
            .opt_table("timing")?
            .map(parse_timing)
            .transpose()?
            .unwrap_or_default();
        let workspace = r
            .opt_table("workspace")?
            .map(parse_workspace)
            .transpose()?
            .unwrap_or_default();
        let (c, rad) = (pile.center, pile.radius);
        if c[0] - rad < workspace.x_min
            || c[0] + rad > workspace.x_max
            || c[1] - rad < workspace.y_min
            || c[1] + rad > workspace.y_max
        {
            let problem = format!("the drop disc leaves the workspace {workspace}");
            return Err(r.error("pile.radius", problem));
        }
        let base = path.parent().unwrap_or(Path::new("."));
        let items = r
            .tables("item")?
            .into_iter()
            .map(|t| parse_item(t, base))
            .collect::<Result<Vec<_>, _>>()?;
        if items.is_empty() {
            return Err(r.error("item", "a scene needs at least one [[item]]"));
        }
        let count: usize = items.iter().map(|i| i.count as usize).sum();
        if count > MAX_ITEMS {
            return Err(r.error(
                "item",
                format!("{count} items (counting `count`), over the limit of {MAX_ITEMS}"),
            ));
        }
        r.finish()?;
        Ok(Scene {
            name,
            description,
            seed,
            pile,
            camera,
            timing,
            workspace,
            items,
            source: path.to_path_buf(),
        })
    }

    /// Total number of item instances (before optional meshes are skipped).
    pub fn item_count(&self) -> usize {
        self.items.iter().map(|i| i.count as usize).sum()
    }
}

fn parse_pile(mut r: Reader<'_>) -> Result<PileSpec, SimError> {
    let center = r.opt_array::<2>("center", -0.3, 0.3)?.unwrap_or([0.0, 0.0]);
    let pile = PileSpec {
        center,
        radius: r.f64_in("radius", None, 0.0, 0.25)?,
        drop_clearance: r.f64_in("drop_clearance", Some(0.02), 0.0, 0.3)?,
        interval: r.f64_in("interval", Some(0.4), 0.05, 5.0)?,
        settle: r.f64_in("settle", Some(3.0), 0.1, 30.0)?,
        tumble: r.bool_or("tumble", true)?,
    };
    r.finish()?;
    Ok(pile)
}

fn parse_camera(mut r: Reader<'_>) -> Result<CameraSpec, SimError> {
    let d = CameraSpec::default();
    let c = CameraSpec {
        distance: r.f64_in("distance", Some(d.distance), 0.4, 2.0)?,
        elevation_deg: r.f64_in("elevation", Some(d.elevation_deg), 20.0, 90.0)?,
        target: r.opt_array::<2>("target", -0.5, 0.5)?.unwrap_or(d.target),
        noise: r.bool_or("noise", d.noise)?,
        downscale: match r.u64_or("downscale", u64::from(d.downscale))? {
            v @ (1 | 2 | 4) => v as u32,
            _ => return Err(r.error("downscale", "must be 1, 2 or 4")),
        },
    };
    if ![1, 2, 4].contains(&c.downscale) {
        return Err(r.error("downscale", "must be 1, 2 or 4"));
    }
    r.finish()?;
    Ok(c)
}

fn parse_timing(mut r: Reader<'_>) -> Result<ActionTimes, SimError> {
    let d = ActionTimes::default();
    let t = ActionTimes {
        observe: r.f64_in("observe", Some(d.observe), 0.0, 600.0)?,
        push: r.f64_in("push", Some(d.push), 0.0, 600.0)?,
        grasp_and_place: r.f64_in("grasp_and_place", Some(d.grasp_and_place), 0.0, 600.0)?,
    };
    r.finish()?;
    Ok(t)
}

fn parse_workspace(mut r: Reader<'_>) -> Result<Workspace, SimError> {
    let d = Workspace::DEFAULT;
    let x = r
        .opt_array::<2>("x", -0.4, 0.5)?
        .unwrap_or([d.x_min, d.x_max]);
    let y = r
        .opt_array::<2>("y", -0.3, 0.5)?
        .unwrap_or([d.y_min, d.y_max]);
    let w = Workspace {
        x_min: x[0],
        x_max: x[1],
        y_min: y[0],
        y_max: y[1],
        z_max: r.f64_in("z_max", Some(d.z_max), 0.05, 0.6)?,
    };
    if x[0] >= x[1] {
        return Err(r.error("x", "must be [min, max] with min < max"));
    }
    if y[0] >= y[1] {
        return Err(r.error("y", "must be [min, max] with min < max"));
    }
    r.finish()?;
    Ok(w)
}

fn parse_item(mut r: Reader<'_>, base: &Path) -> Result<ItemSpec, SimError> {
    let Some(kind) = r.opt_str("shape")? else {
        return Err(r.error(
            "shape",
            "missing: one of box, cylinder, sphere, capsule, mesh",
        ));
    };
    let len = |r: &mut Reader<'_>, k| r.f64_in(k, None, 0.005, 0.4);
    let shape = match kind {
        "box" => ShapeSpec::Box {
            size: r
                .opt_array::<3>("size", 0.005, 0.4)?
                .ok_or_else(|| r.missing("size", "required: [x, y, z] side lengths in metres"))?,
        },
        "cylinder" => ShapeSpec::Cylinder {
            radius: len(&mut r, "radius")?,
            height: len(&mut r, "height")?,
        },
        "sphere" => ShapeSpec::Sphere {
            radius: len(&mut r, "radius")?,
        },
        "capsule" => ShapeSpec::Capsule {
            radius: len(&mut r, "radius")?,
            length: len(&mut r, "length")?,
        },
        "mesh" => {
            let Some(file) = r.opt_str("path")? else {
                return Err(r.missing("path", "required: the OBJ file, relative to the scene"));
            };
            let scale = match r.opt_f64("scale")? {
                Some(s) if (1e-4..=100.0).contains(&s) => [s; 3],
                Some(s) => {
                    return Err(r.error("scale", format!("{s} must be from 0.0001 to 100")));
                }
                None => r
                    .opt_array::<3>("scale_xyz", 1e-4, 100.0)?
                    .unwrap_or([1.0; 3]),
            };
            ShapeSpec::Mesh {
                path: base.join(file),
                scale,
                rotate_deg: r
                    .opt_array::<3>("rotate", -360.0, 360.0)?
                    .unwrap_or([0.0; 3]),
                optional: r.bool_or("optional", false)?,
                collision: r.opt_str("collision")?.map(|c| base.join(c)),
            }
        }
        other => {
            return Err(r.error(
                "shape",
                format!("unknown shape `{other}`: expected box, cylinder, sphere, capsule or mesh"),
            ));
        }
    };
    let pattern = match r.opt_str("pattern")?.unwrap_or("plain") {
        "plain" => Pattern::Plain,
        "checker" => Pattern::Checker,
        "stripes" => Pattern::Stripes,
        "dots" => Pattern::Dots,
        "noise" => Pattern::Noise,
        other => {
            return Err(r.error(
                "pattern",
                format!(
                    "unknown pattern `{other}`: expected plain, checker, stripes, dots or noise"
                ),
            ));
        }
    };
    let color = r.opt_color("color")?;
    if color.is_none() && !matches!(shape, ShapeSpec::Mesh { .. }) {
        return Err(r.missing("color", "required for primitives: [r, g, b] (0-255)"));
    }
    let look = Look {
        color,
        pattern,
        pattern_color: r.opt_color("pattern_color")?.unwrap_or([245, 245, 235]),
        pattern_scale: r.f64_in("pattern_scale", Some(0.01), 0.001, 0.2)?,
    };
    let default_name = match &shape {
        ShapeSpec::Mesh { path, .. } => path.file_stem().map(|s| s.to_string_lossy().into_owned()),
        _ => None,
    }
    .unwrap_or_else(|| kind.to_string());
    let item = ItemSpec {
        name: r
            .opt_str("name")?
            .map(str::to_string)
            .unwrap_or(default_name),
        count: r.u64_or("count", 1)?.min(u64::from(u32::MAX)) as u32,
        mass: r.f64_in("mass", Some(0.1), 0.005, 5.0)?,
        friction: r.f64_in("friction", Some(0.7), 0.0, 2.0)?,
        shape,
        look,
    };
    if r.has("count") && !(1..=64).contains(&item.count) {
        return Err(r.error("count", format!("{} must be in [1, 64]", item.count)));
    }
    r.finish()?;
    Ok(item)
}
