//! `burnish removal`: one JSON request on stdin (tool, surface, trajectory or optimize), one answer on
//! stdout; the keys and units are those of `burnish::process::request`.
//!
//! The request is parsed straight into typed arrays (`[[x, y, z], ...]` into `Vec<[f64; 3]>`) and the
//! depth map is written row by row from the library's flat array through a buffered writer, so that a
//! 1e6-sample request and a 1e6-point answer take well under a second each way.

use std::io::{Read, Write};

use anyhow::{Result, anyhow};
use burnish::process::request::{Request, answer};

/// Largest request [bytes].
pub const MAX_REQUEST_BYTES: u64 = 1 << 30;

/// Writes one JSON value and a newline; a closed `output` ends quietly (see [`crate::io`]).
fn write_value(output: impl Write, value: &impl serde::Serialize) -> Result<()> {
    let mut out = std::io::BufWriter::with_capacity(1 << 20, output);
    let written = serde_json::to_writer(&mut out, value)
        .map_err(std::io::Error::from)
        .and_then(|()| writeln!(out))
        .and_then(|()| out.flush());
    match written {
        Ok(()) => Ok(()),
        Err(e) => crate::io::closed_or(e),
    }
}

/// Reads the request from `input` (at most [`MAX_REQUEST_BYTES`]), writes the answer (or
/// `{"error": "..."}`) to `output`.
///
/// # Errors
/// The request's error (after writing it as JSON), or a failed read or write.
pub fn run(input: impl Read, output: impl Write) -> Result<()> {
    let mut bytes = Vec::new();
    let read = input.take(MAX_REQUEST_BYTES + 1).read_to_end(&mut bytes);
    let result = match read {
        Err(e) => Err(anyhow!("reading standard input: {e}")),
        Ok(_) if bytes.len() as u64 > MAX_REQUEST_BYTES => {
            Err(anyhow!("request: longer than {MAX_REQUEST_BYTES} bytes"))
        }
        Ok(_) => serde_json::from_slice::<Request>(&bytes)
            .map_err(|e| {
                anyhow!(
                    "request: {}",
                    burnish::error::shorten(&crate::io::json_reason(&e))
                )
            })
            .and_then(|r| answer(r).map_err(anyhow::Error::from)),
    };
    drop(bytes);
    match result {
        Ok(a) => write_value(output, &a),
        Err(e) => {
            let line = format!("{e:#}").replace('\n', " ");
            write_value(output, &serde_json::json!({ "error": line }))?;
            Err(e)
        }
    }
}
