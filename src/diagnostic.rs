//! Diagnostics with their source: what `pile check` and `pile run` report.
//!
//! Library errors ([`crate::syntax::SyntaxError`], [`crate::check::CheckError`],
//! [`crate::eval::RuntimeError`]) carry byte spans; a [`Located`] pairs one with the text it
//! points into so that miette can render it, and [`Diagnostics`] collects every one found.

use std::fmt;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, NamedSource, Severity, SourceCode};

use crate::source::{FileId, Sources};

/// A diagnostic together with the source file its spans point into.
pub struct Located {
    inner: Box<dyn Diagnostic + Send + Sync + 'static>,
    source: NamedSource<Arc<str>>,
    name: String,
    text: Arc<str>,
}

impl Located {
    /// `error`, whose spans point into `file` of `sources`.
    pub fn new(
        error: impl Diagnostic + Send + Sync + 'static,
        sources: &Sources,
        file: FileId,
    ) -> Located {
        let file = sources.get(file);
        Located {
            inner: Box::new(error),
            source: file.named(),
            name: file.name.clone(),
            text: file.text.clone(),
        }
    }

    /// The wrapped diagnostic.
    pub fn inner(&self) -> &(dyn Diagnostic + Send + Sync + 'static) {
        &*self.inner
    }

    /// The file name the spans point into.
    pub fn file_name(&self) -> &str {
        &self.name
    }

    fn line_col(&self, offset: usize) -> (usize, usize) {
        let file = crate::source::SourceFile {
            name: String::new(),
            text: self.text.clone(),
        };
        file.line_col(offset)
    }

    /// `file:line:col` of the primary label (or of the file's start).
    pub fn location(&self) -> String {
        let offset = self.primary().map_or(0, |l| l.offset());
        let (line, col) = self.line_col(offset);
        format!("{}:{line}:{col}", self.name)
    }

    fn primary(&self) -> Option<LabeledSpan> {
        let mut labels: Vec<LabeledSpan> = self.inner.labels()?.collect();
        let index = labels.iter().position(|l| l.primary()).unwrap_or(0);
        (!labels.is_empty()).then(|| labels.swap_remove(index))
    }

    /// The diagnostic as JSON, for editors and tools (`--format json`).
    pub fn to_json(&self) -> serde_json::Value {
        let labels: Vec<serde_json::Value> = self
            .inner
            .labels()
            .into_iter()
            .flatten()
            .map(|l| {
                let (line, column) = self.line_col(l.offset());
                let (end_line, end_column) = self.line_col(l.offset() + l.len());
                serde_json::json!({
                    "label": l.label(), "line": line, "column": column,
                    "end_line": end_line, "end_column": end_column,
                    "offset": l.offset(), "length": l.len(),
                })
            })
            .collect();
        let (line, column) = self.line_col(self.primary().map_or(0, |l| l.offset()));
        serde_json::json!({
            "file": self.name,
            "line": line,
            "column": column,
            "severity": match self.inner.severity().unwrap_or(Severity::Error) {
                Severity::Advice => "advice",
                Severity::Warning => "warning",
                Severity::Error => "error",
            },
            "code": self.inner.code().map(|c| c.to_string()),
            "message": self.inner.to_string(),
            "help": self.inner.help().map(|h| h.to_string()),
            "labels": labels,
        })
    }
}

impl fmt::Debug for Located {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.location(), self.inner)
    }
}

impl fmt::Display for Located {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.inner, f)
    }
}

impl std::error::Error for Located {}

impl Diagnostic for Located {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.inner.code()
    }
    fn severity(&self) -> Option<Severity> {
        self.inner.severity()
    }
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.inner.help()
    }
    fn url<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.inner.url()
    }
    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.source)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        self.inner.labels()
    }
}

/// Every diagnostic found in one pass, in source order.
#[derive(Debug, Default)]
pub struct Diagnostics {
    /// The diagnostics.
    pub items: Vec<Located>,
}

impl Diagnostics {
    /// Whether nothing was reported.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// All diagnostics as a JSON array.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::Value::Array(self.items.iter().map(Located::to_json).collect())
    }
}

impl From<Located> for Diagnostics {
    fn from(item: Located) -> Diagnostics {
        Diagnostics { items: vec![item] }
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.items.as_slice() {
            [one] => write!(f, "{one}"),
            items => write!(f, "{} problems found", items.len()),
        }
    }
}

impl std::error::Error for Diagnostics {}

impl Diagnostic for Diagnostics {
    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn Diagnostic> + 'a>> {
        Some(Box::new(self.items.iter().map(|d| d as &dyn Diagnostic)))
    }
}
