//! The lunacam command line: parse arguments, call the library, print `Error:` and exit
//! non-zero (2 for bad input, 1 for a failed check, 3 for anything else).

use clap::{Parser, Subcommand};
use lunacam::error::{exit, ConfigError};
use lunacam::output::{OutputDir, OutputLocationError};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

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
    Run {
        /// The TOML configuration, e.g. configs/lecture.toml
        config: PathBuf,
        /// Write here instead of outputs/<name>/
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Replace the files lunacam writes in an existing output folder
        #[arg(long)]
        force: bool,
        /// Print nothing but errors
        #[arg(long, short)]
        quiet: bool,
        /// Continue an interrupted run of the same config from its last complete frame
        #[arg(long)]
        resume: bool,
    },
    /// Error against run time: every integrator over a ladder of budgets on one
    /// representative frame per regime → convergence.csv, convergence.png/.svg,
    /// convergence.md, and a printed table.
    Convergence {
        config: PathBuf,
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[arg(long)]
        force: bool,
        /// Largest sample budget as a power of two (the ladder is 1, 4, 16, … 2^N)
        #[arg(long, default_value_t = 24, value_parser = clap::value_parser!(u32).range(0..=30))]
        max_log2_samples: u32,
        /// Least time spent timing each point [s]
        #[arg(long, default_value_t = 0.05)]
        min_time: f64,
    },
    /// Measure frames per second on the benchmark scenes (one core and all cores) and print
    /// a markdown table (docs/performance.md).
    Bench {
        /// Least total time per measurement in seconds (more repeats → steadier medians)
        #[arg(long, default_value_t = 2.0)]
        min_time: f64,
        /// Time full frames instead (101² … 2001², uniform and sunlit scenes)
        #[arg(long)]
        frames: bool,
    },
    /// The lecture's Figure 8 as pictures: demo.gif (the camera's view zoomed on the centre
    /// pixel beside the curve, frame by frame) and figure8.png / figure8.svg (one slide) in
    /// outputs/<name>/.
    Demo {
        /// The TOML configuration
        #[arg(default_value = "configs/lecture.toml")]
        config: PathBuf,
        /// Write here instead of outputs/<name>/
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Replace the files lunacam writes in an existing output folder
        #[arg(long)]
        force: bool,
    },
    /// Run the same camera and trajectory with several sunlit surface models and write
    /// outputs/<name>-compare/ (compare.csv, compare.png, compare.svg, compare.json).
    Compare {
        /// A sunlit TOML configuration, e.g. configs/full-moon-lambert.toml
        config: PathBuf,
        /// Comma-separated sunlit models
        #[arg(long, value_delimiter = ',', required = true,
              value_parser = clap::builder::PossibleValuesParser::new(lunacam::scene::surface::Surface::SUNLIT_NAMES))]
        models: Vec<String>,
        /// `geometric`: every model gets the configuration's geometric albedo (its albedo
        /// parameter differs); `parameter`: every model gets the configured albedo parameter
        #[arg(long, value_enum, default_value = "geometric")]
        albedo: lunacam::commands::compare::AlbedoSemantics,
        /// Write here instead of outputs/<name>-compare/
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Replace the files lunacam writes in an existing output folder
        #[arg(long)]
        force: bool,
        /// Print nothing but errors
        #[arg(long, short)]
        quiet: bool,
    },
    /// Compute the curve and run every check without writing anything: exit 0 when every
    /// check holds, 1 when one fails.
    Check {
        config: PathBuf,
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run the built-in table of extreme cases against independent references, print the
    /// summary and write stress.csv and stress.md to outputs/stress/: exit 1 if any fails.
    Stress {
        /// Write here instead of outputs/stress/
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Replace the files lunacam writes in an existing output folder
        #[arg(long)]
        force: bool,
    },
}

/// An error and the exit code it maps to.
struct Failure {
    code: i32,
    error: anyhow::Error,
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        let error: anyhow::Error = e.into();
        let code = if error.is::<ConfigError>() || error.is::<OutputLocationError>() {
            exit::BAD_INPUT
        } else {
            exit::FAILURE
        };
        Failure { code, error }
    }
}

