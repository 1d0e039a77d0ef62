//! `lunacam bench`: frames per second of the sequence driver on the benchmark scenes of
//! docs/performance.md, on one core and on all cores, and what the sensor adds to a whole run
//! ([`run_overhead`]: `lunacam run` without and with `[sensor]`). Timing is repeated until
//! the total is long enough to be reliable; the median is reported with the min and max of the
//! repeats, and `--export-json` / `--export-markdown` write them to files (hyperfine's
//! conventions). Benchmarks measure, tests never time.

use crate::config::{parse_plan, Plan};
use crate::pipeline::sequence::run_frames;
use serde::Serialize;
use std::path::Path;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

mod frames;
mod overhead;
mod sunlit;
pub use frames::*;
pub use overhead::*;
pub use sunlit::*;

/// One benchmark scene: a name and its configuration.
pub struct BenchCase {
    /// Short name of the scene.
    pub name: &'static str,
    /// Its configuration (TOML).
    pub toml: String,
}

fn scene(name: &str, surface: &str, count: u64, extra: &str) -> String {
    format!(
        r#"name = "{name}"
[body]
radius_m = 1737.4e3
{surface}
[camera]
focal_length_m = 0.05
pixel_pitch_m = 1.0e-5
[trajectory]
kind = "linear"
start_distance_m = 1.7384e6
speed_m_s = 2400.0
[frames]
count = {count}
spacing = "log"
start_s = 1.0
end_s = 1.0e9
{extra}
"#
    )
}

/// The benchmark table of docs/performance.md.
pub fn cases() -> Vec<BenchCase> {
    let uniform = "[surface]\nmodel = \"uniform\"\nradiance_w_m2_sr = 100.0\n";
    let lambert = |g: f64| {
        format!("[surface]\nmodel = \"lambertian\"\nalbedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = {g}\n")
    };
    // The issue's sensor without PSF or blur: its cost over the same scene is the overhead
    // the sensor adds (issue #13: at most 10 %).
    let sensor = "[sensor]\nf_number = 2.8\ntransmission = 0.9\nquantum_efficiency = 0.6\nwavelength_m = 550e-9\nexposure_s = 1e-3\nfull_well_e = 20000.0\nread_noise_e = 5.0\ndark_current_e_s = 10.0\ngain_e_per_dn = 2.0\nbias_dn = 100\nadc_bits = 12\nseed = 1\n";
    let lambert_adaptive = "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-10\n";
    vec![
        BenchCase {
            name: "uniform, exact, 100000 frames",
            toml: scene("b1", uniform, 100_000, ""),
        },
        BenchCase {
            name: "uniform, exact, 100000 frames, [sensor]",
            toml: scene("b1s", uniform, 100_000, sensor),
        },
        BenchCase {
            name: "lambertian g=0°, adaptive 1e-10, 10000 frames",
            toml: scene(
                "b2",
                &lambert(0.0),
                10_000,
                "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-10",
            ),
        },
        BenchCase {
            name: "lambertian g=60°, adaptive 1e-10, 10000 frames",
            toml: scene(
                "b3",
                &lambert(60.0),
                10_000,
                "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-10",
            ),
        },
        BenchCase {
            name: "lambertian g=60°, adaptive 1e-10, 10000 frames, [sensor]",
            toml: scene(
                "b3s",
                &lambert(60.0),
                10_000,
                &format!("{lambert_adaptive}{sensor}"),
            ),
        },
    ]
}

/// Measured speed of one case.
#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    /// The case's name.
    pub name: String,
    /// Threads of the pool.
    pub threads: usize,
    /// Frames per repeat.
    pub frames: u64,
    /// Median wall time of the repeats \[s\].
    pub median_s: f64,
    /// The fastest and the slowest repeat: the spread of the measurement.
    pub min_s: f64,
    /// The slowest repeat \[s\].
    pub max_s: f64,
    /// Every repeat's wall time, sorted.
    pub times_s: Vec<f64>,
    /// Number of repeats.
    pub repeats: usize,
    /// Frames per second at the median wall time.
    pub frames_per_second: f64,
    /// Radiance evaluations per frame.
    pub evaluations_per_frame: f64,
}

