//! The abstract syntax tree of a `.pile` file: what was written, with a span per node and no
//! name resolved. [`crate::check`] turns it into a [`crate::check::Program`].

use crate::source::{Span, Spanned};

/// A name as written.
pub type Ident = Spanned<String>;

/// `PartialEq` over the listed fields only: spans are left out of equality, so that trees
/// parsed from differently laid-out text compare equal.
macro_rules! eq_without_spans {
    ($($ty:ident { $($field:ident),* })*) => {
        $(impl PartialEq for $ty {
            fn eq(&self, other: &Self) -> bool {
                true $(&& self.$field == other.$field)*
            }
        })*
    };
}

eq_without_spans! {
    UseDecl { module, names }
    DefDecl { name, params, ret, body }
    StrategyDecl { name, clauses }
    Clause { kind }
    Expr { kind }
}

/// One parsed file.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    /// Declarations in source order.
    pub items: Vec<Item>,
}

/// A top-level declaration.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `use std.targets.smallest_footprint`
    Use(UseDecl),
    /// `def name(u: unit) -> length = u.height`
    Def(DefDecl),
    /// `strategy name { clauses }`
    Strategy(StrategyDecl),
}

/// `use std.targets.smallest_footprint`, `use std.targets.{a, b}`, `use std.targets.*`.
#[derive(Debug, Clone)]
pub struct UseDecl {
    /// The module path (`std.targets`).
    pub module: Vec<Ident>,
    /// What is imported from it.
    pub names: UseNames,
    /// The whole declaration.
    pub span: Span,
}

/// The imported part of a `use`.
#[derive(Debug, Clone, PartialEq)]
pub enum UseNames {
    /// Named definitions.
    Some(Vec<Ident>),
    /// `*`: every definition of the module.
    All,
}

/// `def name(p: type, ...) -> type = body`
#[derive(Debug, Clone)]
pub struct DefDecl {
    /// Function name.
    pub name: Ident,
    /// Typed parameters.
    pub params: Vec<DefParam>,
    /// Declared result type, if written.
    pub ret: Option<Ident>,
    /// Body expression.
    pub body: Expr,
    /// The whole declaration.
    pub span: Span,
}

/// `name: type` in a `def`.
#[derive(Debug, Clone, PartialEq)]
pub struct DefParam {
    /// Parameter name.
    pub name: Ident,
    /// Type name as written (`unit`, `length`, ...).
    pub ty: Ident,
}

/// `strategy name { clauses }`
#[derive(Debug, Clone)]
pub struct StrategyDecl {
    /// Strategy name.
    pub name: Ident,
    /// Clauses in source order.
    pub clauses: Vec<Clause>,
    /// The whole declaration.
    pub span: Span,
}

/// One clause of a strategy, with its span.
#[derive(Debug, Clone)]
pub struct Clause {
    /// What the clause says.
    pub kind: ClauseKind,
    /// From the keyword to the end of the clause.
    pub span: Span,
    /// The clause's leading keyword(s), for diagnostics about the clause itself.
    pub keyword: Span,
}

/// The clauses of the paper's framework (Fig. 3) plus `param` and `let`.
#[derive(Debug, Clone, PartialEq)]
pub enum ClauseKind {
    /// `param ratio = 6.0`
    Param {
        /// The param's name.
        name: Ident,
        /// Its default value (a literal).
        value: Expr,
    },
    /// `perception sparse { transforms = 5 }`
    Perception {
        /// `sparse`, `shape` or `none`.
        module: Ident,
        /// `name = value` options.
        options: Vec<(Ident, Expr)>,
    },
    /// `incomplete when EXPR` (TaskIncomplete)
    Incomplete(Expr),
    /// `done when EXPR` (the negation of TaskIncomplete)
    Done(Expr),
    /// `keep target when EXPR` (ContinueTestingLastTarget)
    Keep(Expr),
    /// `select EXPR` (HighestUtilityTarget)
    Select(Expr),
    /// `confident when EXPR` (ConfidentOfSingulation)
    Confident(Expr),
    /// `complete ACTION` (CompleteAction)
    Complete(Expr),
    /// `test ACTION` (TestAction)
    Test(Expr),
    /// `let name = EXPR`: a named expression the other clauses can use.
    Let {
        /// The bound name.
        name: Ident,
        /// Its expression.
        value: Expr,
    },
}

