//! The checker: from ASTs to a resolved, typed [`Program`].
//!
//! It resolves every name against the builtin registry, the stdlib and the user's
//! definitions, types every expression, checks clauses, arity and named arguments, finds
//! cycles among `def`s, and reports every error it finds at once.

mod call;
mod depth;
mod docs;
pub use depth::MAX_EVAL_DEPTH;
pub use docs::{DefDoc, DocError, ModuleDoc, doc_comment, file_doc, module_doc};
mod error;
mod expr;
mod help;
mod load;
mod overrides;
mod perception;
pub mod program;
pub mod resolve;
mod strategy;
mod suggest;
pub mod types;

use std::collections::HashMap;
use std::sync::Arc;

#[cfg(test)]
pub(crate) use call::parse_default;
pub use error::CheckError;
pub(crate) use help::article;
pub use overrides::parse_overrides;
pub use program::Program;
pub use resolve::{ModuleResolver, ModuleSource, ResolveError};
pub use strategy::literal;
pub use suggest::{closest, did_you_mean};

use crate::builtins;
use crate::diagnostic::{Diagnostics, Located};
use crate::source::{FileId, Sources, Span};
use crate::stdlib;
use crate::syntax::ast;
use program::{FuncId, Function};
use types::Type;

/// Parses and checks one strategy file (with the stdlib) into a [`Program`].
///
/// ```
/// let program = pile::check::check_source(
///     "mine.pile",
///     "use std.targets.smallest_footprint
///      strategy grab {
///          incomplete when scene.units.count > 0
///          select smallest_footprint(scene.units)
///          confident when true
///          complete grasp(target)
///      }",
/// )
/// .unwrap();
/// assert_eq!(program.strategies[0].name, "grab");
/// ```
pub fn check_source(name: &str, text: &str) -> Result<Program, Diagnostics> {
    check_file(name, text, &ModuleResolver::stdlib_only())
}

/// Parses and checks one strategy file with the modules its `use`s name, found through
/// `resolver` (the stdlib, then the file's directory, `--lib` and `PILE_LIB`; see
/// [`ModuleResolver`]). Errors in a module point into that module's file.
pub fn check_file(
    name: &str,
    text: &str,
    resolver: &ModuleResolver,
) -> Result<Program, Diagnostics> {
    let loaded = load::load(name, text, resolver)?;
    let cycles = load::cycles(&loaded);
    let load::Loaded {
        sources,
        files,
        main,
        by_path,
        errors,
    } = loaded;
    let mut checker = Checker::new(sources, resolver.clone());
    checker.errors.extend(errors);
    checker.errors.extend(cycles);
    checker.load(&files, by_path);
    let strategies = checker.strategies(files[main].file, main, &files[main].ast);
    checker.finish(strategies)
}

/// One loaded file: a stdlib module or the user's file.
struct Module {
    path: Option<String>,
    file: FileId,
    /// Functions visible in the file: its own, imported, prelude.
    scope: HashMap<String, FuncId>,
    /// Its own definitions, for `use` from other files.
    own: Vec<(String, FuncId)>,
}

enum DefState {
    Unchecked,
    InProgress,
    Done(Vec<Type>, Type),
}

struct Def {
    decl: ast::DefDecl,
    module: usize,
    state: DefState,
}

pub(crate) struct Checker {
    sources: Sources,
    modules: Vec<Module>,
    defs: Vec<Def>,
    functions: Vec<Option<Function>>,
    def_stack: Vec<FuncId>,
    /// Evaluation depth of each checked `def` (see [`depth`]).
    def_depth: Vec<usize>,
    /// How deep [`Checker::expr`] is nested right now.
    nesting: usize,
    errors: Vec<(FileId, CheckError)>,
    /// Where modules are found, for the help of an unknown module.
    resolver: ModuleResolver,
    /// Which module each path names.
    by_path: HashMap<String, usize>,
}

impl Checker {
    fn new(sources: Sources, resolver: ModuleResolver) -> Checker {
        Checker {
            sources,
            resolver,
            by_path: HashMap::new(),
            modules: Vec::new(),
            defs: Vec::new(),
            functions: Vec::new(),
            def_stack: Vec::new(),
            def_depth: Vec::new(),
            nesting: 0,
            errors: Vec::new(),
        }
    }

    fn error(&mut self, file: FileId, error: CheckError) {
        self.errors.push((file, error));
    }

