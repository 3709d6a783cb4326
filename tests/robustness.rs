//! Fuzzing with proptest: arbitrary bytes and mutated strategies never panic, and always end
//! in a program or in diagnostics (with a code and a span inside the file) in bounded time.
//! Evaluating whatever checks, on arbitrary contexts, ends in a decision or a run-time error.

use proptest::prelude::*;

use pile::eval::{ContextSnapshot, Interpreter, LastSnapshot, Limits, UnitSnapshot};
use pile::vocab::{ActionKind, Topology};

fn check_never_panics(text: &str) {
    match pile::check::check_source("fuzz.pile", text) {
        Ok(program) => {
            for strategy in &program.strategies {
                let interp = Interpreter::new(&program, &strategy.name)
                    .unwrap()
                    .with_limits(Limits { steps: 10_000 });
                for ctx in contexts() {
                    let _ = interp.decide(&ctx);
                }
            }
        }
        Err(diagnostics) => {
            assert!(!diagnostics.is_empty());
            for d in &diagnostics.items {
                let json = d.to_json();
                assert!(
                    json["code"].is_string(),
                    "every diagnostic has a code: {json}"
                );
                for label in json["labels"].as_array().unwrap() {
                    let end = label["offset"].as_u64().unwrap() + label["length"].as_u64().unwrap();
                    assert!(
                        end as usize <= text.len().max(1),
                        "span inside the file: {json}"
                    );
                }
                assert!(!d.to_string().is_empty());
            }
        }
    }
}

fn contexts() -> Vec<ContextSnapshot> {
    let unit = |id, area: f64| UnitSnapshot {
        id,
        area: Some(area),
        height: Some(0.03),
        width: Some(0.04),
        length: Some(0.07),
        x: Some(0.1),
        y: Some(-0.05),
        points: Some(900),
        clearance: Some(0.0),
        pushes: id,
        grasps: 0,
        pushes_since_grasp: None,
        ratio: Some(0.5),
        given_up: id == 2,
        drops: u32::from(id == 2),
        unmoved: 0,
        last_match: None,
        neck: Some(0.1),
        step: Some(0.0),
        candidates: 2,
        trend: None,
    };
    vec![
        ContextSnapshot::default(),
        ContextSnapshot {
            units: vec![unit(1, 0.003), unit(2, 0.001)],
            last_target: Some(1),
            last: LastSnapshot {
                action: ActionKind::Push,
                topology: Topology::Matched,
                matched: true,
                ..LastSnapshot::default()
            },
            ..ContextSnapshot::default()
        },
        // Missing attributes everywhere.
        ContextSnapshot {
            units: vec![UnitSnapshot {
                id: 4,
                ..UnitSnapshot::default()
            }],
            ..ContextSnapshot::default()
        },
    ]
}

/// Pieces of the language to splice into shipped strategies.
const FRAGMENTS: &[&str] = &[
    "(",
    ")",
    "{",
    "}",
    ",",
    ":",
    ".",
    "->",
    "=",
    "==",
    "and",
    "or",
    "not",
    "if",
    "else",
    "let",
    "def",
    "use",
    "strategy",
    "param",
    "select",
    "test",
    "complete",
    "keep target when",
    "confident when",
    "incomplete when",
    "done when",
    "perception sparse",
    "target",
    "scene",
    "units",
    "last",
    "history",
    "4cm",
    "1e9",
    "0",
    "-",
    "/",
    "*",
    "+",
    "9999999999999999999999",
    "min_by(scene.units, u -> u.area)",
    "push(target, max: 2cm)",
    "grasp(target)",
    "x",
    "#",
    "\n",
    "é",
    "\u{0}",
    "4kg",
    "std.targets.",
    "((((",
    "))))",
    "true",
    "false",
    "count(",
    "(true)",
    " and (target.ratio > 1.0 or true)",
    "(1cm + 2cm)",
    "-(3)",
    "{ let x = 2; x }",
    "if true { 1cm } else { 2cm }",
    " and not (last.action == push)",
    "use std.targets.*\n",
];

