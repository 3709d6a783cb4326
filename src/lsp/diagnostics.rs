//! `textDocument/publishDiagnostics`: what `pile check` says of a document, as LSP
//! diagnostics with ranges in the editor's positions.

use lsp_types::{
    Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Range,
};
use miette::{LabeledSpan, Severity};

use super::document::Document;
use super::position::LineIndex;
use crate::check;
use crate::diagnostic::Located;

/// Every diagnostic `pile check` gives the document's text (none when it checks).
pub fn diagnostics(doc: &Document) -> Vec<Diagnostic> {
    let name = doc.name();
    let Err(found) = check::check_source(&name, &doc.text) else {
        return Vec::new();
    };
    let index = LineIndex::new(&doc.text);
    found
        .items
        .iter()
        .map(|d| convert(d, &name, doc, &index))
        .collect()
}

/// One diagnostic. Its spans point into the document, or into another file (a module) when
/// that file has the problem: then it is shown at the document's start, naming the file.
fn convert(d: &Located, name: &str, doc: &Document, index: &LineIndex<'_>) -> Diagnostic {
    let here = d.file_name() == name;
    let labels: Vec<LabeledSpan> = d.inner().labels().into_iter().flatten().collect();
    let primary = labels
        .iter()
        .position(LabeledSpan::primary)
        .or(if labels.is_empty() { None } else { Some(0) });
    let range_of = |l: &LabeledSpan| index.range(l.offset(), l.offset() + l.len());
    let range = match primary {
        Some(i) if here => range_of(&labels[i]),
        _ => Range::default(),
    };
    let mut message = d.to_string();
    if !here {
        message = format!("{}: {message}", d.location());
    }
    if let Some(label) = primary.and_then(|i| labels[i].label()) {
        message.push('\n');
        message.push_str(label);
    }
    if let Some(help) = miette::Diagnostic::help(d) {
        message.push_str(&format!("\nhelp: {help}"));
    }
    let related: Vec<DiagnosticRelatedInformation> = labels
        .iter()
        .enumerate()
        .filter(|(i, _)| here && Some(*i) != primary)
        .map(|(_, l)| DiagnosticRelatedInformation {
            location: Location::new(doc.uri.clone(), range_of(l)),
            message: l.label().unwrap_or("here").to_string(),
        })
        .collect();
    Diagnostic {
        range,
        severity: Some(
            match miette::Diagnostic::severity(d).unwrap_or(Severity::Error) {
                Severity::Advice => DiagnosticSeverity::HINT,
                Severity::Warning => DiagnosticSeverity::WARNING,
                Severity::Error => DiagnosticSeverity::ERROR,
            },
        ),
        code: miette::Diagnostic::code(d).map(|c| NumberOrString::String(c.to_string())),
        source: Some("pile".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Diagnostic::default()
    }
}
