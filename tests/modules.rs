//! User modules: `use` finds `.pile` files beside the strategy, under `--lib` and `PILE_LIB`,
//! checked like the stdlib (diagnostics in the module's own file, did-you-mean, cycles), and
//! `pile doc` lists their definitions. The real binary on real files.

mod common;

use common::{pile_in, scratch, write_files};

const STRATEGY: &str = "use course.roomy.roomiest
strategy s {
    incomplete when scene.units.count > 0
    select roomiest(scene.units)
    confident when true
    complete grasp(target)
}
";

const ROOMY: &str = "# course.roomy: helpers.
use course.measures.room

# The unit with most room.
# Second line.
def roomiest(units: units) -> unit = max_by(units, u -> room(u))
";

const MEASURES: &str = "# The room around a unit.
def room(u: unit) -> number = u.clearance / u.length
";

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn a_module_beside_the_strategy_is_found_with_the_modules_it_uses() {
    let dir = scratch("mod-beside");
    write_files(
        &dir,
        &[
            ("s.pile", STRATEGY),
            ("course/roomy.pile", ROOMY),
            ("course/measures.pile", MEASURES),
        ],
    );
    let o = pile_in(&dir, &["check", "s.pile"], &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), "ok: s (s.pile:2:10)\n");
}

#[test]
fn lib_and_pile_lib_are_searched_after_the_strategy_directory() {
    let dir = scratch("mod-lib");
    write_files(
        &dir,
        &[
            ("work/s.pile", STRATEGY),
            ("lib1/course/roomy.pile", ROOMY),
            ("lib2/course/measures.pile", MEASURES),
        ],
    );
    // Without the libraries: unknown, with where it was looked for.
    let o = pile_in(&dir, &["check", "work/s.pile"], &[]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("unknown module `course.roomy`"), "{err}");
    assert!(err.contains("course/roomy.pile under work"), "{err}");
    // One root from --lib, one from PILE_LIB (split like PATH).
    let env = format!("/nonexistent:{}", dir.join("lib2").display());
    let o = pile_in(
        &dir,
        &["check", "--lib", "lib1", "work/s.pile"],
        &[("PILE_LIB", &env)],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // --lib is global: before the command too.
    let o = pile_in(
        &dir,
        &["--lib", "lib1", "--lib", "lib2", "check", "work/s.pile"],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn an_error_in_a_module_points_into_the_module_file() {
    let dir = scratch("mod-error");
    let broken = "def room(u: unit) -> number = u.clearence / u.length\n";
    write_files(
        &dir,
        &[
            ("s.pile", STRATEGY),
            ("course/roomy.pile", ROOMY),
            ("course/measures.pile", broken),
        ],
    );
    let o = pile_in(&dir, &["check", "s.pile"], &[]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("[course/measures.pile:1:33]"), "{err}");
    assert!(
        err.contains("def room(u: unit) -> number = u.clearence"),
        "{err}"
    );
    assert!(err.contains("did you mean `clearance`?"), "{err}");
    // A syntax error in a module too.
    write_files(&dir, &[("course/measures.pile", "def room(u: unit) = \n")]);
    let err = stderr(&pile_in(&dir, &["check", "s.pile"], &[]));
    assert!(err.contains("pile::syntax::"), "{err}");
    assert!(err.contains("[course/measures.pile:"), "{err}");
}

#[test]
fn misspelt_modules_and_names_get_did_you_mean() {
    let dir = scratch("mod-typo");
    write_files(
        &dir,
        &[
            ("course/roomy.pile", ROOMY),
            ("course/measures.pile", MEASURES),
            ("a.pile", &STRATEGY.replace("course.roomy", "course.rooomy")),
            (
                "b.pile",
                &STRATEGY.replace("roomy.roomiest", "roomy.roomest"),
            ),
            (
                "c.pile",
                &STRATEGY.replace("course.roomy.roomiest", "course.roomy"),
            ),
        ],
    );
    let err = stderr(&pile_in(&dir, &["check", "a.pile"], &[]));
    assert!(err.contains("did you mean `course.roomy`?"), "{err}");
    let err = stderr(&pile_in(&dir, &["check", "b.pile"], &[]));
    assert!(
        err.contains("module `course.roomy` has no definition `roomest`"),
        "{err}"
    );
    assert!(err.contains("did you mean `roomiest`?"), "{err}");
    let err = stderr(&pile_in(&dir, &["check", "c.pile"], &[]));
    assert!(
        err.contains("`course.roomy` is a module: import from it with `use course.roomy.*`"),
        "{err}"
    );
}

#[test]
fn a_cycle_of_modules_is_an_error_with_the_chain() {
    let dir = scratch("mod-cycle");
    write_files(
        &dir,
        &[
            ("s.pile", "use a.f\nstrategy s { select f(scene.units) }\n"),
            (
                "a.pile",
                "use b.g\ndef f(units: units) -> unit = g(units)\n",
            ),
            (
                "b.pile",
                "use a.f\ndef g(units: units) -> unit = min_by(units, u -> u.area)\n",
            ),
        ],
    );
    let o = pile_in(&dir, &["check", "s.pile"], &[]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("modules use each other in a cycle: `a` -> `b` -> `a`"),
        "{err}"
    );
    assert!(err.contains("[b.pile:1:5]"), "{err}");
}

#[test]
fn std_is_reserved_for_the_stdlib() {
    let dir = scratch("mod-std");
    write_files(
        &dir,
        &[
            ("std/mine.pile", MEASURES),
            (
                "s.pile",
                "use std.mine.room\nstrategy s { select min_by(scene.units, u -> room(u)) }\n",
            ),
        ],
    );
    let err = stderr(&pile_in(&dir, &["check", "s.pile"], &[]));
    assert!(err.contains("unknown module `std.mine`"), "{err}");
}

#[test]
fn pile_doc_lists_a_modules_defs_with_their_doc_comments() {
    let dir = scratch("mod-doc");
    write_files(
        &dir,
        &[
            ("lib/course/roomy.pile", ROOMY),
            ("lib/course/measures.pile", MEASURES),
        ],
    );
    let o = pile_in(&dir, &["doc", "course.roomy", "--lib", "lib"], &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stdout(&o),
        "course.roomy (lib/course/roomy.pile)\n  course.roomy: helpers.\n\n  \
         roomiest(units: units) -> unit\n      The unit with most room.\n      Second line.\n"
    );
    let o = pile_in(
        &dir,
        &["doc", "--json", "course.measures", "--lib", "lib"],
        &[],
    );
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["defs"][0]["signature"], "room(u: unit) -> number");
    // The listing of every module, and a misspelt one.
    let o = pile_in(&dir, &["doc", "--lib", "lib"], &[]);
    assert!(stdout(&o).contains("  course.measures\n"), "{}", stdout(&o));
    let o = pile_in(&dir, &["doc", "course.rooom", "--lib", "lib"], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("did you mean `course.roomy`?"),
        "{}",
        stderr(&o)
    );
    // The stdlib documents itself the same way.
    let o = pile_in(&dir, &["doc", "std.targets"], &[]);
    assert!(
        stdout(&o).contains("smallest_footprint(units: units) -> unit\n      The paper's choice")
    );
}

#[test]
fn the_shipped_course_library_checks() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = std::path::Path::new(root);
    let o = pile_in(
        dir,
        &[
            "check",
            "--lib",
            "examples/lib",
            "examples/student/roomy_first.pile",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The language server finds user modules the way `pile check` does (hover and go to
/// definition of `use course.roomy...` open the module's file).
#[cfg(feature = "lsp")]
#[test]
fn the_language_server_resolves_user_modules_through_the_same_resolver() {
    let dir = scratch("mod-lsp");
    write_files(
        &dir,
        &[
            ("s.pile", STRATEGY),
            ("course/roomy.pile", ROOMY),
            ("course/measures.pile", MEASURES),
        ],
    );
    let doc = dir.join("s.pile");
    let found = pile::lsp::modules::resolve_module(Some(&doc), "course.roomy").expect("found");
    assert_eq!(
        found.path.as_deref(),
        Some(dir.join("course/roomy.pile").as_path())
    );
    assert_eq!(found.text, ROOMY);
    assert!(pile::lsp::modules::resolve_module(Some(&doc), "course.nothing").is_none());
    let std = pile::lsp::modules::resolve_module(Some(&doc), "std.targets").expect("stdlib");
    assert!(std.text.contains("smallest_footprint"));
}

#[test]
fn replay_finds_the_modules_of_the_recorded_strategy() {
    let dir = scratch("mod-replay");
    write_files(
        &dir,
        &[
            ("s.pile", STRATEGY),
            ("course/roomy.pile", ROOMY),
            ("course/measures.pile", MEASURES),
        ],
    );
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo.toml");
    let scene = scene.to_str().unwrap();
    let run = [
        "run",
        "s.pile",
        "--scene",
        scene,
        "--seed",
        "1",
        "--max-cycles",
        "3",
        "--quiet",
        "--trace",
        "t.jsonl",
    ];
    let o = pile_in(&dir, &run, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = pile_in(&dir, &["replay", "t.jsonl"], &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("0 of "), "{}", stderr(&o));
}
