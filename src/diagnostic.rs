//! Diagnostics with their source: what `pile check` and `pile run` report.
//!
//! Library errors ([`crate::syntax::SyntaxError`], [`crate::check::CheckError`],
//! [`crate::eval::RuntimeError`]) carry byte spans; a [`Located`] pairs one with the text it
//! points into so that miette can render it, and [`Diagnostics`] collects every one found.

use std::fmt;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, NamedSource, Severity, SourceCode};

use crate::source::{FileId, Sources};

/// Widest source line shown under a diagnostic. miette pads its snippets with format
/// widths, which panic past 65,535 columns; longer lines are named, not shown.
pub const MAX_SHOWN_LINE: usize = 4096;

/// A diagnostic together with the source file its spans point into.
pub struct Located {
    inner: Box<dyn Diagnostic + Send + Sync + 'static>,
    source: NamedSource<Arc<str>>,
    name: String,
    text: Arc<str>,
    /// Set when a labelled line is too long to show: where the problem is, instead.
    too_wide: Option<String>,
}

impl Located {
    /// `error`, whose spans point into `file` of `sources`.
    pub fn new(
        error: impl Diagnostic + Send + Sync + 'static,
        sources: &Sources,
        file: FileId,
    ) -> Located {
        let file = sources.get(file);
        let mut located = Located {
            inner: Box::new(error),
            source: file.named(),
            name: file.name.clone(),
            text: file.text.clone(),
            too_wide: None,
        };
        if located.labels_too_wide() {
            located.too_wide = Some(format!(
                "at {}; the line is too long to show (over {MAX_SHOWN_LINE} bytes)",
                located.location()
            ));
        }
        located
    }

    /// Whether a line under a label, or one line around it, is longer than
    /// [`MAX_SHOWN_LINE`].
    fn labels_too_wide(&self) -> bool {
        let text = self.text.as_bytes();
        let Some(labels) = self.inner.labels() else {
            return false;
        };
        labels.into_iter().any(|l| {
            let start = l.offset().min(text.len());
            let end = (l.offset() + l.len()).min(text.len());
            // From the start of the line before the label to the end of the line after it.
            let mut from = text[..start].iter().rposition(|&b| b == b'\n').unwrap_or(0);
            from = text[..from].iter().rposition(|&b| b == b'\n').unwrap_or(0);
            let mut to = end
                + text[end..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .unwrap_or(text.len() - end);
            if to < text.len() {
                to += 1 + text[to + 1..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .unwrap_or(text.len() - to - 1);
            }
            text[from..to]
                .split(|&b| b == b'\n')
                .any(|line| line.len() > MAX_SHOWN_LINE)
        })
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
        match (&self.too_wide, self.inner.help()) {
            (None, help) => help,
            (Some(wide), None) => Some(Box::new(wide)),
            (Some(wide), Some(help)) => Some(Box::new(format!("{help}\n{wide}"))),
        }
    }
    fn url<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.inner.url()
    }
    fn source_code(&self) -> Option<&dyn SourceCode> {
        match self.too_wide {
            None => Some(&self.source),
            Some(_) => None,
        }
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        match self.too_wide {
            None => self.inner.labels(),
            Some(_) => None,
        }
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
