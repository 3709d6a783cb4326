//! Run-time values and the decisions the interpreter returns.

use std::rc::Rc;

use crate::vocab::Symbol;
pub use crate::vocab::{Direction, UnitId};

/// A value during evaluation.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Numbers, counts and quantities (SI units).
    Number(f64),
    /// Booleans.
    Bool(bool),
    /// Enum symbols.
    Symbol(Symbol),
    /// One unit.
    Unit(UnitId),
    /// Several units, in order.
    Units(Rc<[UnitId]>),
    /// A planned action.
    Action(Action),
}

impl Value {
    pub(crate) fn number(&self) -> f64 {
        match self {
            Value::Number(v) => *v,
            other => unreachable!("checked program: expected a number, got {other:?}"),
        }
    }

    pub(crate) fn bool(&self) -> bool {
        match self {
            Value::Bool(b) => *b,
            other => unreachable!("checked program: expected a bool, got {other:?}"),
        }
    }

    pub(crate) fn unit(&self) -> UnitId {
        match self {
            Value::Unit(u) => *u,
            other => unreachable!("checked program: expected a unit, got {other:?}"),
        }
    }

    pub(crate) fn units(&self) -> Rc<[UnitId]> {
        match self {
            Value::Units(u) => u.clone(),
            other => unreachable!("checked program: expected units, got {other:?}"),
        }
    }
}

/// A push the strategy asked for; the push planner turns it into a motion.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PushAction {
    /// The unit to push.
    pub unit: UnitId,
    /// Longest push, metres.
    pub max_length: f64,
    /// Direction policy.
    pub direction: Direction,
    /// Gripper height above the table, metres.
    pub height: f64,
    /// Shortest push, metres.
    pub min_length: f64,
    /// Table-frame angle of [`Direction::Angle`], radians.
    pub angle: f64,
}

/// A grasp the strategy asked for; the grasp planner turns it into a motion.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraspAction {
    /// The unit to grasp.
    pub unit: UnitId,
    /// Gripper opening, metres.
    pub opening: f64,
}

/// An action with its resolved parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Action {
    /// A test action.
    Push(PushAction),
    /// A complete action.
    Grasp(GraspAction),
}

impl Action {
    /// The unit the action is for.
    pub fn unit(&self) -> UnitId {
        match self {
            Action::Push(p) => p.unit,
            Action::Grasp(g) => g.unit,
        }
    }
}

/// What one cycle of the framework (Fig. 3) decided.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "decision", rename_all = "snake_case")]
pub enum Decision {
    /// TaskIncomplete was false: the episode is over.
    Done,
    /// Act on a target.
    Act {
        /// The target unit.
        target: UnitId,
        /// Whether the last target was kept (ContinueTestingLastTarget).
        kept: bool,
        /// ConfidentOfSingulation: `true` chose the complete action.
        confident: bool,
        /// The action.
        action: Action,
    },
}
