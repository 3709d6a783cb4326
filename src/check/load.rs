//! Gathering a program's files: the stdlib, the strategy file, and every module its `use`s
//! reach, found through a [`ModuleResolver`] and parsed; then the cycles among them.

use std::collections::HashMap;

use super::CheckError;
use super::resolve::{ModuleResolver, ResolveError};
use crate::diagnostic::{Diagnostics, Located};
use crate::source::{FileId, Sources, Span};
use crate::stdlib;
use crate::syntax::{self, ast};

/// One parsed file of a program.
pub(super) struct File {
    /// Module path; `None` for the strategy file.
    pub path: Option<String>,
    pub file: FileId,
    pub ast: ast::File,
}

/// Every file of a program, parsed.
pub(super) struct Loaded {
    pub sources: Sources,
    pub files: Vec<File>,
    /// Index of the strategy file in `files`.
    pub main: usize,
    /// Which file each module path names (the strategy file too, when a module is it).
    pub by_path: HashMap<String, usize>,
    /// Problems found while resolving (an unreadable module file).
    pub errors: Vec<(FileId, CheckError)>,
}

/// The span of a `use` declaration's module path.
pub(super) fn module_span(decl: &ast::UseDecl) -> Span {
    decl.module
        .iter()
        .map(|i| i.span)
        .reduce(Span::to)
        .unwrap_or(decl.span)
}

/// The dotted module path of a `use`.
pub(super) fn module_path(decl: &ast::UseDecl) -> String {
    let path: Vec<&str> = decl.module.iter().map(|i| i.node.as_str()).collect();
    path.join(".")
}

fn uses(ast: &ast::File) -> impl Iterator<Item = &ast::UseDecl> {
    ast.items.iter().filter_map(|item| match item {
        ast::Item::Use(decl) => Some(decl),
        _ => None,
    })
}

/// Loads the stdlib, the strategy file `name` and every module reached from it; every
/// syntax error of every file at once.
pub(super) fn load(
    name: &str,
    text: &str,
    resolver: &ModuleResolver,
) -> Result<Loaded, Diagnostics> {
    let mut sources = Sources::new();
    let mut pending: Vec<(Option<String>, FileId)> = Vec::new();
    for module in stdlib::MODULES {
        let file = sources.add(module.file_name, module.text);
        pending.push((Some(module.path.to_string()), file));
    }
    let main_file = sources.add(name, text);
    pending.push((None, main_file));

    let mut loaded = Loaded {
        sources,
        files: Vec::new(),
        main: stdlib::MODULES.len(),
        by_path: HashMap::new(),
        errors: Vec::new(),
    };
    let mut diagnostics = Diagnostics::default();
    // Breadth first: files in the order they are first named, so errors come in that order.
    let mut next = 0;
    while next < pending.len() {
        let (path, file) = pending[next].clone();
        next += 1;
        let ast = match syntax::parse_file(file, &loaded.sources.get(file).text) {
            Ok(ast) => ast,
            Err(e) => {
                diagnostics
                    .items
                    .push(Located::new(e, &loaded.sources, file));
                ast::File { items: Vec::new() }
            }
        };
        let index = loaded.files.len();
        if let Some(p) = &path {
            loaded.by_path.insert(p.clone(), index);
        }
        for decl in uses(&ast) {
            let wanted = module_path(decl);
            if loaded.by_path.contains_key(&wanted)
                || pending
                    .iter()
                    .any(|(p, _)| p.as_deref() == Some(wanted.as_str()))
            {
                continue;
            }
            match resolver.resolve(&wanted) {
                Ok(m) => {
                    if m.file.as_deref().is_some_and(|f| resolver.is_main(f)) {
                        loaded.by_path.insert(wanted, loaded.main);
                        continue;
                    }
                    let id = loaded.sources.add(m.file_name, m.text);
                    pending.push((Some(wanted), id));
                }
                Err(ResolveError::NotFound) => {} // reported where it is used, with help
                Err(ResolveError::Unreadable { file: f, message }) => loaded.errors.push((
                    file,
                    CheckError::UnreadableModule {
                        module: wanted,
                        file: f.display().to_string(),
                        message,
                        span: module_span(decl).into(),
                    },
                )),
            }
        }
        loaded.files.push(File { path, file, ast });
    }
    if diagnostics.is_empty() {
        Ok(loaded)
    } else {
        Err(diagnostics)
    }
}

