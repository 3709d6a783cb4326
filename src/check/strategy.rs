//! Checking strategies: params, lets, perception, and the framework's clauses (Fig. 3).

use std::collections::HashMap;
use std::rc::Rc;

use super::expr::{Scope, StrategyNames};
use super::program::{Body, Clause, ExprKind, Literal, Param, Perception, Strategy};
use super::types::Type;
use super::{CheckError, Checker, value_meaning};
use crate::builtins::{self, PerceptionKind};
use crate::source::{FileId, Span};
use crate::syntax::ast::{self, ClauseKind, UnaryOp};

/// The clause names, as written, for messages.
fn clause_name(kind: &ClauseKind) -> &'static str {
    match kind {
        ClauseKind::Param { .. } => "param",
        ClauseKind::Let { .. } => "let",
        ClauseKind::Perception { .. } => "perception",
        ClauseKind::Incomplete(_) => "incomplete when",
        ClauseKind::Done(_) => "done when",
        ClauseKind::Keep(_) => "keep target when",
        ClauseKind::Select(_) => "select",
        ClauseKind::Confident(_) => "confident when",
        ClauseKind::Complete(_) => "complete",
        ClauseKind::Test(_) => "test",
    }
}

/// A literal value and its type: `6.0` (number), `2` (count), `4cm`, `-1` (number), `true`.
pub fn literal(e: &ast::Expr) -> Option<(Literal, Type)> {
    use ast::ExprKind as K;
    match &e.kind {
        // How the literal is written decides: `6` is a count, `6.0` a number.
        K::Count(v) => Some((Literal::Number(*v), Type::Count)),
        K::Number(v) => Some((Literal::Number(*v), Type::Number)),
        K::Quantity(v, u) => {
            use ast::QuantityUnit::*;
            let ty = match u {
                Mm | Cm | M => Type::Length,
                Mm2 | Cm2 | M2 => Type::Area,
                Deg | Rad => Type::Angle,
            };
            Some((Literal::Number(v * u.to_si()), ty))
        }
        K::Bool(b) => Some((Literal::Bool(*b), Type::Bool)),
        K::Unary(UnaryOp::Neg, inner) => match literal(inner)? {
            (Literal::Number(v), ty) if ty != Type::Bool => Some((
                Literal::Number(-v),
                if ty == Type::Count { Type::Number } else { ty },
            )),
            _ => None,
        },
        _ => None,
    }
}

impl Checker {
    /// Checks every strategy of the user's file.
    pub(super) fn strategies(
        &mut self,
        file: FileId,
        module: usize,
        ast: &ast::File,
    ) -> Vec<Strategy> {
        let mut out = Vec::new();
        let mut seen: HashMap<String, Span> = HashMap::new();
        for item in &ast.items {
            let ast::Item::Strategy(decl) = item else {
                continue;
            };
            if let Some(first) = seen.insert(decl.name.node.clone(), decl.name.span) {
                self.error(file, super::duplicate(&decl.name, first));
            }
            if let Some(strategy) = self.strategy(file, module, decl) {
                out.push(strategy);
            }
        }
        out
    }

