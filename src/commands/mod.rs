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
/// frame driver and the integrators check. Should a command still run 0.9 s (`STOP_DEADLINE`) after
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
            "error: interrupted; stopped before finishing, nothing was committed",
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

/// The machine a result was measured on (run.json, bench exports).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Machine {
    /// Logical cores available to this process.
    pub cores: usize,
    /// The CPU model from /proc/cpuinfo (`model name`), where the system has one.
    pub cpu_model: Option<String>,
    /// The operating system (`std::env::consts::OS`).
    pub os: &'static str,
    /// The CPU architecture (`std::env::consts::ARCH`).
    pub arch: &'static str,
}

impl Machine {
    /// The machine this process runs on.
    pub fn this() -> Machine {
        let cpu_model = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        });
        Machine {
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            cpu_model,
            os: std::env::consts::OS,
            arch: std::env::consts::ARCH,
        }
    }
}

/// `t` as an RFC 3339 UTC timestamp to the second, e.g. `2026-12-15T18:12:54Z`.
pub fn timestamp_utc(t: std::time::SystemTime) -> String {
    let secs = t
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // civil date from days since 1970-01-01 (Howard Hinnant's algorithm)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::timestamp_utc;
    use std::time::{Duration, UNIX_EPOCH};

    #[test]
    fn timestamps_are_rfc3339_utc() {
        assert_eq!(timestamp_utc(UNIX_EPOCH), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day of a century leap year) 12:34:56
        let t = UNIX_EPOCH + Duration::from_secs(951_827_696);
        assert_eq!(timestamp_utc(t), "2000-02-29T12:34:56Z");
        let t = UNIX_EPOCH + Duration::from_secs(1_797_358_374);
        assert_eq!(timestamp_utc(t), "2026-12-15T18:12:54Z");
    }
}