/// An expression with its span.
#[derive(Debug, Clone)]
pub struct Expr {
    /// What the expression is.
    pub kind: ExprKind,
    /// Where it was written.
    pub span: Span,
}

/// Expression forms.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// `0.5`, `6.0`: a number written with a decimal point.
    Number(f64),
    /// `6`: a whole number written without a decimal point (a count).
    Count(f64),
    /// `4cm`, `10deg`, `20cm2`: the value as written and its unit.
    Quantity(f64, QuantityUnit),
    /// `true`, `false`
    Bool(bool),
    /// `ratio`, `target`, `push` (a param, a local, a root or a symbol)
    Name(String),
    /// `target.area`
    Field(Box<Expr>, Ident),
    /// `min_by(scene.units, u -> u.area)`, `push(target, max: 4cm)`
    Call {
        /// The function's name.
        func: Ident,
        /// Positional, named and lambda arguments.
        args: Vec<Arg>,
    },
    /// `-x`, `not x`
    Unary(UnaryOp, Box<Expr>),
    /// `a + b`, `a and b`, `a < b`
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// `if c { a } else { b }`
    If(Box<Expr>, Box<Expr>, Box<Expr>),
    /// `{ let a = x; let b = y; a + b }`
    Block(Vec<(Ident, Expr)>, Box<Expr>),
    /// `u -> u.area` (only as a call argument)
    Lambda(Ident, Box<Expr>),
}

/// A call argument: positional or `name: value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Arg {
    /// The name of a named argument.
    pub name: Option<Ident>,
    /// The argument.
    pub value: Expr,
}

/// Units a quantity literal can carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuantityUnit {
    /// millimetres
    Mm,
    /// centimetres
    Cm,
    /// metres
    M,
    /// square millimetres
    Mm2,
    /// square centimetres
    Cm2,
    /// square metres
    M2,
    /// degrees
    Deg,
    /// radians
    Rad,
}

impl QuantityUnit {
    /// The unit for a suffix as written.
    pub fn from_suffix(s: &str) -> Option<QuantityUnit> {
        Some(match s {
            "mm" => QuantityUnit::Mm,
            "cm" => QuantityUnit::Cm,
            "m" => QuantityUnit::M,
            "mm2" => QuantityUnit::Mm2,
            "cm2" => QuantityUnit::Cm2,
            "m2" => QuantityUnit::M2,
            "deg" => QuantityUnit::Deg,
            "rad" => QuantityUnit::Rad,
            _ => return None,
        })
    }

    /// Factor to the SI unit (metres, square metres, radians).
    pub fn to_si(self) -> f64 {
        match self {
            QuantityUnit::Mm => 1e-3,
            QuantityUnit::Cm => 1e-2,
            QuantityUnit::M | QuantityUnit::M2 | QuantityUnit::Rad => 1.0,
            QuantityUnit::Mm2 => 1e-6,
            QuantityUnit::Cm2 => 1e-4,
            QuantityUnit::Deg => std::f64::consts::PI / 180.0,
        }
    }
}

/// Prefix operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnaryOp {
    /// `-`
    Neg,
    /// `not`
    Not,
}

/// Infix operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinaryOp {
    /// `or`
    Or,
    /// `and`
    And,
    /// `==`
    Eq,
    /// `!=`
    Ne,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

impl BinaryOp {
    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Or => "or",
            BinaryOp::And => "and",
            BinaryOp::Eq => "==",
            BinaryOp::Ne => "!=",
            BinaryOp::Lt => "<",
            BinaryOp::Le => "<=",
            BinaryOp::Gt => ">",
            BinaryOp::Ge => ">=",
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
        }
    }
}
