//! Explained decisions: which clause decided, the value of every part of each condition the
//! decision evaluated, and what `select` compared. Typed data (the trace's `decide` event,
//! `pile decide --explain`), with a readable form of one line per part.
//!
//! A condition's parts are its atoms: the operands of its top-level `and`, `or` and `not`
//! (through strategy `let`s and `{ let ...; }` blocks), each a comparison (with both sides'
//! values) or another boolean expression. Calls of `def`s and lambdas are atoms as a whole:
//! a part per evaluation inside them would not stay compact.

use std::cell::RefCell;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::error::RuntimeError;
use super::expr::{Eval, compare};
use super::value::{Action, UnitId, Value};
use crate::check::program::{Expr, ExprKind};

/// A clause of Fig. 3, as the explanation names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClauseKind {
    /// `incomplete when`: TaskIncomplete.
    Incomplete,
    /// `done when`: TaskIncomplete negated.
    Done,
    /// `keep target when`: ContinueTestingLastTarget.
    Keep,
    /// `select`: HighestUtilityTarget.
    Select,
    /// `confident when`: ConfidentOfSingulation.
    Confident,
    /// `complete`: CompleteAction.
    Complete,
    /// `test`: TestAction.
    Test,
}

impl ClauseKind {
    /// The clause's keywords, as written.
    pub fn keyword(self) -> &'static str {
        match self {
            ClauseKind::Incomplete => "incomplete when",
            ClauseKind::Done => "done when",
            ClauseKind::Keep => "keep target when",
            ClauseKind::Select => "select",
            ClauseKind::Confident => "confident when",
            ClauseKind::Complete => "complete",
            ClauseKind::Test => "test",
        }
    }
}

/// A value as an explanation records it (JSON: a number, a bool, a symbol's name,
/// `{"unit": id}`, `{"units": [ids]}` or an action).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Shown {
    /// A boolean.
    Bool(bool),
    /// A number, in SI units (an infinite one written `"inf"`, as JSON has none).
    Number(#[serde(with = "number_or_inf")] f64),
    /// A symbol, by its written name.
    Symbol(String),
    /// An action with its options.
    Action(Action),
    /// One unit.
    Unit {
        /// Its id.
        unit: UnitId,
    },
    /// Several units.
    Units {
        /// Their ids, in order.
        units: Vec<UnitId>,
    },
}

impl From<&Value> for Shown {
    fn from(v: &Value) -> Shown {
        match v {
            Value::Number(x) => Shown::Number(*x),
            Value::Bool(b) => Shown::Bool(*b),
            Value::Symbol(s) => Shown::Symbol(s.name().to_string()),
            Value::Unit(u) => Shown::Unit { unit: *u },
            Value::Units(us) => Shown::Units { units: us.to_vec() },
            Value::Action(a) => Shown::Action(*a),
        }
    }
}

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Shown::Bool(b) => write!(f, "{b}"),
            Shown::Number(x) => f.write_str(&number(*x)),
            Shown::Symbol(s) => f.write_str(s),
            Shown::Unit { unit } => write!(f, "unit {unit}"),
            Shown::Units { units } => write!(f, "{} units", units.len()),
            Shown::Action(Action::Push(p)) => write!(
                f,
                "push unit {} (max {}, {}, height {})",
                p.unit,
                number(p.max_length),
                p.direction,
                number(p.height)
            ),
            Shown::Action(Action::Grasp(g)) => {
                write!(f, "grasp unit {} (opening {})", g.unit, number(g.opening))
            }
        }
    }
}

/// Numbers that may be infinite (a `max_by` of clearances with one unit), as JSON: a
/// number, or `"inf"` / `"-inf"`.
mod number_or_inf {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        match *x {
            x if x.is_finite() => s.serialize_f64(x),
            x if x > 0.0 => s.serialize_str("inf"),
            x if x < 0.0 => s.serialize_str("-inf"),
            _ => s.serialize_str("nan"),
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Written {
        Number(f64),
        Name(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        match Written::deserialize(d)? {
            Written::Number(x) => Ok(x),
            Written::Name(n) => match n.as_str() {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                _ => Err(serde::de::Error::custom(format!("not a number: \"{n}\""))),
            },
        }
    }
}

/// A number for reading: two decimals from 1 up, three significant digits below.
fn number(x: f64) -> String {
    let s = if x == 0.0 || x.abs() >= 1.0 {
        format!("{x:.2}")
    } else {
        let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    };
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// One atom of a condition and its value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// Its source text.
    pub text: String,
    /// Its value.
    pub value: Shown,
    /// A comparison's two sides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sides: Option<[Shown; 2]>,
}

/// A candidate `select` compared: the unit and its key.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// The unit.
    pub unit: UnitId,
    /// Its key in the last `min_by` / `max_by` the clause finished.
    #[serde(with = "number_or_inf")]
    pub key: f64,
}

/// One clause as evaluated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClauseRecord {
    /// Which clause.
    pub clause: ClauseKind,
    /// Its value (for `done when`, the condition's, before the negation).
    pub value: Shown,
    /// The parts of a condition, in evaluation order (a part that `and` / `or` did not need
    /// is left out).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<Part>,
    /// What `select` compared.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub candidates: Vec<Candidate>,
}

