//! From pest's errors to [`SyntaxError`]s in the language's words: the rules a position
//! accepts are grouped ("an expression", "an operator", "a clause") and named as the user
//! writes them ("`)`", "`when`"), and common mistakes get a hint.

use pest::Parser as _;
use pest::error::{ErrorVariant, InputLocation};

use super::error::SyntaxError;
use super::parser::{PileParser, Rule};

/// What a rule stands for in an error message, grouped so that lists stay short.
fn describe(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::lparen => "`(`",
        Rule::rparen => "`)`",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
        Rule::comma => "`,`",
        Rule::colon => "`:`",
        Rule::semicolon => "`;`",
        Rule::dot => "`.`",
        Rule::arrow => "`->`",
        Rule::assign => "`=`",
        Rule::glob => "`*`",
        Rule::use_group => "`{`",
        Rule::ident | Rule::type_name => "a name",
        Rule::expr
        | Rule::number
        | Rule::quantity
        | Rule::bad_quantity
        | Rule::boolean
        | Rule::call
        | Rule::if_expr
        | Rule::block
        | Rule::neg
        | Rule::not
        | Rule::named_arg
        | Rule::paren
        | Rule::lambda => "an expression",
        Rule::or
        | Rule::and
        | Rule::eq
        | Rule::ne
        | Rule::lt
        | Rule::le
        | Rule::gt
        | Rule::ge
        | Rule::add
        | Rule::sub
        | Rule::mul
        | Rule::div
        | Rule::field => "an operator",
        Rule::param_clause
        | Rule::perception_clause
        | Rule::incomplete_clause
        | Rule::done_clause
        | Rule::keep_clause
        | Rule::select_clause
        | Rule::confident_clause
        | Rule::complete_clause
        | Rule::test_clause
        | Rule::let_clause
        | Rule::kw_param
        | Rule::kw_perception
        | Rule::kw_incomplete
        | Rule::kw_done
        | Rule::kw_keep
        | Rule::kw_select
        | Rule::kw_confident
        | Rule::kw_complete
        | Rule::kw_test
        | Rule::kw_let => "a clause",
        Rule::use_decl | Rule::kw_use => "`use`",
        Rule::def_decl | Rule::kw_def => "`def`",
        Rule::strategy_decl | Rule::kw_strategy => "`strategy`",
        Rule::kw_target => "`target`",
        Rule::kw_when => "`when`",
        Rule::kw_else => "`else`",
        Rule::kw_if => "`if`",
        Rule::EOI => "end of file",
        _ => return None,
    })
}

pub(super) fn found_at(text: &str, at: usize) -> String {
    let rest = &text[at.min(text.len())..];
    let token: String = match rest.chars().next() {
        None => return "end of file".into(),
        Some(c) if c.is_alphanumeric() || c == '_' => rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.')
            .collect(),
        Some(c) => c.to_string(),
    };
    format!("`{token}`")
}

pub(super) fn convert_error(text: &str, error: pest::error::Error<Rule>) -> SyntaxError {
    let at = match error.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let mut expected: Vec<&str> = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            positives.iter().filter_map(|r| describe(*r)).collect()
        }
        ErrorVariant::CustomError { .. } => Vec::new(),
    };
    expected.sort();
    expected.dedup();
    if expected.contains(&"an expression") {
        // Names, brackets, blocks and `if` all start expressions.
        expected.retain(|e| !matches!(*e, "a name" | "`(`" | "`{`" | "`if`"));
    }
    if expected.contains(&"an operator") {
        // `.` starts a field access, a postfix operator.
        expected.retain(|e| *e != "`.`");
    }
    let expected = match expected.as_slice() {
        [] => "something else".to_string(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    };
    let found = found_at(text, at);
    let help = hint(text, at, &found, &expected);
    // At the end of the file, point just past the last token, where something is missing.
    let at = if at >= text.len() {
        text.trim_end().len()
    } else {
        at
    };
    SyntaxError::Unexpected {
        found,
        span: (at, 0).into(),
        expected,
        help,
    }
}

/// Help for the mistakes people make most.
fn hint(text: &str, at: usize, found: &str, expected: &str) -> Option<String> {
    let word = found.trim_matches('`');
    let before = text[..at].trim_end();
    if expected.contains("a clause") && !expected.contains("an operator") {
        return Some(
            "a strategy holds clauses: param, perception, incomplete when, done when, \
             keep target when, select, confident when, complete, test, let"
                .into(),
        );
    }
    if found == "`=`" && expected.contains("an operator") {
        return Some("compare with `==`".into());
    }
    if matches!(word, "&&" | "&" | "||" | "|" | "!") {
        return Some("write `and`, `or` and `not`".into());
    }
    if before.ends_with(',') && (found == "`)`" || found == "`}`") {
        return None;
    }
    if expected.contains("a name") && is_reserved(word) {
        return Some(format!(
            "`{word}` is a keyword and cannot be used as a name"
        ));
    }
    None
}

fn is_reserved(word: &str) -> bool {
    PileParser::parse(Rule::keyword, word).is_ok_and(|p| p.as_str() == word)
}
