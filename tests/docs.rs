//! The documentation's examples are real: every `pile` block of docs/language.md and
//! README.md checks clean, every `pile-error` block is rejected, and the example strategies
//! in examples/ check clean.

mod common;

fn blocks(path: &str) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = Vec::new();
    let mut current: Option<(String, String)> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start().strip_prefix("```")) {
            (None, Some(tag)) => current = Some((tag.trim().to_string(), String::new())),
            (Some(_), Some(_)) => out.push(current.take().unwrap()),
            (Some((_, body)), None) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) => {}
        }
    }
    out
}

#[test]
fn language_reference_examples() {
    let all = blocks("docs/language.md");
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
    let all = blocks("README.md");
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
