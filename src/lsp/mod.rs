//! `pile lsp`: a language server for `.pile` files over stdio.
//!
//! Diagnostics on open and change (what `pile check` reports), hover documentation for
//! builtins, stdlib and user `def`s, completion of fields after `.`, and go to definition of
//! `def`s and `use`d modules. Messages are `lsp_server`'s JSON-RPC types and `lsp_types`'
//! LSP types, framed by [`transport`] and handled in order by [`server`], synchronously.

mod completion;
mod cursor;
mod definition;
mod diagnostics;
mod document;
mod hover;
pub mod modules;
mod names;
pub mod position;
mod server;
pub mod transport;

pub use server::serve;

/// Serves LSP on this process's stdin and stdout; the exit code (0 after `shutdown`).
pub fn serve_stdio() -> std::io::Result<i32> {
    let stdin = std::io::stdin();
    serve(stdin.lock(), std::io::stdout().lock())
}
