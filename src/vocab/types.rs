//! The types of the language: the lattice the checker, the builtin registry and the
//! interpreter share. Quantities carry dimensions (a length times a length is an area); the
//! arithmetic rules over them are the checker's (`check::types::arithmetic`).

use std::fmt;

/// Families of enum symbols (`push`, `split`, `away`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// What the last action was: `none`, `push`, `grasp`.
    ActionKind,
    /// What the last action did to the target's spatial unit.
    Topology,
    /// How far the best rigid transform moved the target.
    Motion,
    /// How a push chooses its direction.
    Direction,
}

impl Family {
    /// The family's name as a type.
    pub fn name(self) -> &'static str {
        match self {
            Family::ActionKind => "action_kind",
            Family::Topology => "topology",
            Family::Motion => "motion",
            Family::Direction => "direction",
        }
    }
}

/// A type of the language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Type {
    /// `true` or `false`
    Bool,
    /// A plain number: `6.0`, a ratio, a fraction.
    Number,
    /// A whole number of things: pushes, units.
    Count,
    /// Metres, written `4cm`, `40mm`, `0.04m`.
    Length,
    /// Square metres, written `20cm2`.
    Area,
    /// Radians, written `10deg`, `0.2rad`.
    Angle,
    /// One spatial unit of the scene.
    Unit,
    /// A collection of spatial units.
    Units,
    /// A planned robot action (`push(...)`, `grasp(...)`).
    Action,
    /// An enum symbol of a family.
    Symbol(Family),
    /// The `scene` root (only its fields are values).
    Scene,
    /// The `last` root.
    Last,
    /// The `history` root.
    History,
    /// The type of an expression that already has an error; never reported again.
    Error,
}

impl Type {
    /// Every type a `def` parameter or result may be declared with, by name.
    pub const NAMED: &[(&'static str, Type)] = &[
        ("bool", Type::Bool),
        ("number", Type::Number),
        ("count", Type::Count),
        ("length", Type::Length),
        ("area", Type::Area),
        ("angle", Type::Angle),
        ("unit", Type::Unit),
        ("units", Type::Units),
        ("action", Type::Action),
        ("action_kind", Type::Symbol(Family::ActionKind)),
        ("topology", Type::Symbol(Family::Topology)),
        ("motion", Type::Symbol(Family::Motion)),
        ("direction", Type::Symbol(Family::Direction)),
    ];

    /// The type called `name`.
    pub fn from_name(name: &str) -> Option<Type> {
        Type::NAMED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
    }

    /// Dimension (length exponent, angle exponent) of a numeric type.
    pub(crate) fn dimension(self) -> Option<(i8, i8)> {
        Some(match self {
            Type::Number | Type::Count => (0, 0),
            Type::Length => (1, 0),
            Type::Area => (2, 0),
            Type::Angle => (0, 1),
            _ => return None,
        })
    }

    pub(crate) fn from_dimension(d: (i8, i8)) -> Option<Type> {
        Some(match d {
            (0, 0) => Type::Number,
            (1, 0) => Type::Length,
            (2, 0) => Type::Area,
            (0, 1) => Type::Angle,
            _ => return None,
        })
    }

    /// Whether values of this type are numbers (with or without a unit).
    pub fn is_numeric(self) -> bool {
        self.dimension().is_some()
    }

    /// Whether a value of type `self` may stand where `expected` is wanted.
    pub fn fits(self, expected: Type) -> bool {
        self == expected
            || self == Type::Error
            || expected == Type::Error
            || (self == Type::Count && expected == Type::Number)
    }

    /// Whether two numeric types have the same dimension (a count and a number do).
    pub fn same_dimension(self, other: Type) -> bool {
        self == Type::Error || other == Type::Error || self.dimension() == other.dimension()
    }

    /// The common type of two numeric values of one dimension.
    pub fn join(self, other: Type) -> Type {
        match (self, other) {
            (Type::Error, t) | (t, Type::Error) => t,
            (Type::Count, Type::Count) => Type::Count,
            (a, _) => Type::from_dimension(a.dimension().unwrap_or((0, 0))).unwrap_or(a),
        }
    }
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Type::Bool => "bool",
            Type::Number => "number",
            Type::Count => "count",
            Type::Length => "length",
            Type::Area => "area",
            Type::Angle => "angle",
            Type::Unit => "unit",
            Type::Units => "units",
            Type::Action => "action",
            Type::Symbol(family) => family.name(),
            Type::Scene => "scene",
            Type::Last => "last",
            Type::History => "history",
            Type::Error => "error",
        };
        f.write_str(name)
    }
}
