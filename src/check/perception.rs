//! Checking the `perception` clause: the module, its options, their types and values.

use std::collections::HashMap;

use super::call::parse_default;
use super::help::article;
use super::program::{Expr, ExprKind, Literal, OptionValue, Param, Perception};
use super::strategy::literal;
use super::types::Type;
use super::{CheckError, Checker, did_you_mean};
use crate::builtins;
use crate::source::{FileId, Span};
use crate::syntax::ast;

impl Checker {
    pub(super) fn perception_defaults(
        &self,
        spec: &builtins::PerceptionSpec,
    ) -> Vec<(&'static str, OptionValue)> {
        spec.options
            .iter()
            .map(|o| {
                (
                    o.name,
                    OptionValue::Literal(Literal::Number(parse_default(o.default))),
                )
            })
            .collect()
    }

    pub(super) fn perception(
        &mut self,
        file: FileId,
        module: &ast::Ident,
        options: &[(ast::Ident, ast::Expr)],
        params: &[Param],
    ) -> Option<Perception> {
        let Some(spec) = builtins::perception(&module.node) else {
            let help = did_you_mean(&module.node, builtins::PERCEPTION.iter().map(|p| p.name))
                .or_else(|| Some("the modules are `sparse`, `shape` and `none`".into()));
            self.error(
                file,
                CheckError::UnknownPerception {
                    name: module.node.clone(),
                    span: module.span.into(),
                    help,
                },
            );
            return None;
        };
        let mut values = self.perception_defaults(spec);
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for (name, value) in options {
            let Some(index) = spec.options.iter().position(|o| o.name == name.node) else {
                let names: Vec<&str> = spec.options.iter().map(|o| o.name).collect();
                let help = did_you_mean(&name.node, names.iter().copied()).or_else(|| {
                    Some(if names.is_empty() {
                        format!("`{}` takes no options", spec.name)
                    } else {
                        format!("`{}` takes {}", spec.name, names.join(", "))
                    })
                });
                self.error(
                    file,
                    CheckError::UnknownOption {
                        module: spec.name.into(),
                        name: name.node.clone(),
                        span: name.span.into(),
                        help,
                    },
                );
                continue;
            };
            if let Some(first) = seen.insert(spec.options[index].name, name.span) {
                self.error(
                    file,
                    CheckError::DuplicateArgument {
                        name: name.node.clone(),
                        span: name.span.into(),
                        first: first.into(),
                    },
                );
                continue;
            }
            let option = &spec.options[index];
            let what = format!("option `{}`", option.name);
            let (resolved, ty, literal_value) = match (&value.kind, literal(value)) {
                (_, Some((lit, ty))) => (OptionValue::Literal(lit), ty, Some(lit)),
                (ast::ExprKind::Name(n), None) => match params.iter().position(|p| p.name == *n) {
                    Some(i) => (OptionValue::Param(i), params[i].ty, None),
                    None => {
                        self.error(
                            file,
                            CheckError::NotLiteral {
                                what,
                                span: value.span.into(),
                                help: did_you_mean(n, params.iter().map(|p| p.name.as_str())).or(
                                    Some(
                                        "perception options take a literal or the name of a param"
                                            .into(),
                                    ),
                                ),
                            },
                        );
                        continue;
                    }
                },
                _ => {
                    self.error(
                        file,
                        CheckError::NotLiteral {
                            what,
                            span: value.span.into(),
                            help: Some(
                                "perception options take a literal or the name of a param".into(),
                            ),
                        },
                    );
                    continue;
                }
            };
            if !ty.fits(option.ty) {
                let found = Expr {
                    kind: ExprKind::Bool(false),
                    ty,
                    span: value.span,
                };
                self.expect(
                    file,
                    &found,
                    option.ty,
                    Some(format!(
                        "option `{}` is {}",
                        option.name,
                        article(option.ty)
                    )),
                );
                continue;
            }
            // A count is at least 1 unless its range admits 0 (`refine = 0`: no
            // refinement), which the range test below then checks.
            if option.ty == Type::Count
                && option.range.is_none_or(|(low, _)| low >= 1.0)
                && let Some(Literal::Number(v)) = literal_value
                && (v < 1.0 || v.fract() != 0.0)
            {
                self.error(
                    file,
                    CheckError::BadCount {
                        what: format!("option `{}`", option.name),
                        span: value.span.into(),
                    },
                );
                continue;
            }
            let (value_now, help) = match (literal_value, &resolved) {
                (Some(Literal::Number(v)), _) => (Some(v), None),
                (None, OptionValue::Param(i)) => match params[*i].default {
                    Literal::Number(v) => (
                        Some(v),
                        Some(format!(
                            "the default of param `{}`; `--set` is checked against the same range",
                            params[*i].name
                        )),
                    ),
                    Literal::Bool(_) => (None, None),
                },
                _ => (None, None),
            };
            if let Some(v) = value_now
                && let Some(expected) = option.out_of_range(v)
            {
                self.error(
                    file,
                    CheckError::OptionRange {
                        what: format!("option `{}`", option.name),
                        value: option.show(v),
                        span: value.span.into(),
                        expected,
                        help,
                    },
                );
                continue;
            }
            values[index].1 = resolved;
        }
        Some(Perception {
            kind: spec.kind,
            options: values,
        })
    }
}
