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

/// A progress bar with an ETA on stderr for work counted in `unit`s (frames, points, cases,
/// measurements): hidden when `enabled` is false (`-q`) or stderr is not a terminal, so
/// pipes, logs and tests see nothing of it.
pub fn progress(len: u64, unit: &str, enabled: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !enabled || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(len);
    let template =
        format!("{{bar:40}} {{pos}}/{{len}} {unit} ({{elapsed}} elapsed, {{eta}} left) {{msg}}");
    b.set_style(
        indicatif::ProgressStyle::with_template(&template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b.enable_steady_tick(std::time::Duration::from_millis(250));
    b
}
