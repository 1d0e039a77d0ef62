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

/// A flag that Ctrl-C / SIGTERM sets; the pipeline stops at the next chunk of frames.
pub fn cancel_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let _ = ctrlc::set_handler(move || f.store(true, Ordering::Relaxed));
    flag
}

/// `outputs/<name>/`: where a run writes unless `--out` says otherwise.
pub fn default_out(plan: &Plan) -> PathBuf {
    Path::new("outputs").join(&plan.name)
}
