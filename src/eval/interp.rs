//! The interpreter: evaluates a checked strategy's clauses against a [`DecisionContext`].
//!
//! Pure and bounded: it reads the context, never changes anything, and counts every step
//! against a limit. Names were resolved by the checker; here there are only ids and slots.

use std::cell::{Cell, RefCell};

use super::afresh::Afresh;
use super::context::DecisionContext;
use super::error::{RuntimeError, RuntimeErrorKind};
use super::explain::{ClauseKind, ClauseRecord, Explanation, Shown};
use super::expr::Eval;
use super::value::{Action, Decision, UnitId, Value};
use crate::check::Program;
use crate::check::program::{Clause, Literal, OptionValue, Strategy};

/// Bounds on one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Expression steps per clause evaluation.
    pub steps: u64,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits { steps: 1_000_000 }
    }
}

type Result<T> = std::result::Result<T, RuntimeError>;

/// Evaluates one strategy of a program.
///
/// ```
/// use pile::eval::{ContextSnapshot, Decision, Interpreter};
/// let program = pile::check::check_source("s.pile", "
///     strategy grab {
///         incomplete when scene.units.count > 0
///         select min_by(scene.units, u -> u.area)
///         confident when true
///         complete grasp(target)
///     }").unwrap();
/// let interp = Interpreter::new(&program, "grab").unwrap();
/// let ctx: ContextSnapshot = serde_json::from_str(
///     r#"{"units": [{"id": 1, "area": 0.004}, {"id": 2, "area": 0.001}]}"#).unwrap();
/// let Decision::Act { target, .. } = interp.decide(&ctx).unwrap() else { panic!() };
/// assert_eq!(target.0, 2);
/// ```
#[derive(Clone)]
pub struct Interpreter<'p> {
    pub(super) program: &'p Program,
    pub(super) strategy: &'p Strategy,
    pub(super) params: Vec<Literal>,
    pub(super) limits: Limits,
}

impl<'p> Interpreter<'p> {
    /// An interpreter for the strategy called `name`, with its params at their defaults.
    pub fn new(program: &'p Program, name: &str) -> Option<Interpreter<'p>> {
        let strategy = program.strategy(name)?;
        Some(Interpreter {
            program,
            strategy,
            params: strategy.params.iter().map(|p| p.default).collect(),
            limits: Limits::default(),
        })
    }

    /// The same interpreter with other param values (see [`crate::check::parse_overrides`]).
    pub fn with_params(mut self, params: Vec<Literal>) -> Self {
        assert_eq!(
            params.len(),
            self.strategy.params.len(),
            "one value per param"
        );
        self.params = params;
        self
    }

    /// The same interpreter with other limits.
    pub fn with_limits(mut self, limits: Limits) -> Self {
        self.limits = limits;
        self
    }

    /// The limits of every evaluation.
    pub fn limits(&self) -> Limits {
        self.limits
    }

    /// The program the strategy belongs to.
    pub fn program(&self) -> &'p Program {
        self.program
    }

