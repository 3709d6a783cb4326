//! Checking expressions: name resolution, types, calls and their arguments.

use super::program::{Arith, Compare, Expr, ExprKind};
use super::types::{Family, Type, arithmetic};
use super::{CheckError, Checker, did_you_mean, value_meaning};
use crate::builtins::{self, FunctionKind, ParamType, Root};
use crate::source::{FileId, Span};
use crate::syntax::ast::{self, BinaryOp, UnaryOp};

/// The names a strategy's clauses can see besides locals.
#[derive(Debug, Clone, Default)]
pub(super) struct StrategyNames {
    /// Params: name and type.
    pub params: Vec<(String, Type)>,
    /// Strategy-level lets: name, type, whether it reads `target`.
    pub lets: Vec<(String, Type, bool)>,
}

/// What an expression being checked can see.
pub(super) struct Scope {
    pub module: usize,
    pub file: FileId,
    locals: Vec<(String, usize, Type)>,
    next_slot: usize,
    max_slots: usize,
    pub strategy: Option<StrategyNames>,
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

    fn unbind(&mut self, count: usize) {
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
        names.extend(builtins::SYMBOLS.iter().map(|s| s.symbol.name.to_string()));
        names
    }
}

fn mk(kind: ExprKind, ty: Type, span: Span) -> Expr {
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

    pub(super) fn expr(&mut self, s: &mut Scope, e: &ast::Expr) -> Expr {
        let span = e.span;
        match &e.kind {
            ast::ExprKind::Number(v) => {
                let ty = if v.fract() == 0.0 {
                    Type::Count
                } else {
                    Type::Number
                };
                mk(ExprKind::Number(*v), ty, span)
            }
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
            if let Some(i) = names.lets.iter().position(|(n, _, _)| n == name) {
                let (_, ty, needs_target) = names.lets[i];
                if needs_target {
                    self.target_use(s, span, Some(name));
                }
                return mk(ExprKind::Let(i), ty, span);
            }
            if let Some(i) = names.params.iter().position(|(n, _)| n == name) {
                return mk(ExprKind::Param(i), names.params[i].1, span);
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
            return mk(ExprKind::Symbol(symbol), Type::Symbol(symbol.family), span);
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

    fn call(&mut self, s: &mut Scope, func: &ast::Ident, args: &[ast::Arg], span: Span) -> Expr {
        let name = func.node.as_str();
        if let Some(&id) = self.modules[s.module].scope.get(name) {
            return self.call_def(s, id, func, args, span);
        }
        if let Some(spec) = builtins::function(name) {
            return self.call_builtin(s, spec, args, span);
        }
        if let Some(spec) = builtins::action(name) {
            return self.call_action(s, spec, args, span);
        }
        let mut candidates: Vec<&str> = self.modules[s.module]
            .scope
            .keys()
            .map(String::as_str)
            .collect();
        candidates.extend(builtins::FUNCTIONS.iter().map(|f| f.name));
        candidates.extend(builtins::ACTIONS.iter().map(|a| a.name));
        let mut help = did_you_mean(name, candidates.iter().copied());
        if help.is_none() {
            help = self.stdlib_hint(name);
        }
        self.error(
            s.file,
            CheckError::UnknownFunction {
                name: name.into(),
                span: func.span.into(),
                help,
            },
        );
        for arg in args {
            if !matches!(arg.value.kind, ast::ExprKind::Lambda(..)) {
                self.expr(s, &arg.value);
            }
        }
        mk(ExprKind::Bool(false), Type::Error, span)
    }

    fn call_def(
        &mut self,
        s: &mut Scope,
        id: super::FuncId,
        func: &ast::Ident,
        args: &[ast::Arg],
        span: Span,
    ) -> Expr {
        let decl = self.defs[id.0].decl.clone();
        let names: Vec<&str> = decl.params.iter().map(|p| p.name.node.as_str()).collect();
        let bound = self.bind_args(s, &func.node, &names, args, span);
        let signature = self.def_signature(id, Some((s.file, span)));
        let Some((params, ret)) = signature else {
            return mk(ExprKind::Bool(false), Type::Error, span);
        };
        let mut out = Vec::new();
        for (i, arg) in bound.into_iter().enumerate() {
            match arg {
                Some(arg) => {
                    let e = self.expr(s, arg);
                    self.expect(s.file, &e, params[i], None);
                    out.push(e);
                }
                None => return mk(ExprKind::Bool(false), Type::Error, span),
            }
        }
        mk(ExprKind::Call(id, out), ret, span)
    }

    /// Matches positional and named arguments to `params`; reports every misfit.
    fn bind_args<'a>(
        &mut self,
        s: &mut Scope,
        func: &str,
        params: &[&str],
        args: &'a [ast::Arg],
        span: Span,
    ) -> Vec<Option<&'a ast::Expr>> {
        let mut bound: Vec<Option<&ast::Expr>> = vec![None; params.len()];
        let mut first_span: Vec<Option<Span>> = vec![None; params.len()];
        let positional = args.iter().filter(|a| a.name.is_none()).count();
        if positional > params.len() {
            self.error(
                s.file,
                CheckError::Arity {
                    func: func.into(),
                    expected: params.len(),
                    found: args.len(),
                    span: span.into(),
                    help: None,
                },
            );
        }
        let mut next = 0;
        for arg in args {
            if matches!(arg.value.kind, ast::ExprKind::Lambda(..)) {
                self.error(
                    s.file,
                    CheckError::MisplacedLambda {
                        span: arg.value.span.into(),
                        help: None,
                    },
                );
                continue;
            }
            let index = match &arg.name {
                None => {
                    next += 1;
                    if next > params.len() {
                        continue;
                    }
                    next - 1
                }
                Some(name) => match params.iter().position(|p| *p == name.node) {
                    Some(i) => i,
                    None => {
                        let help = did_you_mean(&name.node, params.iter().copied());
                        self.error(
                            s.file,
                            CheckError::UnknownArgument {
                                func: func.into(),
                                name: name.node.clone(),
                                span: name.span.into(),
                                help,
                            },
                        );
                        continue;
                    }
                },
            };
            if let Some(first) = first_span[index] {
                self.error(
                    s.file,
                    CheckError::DuplicateArgument {
                        name: params[index].into(),
                        span: arg.value.span.into(),
                        first: first.into(),
                    },
                );
                continue;
            }
            first_span[index] = Some(arg.value.span);
            bound[index] = Some(&arg.value);
        }
        if positional <= params.len() {
            for (i, b) in bound.iter().enumerate() {
                if b.is_none() {
                    self.error(
                        s.file,
                        CheckError::MissingArgument {
                            func: func.into(),
                            name: params[i].into(),
                            span: span.into(),
                        },
                    );
                }
            }
        }
        bound
    }

    fn call_builtin(
        &mut self,
        s: &mut Scope,
        spec: &builtins::FunctionSpec,
        args: &[ast::Arg],
        span: Span,
    ) -> Expr {
        if let Some(named) = args.iter().find_map(|a| a.name.as_ref()) {
            self.error(
                s.file,
                CheckError::UnknownArgument {
                    func: spec.name.into(),
                    name: named.node.clone(),
                    span: named.span.into(),
                    help: Some(format!("`{}` takes positional arguments only", spec.name)),
                },
            );
            return mk(ExprKind::Bool(false), Type::Error, span);
        }
        if args.len() != spec.params.len() {
            let sig: Vec<&str> = spec.params.iter().map(|(n, _)| *n).collect();
            self.error(
                s.file,
                CheckError::Arity {
                    func: spec.name.into(),
                    expected: spec.params.len(),
                    found: args.len(),
                    span: span.into(),
                    help: Some(format!("write `{}({})`", spec.name, sig.join(", "))),
                },
            );
            return mk(ExprKind::Bool(false), Type::Error, span);
        }
        let mut out = Vec::new();
        let mut numeric: Option<Type> = None;
        for ((_, pty), arg) in spec.params.iter().zip(args) {
            let e = match (pty, &arg.value.kind) {
                (ParamType::Key | ParamType::Predicate, ast::ExprKind::Lambda(param, body)) => {
                    if let Some(meaning) = value_meaning(&param.node) {
                        self.error(s.file, super::reserved(param, meaning));
                    }
                    let slot = s.bind(&param.node, Type::Unit);
                    let body = self.expr(s, body);
                    s.unbind(1);
                    if *pty == ParamType::Predicate {
                        self.expect(s.file, &body, Type::Bool, None);
                    } else if !body.ty.is_numeric() && body.ty != Type::Error {
                        self.error(
                            s.file,
                            CheckError::TypeMismatch {
                                expected: "a number, count, length, area or angle".into(),
                                found: article(body.ty),
                                span: body.span.into(),
                                help: Some(format!(
                                    "`{}` compares units by a quantity, e.g. `u -> u.area`",
                                    spec.name
                                )),
                            },
                        );
                    }
                    let ty = body.ty;
                    mk(ExprKind::Lambda(slot, Box::new(body)), ty, arg.value.span)
                }
                (ParamType::Key | ParamType::Predicate, _) => {
                    let e = self.expr(s, &arg.value);
                    if e.ty != Type::Error {
                        self.error(s.file, CheckError::TypeMismatch {
                            expected: "a lambda".into(),
                            found: article(e.ty),
                            span: e.span.into(),
                            help: Some(format!("write a lambda such as `u -> u.area` as the last argument of `{}`", spec.name)),
                        });
                    }
                    e
                }
                (_, ast::ExprKind::Lambda(..)) => self.expr(s, &arg.value),
                (ParamType::Exact(t), _) => {
                    let e = self.expr(s, &arg.value);
                    self.expect(s.file, &e, *t, None);
                    e
                }
                (ParamType::Numeric, _) => {
                    let e = self.expr(s, &arg.value);
                    match numeric {
                        _ if e.ty == Type::Error => {}
                        _ if !e.ty.is_numeric() => self.expect(s.file, &e, Type::Number, None),
                        Some(t) if !t.same_dimension(e.ty) => {
                            self.error(
                                s.file,
                                CheckError::TypeMismatch {
                                    expected: article(t),
                                    found: article(e.ty),
                                    span: e.span.into(),
                                    help: Some(format!(
                                        "the arguments of `{}` must have one dimension",
                                        spec.name
                                    )),
                                },
                            );
                        }
                        Some(t) => numeric = Some(t.join(e.ty)),
                        None => numeric = Some(e.ty),
                    }
                    e
                }
            };
            out.push(e);
        }
        let ret = match spec.ret {
            ParamType::Exact(t) => t,
            _ => numeric.unwrap_or(Type::Error),
        };
        let ret = if spec.kind == FunctionKind::Abs && ret == Type::Count {
            Type::Count
        } else {
            ret
        };
        mk(ExprKind::Builtin(spec.kind, out), ret, span)
    }

    fn call_action(
        &mut self,
        s: &mut Scope,
        spec: &builtins::ActionSpec,
        args: &[ast::Arg],
        span: Span,
    ) -> Expr {
        let mut unit = None;
        let mut options: Vec<Option<Expr>> = vec![None; spec.options.len()];
        let mut first: Vec<Option<Span>> = vec![None; spec.options.len()];
        let option_names: Vec<&str> = spec.options.iter().map(|o| o.name).collect();
        for (i, arg) in args.iter().enumerate() {
            match &arg.name {
                None if i == 0 => {
                    let e = self.expr(s, &arg.value);
                    self.expect(
                        s.file,
                        &e,
                        Type::Unit,
                        Some(format!(
                            "`{}` acts on one unit, e.g. `{}(target)`",
                            spec.name, spec.name
                        )),
                    );
                    unit = Some(e);
                }
                None => {
                    let name = spec.options.get(i - 1).map_or("", |o| o.name);
                    let help = if name.is_empty() {
                        format!("`{}` has no more options", spec.name)
                    } else {
                        format!("write `{name}: {}`", s_text(self, &arg.value))
                    };
                    self.error(
                        s.file,
                        CheckError::PositionalOption {
                            func: spec.name.into(),
                            name: name.into(),
                            span: arg.value.span.into(),
                            help: Some(help),
                        },
                    );
                    self.expr(s, &arg.value);
                }
                Some(name) => {
                    let value = self.expr(s, &arg.value);
                    let Some(index) = option_names.iter().position(|o| *o == name.node) else {
                        let help =
                            did_you_mean(&name.node, option_names.iter().copied()).or_else(|| {
                                Some(format!("`{}` takes {}", spec.name, list(&option_names)))
                            });
                        self.error(
                            s.file,
                            CheckError::UnknownArgument {
                                func: spec.name.into(),
                                name: name.node.clone(),
                                span: name.span.into(),
                                help,
                            },
                        );
                        continue;
                    };
                    if let Some(prev) = first[index] {
                        self.error(
                            s.file,
                            CheckError::DuplicateArgument {
                                name: name.node.clone(),
                                span: name.span.into(),
                                first: prev.into(),
                            },
                        );
                        continue;
                    }
                    first[index] = Some(name.span);
                    self.expect(s.file, &value, spec.options[index].ty, None);
                    options[index] = Some(value);
                }
            }
        }
        let Some(unit) = unit else {
            self.error(
                s.file,
                CheckError::MissingArgument {
                    func: spec.name.into(),
                    name: "unit".into(),
                    span: span.into(),
                },
            );
            return mk(ExprKind::Bool(false), Type::Error, span);
        };
        let options = options
            .into_iter()
            .zip(spec.options)
            .map(|(o, spec)| o.unwrap_or_else(|| default_expr(spec, span)))
            .collect();
        mk(
            ExprKind::Action(spec.kind, Box::new(unit), options),
            Type::Action,
            span,
        )
    }
}

/// The checked value of an option's default (registry text such as `4cm` or `away`).
pub(super) fn default_expr(spec: &builtins::OptionSpec, span: Span) -> Expr {
    if let Some(symbol) = builtins::symbol(spec.default) {
        return mk(ExprKind::Symbol(symbol), Type::Symbol(symbol.family), span);
    }
    let value = parse_default(spec.default);
    mk(ExprKind::Number(value), spec.ty, span)
}

/// A registry default such as `4cm`, `10deg` or `5`, in SI units.
pub(crate) fn parse_default(text: &str) -> f64 {
    let split = text
        .find(|c: char| c.is_ascii_alphabetic())
        .unwrap_or(text.len());
    let value: f64 = text[..split].parse().expect("registry default is a number");
    let unit = ast::QuantityUnit::from_suffix(&text[split..]).map_or(1.0, |u| u.to_si());
    value * unit
}

fn s_text(checker: &Checker, e: &ast::Expr) -> String {
    checker.sources.slice(e.span).to_string()
}

fn list(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.as_slice() {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// "a length", "an area", "a unit".
pub(crate) fn article(ty: Type) -> String {
    if ty == Type::Units {
        return "units".into();
    }
    let name = ty.to_string();
    let an = matches!(
        ty,
        Type::Area | Type::Angle | Type::Action | Type::Error | Type::Symbol(Family::ActionKind)
    );
    format!("{} {name}", if an { "an" } else { "a" })
}

fn is_bare_number(e: &Expr) -> bool {
    matches!(e.kind, ExprKind::Number(_)) && matches!(e.ty, Type::Number | Type::Count)
}

fn unit_hint(ty: Type) -> Option<&'static str> {
    match ty {
        Type::Length => Some("a length needs a unit: write e.g. `4cm`, `40mm` or `0.04m`"),
        Type::Area => Some("an area needs a unit: write e.g. `20cm2`"),
        Type::Angle => Some("an angle needs a unit: write e.g. `10deg` or `0.2rad`"),
        _ => None,
    }
}

fn mismatch_help(e: &Expr, expected: Type) -> Option<String> {
    if is_bare_number(e) {
        return unit_hint(expected).map(String::from);
    }
    match (e.ty, expected) {
        (Type::Count | Type::Number, Type::Bool) => Some("compare it, e.g. `x > 0`".into()),
        (Type::Units, Type::Unit) => {
            Some("choose one unit, e.g. `min_by(scene.units, u -> u.area)`".into())
        }
        (Type::Unit, Type::Action) => {
            Some("make an action of it, e.g. `push(target)` or `grasp(target)`".into())
        }
        (Type::Number, Type::Count) => Some("a count is a whole number".into()),
        _ => None,
    }
}

fn comparison_help(l: &Expr, r: &Expr, ordered: bool) -> Option<String> {
    if is_bare_number(r) && l.ty.is_numeric() {
        return unit_hint(l.ty).map(String::from);
    }
    if is_bare_number(l) && r.ty.is_numeric() {
        return unit_hint(r.ty).map(String::from);
    }
    if let (Type::Symbol(f), _) | (_, Type::Symbol(f)) = (l.ty, r.ty) {
        let members: Vec<&str> = builtins::SYMBOLS
            .iter()
            .filter(|s| s.symbol.family == f)
            .map(|s| s.symbol.name)
            .collect();
        return Some(format!(
            "{} is one of {}",
            article(Type::Symbol(f)),
            list(&members)
        ));
    }
    if ordered && l.ty == r.ty {
        return Some(format!(
            "{} values are compared with `==` and `!=` only",
            l.ty
        ));
    }
    if l.ty.is_numeric() && r.ty.is_numeric() {
        let l = article(l.ty);
        return Some(format!(
            "both sides need one dimension: compare {l} with {l}"
        ));
    }
    None
}

fn arithmetic_help(l: &Expr, r: &Expr, op: BinaryOp) -> Option<String> {
    if matches!(op, BinaryOp::Add | BinaryOp::Sub) {
        if is_bare_number(r) {
            return unit_hint(l.ty).map(String::from);
        }
        if is_bare_number(l) {
            return unit_hint(r.ty).map(String::from);
        }
    }
    if !l.ty.is_numeric() || !r.ty.is_numeric() {
        return Some("arithmetic works on numbers, counts, lengths, areas and angles".into());
    }
    Some("pile knows numbers, lengths, areas (length * length) and angles; this would be none of them".into())
}

impl Checker {
    /// Help for a function that is not visible: a stdlib definition, perhaps misspelt, that
    /// the file did not import.
    fn stdlib_hint(&self, name: &str) -> Option<String> {
        let defs: Vec<(&str, &str)> = self
            .modules
            .iter()
            .filter_map(|m| m.path.map(|path| (path, m)))
            .flat_map(|(path, m)| m.own.iter().map(move |(n, _)| (path, n.as_str())))
            .collect();
        let found = match defs.iter().find(|(_, n)| *n == name) {
            Some((_, n)) => *n,
            None => *super::closest(name, defs.iter().map(|(_, n)| *n)).first()?,
        };
        let module = defs.iter().find(|(_, n)| *n == found).map(|(m, _)| *m)?;
        let add = format!("add `use {module}.{found}`");
        Some(if found == name {
            format!("it is in `{module}`: {add}")
        } else {
            format!("did you mean `{found}`? It is in `{module}`: {add}")
        })
    }
}
