//! The commands of the `lunacam` binary, one module each. Every command has an `Args` struct
//! (its clap options) and `execute(args) -> Result<exit code>`: it validates through
//! [`crate::config`], runs the [`crate::pipeline`] and writes through [`crate::output`].
//! `main.rs` only parses the command line, calls `execute` and maps errors to exit codes.

pub mod bench;
pub mod check;
pub mod compare;
pub mod convergence;
pub mod demo;
pub mod init;
pub mod run;
pub mod stress;

use crate::config::Plan;
use crate::error::exit;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Exit code of a command whose checks ran: 0 when all held, 1 when one failed.
pub fn verdict(all_passed: bool) -> i32 {
    if all_passed {
        0
    } else {
        exit::CHECK_FAILED
    }
}

/// How long a command may take to stop after Ctrl-C / SIGTERM before the process ends itself.
const STOP_DEADLINE: std::time::Duration = std::time::Duration::from_millis(900);

/// A flag that Ctrl-C / SIGTERM sets, with the process-wide [`crate::cancel`] flag that the
/// frame driver and the integrators check. Should a command still run [`STOP_DEADLINE`] after
/// the signal (a computation without a cancellation point), the process ends with exit 3:
/// nothing is committed, an interrupted `run` stays resumable (its last row may be torn; a
/// resume trims it) and another command's staging folder is removed by its next run.
pub fn cancel_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let _ = ctrlc::set_handler(move || {
        f.store(true, Ordering::Relaxed);
        crate::cancel::request();
        // ctrlc runs this on its own thread: wait for the command to stop by itself
        std::thread::sleep(STOP_DEADLINE);
        crate::output::term::warn(
            "Error: interrupted; stopped before finishing, nothing was committed",
        );
        std::process::exit(exit::FAILURE);
    });
    flag
}

/// The error of a command stopped by a signal (exit 3), with what happened to its results.
pub fn interrupted(what: impl Into<String>) -> anyhow::Error {
    crate::cancel::Interrupted(what.into()).into()
}

/// Stop with [`interrupted`] if a signal arrived (for computations without a frame loop).
pub fn check_interrupt(what: &str) -> anyhow::Result<()> {
    if crate::cancel::requested() {
        return Err(interrupted(format!(
            "interrupted {what}; nothing was written and the previous results are untouched"
        )));
    }
    Ok(())
}

/// `outputs/<name>/`: where a run writes unless `--out` says otherwise.
pub fn default_out(plan: &Plan) -> PathBuf {
    Path::new("outputs").join(&plan.name)
}

/// A clap value parser for a duration in seconds: a finite number from 0 to `MAX` (refuses
/// `inf`, `NaN` and negatives, which would run a measurement loop for ever).
pub fn seconds_in_range<const MAX: u32>(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("expected a number of seconds from 0 to {MAX}"))?;
    if !v.is_finite() || !(0.0..=f64::from(MAX)).contains(&v) {
        return Err(format!(
            "must be a finite number of seconds from 0 to {MAX}; got {}",
            crate::error::shorten_values(s)
        ));
    }
    Ok(v)
}
