//! `pile builtins`: the registry printed for people (text) and for tools (JSON).

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::{ACTIONS, ATTRS, FUNCTIONS, FunctionSpec, PERCEPTION, ParamType, ROOTS, SYMBOLS};
use crate::vocab::Type;

fn param_type(ty: ParamType) -> String {
    match ty {
        ParamType::Exact(t) => t.to_string(),
        ParamType::Numeric => "quantity".into(),
        ParamType::Predicate => "unit -> bool".into(),
        ParamType::Key => "unit -> quantity".into(),
    }
}

fn owner_name(ty: Type) -> &'static str {
    match ty {
        Type::Scene => "scene",
        Type::Last => "last",
        Type::History => "history",
        Type::Unit => "<unit>",
        Type::Units => "<units>",
        _ => "?",
    }
}

/// A builtin function's signature as `pile builtins` shows it: `min_by(units: units, key:
/// unit -> quantity) -> unit`.
pub fn signature(f: &FunctionSpec) -> String {
    let params: Vec<String> = f
        .params
        .iter()
        .map(|(n, t)| format!("{n}: {}", param_type(*t)))
        .collect();
    format!("{}({}) -> {}", f.name, params.join(", "), param_type(f.ret))
}

/// The registry as text, one entry per line group, for `pile builtins`.
pub fn listing_text() -> String {
    let mut out = String::new();
    let _ = writeln!(out, "Roots");
    for r in ROOTS {
        let _ = writeln!(out, "  {:<28} {}\n      {}", r.name, r.ty, r.doc);
    }
    let _ = writeln!(out, "\nQueries (fields)");
    for a in ATTRS {
        let name = format!("{}.{}", owner_name(a.owner), a.name);
        let evidence = if a.evidence {
            " (needs perception)"
        } else {
            ""
        };
        let _ = writeln!(out, "  {name:<28} {}{evidence}\n      {}", a.ty, a.doc);
    }
    let _ = writeln!(out, "\nFunctions");
    for f in FUNCTIONS {
        let _ = writeln!(out, "  {}\n      {}", signature(f), f.doc);
    }
    let _ = writeln!(out, "\nActions");
    for a in ACTIONS {
        let _ = writeln!(out, "  {}(unit, ...) -> action\n      {}", a.name, a.doc);
        for o in a.options {
            let _ = writeln!(out, "      {}: {} = {}  {}", o.name, o.ty, o.default, o.doc);
        }
    }
    let _ = writeln!(out, "\nSymbols");
    for s in SYMBOLS {
        let _ = writeln!(
            out,
            "  {:<28} {}\n      {}",
            s.symbol.name(),
            s.symbol.family().name(),
            s.doc
        );
    }
    let _ = writeln!(out, "\nPerception modules");
    for p in PERCEPTION {
        let _ = writeln!(out, "  perception {}\n      {}", p.name, p.doc);
        for o in p.options {
            let _ = writeln!(
                out,
                "      {} = {} ({})  {}",
                o.name, o.default, o.ty, o.doc
            );
        }
    }
    out
}

/// The registry as one JSON value, for `pile builtins --json`.
pub fn listing_json() -> Value {
    let options = |opts: &[super::OptionSpec]| -> Vec<Value> {
        opts.iter()
            .map(|o| json!({"name": o.name, "type": o.ty.to_string(), "default": o.default, "doc": o.doc}))
            .collect()
    };
    json!({
        "roots": ROOTS.iter().map(|r| json!({"name": r.name, "type": r.ty.to_string(), "doc": r.doc})).collect::<Vec<_>>(),
        "queries": ATTRS.iter().map(|a| json!({
            "owner": a.owner.to_string(), "name": a.name, "type": a.ty.to_string(),
            "needs_perception": a.evidence, "doc": a.doc,
        })).collect::<Vec<_>>(),
        "functions": FUNCTIONS.iter().map(|f| json!({
            "name": f.name,
            "params": f.params.iter().map(|(n, t)| json!({"name": n, "type": param_type(*t)})).collect::<Vec<_>>(),
            "returns": param_type(f.ret), "doc": f.doc,
        })).collect::<Vec<_>>(),
        "actions": ACTIONS.iter().map(|a| json!({
            "name": a.name, "params": [{"name": "unit", "type": "unit"}],
            "options": options(a.options), "returns": "action", "doc": a.doc,
        })).collect::<Vec<_>>(),
        "symbols": SYMBOLS.iter().map(|s| json!({"name": s.symbol.name(), "family": s.symbol.family(), "doc": s.doc})).collect::<Vec<_>>(),
        "perception": PERCEPTION.iter().map(|p| json!({"name": p.name, "options": options(p.options), "doc": p.doc})).collect::<Vec<_>>(),
    })
}
