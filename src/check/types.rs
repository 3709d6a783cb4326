//! The rules of the language's arithmetic over its types ([`crate::vocab::types`]).
//!
//! Quantities carry dimensions: a length times a length is an area, a length divided by a
//! length is a plain number, and a length is never compared with a bare number.

use crate::syntax::ast::BinaryOp;
pub use crate::vocab::types::{Family, Type};

/// The result type of `left op right` for an arithmetic operator, if the operands fit it.
pub fn arithmetic(op: BinaryOp, left: Type, right: Type) -> Option<Type> {
    if left == Type::Error || right == Type::Error {
        return Some(Type::Error);
    }
    let (l, r) = (left.dimension()?, right.dimension()?);
    let both_counts = left == Type::Count && right == Type::Count;
    match op {
        BinaryOp::Add | BinaryOp::Sub => (l == r).then(|| {
            if both_counts {
                Type::Count
            } else {
                left.join(right)
            }
        }),
        BinaryOp::Mul => {
            let t = Type::from_dimension((l.0 + r.0, l.1 + r.1))?;
            Some(if both_counts { Type::Count } else { t })
        }
        BinaryOp::Div => Type::from_dimension((l.0 - r.0, l.1 - r.1)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantities_multiply_and_divide_by_dimension() {
        use BinaryOp::*;
        assert_eq!(
            arithmetic(Mul, Type::Length, Type::Length),
            Some(Type::Area)
        );
        assert_eq!(
            arithmetic(Div, Type::Area, Type::Length),
            Some(Type::Length)
        );
        assert_eq!(
            arithmetic(Div, Type::Length, Type::Length),
            Some(Type::Number)
        );
        assert_eq!(arithmetic(Add, Type::Count, Type::Count), Some(Type::Count));
        assert_eq!(
            arithmetic(Add, Type::Count, Type::Number),
            Some(Type::Number)
        );
        assert_eq!(arithmetic(Add, Type::Length, Type::Number), None);
        assert_eq!(arithmetic(Mul, Type::Area, Type::Length), None);
        assert_eq!(arithmetic(Mul, Type::Angle, Type::Length), None);
        assert_eq!(arithmetic(Add, Type::Bool, Type::Bool), None);
    }
}
