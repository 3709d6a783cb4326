//! `textDocument/completion`: the fields of a receiver after `.`, the perception modules
//! after `perception`, else every name the file can use (clients filter by what is typed).

use lsp_types::{CompletionItem, CompletionItemKind, Documentation, MarkupContent, MarkupKind};

use super::cursor;
use super::document::Document;
use super::hover::{def_signature, markdown};
use super::names::{Meaning, receiver_type, visible_defs};
use crate::builtins::{self, AttrSpec};

/// The clause and expression keywords, for completion at the start of a clause.
const KEYWORDS: &[&str] = &[
    "strategy",
    "param",
    "perception",
    "incomplete when",
    "done when",
    "keep target when",
    "select",
    "confident when",
    "complete",
    "test",
    "let",
    "def",
    "use",
    "if",
    "else",
    "and",
    "or",
    "not",
    "true",
    "false",
];

/// The completions at byte `offset` of `doc`.
pub fn completion(doc: &Document, offset: usize) -> Vec<CompletionItem> {
    let text = doc.text.as_str();
    let start = text[..offset]
        .char_indices()
        .rev()
        .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_'))
        .map_or(0, |(i, c)| i + c.len_utf8());
    if cursor::in_comment(text, start) {
        return Vec::new();
    }
    if let Some(dot) = cursor::dot_before(text, start) {
        return fields(doc, dot);
    }
    if cursor::previous_word(text, start).is_some_and(|w| w.text == "perception") {
        return builtins::PERCEPTION
            .iter()
            .map(|p| {
                item(
                    p.name,
                    CompletionItemKind::MODULE,
                    "perception",
                    &Meaning::Perception(p),
                )
            })
            .collect();
    }
    let mut items: Vec<CompletionItem> = visible_defs(doc)
        .iter()
        .filter_map(|m| match m {
            Meaning::Def { decl, .. } => Some(item(
                &decl.name.node,
                CompletionItemKind::FUNCTION,
                &def_signature(decl),
                m,
            )),
            _ => None,
        })
        .collect();
    for f in builtins::FUNCTIONS {
        let sig = builtins::signature(f);
        items.push(item(
            f.name,
            CompletionItemKind::FUNCTION,
            &sig,
            &Meaning::Function(f),
        ));
    }
    for a in builtins::ACTIONS {
        items.push(item(
            a.name,
            CompletionItemKind::FUNCTION,
            "action",
            &Meaning::Action(a),
        ));
    }
    for r in builtins::ROOTS {
        let ty = r.ty.to_string();
        items.push(item(
            r.name,
            CompletionItemKind::VARIABLE,
            &ty,
            &Meaning::Root(r),
        ));
    }
    for s in builtins::SYMBOLS {
        let family = s.symbol.family().name();
        items.push(item(
            s.symbol.name(),
            CompletionItemKind::ENUM_MEMBER,
            family,
            &Meaning::Symbol(s),
        ));
    }
    for k in KEYWORDS {
        items.push(CompletionItem {
            label: k.to_string(),
            kind: Some(CompletionItemKind::KEYWORD),
            ..CompletionItem::default()
        });
    }
    items
}

/// The fields of the receiver of the dot at `dot`; every field (once per name) when its
/// type cannot be read from the text.
fn fields(doc: &Document, dot: usize) -> Vec<CompletionItem> {
    let specs: Vec<&'static AttrSpec> = match receiver_type(doc, dot) {
        Some(ty) => builtins::attrs_of(ty).collect(),
        None => {
            let mut seen = Vec::new();
            builtins::ATTRS
                .iter()
                .filter(|a| {
                    let first = !seen.contains(&a.name);
                    seen.push(a.name);
                    first
                })
                .collect()
        }
    };
    specs
        .into_iter()
        .map(|a| {
            let ty = a.ty.to_string();
            item(
                a.name,
                CompletionItemKind::FIELD,
                &ty,
                &Meaning::Fields(vec![a]),
            )
        })
        .collect()
}

fn item(label: &str, kind: CompletionItemKind, detail: &str, meaning: &Meaning) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail: Some(detail.to_string()),
        documentation: Some(Documentation::MarkupContent(MarkupContent {
            kind: MarkupKind::Markdown,
            value: markdown(meaning),
        })),
        ..CompletionItem::default()
    }
}
