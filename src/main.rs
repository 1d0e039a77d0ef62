//! The lunacam command line: parse arguments, run the command, print `error:` (as clap does) and exit
//! non-zero (2 for bad input, 1 for a failed check, 3 for anything else).

use clap::Parser;
use lunacam::cli::{Cli, Command};
use lunacam::commands;
use lunacam::error::{exit, ConfigError};
use lunacam::output::OutputLocationError;

/// The exit code of an error: bad input (the config or the output location) or any other.
fn exit_code(error: &anyhow::Error) -> i32 {
    if error.is::<ConfigError>() || error.is::<OutputLocationError>() {
        exit::BAD_INPUT
    } else {
        exit::FAILURE
    }
}

fn main() {
    let cli = Cli::parse();
    // the worker threads, created now: a pool that cannot start is an error, not a panic
    // inside the first parallel loop
    if let Err(e) = rayon::ThreadPoolBuilder::new().build_global() {
        lunacam::output::term::warn(&format!(
            "error: cannot start the worker threads: {e}; free some resources or set RAYON_NUM_THREADS=1"
        ));
        std::process::exit(exit::FAILURE);
    }
    let result = match cli.command {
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
        lunacam::output::term::warn(&format!("error: {e:#}"));
        exit_code(&e)
    });
    std::process::exit(code);
}