    /// Registers every file's definitions, resolves `use`s, then checks every `def`.
    fn load(&mut self, files: &[load::File], by_path: HashMap<String, usize>) {
        self.by_path = by_path;
        for load::File { path, file, ast } in files {
            let module = self.modules.len();
            let mut own: Vec<(String, FuncId)> = Vec::new();
            let mut first: HashMap<String, Span> = HashMap::new();
            for item in &ast.items {
                let ast::Item::Def(def) = item else { continue };
                let name = &def.name.node;
                if let Some(meaning) = builtin_meaning(name) {
                    self.error(*file, reserved(&def.name, meaning));
                    continue;
                }
                if let Some(prev) = first.get(name) {
                    self.error(*file, duplicate(&def.name, *prev));
                    continue;
                }
                first.insert(name.clone(), def.name.span);
                let id = FuncId(self.defs.len());
                self.defs.push(Def {
                    decl: def.clone(),
                    module,
                    state: DefState::Unchecked,
                });
                self.functions.push(None);
                self.def_depth.push(0);
                own.push((name.clone(), id));
            }
            self.modules.push(Module {
                path: path.clone(),
                file: *file,
                scope: own.iter().cloned().collect(),
                own,
            });
        }
        let prelude: Vec<(String, FuncId)> = self
            .modules
            .iter()
            .find(|m| m.path.as_deref() == Some(stdlib::PRELUDE))
            .map(|m| m.own.clone())
            .unwrap_or_default();
        for (index, load::File { ast, .. }) in files.iter().enumerate() {
            if self.modules[index].path.as_deref() != Some(stdlib::PRELUDE) {
                for (name, id) in &prelude {
                    self.modules[index].scope.entry(name.clone()).or_insert(*id);
                }
            }
            for item in &ast.items {
                if let ast::Item::Use(decl) = item {
                    self.use_decl(index, decl);
                }
            }
        }
        for id in 0..self.defs.len() {
            self.def_signature(FuncId(id), None);
        }
    }

