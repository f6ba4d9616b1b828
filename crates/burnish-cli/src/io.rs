//! Standard output and the process's exit status.
//!
//! A closed stdout (the reader went away: `burnish fk < poses | head -1`) is not an error the user
//! caused: the command stops writing, says nothing, and exits with the status it would have had
//! otherwise (ripgrep does the same). Any other write error (a full disk, `> /dev/full`) is an error
//! with a one-line message and status 1. Nothing here panics (robustness-defects.md D3).

use std::io::{ErrorKind, Write};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Exit statuses, documented in the README.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Everything succeeded.
    Success = 0,
    /// An error (bad input, an impossible request, an I/O failure), with a one-line reason on stderr.
    Error = 1,
    /// A usage error (unknown command or flag), from the argument parser.
    Usage = 2,
    /// The result breaks a joint limit (`plan`), or the path leaves the workspace (`workspace`):
    /// the analysis is written so the user sees why.
    LimitBroken = 3,
}

impl From<Status> for ExitCode {
    fn from(s: Status) -> ExitCode {
        ExitCode::from(s as u8)
    }
}

static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// True once a write found stdout closed.
pub fn stdout_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::Relaxed)
}

/// Writes `text` to stdout and flushes. A closed stdout is remembered ([`stdout_closed`]) and
/// reported as success; other errors are returned.
///
/// # Errors
/// Write errors other than a broken pipe, e.g. a full disk.
pub fn emit(text: &str) -> anyhow::Result<()> {
    if stdout_closed() {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) => closed_or(e),
    }
}

/// Maps a stdout write error: a broken pipe is remembered and swallowed, anything else is an error.
///
/// # Errors
/// `e` itself unless it is a broken pipe.
pub fn closed_or(e: std::io::Error) -> anyhow::Result<()> {
    if e.kind() == ErrorKind::BrokenPipe {
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
        Ok(())
    } else {
        Err(anyhow::anyhow!("writing to standard output: {e}"))
    }
}

/// Longest error line [characters]: every user value in a message is already shortened, so this only
/// bounds a pathological chain of contexts.
pub const MAX_ERROR_LINE_CHARS: usize = 4000;

/// Prints `error: <message>` as one line on stderr (newlines and control characters escaped), and
/// never panics, even on a closed stderr.
pub fn error_line(message: &str) {
    let mut line = String::with_capacity(message.len().min(MAX_ERROR_LINE_CHARS) + 8);
    for (count, c) in message.chars().enumerate() {
        if count == MAX_ERROR_LINE_CHARS {
            line.push_str("...");
            break;
        }
        match c {
            '\n' | '\r' => line.push(' '),
            c if c.is_control() => line.extend(c.escape_default()),
            c => line.push(c),
        }
    }
    let _ = writeln!(std::io::stderr(), "error: {line}");
}

/// A serde_json error of a request in the user's words: "an object", not the Rust struct behind it
/// (see [`burnish::error::plain_serde_message`]).
pub fn json_reason(e: &serde_json::Error) -> String {
    burnish::error::plain_serde_message(&e.to_string(), "an object")
}
