//! The documentation's examples are real: every `pile` block of docs/language.md and
//! README.md checks clean, every `pile-error` block is rejected, and the example strategies
//! in examples/ check clean.

mod common;

#[test]
fn language_reference_examples() {
    let all = common::fenced_blocks("docs/language.md");
    let mut checked = 0;
    for (i, (tag, body)) in all.iter().enumerate() {
        let name = format!("docs/language.md block {i}");
        match tag.as_str() {
            "pile" => {
                common::program(&name, body);
                checked += 1;
            }
            "pile-error" => {
                assert!(
                    pile::check::check_source(&name, body).is_err(),
                    "{name} should fail:\n{body}"
                );
                checked += 1;
            }
            _ => {}
        }
    }
    assert!(checked >= 7, "only {checked} examples found");
}

#[test]
fn readme_examples() {
    let all = common::fenced_blocks("README.md");
    let pile_blocks: Vec<_> = all.iter().filter(|(tag, _)| tag == "pile").collect();
    assert!(!pile_blocks.is_empty());
    for (i, (_, body)) in pile_blocks.iter().enumerate() {
        common::program(&format!("README.md block {i}"), body);
    }
}

#[test]
fn example_strategies() {
    let mut found = 0;
    for entry in std::fs::read_dir("examples/strategies").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "pile") {
            let text = std::fs::read_to_string(&path).unwrap();
            common::program(&path.display().to_string(), &text);
            found += 1;
        }
    }
    assert!(found >= 2);
}
