//! Evaluating checked expressions: one clause at a time, in a frame of local slots, every
//! step counted against the limit.

use std::cell::Cell;
use std::rc::Rc;

use super::context::DecisionContext;
use super::error::{RuntimeError, RuntimeErrorKind};
use super::explain::{Candidate, CandidateLog};
use super::interp::Interpreter;
use super::value::{Action, Direction, GraspAction, PushAction, UnitId, Value};
use crate::builtins::{ActionKind, Attr, FunctionKind, LastAttr, Symbol};
use crate::check::MAX_EVAL_DEPTH;
use crate::check::program::{Arith, Body, Compare, Expr, ExprKind, Literal};
use crate::vocab::Type;

type Result<T> = std::result::Result<T, RuntimeError>;

pub(super) struct Eval<'a, 'p> {
    pub(super) interp: &'a Interpreter<'p>,
    pub(super) ctx: &'a dyn DecisionContext,
    pub(super) target: Option<UnitId>,
    pub(super) steps: Cell<u64>,
    /// How deep `expr` is nested now; the checker keeps checked programs within
    /// [`MAX_EVAL_DEPTH`], and this guard keeps any other program there too.
    pub(super) depth: Cell<usize>,
    /// When explaining `select`: what the last `min_by` / `max_by` to finish compared.
    pub(super) candidates: Option<&'a CandidateLog>,
}

impl Eval<'_, '_> {
    pub(super) fn body(&self, body: &Body, mut args: Vec<Value>) -> Result<Value> {
        args.resize(body.slots.max(args.len()), Value::Bool(false));
        let mut frame = args;
        self.expr(&body.expr, &mut frame)
    }

    pub(super) fn expr(&self, e: &Expr, frame: &mut Vec<Value>) -> Result<Value> {
        let depth = self.depth.get();
        if depth >= MAX_EVAL_DEPTH {
            return Err(RuntimeError::at(e.span, |span| {
                RuntimeErrorKind::DepthLimit {
                    limit: MAX_EVAL_DEPTH,
                    span,
                }
            }));
        }
        self.depth.set(depth + 1);
        let out = self.expr_node(e, frame);
        self.depth.set(depth);
        out
    }

    /// Counts `n` more steps against the limit.
    pub(super) fn charge(&self, n: u64, e: &Expr) -> Result<()> {
        let steps = self.steps.get().saturating_add(n);
        self.steps.set(steps);
        let limit = self.interp.limits.steps;
        if steps > limit {
            return Err(RuntimeError::at(e.span, |span| {
                RuntimeErrorKind::StepLimit { limit, span }
            }));
        }
        Ok(())
    }

