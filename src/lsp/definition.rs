//! `textDocument/definition`: where a `def`, a `param` or a `let` is declared, or the file of a
//! `use`d module.

use lsp_types::{Location, Position, Range};

use super::document::Document;
use super::modules::file_uri;
use super::names::{Meaning, meaning_at};
use super::position::LineIndex;

/// The declaration of the name at byte `offset` of `doc`: a `def`'s name, or the start of a
/// module's file. Builtins have no source to go to.
pub fn definition(doc: &Document, offset: usize) -> Option<Location> {
    let (_, meaning) = meaning_at(doc, offset)?;
    match meaning {
        Meaning::Def {
            module,
            path,
            text,
            decl,
            ..
        } => {
            let uri = match module {
                None => doc.uri.clone(),
                Some(_) => file_uri(&path?)?,
            };
            let name = decl.name.span;
            let range = LineIndex::new(&text).range(name.start as usize, name.end as usize);
            Some(Location::new(uri, range))
        }
        Meaning::Clause { name, .. } => {
            let range = LineIndex::new(&doc.text).range(name.0, name.1);
            Some(Location::new(doc.uri.clone(), range))
        }
        Meaning::Module(_, source) => {
            let start = Position::new(0, 0);
            Some(Location::new(
                file_uri(&source.path?)?,
                Range::new(start, start),
            ))
        }
        _ => None,
    }
}
