//! What a strategy can ask about the world: the [`DecisionContext`] trait, and
//! [`ContextSnapshot`], a plain-data implementation for tests, tools and teaching.

use serde::{Deserialize, Serialize};

use super::value::{UnitId, Value};
use crate::builtins::{HistoryAttr, LastAttr, UnitAttr};
use crate::vocab::{ActionKind, Motion, Topology};

/// The scene state, the target's history and the last action's result, as the interpreter
/// sees them. The interaction loop implements it over perception's scene state; tests
/// implement it with [`ContextSnapshot`].
///
/// `None` from a query means the attribute is missing; the interpreter reports it as a
/// run-time error at the expression that asked.
pub trait DecisionContext {
    /// The spatial units of the current observation, in a stable order.
    fn units(&self) -> Vec<UnitId>;
    /// A numeric field of a unit, in SI units (counts as whole numbers).
    fn unit_field(&self, unit: UnitId, attr: UnitAttr) -> Option<f64>;
    /// The target of the previous cycle, if it is still tracked.
    fn last_target(&self) -> Option<UnitId>;
    /// A field of the last action's result: a number, a bool or a symbol.
    fn last(&self, attr: LastAttr) -> Option<Value>;
    /// A count over the episode.
    fn history(&self, attr: HistoryAttr) -> Option<f64>;
}

/// A spatial unit as plain data. Fields left out are missing attributes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct UnitSnapshot {
    pub id: u32,
    pub area: Option<f64>,
    pub height: Option<f64>,
    pub width: Option<f64>,
    pub length: Option<f64>,
    pub x: Option<f64>,
    pub y: Option<f64>,
    pub points: Option<u32>,
    /// Infinite when the unit is alone: written `"inf"` (JSON has no infinity).
    #[serde(default, with = "infinite")]
    pub clearance: Option<f64>,
    #[serde(default)]
    pub pushes: u32,
    #[serde(default)]
    pub grasps: u32,
    pub pushes_since_grasp: Option<u32>,
    #[serde(default, with = "infinite")]
    pub ratio: Option<f64>,
    #[serde(default)]
    pub given_up: bool,
    /// Times given up; a snapshot that says only `given_up` reads 1.
    #[serde(default)]
    pub drops: u32,
    #[serde(default)]
    pub unmoved: u32,
    pub last_match: Option<f64>,
    pub neck: Option<f64>,
    pub step: Option<f64>,
    #[serde(default)]
    pub candidates: u32,
    pub trend: Option<f64>,
}

/// Optional numbers that may be infinite, as JSON: a number, or `"inf"` / `"-inf"`.
mod infinite {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Written {
        Number(f64),
        Name(String),
    }

    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) if x.is_infinite() => s.serialize_str(if *x > 0.0 { "inf" } else { "-inf" }),
            v => v.serialize(s),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        match Option::<Written>::deserialize(d)? {
            None => Ok(None),
            Some(Written::Number(x)) => Ok(Some(x)),
            Some(Written::Name(n)) if n == "inf" => Ok(Some(f64::INFINITY)),
            Some(Written::Name(n)) if n == "-inf" => Ok(Some(f64::NEG_INFINITY)),
            Some(Written::Name(n)) => Err(serde::de::Error::custom(format!(
                "expected a number or \"inf\", found \"{n}\""
            ))),
        }
    }
}

/// The last action's result as plain data (defaults: the first cycle, nothing happened).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct LastSnapshot {
    pub action: ActionKind,
    pub topology: Topology,
    pub matched: bool,
    pub removed: bool,
    pub counted: bool,
    pub ratio: f64,
    pub match_fraction: f64,
    pub translation: f64,
    pub rotation: f64,
    pub motion: Motion,
}

impl Default for LastSnapshot {
    fn default() -> LastSnapshot {
        LastSnapshot {
            action: ActionKind::None,
            topology: Topology::Reset,
            matched: false,
            removed: false,
            counted: false,
            ratio: 1.0,
            match_fraction: 0.0,
            translation: 0.0,
            rotation: 0.0,
            motion: Motion::Still,
        }
    }
}

/// Episode counts as plain data.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct HistorySnapshot {
    pub pushes: u32,
    pub grasps: u32,
    pub counted: u32,
    pub cycles: u32,
    pub resets: u32,
}

/// A whole decision context as plain data (JSON or TOML).
///
/// ```
/// use pile::eval::{ContextSnapshot, DecisionContext, UnitId};
/// let ctx: ContextSnapshot = serde_json::from_str(
///     r#"{"units": [{"id": 1, "area": 0.002}], "last_target": 1}"#,
/// ).unwrap();
/// assert_eq!(ctx.last_target(), Some(UnitId(1)));
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContextSnapshot {
    /// The units of the scene.
    pub units: Vec<UnitSnapshot>,
    /// The previous cycle's target, by id.
    pub last_target: Option<u32>,
    /// The last action's result.
    pub last: LastSnapshot,
    /// Episode counts.
    pub history: HistorySnapshot,
    /// Where each unit id is in `units`: a cache built on first use (leave it default).
    #[serde(skip)]
    pub index: UnitIndex,
}

