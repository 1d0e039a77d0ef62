//! The command line's definition (clap derive): the commands and their options. The binary
//! (`main.rs`) parses it; tests read it (`Cli::command()`) to check that every option has help
//! and that the README's command table lists every option.

use crate::commands;
use clap::{Parser, Subcommand};

/// The command line.
#[derive(Parser)]
#[command(
    name = "lunacam",
    version,
    about = "What one camera pixel sees as a lander's camera retreats from the Moon: exact, checked radiometry."
)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
// The variant docs are also the `--help` text, which prints `outputs/<name>/` literally.
#[allow(rustdoc::invalid_html_tags)]
#[derive(Subcommand)]
pub enum Command {
    /// Compute the centre-pixel curve, check it, and write outputs/<name>/ (curve.csv,
    /// curve.png, curve.svg, run.json).
    Run(commands::run::Args),
    /// Error against run time: every integrator over a ladder of budgets on one
    /// representative frame per regime → convergence.csv, convergence.png/.svg,
    /// convergence.md, and a printed table.
    Convergence(commands::convergence::Args),
    /// Measure frames per second on the benchmark scenes (one core and all cores) and print
    /// a markdown table (docs/performance.md).
    Bench(commands::bench::Args),
    /// The lecture's Figure 8 as pictures: demo.gif (the camera's view zoomed on the centre
    /// pixel beside the curve, frame by frame) and figure8.png / figure8.svg (one slide) in
    /// outputs/<name>/.
    Demo(commands::demo::Args),
    /// Run the same camera and trajectory with several sunlit surface models and write
    /// outputs/<name>-compare/ (compare.csv, compare.png, compare.svg, compare.json).
    Compare(commands::compare::Args),
    /// Compute the curve and run every check without writing anything: exit 0 when every
    /// check holds, 1 when one fails.
    Check(commands::check::Args),
    /// Run the built-in table of extreme cases against independent references, print the
    /// summary and write stress.csv and stress.md to outputs/stress/: exit 1 if any fails.
    Stress(commands::stress::Args),
    /// Write a commented starting config from a shipped template (`--list` lists them).
    Init(commands::init::Args),
}