/// Every cycle of `use`s among the files, each reported once at the `use` that closes it,
/// with the chain of modules.
pub(super) fn cycles(loaded: &Loaded) -> Vec<(FileId, CheckError)> {
    let edges: Vec<Vec<(usize, Span)>> = loaded
        .files
        .iter()
        .map(|f| {
            uses(&f.ast)
                .filter_map(|d| {
                    let target = *loaded.by_path.get(&module_path(d))?;
                    Some((target, module_span(d)))
                })
                .collect()
        })
        .collect();
    let name = |i: usize| match &loaded.files[i].path {
        Some(p) => format!("`{p}`"),
        None => loaded.sources.get(loaded.files[i].file).name.clone(),
    };
    // Depth-first search; a back edge to a file on the stack closes a cycle.
    let mut state = vec![0u8; loaded.files.len()]; // 0 unseen, 1 on the stack, 2 done
    let mut stack: Vec<usize> = Vec::new();
    let mut errors = Vec::new();
    fn visit(
        at: usize,
        edges: &[Vec<(usize, Span)>],
        state: &mut [u8],
        stack: &mut Vec<usize>,
        found: &mut Vec<(usize, usize, Span, Vec<usize>)>,
    ) {
        state[at] = 1;
        stack.push(at);
        for &(to, span) in &edges[at] {
            match state[to] {
                0 => visit(to, edges, state, stack, found),
                1 => {
                    let start = stack.iter().position(|&s| s == to).unwrap_or(0);
                    found.push((at, to, span, stack[start..].to_vec()));
                }
                _ => {}
            }
        }
        stack.pop();
        state[at] = 2;
    }
    let mut found = Vec::new();
    for start in 0..loaded.files.len() {
        if state[start] == 0 {
            visit(start, &edges, &mut state, &mut stack, &mut found);
        }
    }
    for (at, to, span, chain) in found {
        let mut names: Vec<String> = chain.into_iter().map(&name).collect();
        names.push(name(to));
        errors.push((
            loaded.files[at].file,
            CheckError::ModuleCycle {
                module: name(to),
                chain: names.join(" -> "),
                span: span.into(),
            },
        ));
    }
    errors
}

/// Help for a `use` of a module that does not resolve: the module a `use a.b` without a name
/// means, a close module path, or what there is and where it was looked for.
pub(super) fn unknown_module_help(
    resolver: &ModuleResolver,
    path: &str,
    decl: &ast::UseDecl,
) -> Option<String> {
    if let ast::UseNames::Some(names) = &decl.names
        && let [name] = names.as_slice()
    {
        let whole = format!("{path}.{}", name.node);
        if resolver.resolve(&whole).is_ok() {
            return Some(format!(
                "`{whole}` is a module: import from it with `use {whole}.*` or `use {whole}.NAME`"
            ));
        }
    }
    let available = resolver.available();
    if let Some(help) = super::did_you_mean(path, available.iter().map(String::as_str)) {
        return Some(help);
    }
    let shown: Vec<String> = available
        .iter()
        .take(12)
        .map(|m| format!("`{m}`"))
        .collect();
    let more = if available.len() > shown.len() {
        ", ..."
    } else {
        ""
    };
    if resolver.roots().is_empty() {
        return Some(format!("the modules are {}", shown.join(", ")));
    }
    let file = format!("{}.pile", path.replace('.', "/"));
    Some(format!(
        "the modules are {}{more}; `{path}` would be the file {file} under {}",
        shown.join(", "),
        resolver.describe_roots()
    ))
}
