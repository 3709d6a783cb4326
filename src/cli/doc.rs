//! `pile doc [MODULE | FILE.pile]`: a module's `def`s with their signatures and doc comments;
//! without an argument, every module `use` can find from here.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use pile::check::{self, DocError, ModuleDoc, ModuleResolver};

use super::output::{USAGE, libs, render, usage};

/// `pile doc`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// A module path (`std.targets`, `course.roomy`) or a `.pile` file; none: list the modules.
    module: Option<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> ExitCode {
    // Modules are searched from the working directory, then --lib and PILE_LIB.
    let resolver = ModuleResolver::for_dir(Path::new(""), libs());
    let Some(module) = &args.module else {
        return list(&resolver, args.json);
    };
    let doc = if module.ends_with(".pile") {
        let path = PathBuf::from(module);
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
                let resolver = super::output::resolver(&path);
                check::file_doc(&stem.unwrap_or_default(), module, &text, &resolver)
            }
            Err(e) => return usage(&format!("cannot read {module}: {e}")),
        }
    } else {
        check::module_doc(&resolver, module)
    };
    match doc {
        Ok(doc) if args.json => {
            println!("{}", serde_json::to_string_pretty(&doc).expect("json"));
            ExitCode::SUCCESS
        }
        Ok(doc) => {
            print!("{}", text(&doc));
            ExitCode::SUCCESS
        }
        Err(DocError::NotFound(e) | DocError::Unreadable(e)) => usage(&e),
        Err(DocError::Check(d)) => {
            eprint!("{}", render(&d));
            ExitCode::FAILURE
        }
    }
}

/// The listing in `pile builtins`' layout.
fn text(doc: &ModuleDoc) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{} ({})", doc.module, doc.file);
    for line in doc.doc.lines() {
        let _ = writeln!(out, "  {line}");
    }
    for d in &doc.defs {
        let _ = writeln!(out, "\n  {}", d.signature);
        if d.doc.is_empty() {
            let _ = writeln!(out, "      (no doc comment; {})", d.location);
        }
        for line in d.doc.lines() {
            let _ = writeln!(out, "      {line}");
        }
    }
    out
}

fn list(resolver: &ModuleResolver, json: bool) -> ExitCode {
    let modules = resolver.available();
    if json {
        println!("{}", serde_json::to_string_pretty(&modules).expect("json"));
    } else {
        println!("Modules (searched {}):", resolver.describe_roots());
        for m in &modules {
            println!("  {m}");
        }
    }
    if modules.is_empty() {
        ExitCode::from(USAGE)
    } else {
        ExitCode::SUCCESS
    }
}
