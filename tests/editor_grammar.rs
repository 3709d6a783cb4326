//! The TextMate grammar in `editors/`: it parses, every pattern compiles as Oniguruma (the
//! engine of VS Code and most TextMate hosts) reads it, its word lists are the language's,
//! and it scopes a shipped strategy as the language means it.
//!
//! fancy-regex in Oniguruma mode stands in for Oniguruma itself: pure Rust, no system
//! library, and it understands the lookarounds the grammar uses. A Python check would test
//! Python's `re`, which differs from Oniguruma as much and needs Python on the machine.

use fancy_regex::{Regex, RegexBuilder};
use serde_json::Value;

fn grammar() -> Value {
    let text = std::fs::read_to_string("editors/pile.tmLanguage.json").expect("the grammar");
    serde_json::from_str(&text).expect("the grammar is JSON")
}

fn compile(pattern: &str) -> Regex {
    RegexBuilder::new(pattern)
        .oniguruma_mode(true)
        .build()
        .unwrap_or_else(|e| panic!("pattern {pattern:?}: {e}"))
}

/// One `match` rule: its regex, scope name and capture scopes.
struct Rule {
    regex: Regex,
    name: Option<String>,
    captures: Vec<(usize, String)>,
}

/// The top-level patterns with every `include` of the repository expanded, in order.
fn rules(g: &Value) -> Vec<Rule> {
    fn expand(g: &Value, patterns: &Value, out: &mut Vec<Rule>) {
        for p in patterns.as_array().expect("patterns") {
            if let Some(include) = p["include"].as_str() {
                let key = include.strip_prefix('#').expect("a repository include");
                expand(g, &g["repository"][key]["patterns"], out);
                continue;
            }
            let pattern = p["match"].as_str().expect("only match rules");
            let captures = p["captures"]
                .as_object()
                .map(|c| {
                    c.iter()
                        .map(|(k, v)| (k.parse().unwrap(), v["name"].as_str().unwrap().into()))
                        .collect()
                })
                .unwrap_or_default();
            out.push(Rule {
                regex: compile(pattern),
                name: p["name"].as_str().map(String::from),
                captures,
            });
        }
    }
    let mut out = Vec::new();
    expand(g, &g["patterns"], &mut out);
    out
}

/// TextMate's scan of one line, flat: at each position the rule matching earliest wins,
/// the first listed on a tie. Every (text, scope) it gives.
fn scopes(rules: &[Rule], line: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut at = 0;
    while at < line.len() {
        let best = rules
            .iter()
            .filter_map(|r| {
                let c = r.regex.captures_from_pos(line, at).unwrap()?;
                let whole = c.get(0)?;
                (whole.end() > whole.start()).then_some((whole.start(), r, c))
            })
            .min_by_key(|(start, _, _)| *start);
        let Some((_, rule, c)) = best else { break };
        let whole = c.get(0).unwrap();
        if let Some(name) = &rule.name {
            out.push((whole.as_str().to_string(), name.clone()));
        }
        for (group, name) in &rule.captures {
            if let Some(m) = c.get(*group) {
                out.push((m.as_str().to_string(), name.clone()));
            }
        }
        at = whole.end();
    }
    out
}

fn scope_of(rules: &[Rule], line: &str, text: &str) -> String {
    scopes(rules, line)
        .into_iter()
        .find(|(t, _)| t == text)
        .map(|(_, s)| s)
        .unwrap_or_else(|| {
            panic!(
                "`{text}` has no scope in {line:?}: {:?}",
                scopes(rules, line)
            )
        })
}

/// The alternatives `a|b|c` of the first `\b(a|b|c)` group of every rule of `key`.
fn words(g: &Value, key: &str) -> Vec<String> {
    let pattern = g["repository"][key]["patterns"].to_string();
    let mut out = Vec::new();
    for group in pattern.split("\\\\b(").skip(1) {
        let inner = group.split(')').next().unwrap();
        out.extend(inner.split('|').map(String::from));
    }
    out
}

#[test]
fn every_pattern_compiles_and_the_extension_folder_points_at_the_grammar() {
    let g = grammar();
    assert_eq!(g["scopeName"], "source.pile");
    assert!(rules(&g).len() > 20);
    let package: Value =
        serde_json::from_str(&std::fs::read_to_string("editors/vscode/package.json").unwrap())
            .unwrap();
    let path = package["contributes"]["grammars"][0]["path"]
        .as_str()
        .unwrap();
    let linked = std::fs::read_to_string(std::path::Path::new("editors/vscode").join(path));
    assert_eq!(
        linked.unwrap(),
        std::fs::read_to_string("editors/pile.tmLanguage.json").unwrap()
    );
    let config: Value = serde_json::from_str(
        &std::fs::read_to_string("editors/vscode/language-configuration.json").unwrap(),
    )
    .unwrap();
    assert_eq!(config["comments"]["lineComment"], "#");
    compile(config["wordPattern"].as_str().unwrap());
}

