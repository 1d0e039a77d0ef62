//! The lunacam command line: parse arguments, run the command, print `Error:` and exit
//! non-zero (2 for bad input, 1 for a failed check, 3 for anything else).

use clap::{Parser, Subcommand};
use lunacam::commands;
use lunacam::error::{exit, ConfigError};
use lunacam::output::OutputLocationError;

#[derive(Parser)]
#[command(
    name = "lunacam",
    version,
    about = "What one camera pixel sees as a lander's camera retreats from the Moon: exact, checked radiometry."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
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

/// The exit code of an error: bad input (the config or the output location) or any other.
fn exit_code(error: &anyhow::Error) -> i32 {
    if error.is::<ConfigError>() || error.is::<OutputLocationError>() {
        exit::BAD_INPUT
    } else {
        exit::FAILURE
    }
}

fn main() {
    let result = match Cli::parse().command {
        Command::Run(a) => commands::run::execute(a),
        Command::Convergence(a) => commands::convergence::execute(a),
        Command::Bench(a) => commands::bench::execute(a),
        Command::Demo(a) => commands::demo::execute(a),
        Command::Compare(a) => commands::compare::execute(a),
        Command::Check(a) => commands::check::execute(a),
        Command::Stress(a) => commands::stress::execute(a),
        Command::Init(a) => commands::init::execute(a),
    };
    let code = result.unwrap_or_else(|e| {
        eprintln!("Error: {e:#}");
        exit_code(&e)
    });
    std::process::exit(code);
}
