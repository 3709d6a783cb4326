//! Run-time errors: each points at the expression that failed.

use miette::{Diagnostic, SourceSpan};
use thiserror::Error;

use crate::diagnostic::Located;
use crate::source::{FileId, Sources, Span};

/// Why an evaluation failed, and where.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
#[allow(missing_docs)]
pub enum RuntimeErrorKind {
    #[error("division by zero")]
    #[diagnostic(code(pile::run::division_by_zero))]
    DivisionByZero {
        #[label("the divisor is zero here")]
        span: SourceSpan,
    },

    #[error("`{func}` has no unit to choose from")]
    #[diagnostic(
        code(pile::run::empty_selection),
        help(
            "guard it, e.g. `if units.empty {{ ... }} else {{ {func}(...) }}`, or check `incomplete when`"
        )
    )]
    EmptySelection {
        func: String,
        #[label("the collection is empty")]
        span: SourceSpan,
    },

    #[error("the context has no `{field}`{unit}")]
    #[diagnostic(
        code(pile::run::missing_attribute),
        help("the perception module or the backend does not provide it for this observation")
    )]
    MissingAttribute {
        field: String,
        unit: String,
        #[label("missing")]
        span: SourceSpan,
    },

    #[error("the context gave `{field}` a value of the wrong kind")]
    #[diagnostic(code(pile::run::bad_context))]
    BadContext {
        field: String,
        #[label("expected {expected}")]
        span: SourceSpan,
        expected: String,
    },

    #[error("unit {unit} is not in the scene")]
    #[diagnostic(code(pile::run::unknown_unit))]
    UnknownUnit {
        unit: u32,
        #[label("refers to it")]
        span: SourceSpan,
    },

    #[error("the result is not a number")]
    #[diagnostic(
        code(pile::run::not_a_number),
        help("an operation on infinite values (such as `clearance` of a lone unit) has no value")
    )]
    NotANumber {
        #[label("undefined result")]
        span: SourceSpan,
    },

    #[error("`{option}` of `{action}` is {value}")]
    #[diagnostic(
        code(pile::run::bad_option),
        help("action lengths must be positive (a push `height` may be 0)")
    )]
    BadOption {
        action: String,
        option: String,
        value: String,
        #[label("evaluates to {value}")]
        span: SourceSpan,
    },

    #[error("evaluation took more than {limit} steps")]
    #[diagnostic(
        code(pile::run::step_limit),
        help("raise the limit with --max-steps, or simplify the strategy")
    )]
    StepLimit {
        limit: u64,
        #[label("still evaluating here")]
        span: SourceSpan,
    },

    #[error("evaluation nested deeper than {limit} levels")]
    #[diagnostic(
        code(pile::run::depth_limit),
        help("the checker rejects strategies this deep; this program was not checked by it")
    )]
    DepthLimit {
        limit: usize,
        #[label("nested too deep here")]
        span: SourceSpan,
    },

    #[error("there is no target to evaluate `{clause}` for")]
    #[diagnostic(code(pile::run::no_target))]
    NoTarget {
        clause: String,
        #[label("needs a target")]
        span: SourceSpan,
    },
}

/// A run-time error with the file it points into.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{kind}")]
pub struct RuntimeError {
    /// What failed.
    pub kind: RuntimeErrorKind,
    /// The file of the failing expression.
    pub file: FileId,
}

impl RuntimeError {
    pub(crate) fn at(
        span: Span,
        make: impl FnOnce(SourceSpan) -> RuntimeErrorKind,
    ) -> RuntimeError {
        RuntimeError {
            kind: make(span.into()),
            file: span.file,
        }
    }

    /// The error with its source, for rendering.
    pub fn located(&self, sources: &Sources) -> Located {
        Located::new(self.kind.clone(), sources, self.file)
    }
}
