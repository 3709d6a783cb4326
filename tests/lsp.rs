//! `pile lsp` as an editor meets it: the real binary, spoken to over stdio in JSON-RPC with
//! `Content-Length` frames, from `initialize` to `exit`.

use std::io::Read;

use serde_json::{Value, json};

#[path = "lsp/client.rs"]
mod client;
use client::Client;

const STRATEGY: &str = "\
# A strategy for the editor test.
use std.targets.smallest_open

# Whether a unit is small enough to grasp at once.
def small_enough(u: unit) -> bool = u.area < 20cm2

strategy probe {
    # The likelihood-ratio threshold.
    param threshold = 6.0
    incomplete when count(scene.units) > 0
    select smallest_open(scene.units)
    confident when small_enough(target) and target.ratio > threshold
    complete grasp(target)
    test push(target, max: 4cm)
}
";

/// LSP position (line, UTF-16 column; the text is ASCII) of the `nth` occurrence of
/// `needle`, plus `shift` bytes.
fn at(text: &str, needle: &str, nth: usize, shift: usize) -> Value {
    let offset = text.match_indices(needle).nth(nth).expect(needle).0 + shift;
    let line = text[..offset].matches('\n').count();
    let column = offset - text[..offset].rfind('\n').map_or(0, |i| i + 1);
    json!({"line": line, "character": column})
}

fn position(uri: &str, pos: Value) -> Value {
    json!({"textDocument": {"uri": uri}, "position": pos})
}

fn hover_text(response: &Value) -> String {
    response["result"]["contents"]["value"]
        .as_str()
        .unwrap_or_else(|| panic!("a hover: {response}"))
        .to_string()
}

