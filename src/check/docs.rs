//! Documentation of a module's `def`s, for `pile doc` and editors: each definition's checked
//! signature and its doc comment, the `#` lines right above it.

use serde::Serialize;

use super::resolve::{ModuleResolver, ResolveError};
use crate::diagnostic::Diagnostics;
use crate::source::FileId;
use crate::stdlib;
use crate::syntax::{self, ast};

/// One documented `def`.
#[derive(Debug, Clone, Serialize)]
pub struct DefDoc {
    /// Its name.
    pub name: String,
    /// `name(p: type, ...) -> type`, with the checked result type.
    pub signature: String,
    /// The doc comment, without the `#`s (empty when there is none).
    pub doc: String,
    /// `file:line:col` of its name.
    pub location: String,
}

/// A module's documentation.
#[derive(Debug, Clone, Serialize)]
pub struct ModuleDoc {
    /// The module path (`course.roomy`).
    pub module: String,
    /// The file (`examples/course/roomy.pile`, `std/targets.pile`).
    pub file: String,
    /// The comment at the top of the file.
    pub doc: String,
    /// Its `def`s in source order.
    pub defs: Vec<DefDoc>,
}

/// Why a module cannot be documented.
#[derive(Debug)]
pub enum DocError {
    /// No such module; the help names what there is.
    NotFound(String),
    /// The file cannot be read.
    Unreadable(String),
    /// It does not check.
    Check(Diagnostics),
}

/// The documentation of the module at `path`, found through `resolver`.
///
/// ```
/// let resolver = pile::check::ModuleResolver::stdlib_only();
/// let doc = pile::check::module_doc(&resolver, "std.targets").unwrap();
/// let first = &doc.defs[0];
/// assert_eq!(first.signature, "smallest_footprint(units: units) -> unit");
/// assert!(first.doc.starts_with("The paper's choice"));
/// ```
pub fn module_doc(resolver: &ModuleResolver, path: &str) -> Result<ModuleDoc, DocError> {
    let module = match resolver.resolve(path) {
        Ok(m) => m,
        Err(ResolveError::NotFound) => {
            let available = resolver.available();
            let help = super::did_you_mean(path, available.iter().map(String::as_str))
                .unwrap_or_else(|| format!("the modules are {}", available.join(", ")));
            return Err(DocError::NotFound(format!(
                "unknown module `{path}` (searched {}): {help}",
                resolver.describe_roots()
            )));
        }
        Err(ResolveError::Unreadable { file, message }) => {
            return Err(DocError::Unreadable(format!(
                "cannot read {}: {message}",
                file.display()
            )));
        }
    };
    file_doc(path, &module.file_name, &module.text, resolver)
}

/// The documentation of one file's `def`s (a module, or a strategy file's own helpers),
/// checked with the modules it uses.
pub fn file_doc(
    module: &str,
    name: &str,
    text: &str,
    resolver: &ModuleResolver,
) -> Result<ModuleDoc, DocError> {
    let program = super::check_file(name, text, resolver).map_err(DocError::Check)?;
    // The checked file comes right after the stdlib (see `load::load`).
    let file = FileId(stdlib::MODULES.len() as u32);
    let ast = syntax::parse_file(file, text).map_err(|e| {
        DocError::Check(Diagnostics {
            items: vec![crate::diagnostic::Located::new(e, &program.sources, file)],
        })
    })?;
    let mut defs = Vec::new();
    for item in &ast.items {
        let ast::Item::Def(decl) = item else { continue };
        let Some(f) = program.functions.iter().find(|f| f.span == decl.name.span) else {
            continue;
        };
        let params: Vec<String> = decl
            .params
            .iter()
            .zip(&f.params)
            .map(|(p, ty)| format!("{}: {ty}", p.name.node))
            .collect();
        defs.push(DefDoc {
            name: f.name.clone(),
            signature: format!("{}({}) -> {}", f.name, params.join(", "), f.ret),
            doc: doc_comment(text, decl.span.start as usize),
            location: program.sources.location(decl.name.span),
        });
    }
    Ok(ModuleDoc {
        module: module.to_string(),
        file: name.to_string(),
        doc: header_comment(text),
        defs,
    })
}

/// The doc comment of the declaration starting at byte `offset`: the run of `#` lines right
/// above it (no blank line between), without the `#` and one following space.
pub fn doc_comment(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    let mut lines: Vec<&str> = Vec::new();
    // The declaration's own line is the last (partial) line of `before`.
    for line in before
        .lines()
        .rev()
        .skip(usize::from(!before.ends_with('\n')))
    {
        let line = line.trim();
        match line.strip_prefix('#') {
            Some(rest) => lines.push(rest.strip_prefix(' ').unwrap_or(rest).trim_end()),
            None => break,
        }
    }
    lines.reverse();
    lines.join("\n")
}

/// The comment a file starts with, up to its first blank or code line.
fn header_comment(text: &str) -> String {
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|l| l.starts_with('#'))
        .map(|l| {
            let rest = &l[1..];
            rest.strip_prefix(' ').unwrap_or(rest).trim_end()
        })
        .collect();
    lines.join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_doc_comment_is_the_comment_block_right_above() {
        let text = "# header\n\n# one\n#  two\ndef f() -> bool = true\n";
        let at = text.find("def").unwrap();
        assert_eq!(doc_comment(text, at), "one\n two");
        assert_eq!(header_comment(text), "header");
    }

    #[test]
    fn a_blank_line_ends_the_doc_comment() {
        let text = "# not mine\n\ndef f() -> bool = true\n";
        assert_eq!(doc_comment(text, text.find("def").unwrap()), "");
    }
}
