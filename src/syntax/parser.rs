//! From text to [`ast`](super::ast): pest's `Pairs` stop here.
//!
//! No name is resolved at this stage; the checker does that.

use std::sync::LazyLock;

use pest::Parser as _;
use pest::iterators::{Pair, Pairs};
use pest::pratt_parser::{Assoc, Op, PrattParser};

use super::ast::*;
use super::error::SyntaxError;
use super::limits::{check_nesting, check_tree_depth};
use super::pest_error::{convert_error, found_at};
use crate::source::{FileId, Span, Spanned};

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/pile.pest"]
pub(super) struct PileParser;

static PRATT: LazyLock<PrattParser<Rule>> = LazyLock::new(|| {
    PrattParser::new()
        .op(Op::infix(Rule::or, Assoc::Left))
        .op(Op::infix(Rule::and, Assoc::Left))
        .op(Op::prefix(Rule::not))
        .op(Op::infix(Rule::eq, Assoc::Left)
            | Op::infix(Rule::ne, Assoc::Left)
            | Op::infix(Rule::lt, Assoc::Left)
            | Op::infix(Rule::le, Assoc::Left)
            | Op::infix(Rule::gt, Assoc::Left)
            | Op::infix(Rule::ge, Assoc::Left))
        .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
        .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
        .op(Op::prefix(Rule::neg))
        .op(Op::postfix(Rule::field))
});

