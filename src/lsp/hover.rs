//! `textDocument/hover`: the documentation of the name under the cursor, in Markdown.

use std::fmt::Write as _;

use lsp_types::{Hover, HoverContents, MarkupContent, MarkupKind};

use super::document::{Document, doc_comment};
use super::names::{Meaning, meaning_at};
use super::position::LineIndex;
use crate::builtins;
use crate::syntax::ast;

/// The hover for byte `offset` of `doc`, if the name there means something.
pub fn hover(doc: &Document, offset: usize) -> Option<Hover> {
    let (word, meaning) = meaning_at(doc, offset)?;
    let index = LineIndex::new(&doc.text);
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent {
            kind: MarkupKind::Markdown,
            value: markdown(&meaning),
        }),
        range: Some(index.range(word.start, word.end)),
    })
}

/// A fenced block of pile code.
fn code(text: &str) -> String {
    format!("```pile\n{text}\n```")
}

/// What a hover shows for `meaning` (also a completion item's documentation).
pub fn markdown(meaning: &Meaning) -> String {
    match meaning {
        Meaning::Def {
            module, text, decl, ..
        } => {
            let mut out = code(&def_signature(decl));
            let doc = doc_comment(text, decl.span.start as usize);
            if !doc.is_empty() {
                let _ = write!(out, "\n\n{doc}");
            }
            if let Some(module) = module {
                let _ = write!(out, "\n\nfrom `{module}`");
            }
            out
        }
        Meaning::Module(name, source) => {
            // A module's doc is its first comment lines.
            let doc: Vec<&str> = source
                .text
                .lines()
                .take_while(|l| l.trim_start().starts_with('#'))
                .map(|l| l.trim_start().trim_start_matches('#').trim())
                .collect();
            format!("{}\n\n{}", code(&format!("module {name}")), doc.join("\n"))
        }
        Meaning::Function(f) => format!("{}\n\n{}", code(&builtins::signature(f)), f.doc),
        Meaning::Action(a) => {
            let mut out = format!(
                "{}\n\n{}",
                code(&format!("{}(unit, ...) -> action", a.name)),
                a.doc
            );
            for o in a.options {
                let _ = write!(out, "\n- `{}: {} = {}`: {}", o.name, o.ty, o.default, o.doc);
            }
            out
        }
        Meaning::Root(r) => format!("{}\n\n{}", code(&format!("{}: {}", r.name, r.ty)), r.doc),
        Meaning::Symbol(s) => format!(
            "{}\n\n{}",
            code(&format!(
                "{}: {}",
                s.symbol.name(),
                s.symbol.family().name()
            )),
            s.doc
        ),
        Meaning::Fields(fields) => {
            let parts: Vec<String> = fields
                .iter()
                .map(|a| {
                    let evidence = if a.evidence {
                        " (needs perception)"
                    } else {
                        ""
                    };
                    format!(
                        "{}\n\n{}{evidence}",
                        code(&format!("{}.{}: {}", a.owner, a.name, a.ty)),
                        a.doc
                    )
                })
                .collect();
            parts.join("\n\n---\n\n")
        }
        Meaning::Clause { written, doc, .. } => {
            let mut out = code(written);
            if !doc.is_empty() {
                let _ = write!(out, "\n\n{doc}");
            }
            out
        }
        Meaning::Keyword(what) => what.to_string(),
        Meaning::Perception(p) => {
            let mut out = format!("{}\n\n{}", code(&format!("perception {}", p.name)), p.doc);
            for o in p.options {
                let _ = write!(
                    out,
                    "\n- `{} = {}` ({}): {}",
                    o.name, o.default, o.ty, o.doc
                );
            }
            out
        }
    }
}

/// `def name(a: unit, b: length) -> unit`, as declared.
pub fn def_signature(decl: &ast::DefDecl) -> String {
    let params: Vec<String> = decl
        .params
        .iter()
        .map(|p| format!("{}: {}", p.name.node, p.ty.node))
        .collect();
    let ret = decl
        .ret
        .as_ref()
        .map(|r| format!(" -> {}", r.node))
        .unwrap_or_default();
    format!("def {}({}){ret}", decl.name.node, params.join(", "))
}