    fn expr_node(&self, e: &Expr, frame: &mut Vec<Value>) -> Result<Value> {
        let steps = self.steps.get() + 1;
        self.steps.set(steps);
        let limit = self.interp.limits.steps;
        if steps > limit {
            return Err(RuntimeError::at(e.span, |span| {
                RuntimeErrorKind::StepLimit { limit, span }
            }));
        }
        let ctx = self.ctx;
        Ok(match &e.kind {
            ExprKind::Number(v) => Value::Number(*v),
            ExprKind::Bool(b) => Value::Bool(*b),
            ExprKind::Symbol(s) => Value::Symbol(*s),
            ExprKind::Param(i) => match self.interp.params[*i] {
                Literal::Number(v) => Value::Number(v),
                Literal::Bool(b) => Value::Bool(b),
            },
            ExprKind::Let(i) => self.body(&self.interp.strategy.lets[*i], Vec::new())?,
            ExprKind::Local(slot) => frame[*slot].clone(),
            ExprKind::Target => match self.target {
                Some(t) => Value::Unit(t),
                None => {
                    return Err(RuntimeError::at(e.span, |span| {
                        RuntimeErrorKind::NoTarget {
                            clause: "this clause".into(),
                            span,
                        }
                    }));
                }
            },
            ExprKind::RootField(attr) => self.root_field(*attr, e)?,
            ExprKind::Field(base, attr) => {
                let base = self.expr(base, frame)?;
                self.field(&base, *attr, e)?
            }
            ExprKind::Call(id, args) => {
                let values = args
                    .iter()
                    .map(|a| self.expr(a, frame))
                    .collect::<Result<Vec<_>>>()?;
                self.body(&self.interp.program.functions[id.0].body, values)?
            }
            ExprKind::Builtin(kind, args) => self.builtin(*kind, args, e, frame)?,
            ExprKind::Lambda(..) => unreachable!("lambdas are evaluated by their builtin"),
            ExprKind::Action(kind, unit, options) => {
                let unit = self.expr(unit, frame)?.unit();
                if !ctx.units().contains(&unit) {
                    return Err(RuntimeError::at(e.span, |span| {
                        RuntimeErrorKind::UnknownUnit { unit: unit.0, span }
                    }));
                }
                let opts = options
                    .iter()
                    .map(|o| self.expr(o, frame))
                    .collect::<Result<Vec<_>>>()?;
                check_options(*kind, options, &opts)?;
                Value::Action(match kind {
                    ActionKind::Push => Action::Push(PushAction {
                        unit,
                        max_length: opts[0].number(),
                        direction: direction(&opts[1]),
                        height: opts[2].number(),
                        min_length: opts[3].number(),
                        angle: opts[4].number(),
                    }),
                    ActionKind::Grasp => Action::Grasp(GraspAction {
                        unit,
                        opening: opts[0].number(),
                    }),
                    ActionKind::None => unreachable!("checked program: no action is `none`"),
                })
            }
            ExprKind::Neg(inner) => Value::Number(-self.expr(inner, frame)?.number()),
            ExprKind::Not(inner) => Value::Bool(!self.expr(inner, frame)?.bool()),
            ExprKind::Arith(op, l, r) => {
                let (a, b) = (self.expr(l, frame)?.number(), self.expr(r, frame)?.number());
                let v = match op {
                    Arith::Add => a + b,
                    Arith::Sub => a - b,
                    Arith::Mul => a * b,
                    Arith::Div if b == 0.0 => {
                        return Err(RuntimeError::at(r.span, |span| {
                            RuntimeErrorKind::DivisionByZero { span }
                        }));
                    }
                    Arith::Div => a / b,
                };
                finite(v, e)?
            }
            ExprKind::Compare(op, l, r) => {
                let (a, b) = (self.expr(l, frame)?, self.expr(r, frame)?);
                Value::Bool(compare(*op, &a, &b))
            }
            ExprKind::And(l, r) => {
                Value::Bool(self.expr(l, frame)?.bool() && self.expr(r, frame)?.bool())
            }
            ExprKind::Or(l, r) => {
                Value::Bool(self.expr(l, frame)?.bool() || self.expr(r, frame)?.bool())
            }
            ExprKind::If(c, t, f) => {
                if self.expr(c, frame)?.bool() {
                    self.expr(t, frame)?
                } else {
                    self.expr(f, frame)?
                }
            }
            ExprKind::Bind(slot, value, body) => {
                frame[*slot] = self.expr(value, frame)?;
                self.expr(body, frame)?
            }
        })
    }