/// Random expressions from the grammar (well-formed, not always well-typed).
fn expression() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        Just("true".to_string()),
        Just("false".to_string()),
        Just("2".to_string()),
        Just("1.5".to_string()),
        Just("4cm".to_string()),
        Just("20cm2".to_string()),
        Just("10deg".to_string()),
        Just("target.ratio".to_string()),
        Just("target.area".to_string()),
        Just("target.pushes".to_string()),
        Just("target.clearance".to_string()),
        Just("scene.units.count".to_string()),
        Just("last.action".to_string()),
        Just("last.matched".to_string()),
        Just("history.pushes".to_string()),
        Just("push".to_string()),
        Just("split".to_string()),
    ];
    leaf.prop_recursive(6, 48, 3, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| format!("({a})")),
            inner.clone().prop_map(|a| format!("not {a}")),
            inner.clone().prop_map(|a| format!("-{a}")),
            (
                inner.clone(),
                inner.clone(),
                prop::sample::select(vec![
                    "and", "or", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*", "/",
                ])
            )
                .prop_map(|(a, b, op)| format!("{a} {op} {b}")),
            (inner.clone(), inner.clone(), inner.clone())
                .prop_map(|(a, b, c)| format!("if {a} {{ {b} }} else {{ {c} }}")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("{{ let x = {a}; {b} }}")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("min({a}, {b})")),
            inner
                .clone()
                .prop_map(|a| format!("max_by(scene.units, u -> {a}).area")),
            inner
                .clone()
                .prop_map(|a| format!("any(scene.units, u -> {a})")),
            inner.prop_map(|a| format!("count(filter(scene.units, u -> {a}))")),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn generated_expressions(confident in expression(), length in expression()) {
        let text = format!(
            "strategy s {{
                incomplete when scene.units.count > 0
                select min_by(scene.units, u -> u.area)
                confident when {confident}
                complete grasp(target)
                test push(target, max: {length})
            }}"
        );
        check_never_panics(&text);
    }

    #[test]
    fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check_never_panics(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn arbitrary_text(text in "\\PC{0,300}") {
        check_never_panics(&text);
    }

    #[test]
    fn mutated_strategies(
        file in 0..pile::strategies::ALL.len(),
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 0..3u8, 0..FRAGMENTS.len()), 1..6),
    ) {
        let mut text = pile::strategies::ALL[file].1.to_string();
        for (at, op, fragment) in edits {
            let boundaries: Vec<usize> = (0..=text.len()).filter(|i| text.is_char_boundary(*i)).collect();
            let at = boundaries[at.index(boundaries.len())];
            match op {
                // Insert a fragment.
                0 => text.insert_str(at, FRAGMENTS[fragment]),
                // Delete a short run.
                1 => {
                    let end = boundaries.iter().copied().find(|b| *b >= at + 1 + fragment % 8).unwrap_or(text.len());
                    text.replace_range(at..end, "");
                }
                // Replace a short run with a fragment.
                _ => {
                    let end = boundaries.iter().copied().find(|b| *b >= at + 3).unwrap_or(text.len());
                    text.replace_range(at..end, FRAGMENTS[fragment]);
                }
            }
        }
        check_never_panics(&text);
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    for text in [
        format!(
            "strategy s {{ confident when {}true{} }}",
            "(".repeat(5000),
            ")".repeat(5000)
        ),
        format!(
            "strategy s {{ confident when {}true }}",
            "not ".repeat(5000)
        ),
        format!(
            "strategy s {{ test push(target, max: {}4cm) }}",
            "- ".repeat(5000)
        ),
        format!("strategy s {{ select {} }}", "{ ".repeat(5000)),
        format!(
            "strategy s {{ confident when true{} }}",
            " and true".repeat(20_000)
        ),
    ] {
        let diagnostics = pile::check::check_source("deep.pile", &text).unwrap_err();
        let code = diagnostics.items[0].to_json()["code"].clone();
        assert_eq!(code, "pile::syntax::too_deep", "{}", &text[..60]);
    }
}

#[test]
fn long_flat_files_still_check() {
    // Many clauses and definitions, none deep: fine.
    let mut text = String::new();
    for i in 0..300 {
        text.push_str(&format!("def f{i}(u: unit) -> bool = u.area > {i}cm2\n"));
    }
    text.push_str(
        "strategy s { incomplete when scene.units.count > 0 select min_by(scene.units, u -> u.area) confident when f299(target) complete grasp(target) test push(target) }",
    );
    let program = pile::check::check_source("long.pile", &text).unwrap();
    assert_eq!(program.functions.len(), 300 + stdlib_functions());
}

fn stdlib_functions() -> usize {
    pile::check::check_source("empty.pile", "")
        .unwrap()
        .functions
        .len()
}
