//! The help texts of type errors: what to write instead.

use super::program::{Expr, ExprKind};
use super::types::{Family, Type};
use crate::builtins;
use crate::syntax::ast::BinaryOp;

pub(super) fn list(names: &[&str]) -> String {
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

pub(super) fn mismatch_help(e: &Expr, expected: Type) -> Option<String> {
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

pub(super) fn comparison_help(l: &Expr, r: &Expr, ordered: bool) -> Option<String> {
    if is_bare_number(r) && l.ty.is_numeric() {
        return unit_hint(l.ty).map(String::from);
    }
    if is_bare_number(l) && r.ty.is_numeric() {
        return unit_hint(r.ty).map(String::from);
    }
    if let (Type::Symbol(f), _) | (_, Type::Symbol(f)) = (l.ty, r.ty) {
        let members: Vec<&str> = builtins::SYMBOLS
            .iter()
            .filter(|s| s.symbol.family() == f)
            .map(|s| s.symbol.name())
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

pub(super) fn arithmetic_help(l: &Expr, r: &Expr, op: BinaryOp) -> Option<String> {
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
