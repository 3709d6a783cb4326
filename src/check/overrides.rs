//! `--set name=value`: param overrides, checked against the strategy's params.

use super::program::{Literal, OptionValue, Strategy};
use super::{CheckError, did_you_mean};
use crate::diagnostic::{Diagnostics, Located};
use crate::source::{Sources, Span};
use crate::syntax;
use crate::vocab::Type;

/// The strategy's param values with every `name=value` override applied, or every problem
/// with them. Each override is shown in diagnostics as a file named `--set`.
///
/// ```
/// let program = pile::check::check_source("s.pile", "
///     strategy s {
///         param ratio = 6.0
///         incomplete when scene.units.count > 0
///         select min_by(scene.units, u -> u.area)
///         confident when target.ratio > ratio
///         complete grasp(target)
///         test push(target)
///     }").unwrap();
/// let strategy = program.strategy("s").unwrap();
/// let values = pile::check::parse_overrides(strategy, &["ratio=4".to_string()]).unwrap();
/// assert_eq!(values, vec![pile::check::program::Literal::Number(4.0)]);
/// assert!(pile::check::parse_overrides(strategy, &["ration=4".to_string()]).is_err());
/// ```
pub fn parse_overrides(
    strategy: &Strategy,
    overrides: &[String],
) -> Result<Vec<Literal>, Diagnostics> {
    let mut values: Vec<Literal> = strategy.params.iter().map(|p| p.default).collect();
    let mut sources = Sources::new();
    let mut diagnostics = Diagnostics::default();
    for text in overrides {
        let file = sources.add("--set", text.as_str());
        let mut report = |e: CheckError, sources: &Sources| {
            diagnostics.items.push(Located::new(e, sources, file))
        };
        let Some(eq) = text.find('=') else {
            report(
                CheckError::SetSyntax {
                    span: Span::new(file, 0, text.len()).into(),
                },
                &sources,
            );
            continue;
        };
        let name = text[..eq].trim();
        let name_span = Span::new(file, 0, eq);
        let Some(index) = strategy.params.iter().position(|p| p.name == name) else {
            let help =
                did_you_mean(name, strategy.params.iter().map(|p| p.name.as_str())).or_else(|| {
                    let names: Vec<&str> =
                        strategy.params.iter().map(|p| p.name.as_str()).collect();
                    Some(if names.is_empty() {
                        "it has no params".into()
                    } else {
                        format!("its params are {}", names.join(", "))
                    })
                });
            report(
                CheckError::UnknownParam {
                    name: name.into(),
                    strategy: strategy.name.clone(),
                    span: name_span.into(),
                    help,
                },
                &sources,
            );
            continue;
        };
        let param = &strategy.params[index];
        // Parse the value on its own, then shift its spans past `name=`.
        let value_text = &text[eq + 1..];
        let shift =
            |s: miette::SourceSpan| miette::SourceSpan::new((s.offset() + eq + 1).into(), s.len());
        let expr = match syntax::parse_expr(file, value_text) {
            Ok(expr) => expr,
            Err(e) => {
                let e = match e {
                    syntax::SyntaxError::Unexpected {
                        found,
                        span,
                        expected,
                        help,
                    } => syntax::SyntaxError::Unexpected {
                        found,
                        span: shift(span),
                        expected,
                        help,
                    },
                    syntax::SyntaxError::UnknownUnit { unit, span } => {
                        syntax::SyntaxError::UnknownUnit {
                            unit,
                            span: shift(span),
                        }
                    }
                    other => other,
                };
                diagnostics.items.push(Located::new(e, &sources, file));
                continue;
            }
        };
        let value_span = Span::new(file, eq + 1, text.len());
        let Some((literal, ty)) = super::literal(&expr) else {
            report(
                CheckError::NotLiteral {
                    what: format!("the value of `{name}`"),
                    span: value_span.into(),
                    help: Some("give a number, a quantity such as `4cm`, or a boolean".into()),
                },
                &sources,
            );
            continue;
        };
        if !ty.fits(param.ty) {
            let help = match (param.ty, ty) {
                (Type::Count, Type::Number) => Some(format!(
                    "`{name}` is declared with a whole number; declare it as e.g. `{}.0` to allow fractions",
                    default_text(param.default)
                )),
                (Type::Length, Type::Count | Type::Number) => {
                    Some("a length needs a unit: write e.g. `4cm`".into())
                }
                (Type::Angle, Type::Count | Type::Number) => {
                    Some("an angle needs a unit: write e.g. `10deg`".into())
                }
                (Type::Area, Type::Count | Type::Number) => {
                    Some("an area needs a unit: write e.g. `20cm2`".into())
                }
                _ => None,
            };
            report(
                CheckError::TypeMismatch {
                    expected: format!("{} (the type of param `{name}`)", super::article(param.ty)),
                    found: super::article(ty),
                    span: value_span.into(),
                    help,
                },
                &sources,
            );
            continue;
        }
        values[index] = literal;
        // A param that feeds a perception option takes only the option's values.
        let module = crate::builtins::PERCEPTION
            .iter()
            .find(|p| p.kind == strategy.perception.kind);
        for (option, value) in &strategy.perception.options {
            let spec = module.and_then(|m| m.options.iter().find(|o| o.name == *option));
            if let (Some(spec), OptionValue::Param(i), Literal::Number(v)) = (spec, value, literal)
                && *i == index
                && let Some(expected) = spec.out_of_range(v)
            {
                report(
                    CheckError::OptionRange {
                        what: format!("`{name}` (perception option `{option}`)"),
                        value: spec.show(v),
                        span: value_span.into(),
                        expected,
                        help: None,
                    },
                    &sources,
                );
            }
        }
    }
    if diagnostics.is_empty() {
        Ok(values)
    } else {
        Err(diagnostics)
    }
}

fn default_text(value: Literal) -> String {
    match value {
        Literal::Number(v) => format!("{v}"),
        Literal::Bool(b) => b.to_string(),
    }
}