    fn use_decl(&mut self, module: usize, decl: &ast::UseDecl) {
        let file = self.modules[module].file;
        let path = load::module_path(decl);
        let span = load::module_span(decl);
        let Some(&target) = self.by_path.get(&path) else {
            let help = load::unknown_module_help(&self.resolver, &path, decl);
            self.error(
                file,
                CheckError::UnknownModule {
                    module: path,
                    span: span.into(),
                    help,
                },
            );
            return;
        };
        let own = self.modules[target].own.clone();
        let names: Vec<(String, FuncId, Span)> = match &decl.names {
            ast::UseNames::All => own
                .iter()
                .map(|(n, id)| (n.clone(), *id, decl.span))
                .collect(),
            ast::UseNames::Some(names) => {
                let mut found = Vec::new();
                for name in names {
                    match own.iter().find(|(n, _)| *n == name.node) {
                        Some((_, id)) => found.push((name.node.clone(), *id, name.span)),
                        None => {
                            let defined: Vec<&str> = own.iter().map(|(n, _)| n.as_str()).collect();
                            let help =
                                did_you_mean(&name.node, defined.iter().copied()).or_else(|| {
                                    Some(format!("`{path}` defines {}", defined.join(", ")))
                                });
                            self.error(
                                file,
                                CheckError::UnknownImport {
                                    module: path.clone(),
                                    name: name.node.clone(),
                                    span: name.span.into(),
                                    help,
                                },
                            );
                        }
                    }
                }
                found
            }
        };
        for (name, id, span) in names {
            let own_def = self.modules[module]
                .own
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, d)| *d);
            if let Some(own_id) = own_def.filter(|d| *d != id) {
                let first = self.defs[own_id.0].decl.name.span;
                self.error(
                    file,
                    CheckError::DuplicateDefinition {
                        name,
                        span: span.into(),
                        first: first.into(),
                    },
                );
                continue;
            }
            self.modules[module].scope.insert(name, id);
        }
    }

    /// The signature of a `def`, checking its body on first use. `None` on recursion.
    fn def_signature(
        &mut self,
        id: FuncId,
        call: Option<(FileId, Span)>,
    ) -> Option<(Vec<Type>, Type)> {
        match &self.defs[id.0].state {
            DefState::Done(params, ret) => return Some((params.clone(), *ret)),
            DefState::InProgress => {
                if let Some((file, span)) = call {
                    let start = self.def_stack.iter().position(|d| *d == id).unwrap_or(0);
                    let mut chain: Vec<&str> = self.def_stack[start..]
                        .iter()
                        .map(|d| self.defs[d.0].decl.name.node.as_str())
                        .collect();
                    chain.push(&self.defs[id.0].decl.name.node);
                    let error = CheckError::Recursion {
                        name: self.defs[id.0].decl.name.node.clone(),
                        chain: chain.join(" -> "),
                        span: span.into(),
                    };
                    self.error(file, error);
                }
                return None;
            }
            DefState::Unchecked => {}
        }
        self.defs[id.0].state = DefState::InProgress;
        self.def_stack.push(id);
        let decl = self.defs[id.0].decl.clone();
        let module = self.defs[id.0].module;
        let file = self.modules[module].file;
        let mut scope = expr::Scope::new(module, file, Err("def"));
        let mut params = Vec::new();
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for p in &decl.params {
            let ty = self.type_name(file, &p.ty);
            if let Some(meaning) = value_meaning(&p.name.node) {
                self.error(file, reserved(&p.name, meaning));
            } else if let Some(prev) = seen.insert(&p.name.node, p.name.span) {
                self.error(file, duplicate(&p.name, prev));
            }
            scope.bind(&p.name.node, ty);
            params.push(ty);
        }
        let body = self.expr(&mut scope, &decl.body);
        let mut ret = body.ty;
        if let Some(declared) = &decl.ret {
            let declared_ty = self.type_name(file, declared);
            self.expect(file, &body, declared_ty, None);
            ret = declared_ty;
        }
        self.def_stack.pop();
        self.def_depth[id.0] = self.within_depth(
            file,
            &body,
            format!("`{}`", decl.name.node),
            decl.name.span,
            &[],
        );
        self.functions[id.0] = Some(Function {
            name: decl.name.node.clone(),
            params: params.clone(),
            ret,
            body: program::Body {
                expr: body,
                slots: scope.slots(),
            },
            span: decl.name.span,
        });
        self.defs[id.0].state = DefState::Done(params.clone(), ret);
        Some((params, ret))
    }

    /// The evaluation depth of `e` (reading the strategy lets of depths `lets`), reported
    /// at `span` as `what` when it passes [`depth::MAX_EVAL_DEPTH`].
    fn within_depth(
        &mut self,
        file: FileId,
        e: &program::Expr,
        what: String,
        span: Span,
        lets: &[usize],
    ) -> usize {
        let d = depth::eval_depth(e, &self.def_depth, lets);
        if d > depth::MAX_EVAL_DEPTH {
            self.error(
                file,
                CheckError::TooDeep {
                    what,
                    depth: d,
                    limit: depth::MAX_EVAL_DEPTH,
                    span: span.into(),
                },
            );
        }
        d
    }

    fn type_name(&mut self, file: FileId, name: &ast::Ident) -> Type {
        Type::from_name(&name.node).unwrap_or_else(|| {
            let help = did_you_mean(&name.node, Type::NAMED.iter().map(|(n, _)| *n));
            self.error(
                file,
                CheckError::UnknownType {
                    name: name.node.clone(),
                    span: name.span.into(),
                    help,
                },
            );
            Type::Error
        })
    }

    fn finish(self, strategies: Vec<program::Strategy>) -> Result<Program, Diagnostics> {
        if !self.errors.is_empty() {
            let mut errors = self.errors;
            // Source order: files as loaded, then by position.
            errors.sort_by_key(|(file, e)| (*file, first_offset(e)));
            let items = errors
                .into_iter()
                .map(|(file, e)| Located::new(e, &self.sources, file))
                .collect();
            return Err(Diagnostics { items });
        }
        let functions = self
            .functions
            .into_iter()
            .map(|f| f.expect("every def is checked"))
            .collect();
        Ok(Program {
            sources: Arc::new(self.sources),
            strategies,
            functions,
        })
    }
}

fn first_offset(error: &CheckError) -> usize {
    use miette::Diagnostic;
    error
        .labels()
        .and_then(|mut labels| labels.next())
        .map_or(0, |l| l.offset())
}

/// What a name already means as a value (root or symbol), if anything.
pub(crate) fn value_meaning(name: &str) -> Option<String> {
    if builtins::ROOTS.iter().any(|r| r.name == name) {
        return Some("a root of the scene queries".into());
    }
    builtins::symbol(name).map(|s| format!("{} symbol", help::article(Type::Symbol(s.family()))))
}

/// What a name already means as a function (builtin or action), if anything.
fn builtin_meaning(name: &str) -> Option<String> {
    if builtins::function(name).is_some() {
        return Some("a builtin function".into());
    }
    builtins::action(name).map(|_| "an action".into())
}

fn reserved(name: &ast::Ident, meaning: String) -> CheckError {
    CheckError::ReservedName {
        name: name.node.clone(),
        span: name.span.into(),
        meaning,
        help: Some("choose another name".into()),
    }
}

fn duplicate(name: &ast::Ident, first: Span) -> CheckError {
    CheckError::DuplicateDefinition {
        name: name.node.clone(),
        span: name.span.into(),
        first: first.into(),
    }
}
