//! Syntax: the grammar (`grammar/pile.pest`), the AST and the parser.
//!
//! This module knows nothing of the runtime: it turns text into an [`ast::File`] with a span
//! on every node, or a [`SyntaxError`] that says what was expected in the language's words.

pub mod ast;
mod error;
mod parser;

pub use error::SyntaxError;
pub use parser::{MAX_DEPTH, MAX_TREE_DEPTH, parse_expr, parse_file};
