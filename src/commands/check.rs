//! `lunacam check`: compute the curve and run every check without writing anything.

use anyhow::Result;

/// Compute the curve and run every check without writing anything: exit 0 when every check
/// holds, 1 when one fails.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The TOML configuration, e.g. configs/lecture.toml
    pub config: std::path::PathBuf,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
    /// Which frames the independent references check: `sample` (at least 8 per regime and
    /// the frames beside each boundary) or `all` (every frame; its cost is printed)
    #[arg(long, value_name = "FRAMES", default_value = "sample", value_parser = ["sample", "all"])]
    pub verify: String,
}

/// Run the command; the exit code on success (0, or 1 when a check failed).
pub fn execute(args: Args) -> Result<i32> {
    let plan = crate::config::load_plan(&args.config)?;
    let cancel = super::cancel_flag();
    if !args.quiet {
        // what is about to be computed, before the work
        crate::output::term::print(&super::run::report::header(&plan))?;
    }
    let verify = if args.verify == "all" {
        crate::pipeline::check::Verify::All
    } else {
        crate::pipeline::check::Verify::Sample
    };
    let report = super::run::run_with(&plan, None, &cancel, !args.quiet, false, verify)?;
    if report.interrupted {
        // not a failed check (exit 1): the checks did not run to the end
        return Err(super::interrupted(format!(
            "interrupted after {} of {} frames; the checks did not finish",
            report.frames, plan.frames.count
        )));
    }
    if !args.quiet {
        crate::output::term::print(&super::run::report::summary(&report, None))?;
    }
    Ok(super::verdict(report.all_checks_passed))
}
