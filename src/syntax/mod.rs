//! Syntax: the grammar (`grammar/pile.pest`), the AST and the parser.
//!
//! This module knows nothing of the runtime: it turns text into an [`ast::File`] with a span
//! on every node, or a [`SyntaxError`] that says what was expected in the language's words.

pub mod ast;
mod error;
mod limits;
mod parser;
mod pest_error;

pub use error::SyntaxError;
pub use limits::{MAX_DEPTH, MAX_TREE_DEPTH};
pub use parser::{parse_expr, parse_file};