    fn strategy(
        &mut self,
        file: FileId,
        module: usize,
        decl: &ast::StrategyDecl,
    ) -> Option<Strategy> {
        let mut names = Rc::new(StrategyNames::default());
        let mut let_depths = Vec::new();
        let mut params = Vec::new();
        let mut lets = Vec::new();
        let mut first: HashMap<&'static str, Span> = HashMap::new();
        let mut defined: HashMap<String, Span> = HashMap::new();
        let mut evidence: Vec<(String, Span)> = Vec::new();

        // Duplicate clauses, and the one conflict among them: `incomplete when` vs `done when`.
        for clause in &decl.clauses {
            let name = clause_name(&clause.kind);
            if matches!(name, "param" | "let") {
                continue;
            }
            if let Some(prev) = first.get(name) {
                self.error(
                    file,
                    CheckError::DuplicateClause {
                        clause: name.into(),
                        span: clause.keyword.into(),
                        first: (*prev).into(),
                    },
                );
            } else {
                first.insert(name, clause.keyword);
            }
        }
        if let (Some(a), Some(b)) = (first.get("incomplete when"), first.get("done when")) {
            let (first_clause, second_clause, first_span, span) = if a.start < b.start {
                ("incomplete when", "done when", *a, *b)
            } else {
                ("done when", "incomplete when", *b, *a)
            };
            self.error(
                file,
                CheckError::ConflictingClauses {
                    first_clause: first_clause.into(),
                    second_clause: second_clause.into(),
                    span: span.into(),
                    first: first_span.into(),
                    help: Some("`done when X` is `incomplete when not X`: keep one of them".into()),
                },
            );
        }

        // Params and lets, in order: each sees the ones before it.
        for clause in &decl.clauses {
            match &clause.kind {
                ClauseKind::Param { name, value } => {
                    if !self.new_name(file, name, &mut defined) {
                        continue;
                    }
                    let Some((default, ty)) = literal(value) else {
                        self.error(file, CheckError::NotLiteral {
                            what: format!("the value of param `{}`", name.node),
                            span: value.span.into(),
                            help: Some("params take a number, a quantity such as `4cm`, or a boolean; compute with `let`".into()),
                        });
                        continue;
                    };
                    Rc::make_mut(&mut names).push_param(&name.node, ty);
                    params.push(Param {
                        name: name.node.clone(),
                        ty,
                        default,
                        span: name.span,
                    });
                }
                ClauseKind::Let { name, value } => {
                    let mut scope = Scope::new(module, file, Ok(()));
                    scope.strategy = Some(names.clone());
                    let body = self.expr(&mut scope, value);
                    evidence.append(&mut scope.evidence);
                    let (used_target, slots) = (scope.used_target, scope.slots());
                    drop(scope);
                    if self.new_name(file, name, &mut defined) {
                        let what = format!("let `{}`", name.node);
                        let depth = self.within_depth(file, &body, what, name.span, &let_depths);
                        let_depths.push(depth);
                        Rc::make_mut(&mut names).push_let(&name.node, body.ty, used_target);
                        lets.push(Body { expr: body, slots });
                    }
                }
                _ => {}
            }
        }

        let mut perception = Perception {
            kind: PerceptionKind::Sparse,
            options: self.perception_defaults(builtins::perception("sparse").expect("sparse")),
        };
        let mut perception_span = None;
        let mut clause = |checker: &mut Checker,
                          kind: &ClauseKind,
                          e: &ast::Expr,
                          target: Result<(), &'static str>,
                          ty: Type,
                          span: Span| {
            let mut scope = Scope::new(module, file, target);
            scope.strategy = Some(names.clone());
            let body = checker.expr(&mut scope, e);
            let help = match (kind, body.ty) {
                (ClauseKind::Select(_), Type::Units) => {
                    Some("select one unit, e.g. `smallest_footprint(scene.units)`".into())
                }
                (ClauseKind::Complete(_) | ClauseKind::Test(_), Type::Unit) => {
                    Some("give an action, e.g. `grasp(target)` or `push(target)`".into())
                }
                _ => None,
            };
            checker.expect(file, &body, ty, help);
            checker.within_depth(file, &body, "this clause".into(), span, &let_depths);
            evidence.append(&mut scope.evidence);
            Clause {
                body: Body {
                    expr: body,
                    slots: scope.slots(),
                },
                negate: matches!(kind, ClauseKind::Done(_)),
                span,
            }
        };
        let (mut incomplete, mut keep, mut select, mut confident, mut complete, mut test) =
            (None, None, None, None, None, None);
        for c in &decl.clauses {
            let k = &c.kind;
            let name = clause_name(k);
            let is_first = first.get(name) == Some(&c.keyword);
            match k {
                ClauseKind::Param { .. } | ClauseKind::Let { .. } => {}
                ClauseKind::Perception { module: m, options } => {
                    if let Some(p) = self.perception(file, m, options, &params)
                        && is_first
                    {
                        perception = p;
                        perception_span = Some(c.keyword.to(m.span));
                    }
                }
                ClauseKind::Incomplete(e) | ClauseKind::Done(e) => {
                    let checked = clause(self, k, e, Err(name), Type::Bool, c.span);
                    incomplete = incomplete.or(Some(checked));
                }
                ClauseKind::Keep(e) => {
                    let checked = clause(self, k, e, Ok(()), Type::Bool, c.span);
                    keep = keep.or(Some(checked));
                }
                ClauseKind::Select(e) => {
                    let checked = clause(self, k, e, Err("select"), Type::Unit, c.span);
                    select = select.or(Some(checked));
                }
                ClauseKind::Confident(e) => {
                    let checked = clause(self, k, e, Ok(()), Type::Bool, c.span);
                    confident = confident.or(Some(checked));
                }
                ClauseKind::Complete(e) => {
                    let checked = clause(self, k, e, Ok(()), Type::Action, c.span);
                    complete = complete.or(Some(checked));
                }
                ClauseKind::Test(e) => {
                    let checked = clause(self, k, e, Ok(()), Type::Action, c.span);
                    test = test.or(Some(checked));
                }
            }
        }

        if perception.kind == PerceptionKind::None
            && let (Some((query, span)), Some(p)) = (evidence.first(), perception_span)
        {
            self.error(
                file,
                CheckError::NeedsPerception {
                    query: query.clone(),
                    span: (*span).into(),
                    perception: p.into(),
                },
            );
        }

        let always_confident = confident
            .as_ref()
            .is_some_and(|c| matches!(c.body.expr.kind, ExprKind::Bool(true)));
        let missing: &[(&str, bool, &str)] = &[
            (
                "incomplete when",
                incomplete.is_none(),
                "say when the task is incomplete, e.g. `incomplete when scene.units.count > 0`",
            ),
            (
                "select",
                select.is_none(),
                "say which unit to target, e.g. `select smallest_footprint(scene.units)`",
            ),
            (
                "confident when",
                confident.is_none(),
                "say when a target is singulated, e.g. `confident when target.ratio > 6`",
            ),
            (
                "complete",
                complete.is_none(),
                "give the complete action, e.g. `complete grasp(target)`",
            ),
            (
                "test",
                test.is_none() && !always_confident,
                "give the test action, e.g. `test push(target)` (only `confident when true` needs none)",
            ),
        ];
        for (clause, is_missing, help) in missing {
            if *is_missing {
                self.error(
                    file,
                    CheckError::MissingClause {
                        strategy: decl.name.node.clone(),
                        clause: (*clause).into(),
                        span: decl.name.span.into(),
                        help: Some((*help).into()),
                    },
                );
            }
        }
        Some(Strategy {
            name: decl.name.node.clone(),
            span: decl.name.span,
            params,
            lets,
            perception,
            incomplete: incomplete?,
            keep,
            select: select?,
            confident: confident?,
            complete: complete?,
            test,
        })
    }

    /// Registers a strategy-level name, reporting clashes. `false` when it cannot be used.
    fn new_name(
        &mut self,
        file: FileId,
        name: &ast::Ident,
        defined: &mut HashMap<String, Span>,
    ) -> bool {
        if let Some(meaning) = value_meaning(&name.node) {
            self.error(file, super::reserved(name, meaning));
            return false;
        }
        if let Some(first) = defined.get(&name.node) {
            self.error(file, super::duplicate(name, *first));
            return false;
        }
        defined.insert(name.node.clone(), name.span);
        true
    }
}
