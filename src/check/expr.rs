//! Checking expressions: name resolution, types, calls and their arguments.

use std::collections::HashMap;
use std::rc::Rc;

use super::depth::MAX_EVAL_DEPTH;
use super::help::{arithmetic_help, article, comparison_help, list, mismatch_help};
use super::program::{Arith, Compare, Expr, ExprKind};
use super::types::{Type, arithmetic};
use super::{CheckError, Checker, did_you_mean, value_meaning};
use crate::builtins::{self, Root};
use crate::source::{FileId, Span};
use crate::syntax::ast::{self, BinaryOp, UnaryOp};

/// The names a strategy's clauses can see besides locals.
#[derive(Debug, Clone, Default)]
pub(super) struct StrategyNames {
    /// Params: name and type.
    pub params: Vec<(String, Type)>,
    /// Strategy-level lets: name, type, whether it reads `target`.
    pub lets: Vec<(String, Type, bool)>,
    /// Where each name is in `params` or `lets`, so that a strategy of thousands of lets
    /// checks in linear time.
    index: HashMap<String, Named>,
}

#[derive(Debug, Clone, Copy)]
enum Named {
    Param(usize),
    Let(usize),
}

impl StrategyNames {
    pub fn push_param(&mut self, name: &str, ty: Type) {
        self.index
            .entry(name.to_string())
            .or_insert(Named::Param(self.params.len()));
        self.params.push((name.to_string(), ty));
    }

    pub fn push_let(&mut self, name: &str, ty: Type, reads_target: bool) {
        self.index
            .entry(name.to_string())
            .or_insert(Named::Let(self.lets.len()));
        self.lets.push((name.to_string(), ty, reads_target));
    }
}

/// What an expression being checked can see.
pub(super) struct Scope {
    pub module: usize,
    pub file: FileId,
    locals: Vec<(String, usize, Type)>,
    next_slot: usize,
    max_slots: usize,
    pub strategy: Option<Rc<StrategyNames>>,
    /// `Ok` where `target` is available, else the clause's name.
    pub target: Result<(), &'static str>,
    /// Whether `target` was read.
    pub used_target: bool,
    /// Evidence queries read (for the `perception none` check).
    pub evidence: Vec<(String, Span)>,
}

impl Scope {
    pub fn new(module: usize, file: FileId, target: Result<(), &'static str>) -> Scope {
        Scope {
            module,
            file,
            locals: Vec::new(),
            next_slot: 0,
            max_slots: 0,
            strategy: None,
            target,
            used_target: false,
            evidence: Vec::new(),
        }
    }

    /// Binds a new local in a fresh slot.
    pub fn bind(&mut self, name: &str, ty: Type) -> usize {
        let slot = self.next_slot;
        self.next_slot += 1;
        self.max_slots = self.max_slots.max(self.next_slot);
        self.locals.push((name.to_string(), slot, ty));
        slot
    }

    pub(super) fn unbind(&mut self, count: usize) {
        for _ in 0..count {
            self.locals.pop();
        }
    }

    /// Slots the body needs.
    pub fn slots(&self) -> usize {
        self.max_slots
    }

    fn visible_values(&self) -> Vec<String> {
        let mut names: Vec<String> = self.locals.iter().map(|(n, _, _)| n.clone()).collect();
        if let Some(s) = &self.strategy {
            names.extend(s.params.iter().map(|(n, _)| n.clone()));
            names.extend(s.lets.iter().map(|(n, _, _)| n.clone()));
        }
        names.extend(builtins::ROOTS.iter().map(|r| r.name.to_string()));
        names.extend(
            builtins::SYMBOLS
                .iter()
                .map(|s| s.symbol.name().to_string()),
        );
        names
    }
}

pub(super) fn mk(kind: ExprKind, ty: Type, span: Span) -> Expr {
    Expr { kind, ty, span }
}

