//! Nesting limits, checked so that no input can overflow the stack of the parser (which
//! recurses on brackets and prefix operators), the checker or the interpreter.

use super::ast::{Expr, ExprKind};
use super::error::SyntaxError;

/// Deepest nesting of brackets, blocks and prefix operators accepted.
pub const MAX_DEPTH: usize = 64;

/// Deepest expression tree accepted (operator chains count one level per operator, a
/// block one per `let`). Calls of defs and uses of strategy lets nest further; the checker
/// bounds the whole ([`crate::check::MAX_EVAL_DEPTH`]).
pub const MAX_TREE_DEPTH: usize = 256;

/// Rejects input nested deeper than [`MAX_DEPTH`] before pest recurses into it: brackets,
/// blocks and runs of prefix operators (which the Pratt parser recurses on) all count.
pub(super) fn check_nesting(text: &str) -> Result<(), SyntaxError> {
    let (mut depth, mut run) = (0usize, 0usize);
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        let mut width = c.len_utf8();
        match c {
            '#' => {
                while chars.next_if(|&(_, c)| c != '\n' && c != '\r').is_some() {}
                continue;
            }
            '(' | '{' => {
                depth += 1;
                run = 0;
            }
            ')' | '}' => {
                depth = depth.saturating_sub(1);
                run = 0;
            }
            '-' => run += 1,
            c if c.is_whitespace() => {}
            c if c.is_alphanumeric() || c == '_' => {
                let mut end = i + width;
                while let Some((j, d)) = chars.next_if(|&(_, d)| d.is_alphanumeric() || d == '_') {
                    end = j + d.len_utf8();
                }
                width = end - i;
                if &text[i..end] == "not" {
                    run += 1;
                } else {
                    run = 0;
                }
            }
            _ => run = 0,
        }
        if depth + run > MAX_DEPTH {
            return Err(SyntaxError::TooDeep {
                span: (i, width).into(),
                limit: MAX_DEPTH,
            });
        }
    }
    Ok(())
}

/// Rejects trees deeper than [`MAX_TREE_DEPTH`] (long operator chains), so that the checker
/// and the interpreter, which recurse, stay within their stacks. Iterative on purpose.
pub(super) fn check_tree_depth(expr: &Expr) -> Result<(), SyntaxError> {
    let mut stack = vec![(expr, 1usize)];
    while let Some((e, d)) = stack.pop() {
        if d > MAX_TREE_DEPTH {
            return Err(SyntaxError::TooDeep {
                span: e.span.into(),
                limit: MAX_TREE_DEPTH,
            });
        }
        match &e.kind {
            ExprKind::Number(_)
            | ExprKind::Count(_)
            | ExprKind::Quantity(..)
            | ExprKind::Bool(_)
            | ExprKind::Name(_) => {}
            ExprKind::Field(inner, _) | ExprKind::Unary(_, inner) | ExprKind::Lambda(_, inner) => {
                stack.push((inner, d + 1))
            }
            ExprKind::Call { args, .. } => stack.extend(args.iter().map(|a| (&a.value, d + 1))),
            ExprKind::Binary(_, l, r) => stack.extend([(&**l, d + 1), (&**r, d + 1)]),
            ExprKind::If(c, t, f) => stack.extend([(&**c, d + 1), (&**t, d + 1), (&**f, d + 1)]),
            // Each `let` of a block nests what follows it (the checker binds it around
            // the rest), so a block of n lets is n levels deep.
            ExprKind::Block(lets, value) => {
                stack.extend(lets.iter().enumerate().map(|(i, (_, v))| (v, d + 1 + i)));
                stack.push((value, d + 1 + lets.len()));
            }
        }
    }
    Ok(())
}
