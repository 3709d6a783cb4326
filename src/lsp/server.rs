//! The server loop: one message at a time, in order, from the client's stream.
//!
//! Requests before `initialize` are refused, requests after `shutdown` too; `exit` ends the
//! loop with 0 after `shutdown` and 1 without (the protocol's rule), and so does the end of
//! the input. A handler that panics is answered with an internal error, not a dead server.

use std::collections::HashMap;
use std::io::{self, BufRead, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};

use lsp_server::{ErrorCode, Message, Notification, Request, Response};
use lsp_types::{
    CompletionOptions, DidChangeTextDocumentParams, DidCloseTextDocumentParams,
    DidOpenTextDocumentParams, HoverProviderCapability, InitializeResult, OneOf,
    PublishDiagnosticsParams, ServerCapabilities, ServerInfo, TextDocumentPositionParams,
    TextDocumentSyncCapability, TextDocumentSyncKind, Uri,
};
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::document::Document;
use super::position::LineIndex;
use super::{completion, definition, diagnostics, hover, transport};

#[derive(PartialEq)]
enum State {
    Uninitialized,
    Running,
    ShutDown,
}

/// The server's state between messages.
struct Server<W: Write> {
    output: W,
    state: State,
    documents: HashMap<String, Document>,
}

/// Serves LSP on `input`/`output` until `exit` or the end of the input; the exit code.
pub fn serve(mut input: impl BufRead, output: impl Write) -> io::Result<i32> {
    let mut server = Server {
        output,
        state: State::Uninitialized,
        documents: HashMap::new(),
    };
    while let Some(frame) = transport::read(&mut input)? {
        match frame {
            Err(malformed) => {
                eprintln!("pile lsp: {}", malformed.message);
                transport::write_error(&mut server.output, &malformed)?;
            }
            Ok(Message::Request(request)) => server.request(request)?,
            Ok(Message::Notification(n)) if n.method == "exit" => {
                return Ok(if server.state == State::ShutDown {
                    0
                } else {
                    1
                });
            }
            Ok(Message::Notification(n)) => server.notification(n)?,
            Ok(Message::Response(_)) => {} // the server sends no requests
        }
    }
    Ok(if server.state == State::ShutDown {
        0
    } else {
        1
    })
}

impl<W: Write> Server<W> {
    fn send(&mut self, message: impl Into<Message>) -> io::Result<()> {
        transport::write(&mut self.output, message.into())
    }

    fn request(&mut self, request: Request) -> io::Result<()> {
        let id = request.id.clone();
        let refuse = match (&self.state, request.method.as_str()) {
            (State::Uninitialized, "initialize") => None,
            (State::Uninitialized, _) => {
                Some((ErrorCode::ServerNotInitialized, "initialize first".into()))
            }
            (State::ShutDown, _) => {
                Some((ErrorCode::InvalidRequest, "the server is shut down".into()))
            }
            (State::Running, "initialize") => {
                Some((ErrorCode::InvalidRequest, "already initialized".into()))
            }
            _ => None,
        };
        let response = match refuse {
            Some((code, message)) => Response::new_err(id, code as i32, message),
            None => match catch_unwind(AssertUnwindSafe(|| self.answer(request))) {
                Ok(Ok(result)) => Response::new_ok(id, result),
                Ok(Err((code, message))) => Response::new_err(id, code as i32, message),
                Err(_) => Response::new_err(
                    id,
                    ErrorCode::InternalError as i32,
                    "the server failed on this request".into(),
                ),
            },
        };
        self.send(response)
    }

    /// The result of a request the server may answer now.
    fn answer(&mut self, request: Request) -> Result<Value, (ErrorCode, String)> {
        let method = request.method.clone();
        let json =
            |v: serde_json::Result<Value>| v.map_err(|e| (ErrorCode::InternalError, e.to_string()));
        match method.as_str() {
            "initialize" => {
                self.state = State::Running;
                json(serde_json::to_value(capabilities()))
            }
            "shutdown" => {
                self.state = State::ShutDown;
                Ok(Value::Null)
            }
            "textDocument/hover" => {
                let at: TextDocumentPositionParams = params(request)?;
                let found = self.at(&at, hover::hover);
                json(serde_json::to_value(found.flatten()))
            }
            "textDocument/completion" => {
                let at: lsp_types::CompletionParams = params(request)?;
                let found = self.at(&at.text_document_position, completion::completion);
                json(serde_json::to_value(found.unwrap_or_default()))
            }
            "textDocument/definition" => {
                let at: TextDocumentPositionParams = params(request)?;
                let found = self.at(&at, definition::definition);
                json(serde_json::to_value(found.flatten()))
            }
            _ => Err((ErrorCode::MethodNotFound, format!("no method `{method}`"))),
        }
    }

