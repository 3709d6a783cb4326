//! An open document: its text as the editor has it, and the tree parsed from it.

use std::path::PathBuf;

use lsp_types::Uri;

use super::modules::uri_path;
use crate::source::FileId;
use crate::syntax::{self, ast};

/// One open `.pile` document.
pub struct Document {
    /// The editor's name for it.
    pub uri: Uri,
    /// Its file, for a `file:` URI.
    pub path: Option<PathBuf>,
    /// The text as last sent.
    pub text: String,
    /// The parsed text; `None` while it has a syntax error (names are then read lexically
    /// only, see [`super::cursor`]).
    pub ast: Option<ast::File>,
}

impl Document {
    /// A document with `text`, parsed.
    pub fn new(uri: Uri, text: String) -> Document {
        let path = uri_path(&uri);
        let ast = parse(&text);
        Document {
            uri,
            path,
            text,
            ast,
        }
    }

    /// The name diagnostics and `pile check` give the file: its path, else its URI.
    pub fn name(&self) -> String {
        match &self.path {
            Some(p) => p.display().to_string(),
            None => self.uri.as_str().to_string(),
        }
    }
}

/// `text` parsed, or `None` on a syntax error.
pub fn parse(text: &str) -> Option<ast::File> {
    syntax::parse_file(FileId(0), text).ok()
}

/// The `def` called `name` in `file`.
pub fn find_def<'a>(file: &'a ast::File, name: &str) -> Option<&'a ast::DefDecl> {
    file.items.iter().find_map(|item| match item {
        ast::Item::Def(d) if d.name.node == name => Some(d),
        _ => None,
    })
}

/// The `#` comment lines right above byte `start`, without their `#`: a `def`'s doc.
pub fn doc_comment(text: &str, start: usize) -> String {
    let line_start = text[..start].rfind(['\n', '\r']).map_or(0, |i| i + 1);
    let mut lines: Vec<&str> = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.trim_start_matches('#').trim())
        .collect();
    lines.reverse();
    lines.join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_defs_doc_is_the_comment_right_above_it() {
        let text = "# not this\n\n# Line one,\n#   line two.\ndef f() -> bool = true\n";
        let start = text.find("def").unwrap();
        assert_eq!(doc_comment(text, start), "Line one,\nline two.");
        let file = parse(text).unwrap();
        assert_eq!(
            find_def(&file, "f").unwrap().name.span.start as usize,
            start + 4
        );
        assert!(find_def(&file, "g").is_none());
        assert_eq!(doc_comment("def f() = 1", 0), "");
    }
}
