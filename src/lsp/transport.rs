//! JSON-RPC frames over a byte stream: `Content-Length: N\r\n\r\n` and N bytes of JSON.
//!
//! `lsp_server::Message::read` (and so `Connection::stdio`) ends the whole connection on the
//! first malformed frame and allocates whatever `Content-Length` says before reading. This
//! reader instead bounds every header line and body, answers a malformed frame with a
//! JSON-RPC error and reads on, so bad input never ends, hangs or panics the server.

use std::io::{self, BufRead, Read, Write};

use lsp_server::{ErrorCode, Message};
use serde_json::{Value, json};

/// Longest header line read (`Content-Length: ...` is about 30 bytes).
const MAX_HEADER_LINE: u64 = 8 * 1024;

/// Largest body accepted; a larger one is skipped and answered with an error.
pub const MAX_BODY: usize = 64 << 20;

/// A frame that could not be taken as a message, with what to answer.
#[derive(Debug)]
pub struct Malformed {
    /// The JSON-RPC error code (parse error or invalid request).
    pub code: ErrorCode,
    /// What was wrong, for the client's log.
    pub message: String,
    /// The request id, when the body was JSON with one.
    pub id: Value,
}

impl Malformed {
    fn parse(message: String) -> Malformed {
        Malformed {
            code: ErrorCode::ParseError,
            message,
            id: Value::Null,
        }
    }
}

/// Reads the next frame: `None` at the end of the input (also inside a frame).
pub fn read(input: &mut impl BufRead) -> io::Result<Option<Result<Message, Malformed>>> {
    let mut length: Option<usize> = None;
    let mut problem: Option<String> = None;
    let mut lines = 0;
    let mut line = Vec::new();
    loop {
        line.clear();
        if input
            .by_ref()
            .take(MAX_HEADER_LINE)
            .read_until(b'\n', &mut line)?
            == 0
        {
            return Ok(None);
        }
        if line.last() != Some(&b'\n') {
            problem.get_or_insert(format!(
                "a header line is longer than {MAX_HEADER_LINE} bytes"
            ));
            continue;
        }
        let text = String::from_utf8_lossy(&line);
        let text = text.trim_end_matches(['\r', '\n']);
        if text.is_empty() {
            if lines == 0 {
                continue; // blank lines between frames
            }
            break;
        }
        lines += 1;
        match text.split_once(':') {
            Some((name, value)) if name.trim().eq_ignore_ascii_case("content-length") => {
                match value.trim().parse::<usize>() {
                    Ok(n) => length = Some(n),
                    Err(_) => {
                        problem.get_or_insert(format!("bad Content-Length `{}`", value.trim()));
                    }
                }
            }
            Some(_) => {} // Content-Type and other headers
            None => {
                problem.get_or_insert(format!("malformed header line `{}`", clip(text)));
            }
        }
    }
    if let Some(problem) = problem {
        return Ok(Some(Err(Malformed::parse(problem))));
    }
    let Some(length) = length else {
        return Ok(Some(Err(Malformed::parse(
            "a frame without Content-Length".into(),
        ))));
    };
    if length > MAX_BODY {
        let skipped = io::copy(&mut input.by_ref().take(length as u64), &mut io::sink())?;
        if skipped < length as u64 {
            return Ok(None);
        }
        return Ok(Some(Err(Malformed::parse(format!(
            "a frame of {length} bytes is over the {MAX_BODY}-byte limit"
        )))));
    }
    let mut body = vec![0; length];
    match input.read_exact(&mut body) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e),
    }
    Ok(Some(decode(&body)))
}

/// A frame's body as a message.
fn decode(body: &[u8]) -> Result<Message, Malformed> {
    let value: Value = serde_json::from_slice(body)
        .map_err(|e| Malformed::parse(format!("the frame is not JSON: {e}")))?;
    let id = match value.get("id") {
        Some(id @ (Value::Number(_) | Value::String(_))) => id.clone(),
        _ => Value::Null,
    };
    serde_json::from_value(value).map_err(|e| Malformed {
        code: ErrorCode::InvalidRequest,
        message: format!("the frame is not a JSON-RPC message: {e}"),
        id,
    })
}

fn clip(text: &str) -> String {
    text.chars().take(60).collect()
}

/// Writes a message as one frame.
pub fn write(output: &mut impl Write, message: Message) -> io::Result<()> {
    message.write(output)?;
    output.flush()
}

/// Answers a malformed frame. Its id may be `null` (the body had none), which
/// `lsp_server::RequestId` cannot hold, so the frame is written here.
pub fn write_error(output: &mut impl Write, error: &Malformed) -> io::Result<()> {
    let body = json!({
        "jsonrpc": "2.0",
        "id": error.id,
        "error": {"code": error.code as i32, "message": error.message},
    })
    .to_string();
    write!(output, "Content-Length: {}\r\n\r\n{body}", body.len())?;
    output.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(input: &[u8]) -> Vec<Result<String, (i32, String)>> {
        let mut reader = input;
        let mut out = Vec::new();
        while let Some(frame) = read(&mut reader).unwrap() {
            out.push(match frame {
                Ok(Message::Request(r)) => Ok(r.method),
                Ok(Message::Notification(n)) => Ok(n.method),
                Ok(Message::Response(r)) => Ok(format!("response {}", r.id)),
                Err(e) => Err((e.code as i32, e.message)),
            });
        }
        out
    }

    fn frame(body: &str) -> String {
        format!("Content-Length: {}\r\n\r\n{body}", body.len())
    }

    #[test]
    fn reads_frames_and_skips_malformed_ones() {
        let good = frame(r#"{"jsonrpc":"2.0","id":1,"method":"shutdown"}"#);
        let input = [
            frame("{not json"),
            "Content-Length: twelve\r\n\r\n".into(),
            "garbage\r\n\r\n".into(),
            frame(r#"{"jsonrpc":"2.0","id":7}"#),
            frame("[1, 2]"),
            "\r\n".into(),
            good.clone(),
            frame(r#"{"jsonrpc":"2.0","method":"exit"}"#),
        ]
        .concat();
        let got = frames(input.as_bytes());
        assert_eq!(got.len(), 7, "{got:?}");
        assert!(matches!(&got[0], Err((-32700, m)) if m.contains("not JSON")));
        assert!(matches!(&got[1], Err((-32700, m)) if m.contains("twelve")));
        assert!(matches!(&got[2], Err((-32700, m)) if m.contains("garbage")));
        assert!(matches!(&got[3], Err((-32600, _))));
        assert!(matches!(&got[4], Err((-32600, _))));
        assert_eq!(got[5], Ok("shutdown".into()));
        assert_eq!(got[6], Ok("exit".into()));
    }

    #[test]
    fn an_oversized_or_cut_frame_is_not_read_whole() {
        let huge = format!("Content-Length: {}\r\n\r\n", usize::MAX);
        assert!(frames(huge.as_bytes()).is_empty());
        let cut = "Content-Length: 100\r\n\r\n{\"jsonrpc\"";
        assert!(frames(cut.as_bytes()).is_empty());
        let long_line = format!("X-{}: 1\r\n\r\n", "a".repeat(20_000));
        assert!(matches!(
            &frames(long_line.as_bytes())[..],
            [Err((-32700, _))]
        ));
    }
}