/// Exit code of a command whose checks ran: 0 when all held, 1 when one failed.
fn verdict(all_passed: bool) -> i32 {
    if all_passed {
        0
    } else {
        exit::CHECK_FAILED
    }
}

fn cancel_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    // Ctrl-C / SIGTERM: stop at the next chunk of frames (well within a second).
    let _ = ctrlc::set_handler(move || f.store(true, Ordering::Relaxed));
    flag
}

fn default_out(plan: &lunacam::config::Plan) -> PathBuf {
    Path::new("outputs").join(&plan.name)
}

fn main_inner(cli: Cli) -> Result<i32, Failure> {
    match cli.command {
        Command::Run {
            config,
            out,
            force,
            quiet,
            resume,
        } => {
            let plan = lunacam::config::load_plan(&config)?;
            lunacam::pipeline::sequence::preflight(&plan)?;
            let target = out.unwrap_or_else(|| default_out(&plan));
            let mut files = vec!["curve.csv", "curve.png", "curve.svg", "run.json"];
            if plan.outputs.renders_frames() {
                files.push(lunacam::output::frame_sink::FRAMES_DIR);
            }
            let mut dir = if resume {
                OutputDir::resume(&target, force)?
            } else {
                OutputDir::prepare(&target, force, &files)?
            };
            dir.owns_folder(lunacam::output::frame_sink::FRAMES_DIR);
            let cancel = cancel_flag();
            let report =
                lunacam::commands::run::run_resumable(&plan, Some(&dir), &cancel, !quiet, resume)?;
            if report.interrupted {
                let kept = dir.abandon();
                eprintln!(
                    "Error: interrupted after {} of {} frames; the previous results in {} are untouched; the partial curve is in {}: continue with `lunacam run {} --resume{}`",
                    report.frames,
                    plan.frames.count,
                    target.display(),
                    kept.display(),
                    config.display(),
                    if target == default_out(&plan) { String::new() } else { format!(" --out {}", target.display()) }
                );
                return Ok(exit::FAILURE);
            }
            let written = dir.commit()?;
            if !quiet {
                print!(
                    "{}",
                    lunacam::commands::run::summary(&report, Some(&written))
                );
            }
            Ok(verdict(report.all_checks_passed))
        }
        Command::Compare {
            config,
            models,
            albedo,
            out,
            force,
            quiet,
        } => {
            let plan = lunacam::config::load_plan(&config)?;
            lunacam::pipeline::sequence::preflight(&plan)?;
            let surfaces = lunacam::commands::compare::surfaces(&plan, &models, albedo)?;
            let target =
                out.unwrap_or_else(|| Path::new("outputs").join(format!("{}-compare", plan.name)));
            let dir = OutputDir::prepare(&target, force, &lunacam::commands::compare::FILES)?;
            let cancel = cancel_flag();
            let report =
                lunacam::commands::compare::compare(&plan, &surfaces, albedo, Some(&dir), &cancel)?;
            if report.interrupted {
                let kept = dir.abandon();
                eprintln!(
                    "Error: interrupted; the previous results in {} are untouched, the partial comparison is in {}",
                    target.display(),
                    kept.display()
                );
                return Ok(exit::FAILURE);
            }
            let written = dir.commit()?;
            if !quiet {
                print!(
                    "{}",
                    lunacam::commands::compare::summary(&report, Some(&written))
                );
            }
            Ok(verdict(report.all_checks_passed))
        }
        Command::Stress { out, force } => {
            let target = out.unwrap_or_else(|| Path::new("outputs").join("stress"));
            let dir = OutputDir::prepare(&target, force, &["stress.csv", "stress.md"])?;
            let report = lunacam::commands::stress::run();
            dir.write("stress.csv", &lunacam::commands::stress::csv(&report)?)?;
            dir.write(
                "stress.md",
                lunacam::commands::stress::markdown(&report).as_bytes(),
            )?;
            let written = dir.commit()?;
            print!("{}", lunacam::commands::stress::summary(&report));
            println!("  wrote     {}/ (stress.csv, stress.md)", written.display());
            Ok(verdict(report.all_passed))
        }
        Command::Convergence {
            config,
            out,
            force,
            max_log2_samples,
            min_time,
        } => {
            let plan = lunacam::config::load_plan(&config)?;
            let target = out.unwrap_or_else(|| default_out(&plan));
            let dir = OutputDir::prepare(
                &target,
                force,
                &[
                    "convergence.csv",
                    "convergence.png",
                    "convergence.svg",
                    "convergence.md",
                ],
            )?;
            let opt = lunacam::commands::convergence::Options {
                max_log2_samples,
                min_time_s: min_time.clamp(0.0, 60.0),
                ..Default::default()
            };
            let (frames, points) = lunacam::commands::convergence::study(&plan, opt)?;
            let table = lunacam::commands::convergence::table(&frames, &points);
            let title = format!("{}: relative error against wall time per frame", plan.name);
            let panels = lunacam::commands::convergence::panels(&points);
            dir.write(
                "convergence.csv",
                lunacam::commands::convergence::csv(&points).as_bytes(),
            )?;
            dir.write(
                "convergence.png",
                &lunacam::output::plot::convergence_png(&title, &panels, 2100, 800)?,
            )?;
            dir.write(
                "convergence.svg",
                lunacam::output::plot::convergence_svg(&title, &panels, 2100, 800)?.as_bytes(),
            )?;
            dir.write("convergence.md", format!("# {title}\n\n{table}").as_bytes())?;
            let written = dir.commit()?;
            print!("{table}");
            println!(
                "wrote {}/ (convergence.csv, convergence.png, convergence.svg, convergence.md)",
                written.display()
            );
            Ok(0)
        }
        Command::Demo { config, out, force } => {
            let plan = lunacam::config::load_plan(&config)?;
            lunacam::pipeline::sequence::preflight(&plan)?;
            let target = out.unwrap_or_else(|| default_out(&plan));
            let files = ["demo.gif", "figure8.png", "figure8.svg"];
            let dir = OutputDir::prepare(&target, force, &files)?;
            let cancel = cancel_flag();
            let demo = lunacam::commands::demo::demo(&plan, &cancel)?;
            dir.write("demo.gif", &demo.gif)?;
            dir.write("figure8.png", &demo.figure8_png)?;
            dir.write("figure8.svg", demo.figure8_svg.as_bytes())?;
            let written = dir.commit()?;
            for n in &demo.notes {
                println!("note: {n}");
            }
            println!(
                "wrote {}/ (demo.gif: {} frames, {:.1} MB; figure8.png, figure8.svg)",
                written.display(),
                demo.gif_frames,
                demo.gif.len() as f64 / 1e6
            );
            Ok(0)
        }
        Command::Bench { min_time, frames } => {
            let md = if frames {
                lunacam::commands::bench::run_frame_bench(min_time, &[101, 201, 501, 1001, 2001]).1
            } else {
                lunacam::commands::bench::run_all(min_time).1
            };
            print!("{md}");
            Ok(0)
        }
        Command::Check { config, quiet } => {
            let plan = lunacam::config::load_plan(&config)?;
            lunacam::pipeline::sequence::preflight(&plan)?;
            let cancel = cancel_flag();
            let report = lunacam::commands::run::run(&plan, None, &cancel, !quiet)?;
            if !quiet {
                print!("{}", lunacam::commands::run::summary(&report, None));
            }
            Ok(verdict(report.all_checks_passed))
        }
    }
}

fn main() {
    let cli = Cli::parse();
    let code = match main_inner(cli) {
        Ok(c) => c,
        Err(f) => {
            eprintln!("Error: {:#}", f.error);
            f.code
        }
    };
    std::process::exit(code);
}
