//! The terminal: results on stdout, notes and errors on stderr. A write that fails (`>
//! /dev/full`, `| head -1`) is an error of the command (exit 3 with a message), never a panic.

use std::io::Write;

/// Print `s` on stdout; an error names stdout and its cause.
pub fn print(s: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(s.as_bytes())
        .and_then(|_| out.flush())
        .map_err(|e| anyhow::Error::new(StdoutError(e)))
}

/// Print a line on stderr; nothing to do if stderr itself cannot be written.
pub fn warn(s: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{s}").and_then(|_| err.flush());
}

/// Standard output could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write the results summary to standard output: {0} (the results folder, if any, is complete)")]
pub struct StdoutError(pub std::io::Error);
