//! How deep the interpreter nests to evaluate a checked expression: one level per node,
//! plus the depth of every `def` it calls and every strategy `let` it reads. The checker
//! rejects anything deeper than [`MAX_EVAL_DEPTH`], so that a checked strategy cannot
//! overflow the interpreter's stack however its defs, lets and blocks are chained.

use super::program::{Expr, ExprKind};

/// Deepest evaluation accepted (see the module doc). A decision this deep needs well under
/// a megabyte of stack; threads that decide get at least two.
pub const MAX_EVAL_DEPTH: usize = 512;

/// The evaluation depth of `e`, given the depths of the defs (`functions`, by id) and of
/// the strategy's lets (`lets`, by index) it may refer to. Iterative, so that it cannot
/// overflow however deep the tree is.
pub(super) fn eval_depth(e: &Expr, functions: &[usize], lets: &[usize]) -> usize {
    let mut deepest = 0;
    let mut stack = vec![(e, 1usize)];
    while let Some((e, d)) = stack.pop() {
        let here = match &e.kind {
            ExprKind::Call(id, _) => d + functions.get(id.0).copied().unwrap_or(0),
            ExprKind::Let(i) => d + lets.get(*i).copied().unwrap_or(0),
            _ => d,
        };
        deepest = deepest.max(here);
        match &e.kind {
            ExprKind::Number(_)
            | ExprKind::Bool(_)
            | ExprKind::Symbol(_)
            | ExprKind::Param(_)
            | ExprKind::Let(_)
            | ExprKind::Local(_)
            | ExprKind::Target
            | ExprKind::RootField(_) => {}
            ExprKind::Field(inner, _)
            | ExprKind::Lambda(_, inner)
            | ExprKind::Neg(inner)
            | ExprKind::Not(inner) => stack.push((inner, d + 1)),
            ExprKind::Call(_, args) | ExprKind::Builtin(_, args) => {
                stack.extend(args.iter().map(|a| (a, d + 1)));
            }
            ExprKind::Action(_, unit, options) => {
                stack.push((unit, d + 1));
                stack.extend(options.iter().map(|a| (a, d + 1)));
            }
            ExprKind::Arith(_, l, r)
            | ExprKind::Compare(_, l, r)
            | ExprKind::And(l, r)
            | ExprKind::Or(l, r)
            | ExprKind::Bind(_, l, r) => stack.extend([(&**l, d + 1), (&**r, d + 1)]),
            ExprKind::If(c, t, f) => stack.extend([(&**c, d + 1), (&**t, d + 1), (&**f, d + 1)]),
        }
    }
    deepest
}