/// Time the sequence for `plan` on a pool of `threads`.
pub fn time_plan(name: &str, plan: &Plan, threads: usize, min_total_s: f64) -> BenchResult {
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => {
            crate::output::term::warn(&format!(
                "error: cannot start {threads} worker threads: {e}"
            ));
            std::process::exit(crate::error::exit::FAILURE);
        }
    };
    let cancel = AtomicBool::new(false);
    let mut times = Vec::new();
    let mut evals = 0;
    let start = Instant::now();
    while times.len() < 3 || (start.elapsed().as_secs_f64() < min_total_s && times.len() < 50) {
        if crate::cancel::requested() && !times.is_empty() {
            break; // a stop: the caller reports it
        }
        let t0 = Instant::now();
        let stats = pool
            .install(|| run_frames::<crate::trajectory::TrajectoryError>(plan, &cancel, |_| Ok(())))
            .expect("benchmark scenes are valid");
        times.push(t0.elapsed().as_secs_f64());
        evals = stats.evaluations;
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    BenchResult {
        name: name.to_string(),
        threads,
        frames: plan.frames.count,
        median_s: median,
        min_s: times[0],
        max_s: times[times.len() - 1],
        times_s: times.clone(),
        repeats: times.len(),
        frames_per_second: plan.frames.count as f64 / median,
        evaluations_per_frame: evals as f64 / plan.frames.count as f64,
    }
}

/// Run every case on one thread and on all available threads, then the sunlit table
/// ([`run_sunlit`], one thread), then the sensor-overhead table ([`run_overhead`], one
/// thread); returns the markdown tables. With the environment variable `LUNACAM_BENCH=sunlit`
/// only the sunlit table is run, with `LUNACAM_BENCH=sensor` only the sensor-overhead table.
pub fn run_all(
    min_total_s: f64,
) -> anyhow::Result<(Vec<BenchResult>, Vec<OverheadResult>, String)> {
    run_all_with_progress(min_total_s, &indicatif::ProgressBar::hidden())
}

/// [`run_all`], advancing `bar` by one per measurement of the sequence cases; with
/// `LUNACAM_BENCH=sunlit` only the sunlit single-pixel scenes (`sunlit:LAW`: those of one law),
/// with `LUNACAM_BENCH=sensor` only the sensor-overhead table.
pub fn run_all_with_progress(
    min_total_s: f64,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<(Vec<BenchResult>, Vec<OverheadResult>, String)> {
    match std::env::var("LUNACAM_BENCH").as_deref() {
        Ok("sunlit") => {
            let (r, md) = run_sunlit(min_total_s);
            return Ok((r, Vec::new(), md));
        }
        // `sunlit:lambertian`: the sunlit scenes of one law
        Ok(v) if v.starts_with("sunlit:") => {
            let (r, md) = run_sunlit_law(min_total_s, Some(&v[7..]));
            return Ok((r, Vec::new(), md));
        }
        Ok("sensor") => {
            let (o, md) = run_overhead(min_total_s, bar)?;
            return Ok((Vec::new(), o, md));
        }
        _ => {}
    }
    let (sunlit, sunlit_md) = run_sunlit(min_total_s);
    let (mut results, md) = run_sequence_cases(min_total_s, bar);
    results.extend(sunlit);
    let (overhead, overhead_md) = run_overhead(min_total_s, bar)?;
    Ok((
        results,
        overhead,
        format!("{md}\n{sunlit_md}\n{overhead_md}"),
    ))
}

/// The sequence cases of [`cases`] on one thread and on all available threads.
fn run_sequence_cases(
    min_total_s: f64,
    bar: &indicatif::ProgressBar,
) -> (Vec<BenchResult>, String) {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let thread_counts = if all > 1 { vec![1, all] } else { vec![1] };
    let cases = cases();
    bar.set_length((cases.len() * thread_counts.len()) as u64);
    let mut results = Vec::new();
    for c in cases {
        let plan = parse_plan(&c.toml, Path::new("<bench>")).expect("benchmark config is valid");
        for &threads in &thread_counts {
            bar.set_message(format!("{}, {threads} thread(s)", c.name));
            results.push(time_plan(c.name, &plan, threads, min_total_s));
            bar.inc(1);
        }
    }
    let md = markdown_sequence(&results);
    (results, md)
}

/// The sequence benchmark as a markdown table: median with min and max (the spread).
pub fn markdown_sequence(results: &[BenchResult]) -> String {
    let mut md = String::from("| scene | threads | frames | repeats | median wall [s] | min [s] | max [s] | frames/s (median) | radiance evaluations/frame |\n|---|---|---|---|---|---|---|---|---|\n");
    for r in results {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.3e} | {:.0} |\n",
            r.name,
            r.threads,
            r.frames,
            r.repeats,
            r.median_s,
            r.min_s,
            r.max_s,
            r.frames_per_second,
            r.evaluations_per_frame
        ));
    }
    md
}