impl Checker {
    /// Reports a mismatch unless `e` fits `expected`.
    pub(super) fn expect(&mut self, file: FileId, e: &Expr, expected: Type, help: Option<String>) {
        if !e.ty.fits(expected) {
            let help = help.or_else(|| mismatch_help(e, expected));
            self.error(
                file,
                CheckError::TypeMismatch {
                    expected: article(expected),
                    found: article(e.ty),
                    span: e.span.into(),
                    help,
                },
            );
        }
    }

    /// Checks `e`, following no deeper than evaluation may nest (see [`super::depth`]).
    pub(super) fn expr(&mut self, s: &mut Scope, e: &ast::Expr) -> Expr {
        if self.nesting >= MAX_EVAL_DEPTH {
            self.error(
                s.file,
                CheckError::TooDeep {
                    what: "this expression".into(),
                    depth: self.nesting + 1,
                    limit: MAX_EVAL_DEPTH,
                    span: e.span.into(),
                },
            );
            return mk(ExprKind::Bool(false), Type::Error, e.span);
        }
        self.nesting += 1;
        let out = self.expr_node(s, e);
        self.nesting -= 1;
        out
    }

    fn expr_node(&mut self, s: &mut Scope, e: &ast::Expr) -> Expr {
        let span = e.span;
        match &e.kind {
            ast::ExprKind::Count(v) => mk(ExprKind::Number(*v), Type::Count, span),
            ast::ExprKind::Number(v) => mk(ExprKind::Number(*v), Type::Number, span),
            ast::ExprKind::Quantity(v, unit) => {
                use ast::QuantityUnit::*;
                let ty = match unit {
                    Mm | Cm | M => Type::Length,
                    Mm2 | Cm2 | M2 => Type::Area,
                    Deg | Rad => Type::Angle,
                };
                mk(ExprKind::Number(v * unit.to_si()), ty, span)
            }
            ast::ExprKind::Bool(b) => mk(ExprKind::Bool(*b), Type::Bool, span),
            ast::ExprKind::Name(name) => self.name(s, name, span),
            ast::ExprKind::Field(base, field) => self.field(s, base, field, span),
            ast::ExprKind::Call { func, args } => self.call(s, func, args, span),
            ast::ExprKind::Unary(op, inner) => {
                let inner = self.expr(s, inner);
                match op {
                    UnaryOp::Not => {
                        self.expect(s.file, &inner, Type::Bool, None);
                        mk(ExprKind::Not(Box::new(inner)), Type::Bool, span)
                    }
                    UnaryOp::Neg => {
                        let ty = if inner.ty.is_numeric() || inner.ty == Type::Error {
                            if inner.ty == Type::Count {
                                Type::Number
                            } else {
                                inner.ty
                            }
                        } else {
                            self.expect(s.file, &inner, Type::Number, None);
                            Type::Error
                        };
                        mk(ExprKind::Neg(Box::new(inner)), ty, span)
                    }
                }
            }
            ast::ExprKind::Binary(op, l, r) => self.binary(s, *op, l, r, span),
            ast::ExprKind::If(c, t, f) => {
                let c = self.expr(s, c);
                self.expect(s.file, &c, Type::Bool, None);
                let t = self.expr(s, t);
                let f = self.expr(s, f);
                let ty = self.unify(s.file, &t, &f, "the branches of `if` must have one type");
                mk(
                    ExprKind::If(Box::new(c), Box::new(t), Box::new(f)),
                    ty,
                    span,
                )
            }
            ast::ExprKind::Block(lets, value) => {
                let mut bound = Vec::new();
                for (name, v) in lets {
                    let v = self.expr(s, v);
                    if let Some(meaning) = value_meaning(&name.node) {
                        self.error(s.file, super::reserved(name, meaning));
                    }
                    let slot = s.bind(&name.node, v.ty);
                    bound.push((slot, v));
                }
                let mut out = self.expr(s, value);
                s.unbind(bound.len());
                for (slot, v) in bound.into_iter().rev() {
                    let ty = out.ty;
                    out = mk(ExprKind::Bind(slot, Box::new(v), Box::new(out)), ty, span);
                }
                out
            }
            ast::ExprKind::Lambda(..) => {
                self.error(
                    s.file,
                    CheckError::MisplacedLambda {
                        span: span.into(),
                        help: Some("write e.g. `min_by(scene.units, u -> u.area)`".into()),
                    },
                );
                mk(ExprKind::Bool(false), Type::Error, span)
            }
        }
    }

