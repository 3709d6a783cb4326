//! The standard library: `.pile` modules embedded in the binary.
//!
//! `std.prelude` is visible in every file; the other modules are imported with `use`, e.g.
//! `use std.targets.smallest_footprint`.

/// One embedded module.
pub struct Module {
    /// Import path (`std.targets`).
    pub path: &'static str,
    /// Display name in diagnostics.
    pub file_name: &'static str,
    /// The source.
    pub text: &'static str,
}

/// The prelude's path.
pub const PRELUDE: &str = "std.prelude";

/// Every stdlib module.
pub const MODULES: &[Module] = &[
    Module {
        path: "std.prelude",
        file_name: "std/prelude.pile",
        text: include_str!("../stdlib/prelude.pile"),
    },
    Module {
        path: "std.targets",
        file_name: "std/targets.pile",
        text: include_str!("../stdlib/targets.pile"),
    },
];

/// The module paths, for messages: "`std.prelude` and `std.targets`".
pub fn module_list() -> String {
    let names: Vec<String> = MODULES.iter().map(|m| format!("`{}`", m.path)).collect();
    names.join(", ")
}