/// Parses a whole `.pile` file.
///
/// ```
/// use pile::source::Sources;
/// let mut sources = Sources::new();
/// let id = sources.add("a.pile", "strategy s { select smallest_footprint(scene.units) }");
/// let file = pile::syntax::parse_file(id, &sources.get(id).text).unwrap();
/// assert_eq!(file.items.len(), 1);
/// ```
pub fn parse_file(file: FileId, text: &str) -> Result<File, SyntaxError> {
    check_nesting(text)?;
    let pairs = PileParser::parse(Rule::file, text).map_err(|e| convert_error(text, e))?;
    let builder = Builder { file };
    let root = pairs.into_iter().next().expect("file rule");
    let mut items = Vec::new();
    for pair in root.into_inner() {
        match pair.as_rule() {
            Rule::use_decl => items.push(Item::Use(builder.use_decl(pair))),
            Rule::def_decl => items.push(Item::Def(builder.def_decl(pair)?)),
            Rule::strategy_decl => items.push(Item::Strategy(builder.strategy(pair)?)),
            Rule::EOI => {}
            rule => unreachable!("item rule {rule:?}"),
        }
    }
    for item in &items {
        match item {
            Item::Use(_) => {}
            Item::Def(def) => check_tree_depth(&def.body)?,
            Item::Strategy(s) => {
                for clause in &s.clauses {
                    match &clause.kind {
                        ClauseKind::Param { value: e, .. }
                        | ClauseKind::Let { value: e, .. }
                        | ClauseKind::Incomplete(e)
                        | ClauseKind::Done(e)
                        | ClauseKind::Keep(e)
                        | ClauseKind::Select(e)
                        | ClauseKind::Confident(e)
                        | ClauseKind::Complete(e)
                        | ClauseKind::Test(e) => check_tree_depth(e)?,
                        ClauseKind::Perception { options, .. } => {
                            for (_, e) in options {
                                check_tree_depth(e)?;
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(File { items })
}

/// Parses a single expression (a `--set` value, for instance).
pub fn parse_expr(file: FileId, text: &str) -> Result<Expr, SyntaxError> {
    check_nesting(text)?;
    let mut pairs = PileParser::parse(Rule::expr, text).map_err(|e| convert_error(text, e))?;
    let pair = pairs.next().expect("expr rule");
    let end = pair.as_span().end();
    if end < text.len() {
        let rest = text[end..].trim_start();
        let at = text.len() - rest.len();
        return Err(SyntaxError::Unexpected {
            found: found_at(text, at),
            span: (at, 0).into(),
            expected: "end of input".into(),
            help: None,
        });
    }
    let expr = Builder { file }.expr(pair)?;
    check_tree_depth(&expr)?;
    Ok(expr)
}

struct Builder {
    file: FileId,
}

type Result2<T> = Result<T, SyntaxError>;

impl Builder {
    fn span(&self, pair: &Pair<Rule>) -> Span {
        let s = pair.as_span();
        Span::new(self.file, s.start(), s.end())
    }

    fn ident(&self, pair: Pair<Rule>) -> Ident {
        debug_assert!(matches!(pair.as_rule(), Rule::ident | Rule::type_name));
        let pair = if pair.as_rule() == Rule::type_name {
            pair.into_inner().next().expect("type name")
        } else {
            pair
        };
        Spanned {
            node: pair.as_str().to_string(),
            span: self.span(&pair),
        }
    }

    /// The significant children: punctuation and keywords are dropped.
    fn parts<'i>(&self, pair: Pair<'i, Rule>) -> impl Iterator<Item = Pair<'i, Rule>> {
        pair.into_inner().filter(|p| !is_token(p.as_rule()))
    }

    fn use_decl(&self, pair: Pair<Rule>) -> UseDecl {
        let span = self.span(&pair);
        let mut module = Vec::new();
        let mut names = None;
        for part in self.parts(pair) {
            match part.as_rule() {
                Rule::ident => module.push(self.ident(part)),
                Rule::use_group => {
                    names = Some(UseNames::Some(
                        self.parts(part).map(|p| self.ident(p)).collect(),
                    ))
                }
                Rule::glob => names = Some(UseNames::All),
                rule => unreachable!("use part {rule:?}"),
            }
        }
        let names = names.unwrap_or_else(|| {
            // `use a.b.name`: the last segment is the imported name.
            let last = module.pop().expect("use path");
            UseNames::Some(vec![last])
        });
        UseDecl {
            module,
            names,
            span,
        }
    }

    fn def_decl(&self, pair: Pair<Rule>) -> Result2<DefDecl> {
        let span = self.span(&pair);
        let mut parts = self.parts(pair);
        let name = self.ident(parts.next().expect("def name"));
        let mut params = Vec::new();
        let mut ret = None;
        let mut body = None;
        for part in parts {
            match part.as_rule() {
                Rule::def_params => {
                    for param in self.parts(part) {
                        let mut p = self.parts(param);
                        let name = self.ident(p.next().expect("param name"));
                        let ty = self.ident(p.next().expect("param type"));
                        params.push(DefParam { name, ty });
                    }
                }
                Rule::type_name => ret = Some(self.ident(part)),
                Rule::expr => body = Some(self.expr(part)?),
                rule => unreachable!("def part {rule:?}"),
            }
        }
        Ok(DefDecl {
            name,
            params,
            ret,
            body: body.expect("def body"),
            span,
        })
    }

    fn strategy(&self, pair: Pair<Rule>) -> Result2<StrategyDecl> {
        let span = self.span(&pair);
        let mut parts = self.parts(pair);
        let name = self.ident(parts.next().expect("strategy name"));
        let clauses = parts.map(|p| self.clause(p)).collect::<Result2<_>>()?;
        Ok(StrategyDecl {
            name,
            clauses,
            span,
        })
    }

    fn clause(&self, pair: Pair<Rule>) -> Result2<Clause> {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let keyword = pair
            .clone()
            .into_inner()
            .take_while(|p| is_keyword(p.as_rule()))
            .map(|p| self.span(&p))
            .reduce(Span::to)
            .unwrap_or(span);
        let mut parts = self.parts(pair);
        let expr = |parts: &mut dyn Iterator<Item = Pair<Rule>>| -> Result2<Expr> {
            self.expr(parts.next().expect("clause expression"))
        };
        let kind = match rule {
            Rule::param_clause => ClauseKind::Param {
                name: self.ident(parts.next().expect("param name")),
                value: expr(&mut parts)?,
            },
            Rule::let_clause => ClauseKind::Let {
                name: self.ident(parts.next().expect("let name")),
                value: expr(&mut parts)?,
            },
            Rule::perception_clause => {
                let module = self.ident(parts.next().expect("perception module"));
                let mut options = Vec::new();
                if let Some(opts) = parts.next() {
                    for option in self.parts(opts) {
                        let mut o = self.parts(option);
                        let name = self.ident(o.next().expect("option name"));
                        options.push((name, self.expr(o.next().expect("option value"))?));
                    }
                }
                ClauseKind::Perception { module, options }
            }
            Rule::incomplete_clause => ClauseKind::Incomplete(expr(&mut parts)?),
            Rule::done_clause => ClauseKind::Done(expr(&mut parts)?),
            Rule::keep_clause => ClauseKind::Keep(expr(&mut parts)?),
            Rule::select_clause => ClauseKind::Select(expr(&mut parts)?),
            Rule::confident_clause => ClauseKind::Confident(expr(&mut parts)?),
            Rule::complete_clause => ClauseKind::Complete(expr(&mut parts)?),
            Rule::test_clause => ClauseKind::Test(expr(&mut parts)?),
            rule => unreachable!("clause rule {rule:?}"),
        };
        Ok(Clause {
            kind,
            span,
            keyword,
        })
    }

    fn expr(&self, pair: Pair<Rule>) -> Result2<Expr> {
        debug_assert_eq!(pair.as_rule(), Rule::expr);
        // Each operator of a flat chain (`1 + 1 + ...`, `a.b.c...`) nests the tree one level
        // deeper; refuse long chains before the tree is built (dropping a tree 200,000
        // levels deep overflows the stack).
        let too_deep = pair
            .clone()
            .into_inner()
            .filter(|p| {
                matches!(
                    p.as_rule(),
                    Rule::or
                        | Rule::and
                        | Rule::eq
                        | Rule::ne
                        | Rule::le
                        | Rule::ge
                        | Rule::lt
                        | Rule::gt
                        | Rule::add
                        | Rule::sub
                        | Rule::mul
                        | Rule::div
                        | Rule::field
                )
            })
            .nth(super::limits::MAX_TREE_DEPTH);
        if let Some(op) = too_deep {
            return Err(SyntaxError::TooDeep {
                span: self.span(&op).into(),
                limit: super::limits::MAX_TREE_DEPTH,
            });
        }
        let pairs: Pairs<Rule> = pair.into_inner();
        PRATT
            .map_primary(|p| self.primary(p))
            .map_prefix(|op, rhs| {
                let rhs = rhs?;
                let op_span = self.span(&op);
                let unary = match op.as_rule() {
                    Rule::neg => UnaryOp::Neg,
                    Rule::not => UnaryOp::Not,
                    rule => unreachable!("prefix {rule:?}"),
                };
                Ok(Expr {
                    span: op_span.to(rhs.span),
                    kind: ExprKind::Unary(unary, Box::new(rhs)),
                })
            })
            .map_postfix(|lhs, op| {
                let lhs = lhs?;
                let name = self.ident(self.parts(op).next().expect("field name"));
                Ok(Expr {
                    span: lhs.span.to(name.span),
                    kind: ExprKind::Field(Box::new(lhs), name),
                })
            })
            .map_infix(|lhs, op, rhs| {
                let (lhs, rhs) = (lhs?, rhs?);
                let binary = match op.as_rule() {
                    Rule::or => BinaryOp::Or,
                    Rule::and => BinaryOp::And,
                    Rule::eq => BinaryOp::Eq,
                    Rule::ne => BinaryOp::Ne,
                    Rule::lt => BinaryOp::Lt,
                    Rule::le => BinaryOp::Le,
                    Rule::gt => BinaryOp::Gt,
                    Rule::ge => BinaryOp::Ge,
                    Rule::add => BinaryOp::Add,
                    Rule::sub => BinaryOp::Sub,
                    Rule::mul => BinaryOp::Mul,
                    Rule::div => BinaryOp::Div,
                    rule => unreachable!("infix {rule:?}"),
                };
                Ok(Expr {
                    span: lhs.span.to(rhs.span),
                    kind: ExprKind::Binary(binary, Box::new(lhs), Box::new(rhs)),
                })
            })
            .parse(pairs)
    }

    fn primary(&self, pair: Pair<Rule>) -> Result2<Expr> {
        let span = self.span(&pair);
        let kind = match pair.as_rule() {
            Rule::expr => return self.expr(pair),
            Rule::paren => {
                let inner = self.parts(pair).next().expect("parenthesised expression");
                let mut e = self.expr(inner)?;
                // The brackets belong to the expression's span.
                e.span = span;
                return Ok(e);
            }
            Rule::number => {
                let value = self.number(pair.as_str(), span)?;
                if pair.as_str().contains('.') {
                    ExprKind::Number(value)
                } else {
                    ExprKind::Count(value)
                }
            }
            Rule::quantity => {
                let text = pair.as_str();
                let split = text
                    .find(|c: char| c.is_ascii_alphabetic())
                    .expect("unit suffix");
                let value = self.number(&text[..split], span)?;
                let unit = QuantityUnit::from_suffix(&text[split..]).expect("grammar suffix");
                ExprKind::Quantity(value, unit)
            }
            Rule::bad_quantity => {
                let text = pair.as_str();
                let split = text
                    .find(|c: char| c.is_ascii_alphabetic() || c == '_')
                    .expect("suffix");
                return Err(SyntaxError::UnknownUnit {
                    unit: text[split..].to_string(),
                    span: span.into(),
                });
            }
            Rule::boolean => ExprKind::Bool(pair.as_str() == "true"),
            Rule::ident => ExprKind::Name(pair.as_str().to_string()),
            Rule::call => {
                let mut parts = self.parts(pair);
                let func = self.ident(parts.next().expect("callee"));
                let args = parts.map(|a| self.arg(a)).collect::<Result2<_>>()?;
                ExprKind::Call { func, args }
            }
            Rule::if_expr => {
                let mut parts = self.parts(pair);
                let cond = self.expr(parts.next().expect("condition"))?;
                let then = self.primary(parts.next().expect("then block"))?;
                let other = self.primary(parts.next().expect("else branch"))?;
                ExprKind::If(Box::new(cond), Box::new(then), Box::new(other))
            }
            Rule::block => {
                let mut lets = Vec::new();
                let mut value = None;
                for part in self.parts(pair) {
                    match part.as_rule() {
                        Rule::let_stmt => {
                            let mut p = self.parts(part);
                            let name = self.ident(p.next().expect("let name"));
                            lets.push((name, self.expr(p.next().expect("let value"))?));
                        }
                        Rule::expr => value = Some(self.expr(part)?),
                        rule => unreachable!("block part {rule:?}"),
                    }
                }
                ExprKind::Block(lets, Box::new(value.expect("block value")))
            }
            rule => unreachable!("primary {rule:?}"),
        };
        Ok(Expr { kind, span })
    }

    fn arg(&self, pair: Pair<Rule>) -> Result2<Arg> {
        match pair.as_rule() {
            Rule::expr => Ok(Arg {
                name: None,
                value: self.expr(pair)?,
            }),
            Rule::named_arg => {
                let mut parts = self.parts(pair);
                let name = self.ident(parts.next().expect("arg name"));
                let value = self.expr(parts.next().expect("arg value"))?;
                Ok(Arg {
                    name: Some(name),
                    value,
                })
            }
            Rule::lambda => {
                let span = self.span(&pair);
                let mut parts = self.parts(pair);
                let param = self.ident(parts.next().expect("lambda param"));
                let body = self.expr(parts.next().expect("lambda body"))?;
                Ok(Arg {
                    name: None,
                    value: Expr {
                        kind: ExprKind::Lambda(param, Box::new(body)),
                        span,
                    },
                })
            }
            rule => unreachable!("argument {rule:?}"),
        }
    }

    fn number(&self, text: &str, span: Span) -> Result2<f64> {
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(SyntaxError::BadNumber {
                text: text.to_string(),
                span: span.into(),
            }),
        }
    }
}

fn is_keyword(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::kw_strategy
            | Rule::kw_param
            | Rule::kw_perception
            | Rule::kw_incomplete
            | Rule::kw_done
            | Rule::kw_keep
            | Rule::kw_target
            | Rule::kw_select
            | Rule::kw_confident
            | Rule::kw_complete
            | Rule::kw_test
            | Rule::kw_when
            | Rule::kw_let
            | Rule::kw_def
            | Rule::kw_use
            | Rule::kw_if
            | Rule::kw_else
    )
}

fn is_token(rule: Rule) -> bool {
    is_keyword(rule)
        || matches!(
            rule,
            Rule::lparen
                | Rule::rparen
                | Rule::lbrace
                | Rule::rbrace
                | Rule::comma
                | Rule::colon
                | Rule::semicolon
                | Rule::dot
                | Rule::arrow
                | Rule::assign
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: FileId = FileId(0);

    #[test]
    fn layout_does_not_change_the_tree() {
        let a = parse_file(
            FILE,
            "strategy s { confident when a and b or not c.d > 2cm }",
        )
        .unwrap();
        let b = parse_file(
            FILE,
            "# comment\nstrategy s {\n  confident when\n    a and b # why\n    or not c.d > 2cm\n}\n",
        )
        .unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn precedence_and_spans() {
        let text = "-a.b * 2 + 3 < 4 and not x == y";
        let e = parse_expr(FILE, text).unwrap();
        let ExprKind::Binary(BinaryOp::And, l, r) = &e.kind else {
            panic!("{e:?}")
        };
        assert_eq!((e.span.start, e.span.end), (0, text.len() as u32));
        let ExprKind::Binary(BinaryOp::Lt, sum, _) = &l.kind else {
            panic!("{l:?}")
        };
        let ExprKind::Binary(BinaryOp::Add, product, _) = &sum.kind else {
            panic!("{sum:?}")
        };
        let ExprKind::Binary(BinaryOp::Mul, neg, _) = &product.kind else {
            panic!()
        };
        // Unary minus binds tighter than `*`, field access tighter than minus.
        let ExprKind::Unary(UnaryOp::Neg, field) = &neg.kind else {
            panic!()
        };
        assert!(matches!(field.kind, ExprKind::Field(..)));
        assert_eq!(
            &text[neg.span.start as usize..neg.span.end as usize],
            "-a.b"
        );
        // `not` applies to the whole comparison.
        let ExprKind::Unary(UnaryOp::Not, cmp) = &r.kind else {
            panic!("{r:?}")
        };
        assert!(matches!(cmp.kind, ExprKind::Binary(BinaryOp::Eq, ..)));
    }

    #[test]
    fn quantities_carry_their_units() {
        let e = parse_expr(FILE, "4cm").unwrap();
        assert_eq!(e.kind, ExprKind::Quantity(4.0, QuantityUnit::Cm));
        let e = parse_expr(FILE, "1.5cm2").unwrap();
        assert_eq!(e.kind, ExprKind::Quantity(1.5, QuantityUnit::Cm2));
        assert!(matches!(
            parse_expr(FILE, "3kg"),
            Err(SyntaxError::UnknownUnit { unit, .. }) if unit == "kg"
        ));
    }

    #[test]
    fn use_forms() {
        let f = parse_file(
            FILE,
            "use std.targets.a use std.targets.{a, b,} use std.targets.*",
        )
        .unwrap();
        let names: Vec<UseNames> = f
            .items
            .iter()
            .map(|i| match i {
                Item::Use(u) => u.names.clone(),
                _ => panic!(),
            })
            .collect();
        let name = |s: &str| {
            UseNames::Some(vec![Spanned {
                node: s.into(),
                span: Span::new(FILE, 0, 0),
            }])
        };
        assert_eq!(names[0], name("a"));
        assert!(matches!(&names[1], UseNames::Some(v) if v.len() == 2));
        assert_eq!(names[2], UseNames::All);
    }
}