    /// `answer` at the position of `at` in its document (`None` for an unknown document).
    fn at<T>(
        &self,
        at: &TextDocumentPositionParams,
        answer: fn(&Document, usize) -> T,
    ) -> Option<T> {
        let doc = self.documents.get(at.text_document.uri.as_str())?;
        let offset = LineIndex::new(&doc.text).offset(at.position);
        Some(answer(doc, offset))
    }

    fn notification(&mut self, n: Notification) -> io::Result<()> {
        if self.state != State::Running {
            return Ok(()); // dropped, as the protocol says, before `initialize`
        }
        match n.method.as_str() {
            "textDocument/didOpen" => {
                let Some(p) = notification_params::<DidOpenTextDocumentParams>(n) else {
                    return Ok(());
                };
                let doc = Document::new(p.text_document.uri, p.text_document.text);
                self.open(doc, Some(p.text_document.version))
            }
            "textDocument/didChange" => {
                let Some(p) = notification_params::<DidChangeTextDocumentParams>(n) else {
                    return Ok(());
                };
                let uri = p.text_document.uri;
                let mut text = match self.documents.remove(uri.as_str()) {
                    Some(doc) => doc.text,
                    None => String::new(),
                };
                // The server asks for whole texts; a change with a range is applied anyway.
                for change in p.content_changes {
                    match change.range {
                        Some(range) => {
                            let index = LineIndex::new(&text);
                            let (start, end) = (index.offset(range.start), index.offset(range.end));
                            text.replace_range(start..end.max(start), &change.text);
                        }
                        None => text = change.text,
                    }
                }
                let doc = Document::new(uri, text);
                self.open(doc, Some(p.text_document.version))
            }
            "textDocument/didClose" => {
                let Some(p) = notification_params::<DidCloseTextDocumentParams>(n) else {
                    return Ok(());
                };
                self.documents.remove(p.text_document.uri.as_str());
                self.publish(p.text_document.uri, Vec::new(), None)
            }
            _ => Ok(()), // initialized, didSave, $/cancelRequest, ...
        }
    }

    /// Stores a document's new text and publishes its diagnostics.
    fn open(&mut self, doc: Document, version: Option<i32>) -> io::Result<()> {
        let found = catch_unwind(AssertUnwindSafe(|| diagnostics::diagnostics(&doc)))
            .unwrap_or_else(|_| {
                eprintln!("pile lsp: checking {} failed", doc.name());
                Vec::new()
            });
        let uri = doc.uri.clone();
        self.documents.insert(uri.as_str().to_string(), doc);
        self.publish(uri, found, version)
    }

    fn publish(
        &mut self,
        uri: Uri,
        diagnostics: Vec<lsp_types::Diagnostic>,
        version: Option<i32>,
    ) -> io::Result<()> {
        let params = PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        self.send(Notification::new(
            "textDocument/publishDiagnostics".into(),
            params,
        ))
    }
}

fn params<P: DeserializeOwned>(request: Request) -> Result<P, (ErrorCode, String)> {
    serde_json::from_value(request.params).map_err(|e| {
        (
            ErrorCode::InvalidParams,
            format!("bad params for `{}`: {e}", request.method),
        )
    })
}

/// A notification's params; a malformed one is named on stderr and dropped (a notification
/// has no answer to carry an error).
fn notification_params<P: DeserializeOwned>(n: Notification) -> Option<P> {
    serde_json::from_value(n.params)
        .map_err(|e| eprintln!("pile lsp: bad params for `{}`: {e}", n.method))
        .ok()
}

/// What the server offers.
fn capabilities() -> InitializeResult {
    InitializeResult {
        capabilities: ServerCapabilities {
            text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
            hover_provider: Some(HoverProviderCapability::Simple(true)),
            completion_provider: Some(CompletionOptions {
                trigger_characters: Some(vec![".".into()]),
                ..CompletionOptions::default()
            }),
            definition_provider: Some(OneOf::Left(true)),
            ..ServerCapabilities::default()
        },
        server_info: Some(ServerInfo {
            name: "pile".into(),
            version: Some(env!("CARGO_PKG_VERSION").into()),
        }),
    }
}
