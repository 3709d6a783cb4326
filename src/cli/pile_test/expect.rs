//! Expectations: keys of a JSON result (a decision, a summary) with a value or a bound.
//!
//! `target = 2`, `confident = false`, `"action.kind" = "push"`, `counted = ">= 4"`,
//! `"action.max_length" = "< 0.05"`. Numbers compare with a tolerance of 1e-9 (relative).

use serde_json::Value;

/// The value at a dotted key (`action.kind`).
fn lookup<'a>(value: &'a Value, key: &str) -> Option<&'a Value> {
    key.split('.').try_fold(value, |v, k| v.get(k))
}

/// The keys a value has, dotted, for "it has ..." help.
fn keys(value: &Value, prefix: &str, out: &mut Vec<String>) {
    if let Value::Object(map) = value {
        for (k, v) in map {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                Value::Object(_) => keys(v, &key, out),
                _ => out.push(key),
            }
        }
    }
}

const OPS: &[&str] = &[">=", "<=", "==", "!=", ">", "<"];

/// A bound written as a string: `">= 4"`.
fn bound(text: &str) -> Option<(&'static str, f64)> {
    let text = text.trim();
    let op = OPS.iter().find(|op| text.starts_with(**op))?;
    let number = text[op.len()..].trim().parse().ok()?;
    Some((op, number))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

fn holds(op: &str, actual: f64, limit: f64) -> bool {
    match op {
        ">=" => actual >= limit || close(actual, limit),
        "<=" => actual <= limit || close(actual, limit),
        ">" => actual > limit,
        "<" => actual < limit,
        "==" => close(actual, limit),
        _ => !close(actual, limit),
    }
}

fn show(v: &Value) -> String {
    match v {
        Value::String(s) => format!("\"{s}\""),
        other => other.to_string(),
    }
}

/// Every expectation of `expect` that `actual` (a `what`: "decision", "summary") misses.
pub fn check(what: &str, actual: &Value, expect: &toml::Table) -> Vec<String> {
    let mut failures = Vec::new();
    for (key, want) in expect {
        let Some(got) = lookup(actual, key) else {
            let mut have = Vec::new();
            keys(actual, "", &mut have);
            let help = pile::check::did_you_mean(key, have.iter().map(String::as_str))
                .unwrap_or_else(|| format!("it has {}", have.join(", ")));
            failures.push(format!("the {what} has no `{key}` ({help})"));
            continue;
        };
        let ok = match (want, got) {
            (toml::Value::String(s), Value::Number(n)) => match bound(s) {
                Some((op, limit)) => holds(op, n.as_f64().unwrap_or(f64::NAN), limit),
                None => {
                    failures.push(format!(
                        "`{key}`: \"{s}\" is no bound (write e.g. \">= 4\", \"< 0.05\")"
                    ));
                    continue;
                }
            },
            (toml::Value::String(s), Value::String(g)) => s == g,
            (toml::Value::Integer(i), Value::Number(n)) => {
                close(n.as_f64().unwrap_or(f64::NAN), *i as f64)
            }
            (toml::Value::Float(f), Value::Number(n)) => close(n.as_f64().unwrap_or(f64::NAN), *f),
            (toml::Value::Boolean(b), Value::Bool(g)) => b == g,
            _ => false,
        };
        if !ok {
            let want = match want {
                toml::Value::String(s) if bound(s).is_some() => s.clone(),
                other => other.to_string(),
            };
            failures.push(format!("`{key}` is {}, expected {want}", show(got)));
        }
    }
    failures
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        text.parse().unwrap()
    }

    #[test]
    fn values_and_bounds() {
        let actual = serde_json::json!({"counted": 3, "end": "done", "action": {"kind": "push", "max_length": 0.04}});
        let ok = table(
            "counted = \">= 3\"\nend = \"done\"\n\"action.kind\" = \"push\"\n\"action.max_length\" = 0.04",
        );
        assert!(check("summary", &actual, &ok).is_empty());
        let bad = table("counted = \">= 4\"\n\"action.kind\" = \"grasp\"\ncountd = 1");
        let failures = check("summary", &actual, &bad);
        assert_eq!(failures.len(), 3, "{failures:?}");
        assert!(failures.contains(&"`counted` is 3, expected >= 4".to_string()));
        assert!(
            failures
                .iter()
                .any(|f| f.contains("did you mean `counted`?"))
        );
    }
}