/// Every clause one decision evaluated, in order; the last one decided.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Explanation {
    /// The clauses.
    pub clauses: Vec<ClauseRecord>,
}

impl Explanation {
    /// The clause that decided: the action's (`complete` or `test`), or TaskIncomplete's
    /// when the task is done.
    pub fn decided_by(&self) -> Option<ClauseKind> {
        self.clauses.last().map(|c| c.clause)
    }

    /// The readable form: a line per clause and a line per part, each prefixed by `indent`.
    pub fn lines(&self, indent: &str) -> Vec<String> {
        let mut out = Vec::new();
        for c in &self.clauses {
            let mut line = format!("{indent}{}: {}", c.clause.keyword(), c.value);
            if !c.candidates.is_empty() {
                let keys: Vec<String> = c
                    .candidates
                    .iter()
                    .map(|k| format!("{}: {}", k.unit, number(k.key)))
                    .collect();
                let _ = write!(line, " of [{}]", keys.join(", "));
            }
            out.push(line);
            for p in &c.parts {
                let mut line = format!("{indent}  {}: {}", p.text, p.value);
                if let Some([l, r]) = &p.sides {
                    let _ = write!(line, " ({l} vs {r})");
                }
                out.push(line);
            }
        }
        out
    }
}

/// Where an explaining evaluation records what `min_by` / `max_by` compared.
pub(super) type CandidateLog = RefCell<Option<Vec<Candidate>>>;

type Result<T> = std::result::Result<T, RuntimeError>;

impl Eval<'_, '_> {
    /// Evaluates a condition like [`Eval::expr`], recording its parts. The connectives it
    /// walks count their steps as evaluation does, so limits hold alike.
    pub(super) fn condition(
        &self,
        e: &Expr,
        frame: &mut Vec<Value>,
        parts: &mut Vec<Part>,
    ) -> Result<Value> {
        let structural = matches!(
            &e.kind,
            ExprKind::And(..) | ExprKind::Or(..) | ExprKind::Let(_) | ExprKind::Bind(..)
        ) || matches!(&e.kind, ExprKind::Not(inner)
            if matches!(inner.kind, ExprKind::And(..) | ExprKind::Or(..)));
        if !structural && !matches!(e.kind, ExprKind::Compare(..)) {
            let value = self.expr(e, frame)?;
            parts.push(Part {
                text: self.text(e),
                value: Shown::from(&value),
                sides: None,
            });
            return Ok(value);
        }
        self.charge(1, e)?;
        Ok(match &e.kind {
            ExprKind::And(l, r) => Value::Bool(
                self.condition(l, frame, parts)?.bool() && self.condition(r, frame, parts)?.bool(),
            ),
            ExprKind::Or(l, r) => Value::Bool(
                self.condition(l, frame, parts)?.bool() || self.condition(r, frame, parts)?.bool(),
            ),
            ExprKind::Not(inner) => Value::Bool(!self.condition(inner, frame, parts)?.bool()),
            ExprKind::Let(i) => {
                let body = &self.interp.strategy.lets[*i];
                let mut own = vec![Value::Bool(false); body.slots];
                self.condition(&body.expr, &mut own, parts)?
            }
            ExprKind::Bind(slot, value, body) => {
                frame[*slot] = self.expr(value, frame)?;
                self.condition(body, frame, parts)?
            }
            ExprKind::Compare(op, l, r) => {
                let (a, b) = (self.expr(l, frame)?, self.expr(r, frame)?);
                let value = Value::Bool(compare(*op, &a, &b));
                parts.push(Part {
                    text: self.text(e),
                    value: Shown::from(&value),
                    sides: Some([Shown::from(&a), Shown::from(&b)]),
                });
                value
            }
            _ => unreachable!("structural or a comparison"),
        })
    }

    /// The source text of `e`, on one line.
    fn text(&self, e: &Expr) -> String {
        let text = self.interp.program.sources.slice(e.span);
        text.split_whitespace().collect::<Vec<_>>().join(" ")
    }
}
