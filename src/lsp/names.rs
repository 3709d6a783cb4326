//! What the name under a cursor means: a `def` (the file's own, imported or the prelude's),
//! a module path of a `use`, or an entry of the builtin registry. Hover and go to
//! definition both answer from a [`Meaning`].

use std::path::PathBuf;

use super::cursor::{self, Word};
use super::document::{self, Document};
use super::modules::{ModuleSource, resolve_module};
use crate::builtins::{self, ActionSpec, AttrSpec, FunctionSpec, PerceptionSpec, RootSpec};
use crate::stdlib;
use crate::syntax::ast;
use crate::vocab::Type;

/// What a name means.
pub enum Meaning {
    /// A `def`, with the text and file it is in.
    Def {
        /// The module it comes from (`None`: the document itself).
        module: Option<String>,
        /// The file it is in (`None`: the document, or a module with no file).
        path: Option<PathBuf>,
        /// The text the declaration's spans point into.
        text: String,
        /// The declaration.
        decl: ast::DefDecl,
    },
    /// A module path in a `use`.
    Module(String, ModuleSource),
    /// A builtin function.
    Function(&'static FunctionSpec),
    /// An action.
    Action(&'static ActionSpec),
    /// A root of the queries.
    Root(&'static RootSpec),
    /// A symbol (`push`, `matched`, ...), with its doc.
    Symbol(&'static builtins::SymbolSpec),
    /// A field after a dot: every field of that name the receiver may have.
    Fields(Vec<&'static AttrSpec>),
    /// A perception module.
    Perception(&'static PerceptionSpec),
    /// A strategy's `param` or `let` clause, in the document.
    Clause {
        /// The clause's text (`param ratio = 6.0`).
        written: String,
        /// Its doc comment.
        doc: String,
        /// The byte range of its name.
        name: (usize, usize),
    },
    /// A keyword, with what it does.
    Keyword(&'static str),
}

/// What each clause and declaration keyword does (Fig. 3's names in parentheses).
const KEYWORDS: &[(&str, &str)] = &[
    (
        "strategy",
        "`strategy name { clauses }`: one strategy, the clauses of the interaction loop (Fig. 3).",
    ),
    (
        "param",
        "`param name = literal`: a named value the clauses read; `--set name=value` changes it.",
    ),
    (
        "perception",
        "`perception module { option = value }`: how a push's evidence is computed (`sparse`, `shape` or `none`).",
    ),
    (
        "incomplete",
        "`incomplete when EXPR` (TaskIncomplete): the episode goes on while it holds.",
    ),
    (
        "done",
        "`done when EXPR`: the episode ends when it holds (the negation of TaskIncomplete).",
    ),
    (
        "keep",
        "`keep target when EXPR` (ContinueTestingLastTarget): the last target stays the target while it holds.",
    ),
    (
        "select",
        "`select EXPR` (HighestUtilityTarget): the unit to work on when no target is kept.",
    ),
    (
        "confident",
        "`confident when EXPR` (ConfidentOfSingulation): when it holds the complete action runs, else the test action.",
    ),
    (
        "complete",
        "`complete ACTION` (CompleteAction): the action when confident, a grasp.",
    ),
    (
        "test",
        "`test ACTION` (TestAction): the action when not confident, a push.",
    ),
    (
        "let",
        "`let name = EXPR`: a named expression, evaluated where it is used.",
    ),
    (
        "def",
        "`def name(p: type, ...) -> type = EXPR`: a function of your own; the `#` comment above it is its documentation.",
    ),
    (
        "use",
        "`use module.name`, `use module.{a, b}`, `use module.*`: definitions of a module (`std.targets`).",
    ),
];

/// The name under byte `offset` of `doc` and what it means.
pub fn meaning_at(doc: &Document, offset: usize) -> Option<(Word<'_>, Meaning)> {
    let text = doc.text.as_str();
    let word = cursor::word_at(text, offset)?;
    if let Some(meaning) = in_use(doc, word) {
        return Some((word, meaning));
    }
    if let Some(dot) = cursor::dot_before(text, word.start) {
        let fields: Vec<_> = match receiver_type(doc, dot) {
            Some(ty) => builtins::attrs_of(ty)
                .filter(|a| a.name == word.text)
                .collect(),
            None => builtins::ATTRS
                .iter()
                .filter(|a| a.name == word.text)
                .collect(),
        };
        return (!fields.is_empty()).then_some((word, Meaning::Fields(fields)));
    }
    if cursor::previous_word(text, word.start).is_some_and(|w| w.text == "perception") {
        return builtins::perception(word.text).map(|p| (word, Meaning::Perception(p)));
    }
    if let Some((_, what)) = KEYWORDS.iter().find(|(k, _)| *k == word.text) {
        return Some((word, Meaning::Keyword(what)));
    }
    let meaning = strategy_clause(doc, offset, word.text)
        .or_else(|| visible_def(doc, word.text))
        .or_else(|| builtin(word.text))?;
    Some((word, meaning))
}

/// The `param` or `let` clause called `name` of the strategy around byte `offset`.
fn strategy_clause(doc: &Document, offset: usize, name: &str) -> Option<Meaning> {
    let strategy = doc
        .ast
        .iter()
        .flat_map(|f| &f.items)
        .find_map(|i| match i {
            ast::Item::Strategy(s)
                if (s.span.start as usize..=s.span.end as usize).contains(&offset) =>
            {
                Some(s)
            }
            _ => None,
        })?;
    strategy.clauses.iter().find_map(|c| match &c.kind {
        ast::ClauseKind::Param { name: n, value } | ast::ClauseKind::Let { name: n, value }
            if n.node == name =>
        {
            // To the end of the value: a clause's span runs on over the comments after it.
            let (start, end) = (c.span.start as usize, value.span.end as usize);
            Some(Meaning::Clause {
                written: doc.text[start..end].to_string(),
                doc: document::doc_comment(&doc.text, start),
                name: (n.span.start as usize, n.span.end as usize),
            })
        }
        _ => None,
    })
}

/// A name in a `use` declaration: a module path (up to the name) or an imported `def`.
fn in_use(doc: &Document, word: Word<'_>) -> Option<Meaning> {
    let decl =
        uses(doc).find(|u| (u.span.start as usize..=u.span.end as usize).contains(&word.start))?;
    let module = module_path(decl);
    if decl
        .module
        .iter()
        .any(|i| i.span.start as usize == word.start)
    {
        let source = resolve_module(doc.path.as_deref(), &module)?;
        return Some(Meaning::Module(module, source));
    }
    // `use std.targets` names a module where a `def` would stand: the module.
    def_in_module(doc, &module, word.text).or_else(|| {
        let whole = format!("{module}.{}", word.text);
        let source = resolve_module(doc.path.as_deref(), &whole)?;
        Some(Meaning::Module(whole, source))
    })
}

/// The `use` declarations of the document.
fn uses(doc: &Document) -> impl Iterator<Item = &ast::UseDecl> {
    doc.ast
        .iter()
        .flat_map(|f| &f.items)
        .filter_map(|i| match i {
            ast::Item::Use(u) => Some(u),
            _ => None,
        })
}

fn module_path(decl: &ast::UseDecl) -> String {
    let names: Vec<&str> = decl.module.iter().map(|i| i.node.as_str()).collect();
    names.join(".")
}

/// The `def` called `name` as the document sees it: its own, imported, or the prelude's.
pub fn visible_def(doc: &Document, name: &str) -> Option<Meaning> {
    if let Some(decl) = doc.ast.as_ref().and_then(|f| document::find_def(f, name)) {
        return Some(Meaning::Def {
            module: None,
            path: None,
            text: doc.text.clone(),
            decl: decl.clone(),
        });
    }
    uses(doc)
        .filter(|u| match &u.names {
            ast::UseNames::All => true,
            ast::UseNames::Some(names) => names.iter().any(|n| n.node == name),
        })
        .find_map(|u| def_in_module(doc, &module_path(u), name))
        .or_else(|| def_in_module(doc, stdlib::PRELUDE, name))
}

/// The `def` called `name` in module `module`, as the document imports it.
fn def_in_module(doc: &Document, module: &str, name: &str) -> Option<Meaning> {
    let source = resolve_module(doc.path.as_deref(), module)?;
    let file = document::parse(&source.text)?;
    let decl = document::find_def(&file, name)?.clone();
    Some(Meaning::Def {
        module: Some(module.to_string()),
        path: source.path,
        text: source.text,
        decl,
    })
}

/// The `def` names the document sees, with their meanings (for completion).
pub fn visible_defs(doc: &Document) -> Vec<Meaning> {
    let mut names: Vec<String> = Vec::new();
    let mut add = |file: &ast::File| {
        for item in &file.items {
            if let ast::Item::Def(d) = item {
                names.push(d.name.node.clone());
            }
        }
    };
    if let Some(file) = &doc.ast {
        add(file);
    }
    for module in uses(doc)
        .map(module_path)
        .chain([stdlib::PRELUDE.to_string()])
    {
        if let Some(file) =
            resolve_module(doc.path.as_deref(), &module).and_then(|s| document::parse(&s.text))
        {
            add(&file);
        }
    }
    names.sort();
    names.dedup();
    names.iter().filter_map(|n| visible_def(doc, n)).collect()
}

/// A builtin function, action, root or symbol called `name`.
fn builtin(name: &str) -> Option<Meaning> {
    if let Some(f) = builtins::function(name) {
        return Some(Meaning::Function(f));
    }
    if let Some(a) = builtins::action(name) {
        return Some(Meaning::Action(a));
    }
    if let Some(r) = builtins::ROOTS.iter().find(|r| r.name == name) {
        return Some(Meaning::Root(r));
    }
    let symbol = builtins::symbol(name)?;
    builtins::SYMBOLS
        .iter()
        .find(|s| s.symbol == symbol)
        .map(Meaning::Symbol)
}

/// The type of the receiver of the dot at `dot`, when the text says it: a root and fields
/// (`scene.units`), a `def` parameter of a written type, or a lambda's parameter (a unit).
pub fn receiver_type(doc: &Document, dot: usize) -> Option<Type> {
    let chain = cursor::receiver(&doc.text, dot);
    let (first, rest) = chain.split_first()?;
    let mut ty = builtins::ROOTS
        .iter()
        .find(|r| r.name == *first)
        .map(|r| r.ty)
        .or_else(|| param_type(doc, first, dot))
        .or_else(|| is_lambda_param(&doc.text, first).then_some(Type::Unit))?;
    for field in rest {
        ty = builtins::attrs_of(ty).find(|a| a.name == *field)?.ty;
    }
    Some(ty)
}

/// The type written for `name` in the nearest `name: type` before byte `offset`: a `def`'s
/// parameter (read from the text, so it works while the `def` is half typed).
fn param_type(doc: &Document, name: &str, offset: usize) -> Option<Type> {
    let text = &doc.text[..offset];
    text.rmatch_indices(name).find_map(|(i, _)| {
        let whole = cursor::word_at(text, i).is_some_and(|w| w.start == i && w.text == name);
        let rest = text[i + name.len()..].trim_start().strip_prefix(':')?;
        let ty = cursor::word_at(rest, rest.len() - rest.trim_start().len())?;
        whole.then(|| Type::from_name(ty.text)).flatten()
    })
}

/// Whether `name ->` (a lambda over units) is written somewhere in the text.
fn is_lambda_param(text: &str, name: &str) -> bool {
    text.match_indices(name).any(|(i, _)| {
        let before_ok = cursor::word_at(text, i).is_some_and(|w| w.text == name);
        before_ok && text[i + name.len()..].trim_start().starts_with("->")
    })
}
