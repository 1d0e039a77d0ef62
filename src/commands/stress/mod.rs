//! `lunacam stress`: a built-in table of extreme cases — distances from a hair above the
//! surface to 1e15 radii, pixels from 1e-9 to 1e3 focal lengths, the limb exactly on a
//! pixel's edge and corner and one ulp either side, phase angles 0 … 180°, radiance scales
//! 1e-300 … 1e300 — each with every weighting, computed by the code under test and compared
//! with a reference that shares none of its code (see [`crate::integrate::dd_reference`],
//! computed in double-double, [`crate::numeric::dd`]).
//!
//! [`cases::cases`] is the table, [`runner::run`] evaluates it (in parallel; about a second on
//! two cores), and [`report::csv`](fn@report::csv), [`report::markdown`] and
//! [`report::summary`] render the result. A case passes when its value is finite, non-negative
//! and within the tolerance of the reference; a reference of exactly 0 (the dark side) demands
//! a value of exactly 0.
//!
//! The files: [`scene`] says what one case is and computes its value and its reference,
//! [`cases`] lists the cases, [`runner`] runs and judges them, [`report`] renders the results;
//! this one holds the command.

pub mod cases;
pub mod report;
pub mod runner;
pub mod scene;

use report::{csv, markdown, summary};
use runner::run_with_progress;

/// `lunacam stress`: run the built-in table of extreme cases against independent references,
/// print the summary and write stress.csv and stress.md to outputs/stress/: exit 1 if any
/// fails.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Write here instead of outputs/stress/
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Replace the files lunacam writes in an existing output folder
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run the command; the exit code on success (0, or 1 when a row failed).
pub fn execute(args: Args) -> anyhow::Result<i32> {
    let target = args
        .out
        .unwrap_or_else(|| std::path::Path::new("outputs").join("stress"));
    let dir = crate::output::OutputDir::prepare(
        &target,
        "stress",
        args.force,
        false,
        &["stress.csv", "stress.md"],
    )?;
    let _cancel = super::cancel_flag();
    let bar = crate::output::term::progress(0, "scenes", !args.quiet);
    let report = run_with_progress(&bar);
    bar.finish_and_clear();
    super::check_interrupt("during the stress table")?;
    dir.write("stress.csv", &csv(&report)?)?;
    dir.write("stress.md", markdown(&report).as_bytes())?;
    let written = dir.commit()?;
    if !args.quiet {
        crate::output::term::print(&format!(
            "{}  wrote     {}/ (stress.csv, stress.md)\n",
            summary(&report),
            written.display()
        ))?;
    }
    Ok(super::verdict(report.all_passed))
}
