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
}

/// Run the command; the exit code on success (0, or 1 when a check failed).
pub fn execute(args: Args) -> Result<i32> {
    let plan = crate::config::load_plan(&args.config)?;
    let cancel = super::cancel_flag();
    let report = super::run::run(&plan, None, &cancel, !args.quiet)?;
    if !args.quiet {
        print!("{}", super::run::summary(&report, None));
    }
    Ok(super::verdict(report.all_checks_passed))
}
