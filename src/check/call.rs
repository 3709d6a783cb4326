//! Checking calls: `def`s, builtin functions with their lambdas, and actions with their
//! named options.

use super::expr::{Scope, mk};
use super::help::{article, list};
use super::program::{Expr, ExprKind};
use super::types::Type;
use super::{CheckError, Checker, did_you_mean, value_meaning};
use crate::builtins::{self, FunctionKind, ParamType};
use crate::source::Span;
use crate::syntax::ast;

impl Checker {
    pub(super) fn call(
        &mut self,
        s: &mut Scope,
        func: &ast::Ident,
        args: &[ast::Arg],
        span: Span,
    ) -> Expr {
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

impl Checker {
    /// Help for a function that is not visible: a stdlib definition, perhaps misspelt, that
    /// the file did not import.
    fn stdlib_hint(&self, name: &str) -> Option<String> {
        let defs: Vec<(&str, &str)> = self
            .modules
            .iter()
            .filter_map(|m| m.path.as_deref().map(|path| (path, m)))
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

/// The checked value of an option's default (registry text such as `4cm` or `away`).
pub(super) fn default_expr(spec: &builtins::OptionSpec, span: Span) -> Expr {
    if let Some(symbol) = builtins::symbol(spec.default) {
        return mk(
            ExprKind::Symbol(symbol),
            Type::Symbol(symbol.family()),
            span,
        );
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
