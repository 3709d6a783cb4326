//! pile: interactive singulation of objects from a pile.
//!
//! A strategy file is parsed ([`syntax`]), checked into a resolved, typed [`check::Program`]
//! ([`check`]), and evaluated by the [`eval::Interpreter`] against a
//! [`eval::DecisionContext`] that the interaction loop provides.
//!
//! ```
//! use pile::eval::{ContextSnapshot, Decision, Interpreter};
//!
//! let program = pile::check::check_source("adaptive.pile", pile::strategies::ADAPTIVE).unwrap();
//! let interp = Interpreter::new(&program, "adaptive").unwrap();
//! // One unit, pushed twice, cumulative ratio 7 after a matched push: confident, so grasp.
//! let ctx: ContextSnapshot = serde_json::from_str(r#"{
//!     "units": [{"id": 3, "area": 0.002, "pushes": 2, "ratio": 7.0}],
//!     "last_target": 3,
//!     "last": {"action": "push", "topology": "matched", "matched": true}
//! }"#).unwrap();
//! let Decision::Act { confident, action, .. } = interp.decide(&ctx).unwrap() else { panic!() };
//! assert!(confident);
//! assert!(matches!(action, pile::eval::Action::Grasp(_)));
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod bench;
pub mod builtins;
pub mod check;
pub mod diagnostic;
pub mod eval;
pub mod experiment;
pub mod font;
pub mod framework;
#[cfg(feature = "lsp")]
pub mod lsp;
pub mod observation;
pub mod output;
pub mod perception;
pub mod planning;
pub mod recording;
pub mod report;
pub mod robot;
pub mod source;
pub mod stdlib;
pub mod strategies;
pub mod syntax;
pub mod vocab;
