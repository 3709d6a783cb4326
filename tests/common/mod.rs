//! Helpers shared by the integration tests.
#![allow(dead_code)]

use miette::{Diagnostic, GraphicalReportHandler, GraphicalTheme};

use pile::diagnostic::Diagnostics;

/// Renders diagnostics as a user sees them, without colour, at width 80.
pub fn render(diagnostics: &Diagnostics) -> String {
    let handler =
        GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor()).with_width(80);
    let mut out = String::new();
    for d in &diagnostics.items {
        handler
            .render_report(&mut out, d as &dyn Diagnostic)
            .expect("render");
    }
    out
}

/// Checks a program from text, panicking with the rendered diagnostics on failure.
pub fn program(name: &str, text: &str) -> pile::check::Program {
    pile::check::check_source(name, text).unwrap_or_else(|d| panic!("{}", render(&d)))
}