#[test]
fn an_editor_session_over_stdio() {
    let cache = std::env::temp_dir().join(format!("pile-lsp-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    let mut client = Client::start(&cache);
    let uri = "file:///tmp/pile%20lsp/probe.pile";

    // A request before initialize is refused, not answered.
    let early = client.request("textDocument/hover", position(uri, at("", "", 0, 0)));
    assert_eq!(early["error"]["code"], -32002, "{early}");

    let init = client.request(
        "initialize",
        json!({"processId": null, "rootUri": null, "capabilities": {}}),
    );
    let caps = &init["result"]["capabilities"];
    assert_eq!(caps["hoverProvider"], true, "{init}");
    assert_eq!(caps["definitionProvider"], true);
    assert_eq!(
        caps["completionProvider"]["triggerCharacters"],
        json!(["."])
    );
    client.notify("initialized", json!({}));

    // didOpen of a strategy with an unknown field: one diagnostic on `ratoi`.
    let broken = STRATEGY.replace("target.ratio", "target.ratoi");
    client.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": uri, "languageId": "pile", "version": 1, "text": broken}}),
    );
    let published = client.notification("textDocument/publishDiagnostics");
    assert_eq!(published["uri"], uri);
    let diagnostics = published["diagnostics"].as_array().unwrap();
    assert_eq!(diagnostics.len(), 1, "{published}");
    let d = &diagnostics[0];
    let start = at(&broken, "ratoi", 0, 0);
    let end = at(&broken, "ratoi", 0, 5);
    assert_eq!(d["range"], json!({"start": start, "end": end}), "{d}");
    assert!(
        d["message"]
            .as_str()
            .unwrap()
            .starts_with("`unit` has no field `ratoi`\nunknown field"),
        "{d}"
    );
    assert!(
        d["message"]
            .as_str()
            .unwrap()
            .contains("help: did you mean `ratio`?"),
        "{d}"
    );
    assert_eq!(d["code"], "pile::check::unknown_field");
    assert_eq!(d["severity"], 1);
    assert_eq!(d["source"], "pile");

    // didChange that fixes it: no diagnostics.
    client.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": STRATEGY}]}),
    );
    let published = client.notification("textDocument/publishDiagnostics");
    assert_eq!(published["diagnostics"], json!([]), "{published}");
    assert_eq!(published["version"], 2);

    // Hover: a builtin function, an action, a user def (its comment), a stdlib def, a field.
    let count = hover_text(&client.request(
        "textDocument/hover",
        position(uri, at(STRATEGY, "count(", 0, 2)),
    ));
    assert!(count.contains("count(units: units) -> count"), "{count}");
    assert!(count.contains("How many units there are"), "{count}");
    let grasp = hover_text(&client.request(
        "textDocument/hover",
        position(uri, at(STRATEGY, "grasp(", 0, 0)),
    ));
    assert!(grasp.contains("top-down parallel-jaw grasp"), "{grasp}");
    assert!(grasp.contains("`opening: length = 9cm`"), "{grasp}");
    let call = client.request(
        "textDocument/hover",
        position(uri, at(STRATEGY, "small_enough(target)", 0, 3)),
    );
    let user = hover_text(&call);
    assert!(user.contains("def small_enough(u: unit) -> bool"), "{user}");
    assert!(
        user.contains("Whether a unit is small enough to grasp at once."),
        "{user}"
    );
    assert_eq!(
        call["result"]["range"]["start"],
        at(STRATEGY, "small_enough(target)", 0, 0)
    );
    let std = hover_text(&client.request(
        "textDocument/hover",
        position(uri, at(STRATEGY, "smallest_open(scene", 0, 1)),
    ));
    assert!(
        std.contains("def smallest_open(units: units) -> unit"),
        "{std}"
    );
    assert!(std.contains("has not given up on"), "{std}");
    assert!(std.contains("from `std.targets`"), "{std}");
    let field = hover_text(&client.request(
        "textDocument/hover",
        position(uri, at(STRATEGY, "ratio >", 0, 1)),
    ));
    assert!(field.contains("unit.ratio: number"), "{field}");
    assert!(!field.contains("last.ratio"), "target is a unit: {field}");
    let param = client.request(
        "textDocument/hover",
        position(uri, at(STRATEGY, "threshold\n", 0, 2)),
    );
    let param = hover_text(&param);
    assert!(
        param.starts_with("```pile\nparam threshold = 6.0\n```"),
        "{param}"
    );
    assert!(param.contains("The likelihood-ratio threshold."), "{param}");
    let keyword = client.request(
        "textDocument/hover",
        position(uri, at(STRATEGY, "select", 0, 0)),
    );
    assert!(
        hover_text(&keyword).contains("HighestUtilityTarget"),
        "{keyword}"
    );
    let comment = client.request(
        "textDocument/hover",
        position(uri, at(STRATEGY, "editor test", 0, 0)),
    );
    assert_eq!(
        comment["result"],
        Value::Null,
        "no hover in a comment: {comment}"
    );

    // Completion after `target.`: the fields of a unit (the text need not parse).
    let typing = STRATEGY.replace("target.ratio > threshold", "target.");
    client.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 3}, "contentChanges": [{"text": typing}]}),
    );
    let published = client.notification("textDocument/publishDiagnostics");
    assert_eq!(
        published["diagnostics"].as_array().unwrap().len(),
        1,
        "a syntax error"
    );
    let completion = client.request(
        "textDocument/completion",
        json!({"textDocument": {"uri": uri}, "position": at(&typing, "target.\n", 0, 7),
               "context": {"triggerKind": 2, "triggerCharacter": "."}}),
    );
    let labels: Vec<&str> = completion["result"]
        .as_array()
        .unwrap_or_else(|| panic!("{completion}"))
        .iter()
        .map(|i| i["label"].as_str().unwrap())
        .collect();
    for field in ["area", "height", "clearance", "pushes", "ratio", "given_up"] {
        assert!(labels.contains(&field), "{field} in {labels:?}");
    }
    for other in ["units", "action", "count", "cycles"] {
        assert!(
            !labels.contains(&other),
            "{other} is not a unit field: {labels:?}"
        );
    }
    // A half-typed `def`: its parameter's written type gives the fields.
    let in_def = STRATEGY.replace("u.area < 20cm2", "u.");
    client.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 4}, "contentChanges": [{"text": in_def}]}),
    );
    client.notification("textDocument/publishDiagnostics");
    let completion = client.request(
        "textDocument/completion",
        json!({"textDocument": {"uri": uri}, "position": at(&in_def, "u.\n", 0, 2)}),
    );
    let labels: Vec<&str> = completion["result"]
        .as_array()
        .unwrap_or_else(|| panic!("{completion}"))
        .iter()
        .map(|i| i["label"].as_str().unwrap())
        .collect();
    assert!(
        labels.contains(&"area") && !labels.contains(&"units"),
        "{labels:?}"
    );

    // A change with a range (incremental) is applied to the text the server holds.
    let start = at(&in_def, "u.\n", 0, 0);
    let end = at(&in_def, "u.\n", 0, 2);
    client.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 5}, "contentChanges": [
            {"range": {"start": start, "end": end}, "text": "u.area < 20cm2"}]}),
    );
    let published = client.notification("textDocument/publishDiagnostics");
    assert_eq!(published["diagnostics"], json!([]), "{published}");

    // Definition: a def call goes to its name; `use std.targets` to the module's file.
    let def = client.request(
        "textDocument/definition",
        position(uri, at(STRATEGY, "small_enough(target)", 0, 5)),
    );
    assert_eq!(def["result"]["uri"], uri, "{def}");
    let name = json!({"start": at(STRATEGY, "small_enough(u", 0, 0), "end": at(STRATEGY, "small_enough(u", 0, 12)});
    assert_eq!(def["result"]["range"], name);
    let module = client.request(
        "textDocument/definition",
        position(uri, at(STRATEGY, "targets", 0, 2)),
    );
    let module_uri = module["result"]["uri"]
        .as_str()
        .unwrap_or_else(|| panic!("{module}"));
    assert!(module_uri.ends_with("/std/targets.pile"), "{module_uri}");
    let file = module_uri.strip_prefix("file://").unwrap();
    assert!(file.starts_with(cache.to_str().unwrap()), "{file}");
    let text = std::fs::read_to_string(file).unwrap();
    assert!(text.contains("def smallest_open(units: units) -> unit"));
    let imported = client.request(
        "textDocument/definition",
        position(uri, at(STRATEGY, "smallest_open(scene", 0, 0)),
    );
    assert_eq!(imported["result"]["uri"], module_uri);
    let line = text[..text.find("def smallest_open").unwrap()]
        .matches('\n')
        .count();
    assert_eq!(
        imported["result"]["range"]["start"],
        json!({"line": line, "character": 4})
    );
    let param = client.request(
        "textDocument/definition",
        position(uri, at(STRATEGY, "threshold\n", 0, 0)),
    );
    let declared = at(STRATEGY, "threshold = ", 0, 0);
    assert_eq!(param["result"]["range"]["start"], declared, "{param}");
    let builtin = client.request(
        "textDocument/definition",
        position(uri, at(STRATEGY, "count(", 0, 0)),
    );
    assert_eq!(builtin["result"], Value::Null);

    // Malformed frames: each answered with an error, and the server reads on.
    client.send_raw(b"Content-Length: 9\r\n\r\n{not json");
    let error = client.next();
    assert_eq!(error["error"]["code"], -32700, "{error}");
    assert_eq!(error["id"], Value::Null);
    client.send_raw(b"Content-Length: lots\r\n\r\n");
    assert_eq!(client.next()["error"]["code"], -32700);
    client.send(json!({"jsonrpc": "2.0", "id": 99, "params": {}}));
    let invalid = client.next();
    assert_eq!(
        (invalid["id"].clone(), invalid["error"]["code"].clone()),
        (json!(99), json!(-32600))
    );
    let bad_params = client.request("textDocument/hover", json!({"textDocument": 5}));
    assert_eq!(bad_params["error"]["code"], -32602, "{bad_params}");
    let unknown = client.request("pile/nothing", json!({}));
    assert_eq!(unknown["error"]["code"], -32601);
    let still = client.request(
        "textDocument/hover",
        position(uri, at(STRATEGY, "grasp(", 0, 0)),
    );
    assert!(hover_text(&still).contains("grasp"));

    let shutdown = client.request("shutdown", Value::Null);
    assert_eq!(shutdown["result"], Value::Null, "{shutdown}");
    client.notify("exit", Value::Null);
    let status = client.child.wait().unwrap();
    let mut stderr = String::new();
    client
        .child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    assert_eq!(status.code(), Some(0), "stderr:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let _ = std::fs::remove_dir_all(&cache);
}

#[test]
fn exit_without_shutdown_or_at_the_end_of_input_is_code_1() {
    let cache = std::env::temp_dir().join(format!("pile-lsp-test-exit-{}", std::process::id()));
    let mut client = Client::start(&cache);
    client.notify("exit", Value::Null);
    assert_eq!(client.child.wait().unwrap().code(), Some(1));

    // Garbage then the end of the input: no panic, no hang.
    let mut client = Client::start(&cache);
    client.send_raw(b"Content-Length: 99999999999999999999\r\n\r\n\x00\xff garbage");
    drop(client.stdin);
    let status = client.child.wait().unwrap();
    let mut stderr = String::new();
    client
        .child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let _ = std::fs::remove_dir_all(&cache);
}