/// The results file of `--export-json` (hyperfine's convention: one object whose `results`
/// list every measurement with its times), with when and where it was measured.
#[derive(Debug, Serialize)]
pub struct BenchExport<'a, R: Serialize> {
    /// The lunacam version that measured (`CARGO_PKG_VERSION`).
    pub lunacam_version: &'static str,
    /// When it was measured, UTC (RFC 3339, seconds).
    pub timestamp_utc: String,
    /// The machine it was measured on.
    pub machine: super::Machine,
    /// `sequence` (frames per second of the centre-pixel driver) or `frames` (full frames).
    pub benchmark: &'static str,
    /// Least total time spent timing each case \[s\].
    pub min_time_s: f64,
    /// Every measurement.
    pub results: &'a [R],
    /// The sensor-overhead pairs (`sequence` only: [`run_overhead`]).
    #[serde(skip_serializing_if = "<[OverheadResult]>::is_empty")]
    pub sensor_overhead: &'a [OverheadResult],
}

/// `lunacam bench`: measure frames per second on the benchmark scenes (one core and all
/// cores) and print a markdown table (docs/performance.md).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Least total time per measurement in seconds, 0 to 600 (more repeats → steadier medians)
    #[arg(long, default_value_t = 2.0, value_parser = super::seconds_in_range::<600>)]
    pub min_time: f64,
    /// Time full frames instead (101² … 2001², uniform and sunlit scenes)
    #[arg(long)]
    pub frames: bool,
    /// Also write the results with every repeat's time, the machine and the time as JSON
    #[arg(long, value_name = "FILE")]
    pub export_json: Option<PathBuf>,
    /// Also write the markdown table (median, min, max) to FILE
    #[arg(long, value_name = "FILE")]
    pub export_markdown: Option<PathBuf>,
    /// Replace existing export files
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors (the export files are still written)
    #[arg(long, short)]
    pub quiet: bool,
}

/// Refuse, before any timing, an export path that could not be written: a folder, a file
/// that exists without `--force`, or a missing parent folder.
fn check_export_path(path: &Path, force: bool) -> Result<(), crate::output::OutputLocationError> {
    let fail = |why: String| Err(crate::output::OutputLocationError(why));
    if path.is_dir() {
        return fail(format!("{} is a directory; name a file", path.display()));
    }
    if path.exists() && !force {
        return fail(format!(
            "{} exists; lunacam never overwrites silently: pass --force to replace it, or name another file",
            path.display()
        ));
    }
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() && !p.is_dir() => fail(format!(
            "the folder {} of {} does not exist; create it or name another file",
            p.display(),
            path.display()
        )),
        _ => Ok(()),
    }
}

/// Run the command; the exit code on success (0).
pub fn execute(args: Args) -> anyhow::Result<i32> {
    use crate::output::file::write_whole;
    // output paths are validated before any work starts
    for p in [&args.export_json, &args.export_markdown]
        .into_iter()
        .flatten()
    {
        check_export_path(p, args.force)?;
    }
    let _cancel = super::cancel_flag();
    let bar = crate::output::term::progress(0, "measurements", !args.quiet);
    let (md, json) = if args.frames {
        let (r, md) =
            run_frame_bench_with_progress(args.min_time, &[101, 201, 501, 1001, 2001], &bar);
        (md, export_json("frames", args.min_time, &r, &[])?)
    } else {
        let (r, o, md) = run_all_with_progress(args.min_time, &bar)?;
        (md, export_json("sequence", args.min_time, &r, &o)?)
    };
    bar.finish_and_clear();
    super::check_interrupt("during the benchmark")?;
    if let Some(p) = &args.export_json {
        write_whole(p, &json, args.force)?;
    }
    if let Some(p) = &args.export_markdown {
        write_whole(p, md.as_bytes(), args.force)?;
    }
    if !args.quiet {
        crate::output::term::print(&md)?;
    }
    Ok(0)
}

/// The `--export-json` bytes of `results`.
fn export_json<R: Serialize>(
    benchmark: &'static str,
    min_time_s: f64,
    results: &[R],
    sensor_overhead: &[OverheadResult],
) -> anyhow::Result<Vec<u8>> {
    let e = BenchExport {
        lunacam_version: env!("CARGO_PKG_VERSION"),
        timestamp_utc: super::timestamp_utc(std::time::SystemTime::now()),
        machine: super::Machine::this(),
        benchmark,
        min_time_s,
        results,
        sensor_overhead,
    };
    let mut bytes = serde_json::to_vec_pretty(&e)?;
    bytes.push(b'\n');
    Ok(bytes)
}