#[test]
fn its_word_lists_are_the_languages() {
    let g = grammar();
    let pest = std::fs::read_to_string("grammar/pile.pest").unwrap();
    let rule = |name: &str| -> Vec<String> {
        let start = pest.find(&format!("\n{name} ")).expect(name);
        let body = &pest[start..][..pest[start..].find('}').unwrap()];
        body.split('"')
            .skip(1)
            .step_by(2)
            .map(String::from)
            .collect()
    };
    let mut grammar_words = words(&g, "keywords");
    grammar_words.extend(words(&g, "clause-words"));
    for keyword in rule("keyword") {
        assert!(
            grammar_words.contains(&keyword),
            "keyword `{keyword}` is not highlighted"
        );
    }
    let mut units = rule("unit_suffix");
    let numbers = g["repository"]["numbers"].to_string();
    units.sort();
    let mut listed: Vec<String> = numbers
        .split(")(")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap()
        .split('|')
        .map(String::from)
        .collect();
    listed.sort();
    assert_eq!(listed, units);
    let sorted = |mut v: Vec<String>| {
        v.sort();
        v
    };
    let names = |it: &mut dyn Iterator<Item = &'static str>| sorted(it.map(String::from).collect());
    assert_eq!(
        sorted(words(&g, "builtins")),
        names(&mut pile::builtins::FUNCTIONS.iter().map(|f| f.name))
    );
    assert_eq!(
        sorted(words(&g, "actions")),
        names(&mut pile::builtins::ACTIONS.iter().map(|a| a.name))
    );
    assert_eq!(
        sorted(words(&g, "roots")),
        names(&mut pile::builtins::ROOTS.iter().map(|r| r.name))
    );
    assert_eq!(
        sorted(words(&g, "symbols")),
        names(&mut pile::builtins::SYMBOLS.iter().map(|s| s.symbol.name()))
    );
    let modules = g["repository"]["perception"].to_string();
    let group = modules
        .split("\\\\s+(")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    let perception: Vec<String> = group.split('|').map(String::from).collect();
    assert_eq!(
        sorted(perception),
        names(&mut pile::builtins::PERCEPTION.iter().map(|p| p.name))
    );
}

#[test]
fn it_scopes_a_shipped_strategy() {
    let rules = rules(&grammar());
    let adaptive = std::fs::read_to_string("strategies/adaptive.pile").unwrap();
    let line = |needle: &str| {
        adaptive
            .lines()
            .find(|l| l.contains(needle))
            .unwrap()
            .to_string()
    };
    let strategy = line("strategy adaptive");
    assert_eq!(
        scope_of(&rules, &strategy, "strategy"),
        "keyword.declaration.strategy.pile"
    );
    assert_eq!(
        scope_of(&rules, &strategy, "adaptive"),
        "entity.name.type.strategy.pile"
    );
    let test = line("test push");
    assert_eq!(scope_of(&rules, &test, "test"), "keyword.other.clause.pile");
    assert_eq!(
        scope_of(&rules, &test, "push"),
        "support.function.action.pile"
    );
    assert_eq!(
        scope_of(&rules, &test, "target"),
        "variable.language.root.pile"
    );
    assert_eq!(scope_of(&rules, &test, "4"), "constant.numeric.pile");
    assert_eq!(scope_of(&rules, &test, "cm"), "keyword.other.unit.pile");
    let confident = line("last.action == push");
    assert_eq!(
        scope_of(&rules, &confident, "push"),
        "constant.language.symbol.pile"
    );
    assert_eq!(
        scope_of(&rules, &confident, "=="),
        "keyword.operator.comparison.pile"
    );
    assert_eq!(
        scope_of(&rules, &confident, "and"),
        "keyword.operator.logical.pile"
    );
    assert_eq!(
        scope_of(&rules, &confident, "pushes"),
        "variable.other.property.pile"
    );
    let keep = line("keep target when");
    assert_eq!(
        scope_of(&rules, &keep, "keep target when"),
        "keyword.other.clause.pile"
    );
    assert_eq!(
        scope_of(&rules, &keep, "not"),
        "keyword.operator.logical.pile"
    );
    let comment = line("# The likelihood-ratio");
    assert_eq!(
        scopes(&rules, &comment)[0].1,
        "comment.line.number-sign.pile"
    );
    let perception = line("perception sparse");
    assert_eq!(
        scope_of(&rules, &perception, "sparse"),
        "support.type.perception.pile"
    );
    assert_eq!(scope_of(&rules, &perception, "5"), "constant.numeric.pile");
    let uses = line("use std.targets");
    assert_eq!(
        scope_of(&rules, &uses, "std.targets.smallest_open"),
        "entity.name.namespace.pile"
    );

    let targets = pile::stdlib::MODULES[1].text;
    let def = targets
        .lines()
        .find(|l| l.starts_with("def smallest_fresh"))
        .unwrap();
    assert_eq!(
        scope_of(&rules, def, "smallest_fresh"),
        "entity.name.function.pile"
    );
    assert_eq!(scope_of(&rules, def, "count"), "storage.type.pile");
    assert_eq!(scope_of(&rules, def, "unit"), "storage.type.pile");
    let body = "    let fresh = filter(units, u -> u.pushes <= pushes)";
    assert_eq!(
        scope_of(&rules, body, "filter"),
        "support.function.builtin.pile"
    );
    assert_eq!(scope_of(&rules, body, "->"), "keyword.operator.arrow.pile");
    assert_eq!(
        scope_of(&rules, "x = 0.5 * 20cm2", "20"),
        "constant.numeric.pile"
    );
    assert_eq!(
        scope_of(&rules, "x = 0.5 * 20cm2", "cm2"),
        "keyword.other.unit.pile"
    );
    assert_eq!(
        scope_of(&rules, "x = 0.5 * 20cm2", "0.5"),
        "constant.numeric.pile"
    );
}
