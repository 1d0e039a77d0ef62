//! Errors, one enum per domain. Every message says what was wrong, where, and what is allowed.

use std::path::PathBuf;

/// A problem with the user's configuration: file, line, key, what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct ConfigError {
    /// The configuration file.
    pub file: PathBuf,
    /// 1-based line of the offending value, when known.
    pub line: Option<usize>,
    /// Dotted key path, e.g. `camera.resolution` (empty for file-level problems).
    pub key: String,
    /// What was wrong and what is allowed.
    pub message: String,
}

impl ConfigError {
    fn render(&self) -> String {
        let mut s = format!("{}", self.file.display());
        if let Some(l) = self.line {
            s.push_str(&format!(", line {l}"));
        }
        if !self.key.is_empty() {
            s.push_str(&format!(", key `{}`", self.key));
        }
        s.push_str(": ");
        s.push_str(&shorten_values(&self.message));
        s
    }
}

/// Longest run of text without a space that a message quotes whole (a value echoed back).
const MAX_QUOTED: usize = 80;

/// Cut every space-free run longer than `MAX_QUOTED` (80) characters (an echoed value: a
/// million-character name, a 300-digit number) to its first 60 characters, saying how long
/// it was.
pub fn shorten_values(message: &str) -> String {
    message
        .split(' ')
        .map(|w| {
            let n = w.chars().count();
            if n <= MAX_QUOTED {
                w.to_string()
            } else {
                let head: String = w.chars().take(60).collect();
                format!("{head}… ({n} characters)")
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Exit codes of the binary.
pub mod exit {
    /// A check failed (the `check` command, or `stress`).
    pub const CHECK_FAILED: i32 = 1;
    /// Bad input: configuration, arguments, output location.
    pub const BAD_INPUT: i32 = 2;
    /// Anything else: I/O failure while writing, interrupted run.
    pub const FAILURE: i32 = 3;
}