    fn name(&mut self, s: &mut Scope, name: &str, span: Span) -> Expr {
        if let Some((_, slot, ty)) = s.locals.iter().rev().find(|(n, _, _)| n == name) {
            return mk(ExprKind::Local(*slot), *ty, span);
        }
        if let Some(names) = &s.strategy {
            match names.index.get(name) {
                Some(&Named::Let(i)) => {
                    let (_, ty, needs_target) = names.lets[i];
                    if needs_target {
                        self.target_use(s, span, Some(name));
                    }
                    return mk(ExprKind::Let(i), ty, span);
                }
                Some(&Named::Param(i)) => {
                    return mk(ExprKind::Param(i), names.params[i].1, span);
                }
                None => {}
            }
        }
        if let Some(root) = builtins::ROOTS.iter().find(|r| r.name == name) {
            if root.root == Root::Target {
                self.target_use(s, span, None);
                return mk(ExprKind::Target, Type::Unit, span);
            }
            let field = builtins::attrs_of(root.ty).next().map_or("", |a| a.name);
            self.error(
                s.file,
                CheckError::RootValue {
                    root: name.into(),
                    span: span.into(),
                    help: Some(format!("read one of its fields, e.g. `{name}.{field}`")),
                },
            );
            return mk(ExprKind::Bool(false), Type::Error, span);
        }
        if let Some(symbol) = builtins::symbol(name) {
            return mk(
                ExprKind::Symbol(symbol),
                Type::Symbol(symbol.family()),
                span,
            );
        }
        let visible = s.visible_values();
        let mut help = did_you_mean(name, visible.iter().map(String::as_str));
        if help.is_none() && self.modules[s.module].scope.contains_key(name)
            || builtins::function(name).is_some()
            || builtins::action(name).is_some()
        {
            help = Some(format!(
                "`{name}` is a function: call it, as in `{name}(...)`"
            ));
        }
        if help.is_none() {
            help = Some(match s.strategy {
                None => "a def sees only its parameters, scene, last and history".into(),
                Some(_) => format!("declare it in the strategy, e.g. `param {name} = 10`"),
            });
        }
        self.error(
            s.file,
            CheckError::UnknownName {
                name: name.into(),
                span: span.into(),
                help,
            },
        );
        mk(ExprKind::Bool(false), Type::Error, span)
    }

    fn target_use(&mut self, s: &mut Scope, span: Span, via: Option<&str>) {
        s.used_target = true;
        if let Err(clause) = s.target {
            let help = match (clause, via) {
                ("def", _) => "pass the unit as a parameter: `def f(u: unit) = ...`".to_string(),
                (_, Some(name)) => format!("`{name}` reads `target`; only keep target when, confident when, complete and test have a target"),
                _ => "only keep target when, confident when, complete and test have a target; select a unit from `scene.units` instead".to_string(),
            };
            self.error(
                s.file,
                CheckError::TargetUnavailable {
                    clause: clause.into(),
                    span: span.into(),
                    help: Some(help),
                },
            );
        }
    }