    fn root_field(&self, attr: Attr, e: &Expr) -> Result<Value> {
        let missing = |field: &str| {
            RuntimeError::at(e.span, |span| RuntimeErrorKind::MissingAttribute {
                field: field.into(),
                unit: String::new(),
                span,
            })
        };
        match attr {
            Attr::SceneUnits => {
                // Copying the units costs a step per unit, so that the step limit bounds
                // the time a decision takes however large the scene.
                let units = self.ctx.units();
                self.charge(units.len() as u64, e)?;
                Ok(Value::Units(units.into()))
            }
            Attr::Last(a) => {
                let v = self
                    .ctx
                    .last(a)
                    .ok_or_else(|| missing(&format!("last.{}", last_name(a))))?;
                let fits = match (&v, e.ty) {
                    (Value::Number(_), t) => t.is_numeric(),
                    (Value::Bool(_), Type::Bool) => true,
                    (Value::Symbol(s), Type::Symbol(f)) => s.family() == f,
                    _ => false,
                };
                if !fits {
                    let expected = e.ty.to_string();
                    return Err(RuntimeError::at(e.span, |span| {
                        RuntimeErrorKind::BadContext {
                            field: format!("last.{}", last_name(a)),
                            span,
                            expected,
                        }
                    }));
                }
                Ok(v)
            }
            Attr::History(a) => self
                .ctx
                .history(a)
                .map(Value::Number)
                .ok_or_else(|| missing("history field")),
            _ => unreachable!("not a root field: {attr:?}"),
        }
    }

    fn field(&self, base: &Value, attr: Attr, e: &Expr) -> Result<Value> {
        match attr {
            Attr::UnitsCount => Ok(Value::Number(base.units().len() as f64)),
            Attr::UnitsEmpty => Ok(Value::Bool(base.units().is_empty())),
            Attr::Unit(a) => {
                let unit = base.unit();
                let value = self.ctx.unit_field(unit, a).ok_or_else(|| {
                    let field = crate::builtins::ATTRS
                        .iter()
                        .find(|s| s.attr == attr)
                        .map_or("field", |s| s.name);
                    RuntimeError::at(e.span, |span| RuntimeErrorKind::MissingAttribute {
                        field: field.into(),
                        unit: format!(" for unit {}", unit.0),
                        span,
                    })
                })?;
                Ok(if a.is_bool() {
                    Value::Bool(value != 0.0)
                } else {
                    Value::Number(value)
                })
            }
            _ => unreachable!("not a value field: {attr:?}"),
        }
    }

    fn builtin(
        &self,
        kind: FunctionKind,
        args: &[Expr],
        e: &Expr,
        frame: &mut Vec<Value>,
    ) -> Result<Value> {
        let lambda = |i: usize| match &args[i].kind {
            ExprKind::Lambda(slot, body) => (*slot, &**body),
            _ => unreachable!("checked program: lambda argument"),
        };
        Ok(match kind {
            FunctionKind::Count => Value::Number(self.expr(&args[0], frame)?.units().len() as f64),
            FunctionKind::MinBy | FunctionKind::MaxBy => {
                let units = self.expr(&args[0], frame)?.units();
                let (slot, key) = lambda(1);
                let mut best: Option<(f64, UnitId)> = None;
                let mut compared = Vec::new();
                for &u in units.iter() {
                    frame[slot] = Value::Unit(u);
                    let k = self.expr(key, frame)?.number();
                    if self.candidates.is_some() {
                        compared.push(Candidate { unit: u, key: k });
                    }
                    let better = match best {
                        None => true,
                        Some((b, _)) if kind == FunctionKind::MinBy => k < b,
                        Some((b, _)) => k > b,
                    };
                    if better {
                        best = Some((k, u));
                    }
                }
                if let Some(log) = self.candidates {
                    *log.borrow_mut() = Some(compared);
                }
                let name = if kind == FunctionKind::MinBy {
                    "min_by"
                } else {
                    "max_by"
                };
                match best {
                    Some((_, u)) => Value::Unit(u),
                    None => {
                        return Err(RuntimeError::at(e.span, |span| {
                            RuntimeErrorKind::EmptySelection {
                                func: name.into(),
                                span,
                            }
                        }));
                    }
                }
            }
            FunctionKind::Filter | FunctionKind::Any | FunctionKind::All => {
                let units = self.expr(&args[0], frame)?.units();
                let (slot, predicate) = lambda(1);
                let mut kept = Vec::new();
                for &u in units.iter() {
                    frame[slot] = Value::Unit(u);
                    let holds = self.expr(predicate, frame)?.bool();
                    match kind {
                        FunctionKind::Any if holds => return Ok(Value::Bool(true)),
                        FunctionKind::All if !holds => return Ok(Value::Bool(false)),
                        FunctionKind::Filter if holds => kept.push(u),
                        _ => {}
                    }
                }
                match kind {
                    FunctionKind::Filter => Value::Units(Rc::from(kept)),
                    FunctionKind::Any => Value::Bool(false),
                    _ => Value::Bool(true),
                }
            }
            FunctionKind::Min | FunctionKind::Max | FunctionKind::Abs | FunctionKind::Clamp => {
                let v = args
                    .iter()
                    .map(|a| Ok(self.expr(a, frame)?.number()))
                    .collect::<Result<Vec<f64>>>()?;
                let r = match kind {
                    FunctionKind::Min => v[0].min(v[1]),
                    FunctionKind::Max => v[0].max(v[1]),
                    FunctionKind::Abs => v[0].abs(),
                    _ => v[0].max(v[1]).min(v[2]),
                };
                finite(r, e)?
            }
        })
    }
}