/// A lookup of units by id, so that a decision over a context of many units is not
/// quadratic. Not part of the data: it compares equal to any other.
#[derive(Debug, Clone, Default)]
pub struct UnitIndex(std::sync::OnceLock<std::collections::HashMap<u32, usize>>);

impl PartialEq for UnitIndex {
    fn eq(&self, _: &UnitIndex) -> bool {
        true
    }
}

impl LastSnapshot {
    /// The value of one `last` field.
    pub fn value(&self, attr: LastAttr) -> Option<Value> {
        match attr {
            LastAttr::Action => Some(Value::Symbol(self.action.into())),
            LastAttr::Topology => Some(Value::Symbol(self.topology.into())),
            LastAttr::Motion => Some(Value::Symbol(self.motion.into())),
            LastAttr::Matched => Some(Value::Bool(self.matched)),
            LastAttr::Removed => Some(Value::Bool(self.removed)),
            LastAttr::Counted => Some(Value::Bool(self.counted)),
            LastAttr::Ratio => Some(Value::Number(self.ratio)),
            LastAttr::MatchFraction => Some(Value::Number(self.match_fraction)),
            LastAttr::Translation => Some(Value::Number(self.translation)),
            LastAttr::Rotation => Some(Value::Number(self.rotation)),
        }
    }
}

impl HistorySnapshot {
    /// The value of one `history` field.
    pub fn value(&self, attr: HistoryAttr) -> f64 {
        f64::from(match attr {
            HistoryAttr::Pushes => self.pushes,
            HistoryAttr::Grasps => self.grasps,
            HistoryAttr::Counted => self.counted,
            HistoryAttr::Cycles => self.cycles,
            HistoryAttr::Resets => self.resets,
        })
    }
}

impl ContextSnapshot {
    /// Reads a context from JSON, which must be an object (serde would take `[]` too).
    pub fn from_json(text: &str) -> Result<ContextSnapshot, String> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if !value.is_object() {
            return Err("a context is a JSON object: {\"units\": [...], ...}".into());
        }
        serde_json::from_value(value).map_err(|e| e.to_string())
    }

    fn unit(&self, id: UnitId) -> Option<&UnitSnapshot> {
        let index = self.index.0.get_or_init(|| {
            let mut index = std::collections::HashMap::with_capacity(self.units.len());
            for (i, u) in self.units.iter().enumerate() {
                index.entry(u.id).or_insert(i);
            }
            index
        });
        // `units` is public: after a change the index may be stale, so confirm.
        match index.get(&id.0).and_then(|&i| self.units.get(i)) {
            Some(u) if u.id == id.0 => Some(u),
            _ => self.units.iter().find(|u| u.id == id.0),
        }
    }
}

impl DecisionContext for ContextSnapshot {
    fn units(&self) -> Vec<UnitId> {
        self.units.iter().map(|u| UnitId(u.id)).collect()
    }

    fn unit_field(&self, unit: UnitId, attr: UnitAttr) -> Option<f64> {
        let u = self.unit(unit)?;
        match attr {
            UnitAttr::Id => Some(f64::from(u.id)),
            UnitAttr::Area => u.area,
            UnitAttr::Height => u.height,
            UnitAttr::Width => u.width,
            UnitAttr::Length => u.length,
            UnitAttr::X => u.x,
            UnitAttr::Y => u.y,
            UnitAttr::Points => u.points.map(f64::from),
            UnitAttr::Clearance => u.clearance,
            UnitAttr::Pushes => Some(f64::from(u.pushes)),
            UnitAttr::Grasps => Some(f64::from(u.grasps)),
            UnitAttr::PushesSinceGrasp => Some(f64::from(u.pushes_since_grasp.unwrap_or(u.pushes))),
            UnitAttr::Ratio => Some(u.ratio.unwrap_or(1.0)),
            UnitAttr::GivenUp => Some(f64::from(u8::from(u.given_up || u.drops > 0))),
            UnitAttr::Drops => Some(f64::from(u.drops.max(u32::from(u.given_up)))),
            UnitAttr::Unmoved => Some(f64::from(u.unmoved)),
            UnitAttr::LastMatch => Some(u.last_match.unwrap_or(0.0)),
            UnitAttr::Neck => u.neck,
            UnitAttr::Step => u.step,
            UnitAttr::Candidates => Some(f64::from(u.candidates)),
            UnitAttr::Trend => Some(u.trend.unwrap_or(1.0)),
        }
    }

    fn last_target(&self) -> Option<UnitId> {
        self.last_target.map(UnitId)
    }

    fn last(&self, attr: LastAttr) -> Option<Value> {
        self.last.value(attr)
    }

    fn history(&self, attr: HistoryAttr) -> Option<f64> {
        Some(self.history.value(attr))
    }
}