    fn field(&mut self, s: &mut Scope, base: &ast::Expr, field: &ast::Ident, span: Span) -> Expr {
        // `scene.units`, `last.ratio`, `history.pushes`: a root with its field.
        let root = match &base.kind {
            ast::ExprKind::Name(n) => builtins::ROOTS
                .iter()
                .find(|r| r.name == n && r.root != Root::Target)
                .filter(|_| !s.locals.iter().any(|(l, _, _)| l == n)),
            _ => None,
        };
        let (owner, base) = match root {
            Some(root) => (root.ty, None),
            None => {
                let base = self.expr(s, base);
                (base.ty, Some(base))
            }
        };
        if owner == Type::Error {
            return mk(ExprKind::Bool(false), Type::Error, span);
        }
        let Some(attr) = builtins::attrs_of(owner).find(|a| a.name == field.node) else {
            let fields: Vec<&str> = builtins::attrs_of(owner).map(|a| a.name).collect();
            let help = did_you_mean(&field.node, fields.iter().copied())
                .or_else(|| (!fields.is_empty()).then(|| format!("{owner} has {}", list(&fields))));
            self.error(
                s.file,
                CheckError::UnknownField {
                    field: field.node.clone(),
                    ty: format!("`{owner}`"),
                    span: field.span.into(),
                    help,
                },
            );
            return mk(ExprKind::Bool(false), Type::Error, span);
        };
        if attr.evidence {
            s.evidence
                .push((self.sources.slice(span).to_string(), span));
        }
        match base {
            None => mk(ExprKind::RootField(attr.attr), attr.ty, span),
            Some(base) => mk(ExprKind::Field(Box::new(base), attr.attr), attr.ty, span),
        }
    }

    fn binary(
        &mut self,
        s: &mut Scope,
        op: BinaryOp,
        l: &ast::Expr,
        r: &ast::Expr,
        span: Span,
    ) -> Expr {
        let (l, r) = (self.expr(s, l), self.expr(s, r));
        let (lt, rt) = (l.ty, r.ty);
        let bad = |help: Option<String>| CheckError::BadOperands {
            op: op.symbol().into(),
            left: lt.to_string(),
            right: rt.to_string(),
            span: span.into(),
            help,
        };
        let (kind, ty) = match op {
            BinaryOp::And | BinaryOp::Or => {
                self.expect(s.file, &l, Type::Bool, None);
                self.expect(s.file, &r, Type::Bool, None);
                let (l, r) = (Box::new(l), Box::new(r));
                let kind = if op == BinaryOp::And {
                    ExprKind::And(l, r)
                } else {
                    ExprKind::Or(l, r)
                };
                (kind, Type::Bool)
            }
            BinaryOp::Eq
            | BinaryOp::Ne
            | BinaryOp::Lt
            | BinaryOp::Le
            | BinaryOp::Gt
            | BinaryOp::Ge => {
                let ordered = !matches!(op, BinaryOp::Eq | BinaryOp::Ne);
                let ok = if lt == Type::Error || rt == Type::Error {
                    true
                } else if lt.is_numeric() && rt.is_numeric() {
                    lt.same_dimension(rt)
                } else {
                    !ordered && lt == rt && matches!(lt, Type::Bool | Type::Symbol(_) | Type::Unit)
                };
                if !ok {
                    let help = comparison_help(&l, &r, ordered);
                    self.error(s.file, bad(help));
                }
                let cmp = Compare::from_op(op).expect("comparison");
                (ExprKind::Compare(cmp, Box::new(l), Box::new(r)), Type::Bool)
            }
            BinaryOp::Add | BinaryOp::Sub | BinaryOp::Mul | BinaryOp::Div => {
                let ty = arithmetic(op, lt, rt).unwrap_or_else(|| {
                    let help = arithmetic_help(&l, &r, op);
                    self.error(s.file, bad(help));
                    Type::Error
                });
                let arith = match op {
                    BinaryOp::Add => Arith::Add,
                    BinaryOp::Sub => Arith::Sub,
                    BinaryOp::Mul => Arith::Mul,
                    _ => Arith::Div,
                };
                (ExprKind::Arith(arith, Box::new(l), Box::new(r)), ty)
            }
        };
        mk(kind, ty, span)
    }

    fn unify(&mut self, file: FileId, a: &Expr, b: &Expr, why: &str) -> Type {
        if a.ty == Type::Error || b.ty == Type::Error {
            return Type::Error;
        }
        if a.ty.is_numeric() && b.ty.is_numeric() && a.ty.same_dimension(b.ty) {
            return a.ty.join(b.ty);
        }
        if a.ty == b.ty {
            return a.ty;
        }
        self.expect(file, b, a.ty, Some(why.into()));
        Type::Error
    }
}