fn finite(v: f64, e: &Expr) -> Result<Value> {
    if v.is_nan() {
        return Err(RuntimeError::at(e.span, |span| {
            RuntimeErrorKind::NotANumber { span }
        }));
    }
    Ok(Value::Number(v))
}

pub(super) fn compare(op: Compare, a: &Value, b: &Value) -> bool {
    if let (Value::Number(x), Value::Number(y)) = (a, b) {
        return match op {
            Compare::Eq => x == y,
            Compare::Ne => x != y,
            Compare::Lt => x < y,
            Compare::Le => x <= y,
            Compare::Gt => x > y,
            Compare::Ge => x >= y,
        };
    }
    match op {
        Compare::Eq => a == b,
        Compare::Ne => a != b,
        _ => unreachable!("checked program: ordered comparison of {a:?} and {b:?}"),
    }
}

fn direction(v: &Value) -> Direction {
    match v {
        Value::Symbol(Symbol::Direction(d)) => *d,
        other => unreachable!("checked program: expected a direction, got {other:?}"),
    }
}

fn last_name(attr: LastAttr) -> &'static str {
    crate::builtins::ATTRS
        .iter()
        .find(|a| a.attr == Attr::Last(attr))
        .map_or("field", |a| a.name)
}

/// Action lengths must be positive (a push height may be zero: on the table).
fn check_options(kind: ActionKind, options: &[Expr], values: &[Value]) -> Result<()> {
    let spec = crate::builtins::ACTIONS
        .iter()
        .find(|a| a.kind == kind)
        .expect("action spec");
    for ((option, expr), value) in spec.options.iter().zip(options).zip(values) {
        // Any angle is a direction.
        if let (Value::Number(v), false) = (value, option.ty == Type::Angle) {
            let bad = *v < 0.0 || (*v == 0.0 && option.name != "height");
            if bad {
                return Err(RuntimeError::at(expr.span, |span| {
                    RuntimeErrorKind::BadOption {
                        action: spec.name.into(),
                        option: option.name.into(),
                        value: format!("{:.1} mm", v * 1000.0),
                        span,
                    }
                }));
            }
        }
    }
    // A push's range: `min` no longer than `max`.
    if let (ActionKind::Push, [max, _, _, min, ..], [_, _, _, min_expr, ..]) =
        (kind, values, options)
        && min.number() > max.number()
    {
        return Err(RuntimeError::at(min_expr.span, |span| {
            RuntimeErrorKind::BadOption {
                action: spec.name.into(),
                option: "min".into(),
                value: format!(
                    "{:.1} mm, longer than `max` ({:.1} mm)",
                    min.number() * 1000.0,
                    max.number() * 1000.0
                ),
                span,
            }
        }));
    }
    Ok(())
}
