//! Syntax errors: what the parser reports, in the words of the language, not of the grammar.

use miette::{Diagnostic, SourceSpan};
use thiserror::Error;

/// A `.pile` text that does not parse.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
pub enum SyntaxError {
    /// The text stops matching the grammar.
    #[error("unexpected {found}")]
    #[diagnostic(code(pile::syntax::unexpected))]
    Unexpected {
        /// What stands at the error position (`end of file`, "`}`", ...).
        found: String,
        /// What would have been accepted there.
        #[label("expected {expected}")]
        span: SourceSpan,
        /// The accepted tokens, in words.
        expected: String,
        /// A hint for common mistakes.
        #[help]
        help: Option<String>,
    },
    /// A number followed by letters that are not a unit.
    #[error("unknown unit `{unit}`")]
    #[diagnostic(
        code(pile::syntax::unknown_unit),
        help("lengths take mm, cm or m; areas mm2, cm2 or m2; angles deg or rad")
    )]
    UnknownUnit {
        /// The suffix as written.
        unit: String,
        /// The whole literal.
        #[label("not a unit")]
        span: SourceSpan,
    },
    /// A literal too large to represent.
    #[error("number `{text}` is out of range")]
    #[diagnostic(code(pile::syntax::number))]
    BadNumber {
        /// The literal.
        text: String,
        /// Where.
        #[label("not a finite number")]
        span: SourceSpan,
    },
    /// The file is too deeply nested to parse safely.
    #[error("expression nested too deeply")]
    #[diagnostic(
        code(pile::syntax::too_deep),
        help("pile parses at most {limit} levels of nesting; name parts with `let`")
    )]
    TooDeep {
        /// Where the nesting passes the limit.
        #[label("too deep")]
        span: SourceSpan,
        /// The limit.
        limit: usize,
    },
}