    /// The strategy being run.
    pub fn strategy(&self) -> &'p Strategy {
        self.strategy
    }

    /// The current value of every param, by name.
    pub fn params(&self) -> impl Iterator<Item = (&str, Literal)> {
        self.strategy
            .params
            .iter()
            .map(|p| p.name.as_str())
            .zip(self.params.iter().copied())
    }

    /// The value of a perception option, with params resolved.
    pub fn perception_option(&self, name: &str) -> Option<f64> {
        let (_, value) = self
            .strategy
            .perception
            .options
            .iter()
            .find(|(n, _)| *n == name)?;
        let literal = match value {
            OptionValue::Literal(l) => *l,
            OptionValue::Param(i) => self.params[*i],
        };
        match literal {
            Literal::Number(v) => Some(v),
            Literal::Bool(_) => None,
        }
    }

    /// One whole decision of the framework (Fig. 3): TaskIncomplete, SelectTarget
    /// (ContinueTestingLastTarget or HighestUtilityTarget), then SelectAction
    /// (ConfidentOfSingulation: CompleteAction or TestAction).
    pub fn decide(&self, ctx: &dyn DecisionContext) -> Result<Decision> {
        self.decide_logged(ctx, &mut None)
    }

    /// The same decision with its [`Explanation`]: every clause evaluated, the parts of each
    /// condition and what `select` compared.
    pub fn decide_explained(&self, ctx: &dyn DecisionContext) -> Result<(Decision, Explanation)> {
        let mut log = Some(Explanation::default());
        let decision = self.decide_logged(ctx, &mut log)?;
        Ok((decision, log.unwrap_or_default()))
    }

    fn decide_logged(&self, ctx: &dyn DecisionContext, log: &mut Log) -> Result<Decision> {
        if !self.incomplete_logged(ctx, log)? {
            return Ok(Decision::Done);
        }
        let units = ctx.units();
        let last = ctx.last_target().filter(|t| units.contains(t));
        let (target, kept) = match last {
            Some(t) if self.keep_logged(ctx, t, log)? => (t, true),
            _ => {
                // The last target, dropped, is given up for `select` as for the loop.
                let dropping = Afresh {
                    inner: ctx,
                    chosen: None,
                    dropped: ctx.last_target(),
                };
                (self.select_logged(&dropping, log)?, false)
            }
        };
        // A unit chosen, not kept, starts afresh for the rest of the decision too.
        let afresh = Afresh {
            inner: ctx,
            chosen: Some(target),
            dropped: ctx.last_target(),
        };
        let ctx: &dyn DecisionContext = if kept { ctx } else { &afresh };
        let confident = self.confident_logged(ctx, target, log)?;
        let action = self.action_logged(ctx, target, confident, log)?;
        Ok(Decision::Act {
            target,
            kept,
            confident,
            action,
        })
    }

    /// TaskIncomplete.
    pub fn incomplete(&self, ctx: &dyn DecisionContext) -> Result<bool> {
        self.incomplete_logged(ctx, &mut None)
    }

    fn incomplete_logged(&self, ctx: &dyn DecisionContext, log: &mut Log) -> Result<bool> {
        let clause = &self.strategy.incomplete;
        let kind = if clause.negate {
            ClauseKind::Done
        } else {
            ClauseKind::Incomplete
        };
        let value = self.clause(ctx, None, clause, kind, log)?.bool();
        Ok(value != clause.negate)
    }

    /// ContinueTestingLastTarget, with `target` = the last target. `false` without a clause.
    pub fn keep_target(&self, ctx: &dyn DecisionContext, last_target: UnitId) -> Result<bool> {
        self.keep_logged(ctx, last_target, &mut None)
    }

    fn keep_logged(&self, ctx: &dyn DecisionContext, last: UnitId, log: &mut Log) -> Result<bool> {
        match &self.strategy.keep {
            Some(clause) => Ok(self
                .clause(ctx, Some(last), clause, ClauseKind::Keep, log)?
                .bool()),
            None => Ok(false),
        }
    }

    /// HighestUtilityTarget.
    pub fn select(&self, ctx: &dyn DecisionContext) -> Result<UnitId> {
        self.select_logged(ctx, &mut None)
    }

    fn select_logged(&self, ctx: &dyn DecisionContext, log: &mut Log) -> Result<UnitId> {
        let clause = &self.strategy.select;
        let unit = self
            .clause(ctx, None, clause, ClauseKind::Select, log)?
            .unit();
        if !ctx.units().contains(&unit) {
            return Err(RuntimeError::at(clause.body.expr.span, |span| {
                RuntimeErrorKind::UnknownUnit { unit: unit.0, span }
            }));
        }
        Ok(unit)
    }

    /// ConfidentOfSingulation for `target`.
    pub fn confident(&self, ctx: &dyn DecisionContext, target: UnitId) -> Result<bool> {
        self.confident_logged(ctx, target, &mut None)
    }

    fn confident_logged(
        &self,
        ctx: &dyn DecisionContext,
        target: UnitId,
        log: &mut Log,
    ) -> Result<bool> {
        let clause = &self.strategy.confident;
        Ok(self
            .clause(ctx, Some(target), clause, ClauseKind::Confident, log)?
            .bool())
    }

    /// CompleteAction when `confident`, else TestAction, for `target`.
    pub fn action(
        &self,
        ctx: &dyn DecisionContext,
        target: UnitId,
        confident: bool,
    ) -> Result<Action> {
        self.action_logged(ctx, target, confident, &mut None)
    }

    fn action_logged(
        &self,
        ctx: &dyn DecisionContext,
        target: UnitId,
        confident: bool,
        log: &mut Log,
    ) -> Result<Action> {
        let (clause, kind) = match (&self.strategy.test, confident) {
            (_, true) | (None, false) => (&self.strategy.complete, ClauseKind::Complete),
            (Some(test), false) => (test, ClauseKind::Test),
        };
        match self.clause(ctx, Some(target), clause, kind, log)? {
            Value::Action(action) => Ok(action),
            other => unreachable!("checked program: action clause gave {other:?}"),
        }
    }

    /// Evaluates one clause; with a log, records it (conditions part by part, `select`
    /// with what it compared).
    fn clause(
        &self,
        ctx: &dyn DecisionContext,
        target: Option<UnitId>,
        clause: &Clause,
        kind: ClauseKind,
        log: &mut Log,
    ) -> Result<Value> {
        let candidates = RefCell::new(None);
        let explaining = log.is_some();
        let eval = Eval {
            interp: self,
            ctx,
            target,
            steps: Cell::new(0),
            depth: Cell::new(0),
            candidates: (explaining && kind == ClauseKind::Select).then_some(&candidates),
        };
        let Some(explanation) = log else {
            return eval.body(&clause.body, Vec::new());
        };
        let mut parts = Vec::new();
        let value = match kind {
            ClauseKind::Incomplete
            | ClauseKind::Done
            | ClauseKind::Keep
            | ClauseKind::Confident => {
                let mut frame = vec![Value::Bool(false); clause.body.slots];
                eval.condition(&clause.body.expr, &mut frame, &mut parts)?
            }
            _ => eval.body(&clause.body, Vec::new())?,
        };
        explanation.clauses.push(ClauseRecord {
            clause: kind,
            value: Shown::from(&value),
            parts,
            candidates: candidates.into_inner().unwrap_or_default(),
        });
        Ok(value)
    }
}

/// Where a decision records its explanation, if it is asked for one.
type Log = Option<Explanation>;
