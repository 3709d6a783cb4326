//! The checked program: every name resolved to an id, every expression typed.
//!
//! This is all the interpreter sees. It holds no string names except for display.

use std::sync::Arc;

use crate::builtins::{ActionKind, Attr, FunctionKind, PerceptionKind, Symbol};
use crate::check::types::Type;
use crate::source::{Sources, Span};
use crate::syntax::ast::BinaryOp;

/// A checked set of strategies with the functions they use.
#[derive(Debug)]
pub struct Program {
    /// Every source file the program was made from (the user's and the stdlib's).
    pub sources: Arc<Sources>,
    /// The strategies, in source order.
    pub strategies: Vec<Strategy>,
    /// User and stdlib functions, addressed by [`FuncId`].
    pub functions: Vec<Function>,
}

impl Program {
    /// The strategy called `name`.
    pub fn strategy(&self, name: &str) -> Option<&Strategy> {
        self.strategies.iter().find(|s| s.name == name)
    }
}

/// Index of a function in [`Program::functions`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FuncId(pub usize);

/// A `def`, checked.
#[derive(Debug)]
pub struct Function {
    /// Name, for display.
    pub name: String,
    /// Parameter types; arguments arrive in slots `0..params.len()`.
    pub params: Vec<Type>,
    /// Result type.
    pub ret: Type,
    /// The body.
    pub body: Body,
    /// Where it was defined.
    pub span: Span,
}

/// An expression with the number of local slots it needs.
#[derive(Debug, Clone)]
pub struct Body {
    /// The expression.
    pub expr: Expr,
    /// Local slots (parameters, `let`s, lambda parameters).
    pub slots: usize,
}

/// A literal value a param holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Literal {
    /// A number (plain, count or quantity in SI units).
    Number(f64),
    /// A boolean.
    Bool(bool),
}

/// A `param` clause.
#[derive(Debug, Clone)]
pub struct Param {
    /// Name.
    pub name: String,
    /// Type (`number`, `length`, `bool`, ...).
    pub ty: Type,
    /// Default value.
    pub default: Literal,
    /// Where it was declared.
    pub span: Span,
}

/// A perception option's value: a literal, or a param's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OptionValue {
    /// Written as a literal (or the module's default).
    Literal(Literal),
    /// Written as the name of a param (index into [`Strategy::params`]).
    Param(usize),
}

/// The `perception` clause, checked (defaults filled in).
#[derive(Debug, Clone)]
pub struct Perception {
    /// The module.
    pub kind: PerceptionKind,
    /// Every option of the module, by name, in the registry's order.
    pub options: Vec<(&'static str, OptionValue)>,
}

/// A strategy, checked.
#[derive(Debug)]
pub struct Strategy {
    /// Name.
    pub name: String,
    /// Where it was declared.
    pub span: Span,
    /// `param` clauses.
    pub params: Vec<Param>,
    /// Strategy-level `let`s, addressed by [`ExprKind::Let`].
    pub lets: Vec<Body>,
    /// `perception`.
    pub perception: Perception,
    /// `incomplete when` (or `done when`, negated).
    pub incomplete: Clause,
    /// `keep target when`; `None` means never keep.
    pub keep: Option<Clause>,
    /// `select`.
    pub select: Clause,
    /// `confident when`.
    pub confident: Clause,
    /// `complete`.
    pub complete: Clause,
    /// `test`; `None` only when `confident when true`.
    pub test: Option<Clause>,
}

/// One decision clause.
#[derive(Debug, Clone)]
pub struct Clause {
    /// The expression to evaluate.
    pub body: Body,
    /// `true` for `done when`: the clause's value is negated to give TaskIncomplete.
    pub negate: bool,
    /// The clause's span.
    pub span: Span,
}

/// A typed expression.
#[derive(Debug, Clone)]
pub struct Expr {
    /// What to compute.
    pub kind: ExprKind,
    /// Its type.
    pub ty: Type,
    /// Where it was written.
    pub span: Span,
}

/// Arithmetic operators, resolved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arith {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// Comparison operators, resolved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compare {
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
}

impl Compare {
    /// The comparison for a source operator.
    pub fn from_op(op: BinaryOp) -> Option<Compare> {
        Some(match op {
            BinaryOp::Eq => Compare::Eq,
            BinaryOp::Ne => Compare::Ne,
            BinaryOp::Lt => Compare::Lt,
            BinaryOp::Le => Compare::Le,
            BinaryOp::Gt => Compare::Gt,
            BinaryOp::Ge => Compare::Ge,
            _ => return None,
        })
    }
}

/// Expression forms after checking.
#[derive(Debug, Clone)]
pub enum ExprKind {
    /// A number (SI units), boolean or symbol known at check time.
    Number(f64),
    /// `true` / `false`.
    Bool(bool),
    /// An enum symbol.
    Symbol(Symbol),
    /// A strategy param's current value.
    Param(usize),
    /// A strategy-level `let`, evaluated where used.
    Let(usize),
    /// A local slot of the current frame.
    Local(usize),
    /// The target unit.
    Target,
    /// A field of a root (`scene.units`, `last.ratio`, `history.pushes`).
    RootField(Attr),
    /// A field of a unit or units value.
    Field(Box<Expr>, Attr),
    /// A call of a `def`.
    Call(FuncId, Vec<Expr>),
    /// A builtin function; lambdas arrive as [`ExprKind::Lambda`] arguments.
    Builtin(FunctionKind, Vec<Expr>),
    /// `u -> body`: binds slot `.0` for each unit, evaluates `.1`.
    Lambda(usize, Box<Expr>),
    /// An action: the unit, then every option in the registry's order.
    Action(ActionKind, Box<Expr>, Vec<Expr>),
    /// `-x`
    Neg(Box<Expr>),
    /// `not x`
    Not(Box<Expr>),
    /// `a + b` and friends.
    Arith(Arith, Box<Expr>, Box<Expr>),
    /// `a < b` and friends.
    Compare(Compare, Box<Expr>, Box<Expr>),
    /// `a and b` (short-circuit).
    And(Box<Expr>, Box<Expr>),
    /// `a or b` (short-circuit).
    Or(Box<Expr>, Box<Expr>),
    /// `if c { a } else { b }`
    If(Box<Expr>, Box<Expr>, Box<Expr>),
    /// `{ let x = value; body }`: stores `value` in slot `.0`, then evaluates `body`.
    Bind(usize, Box<Expr>, Box<Expr>),
}
