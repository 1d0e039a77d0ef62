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

/// One sunlit single-pixel scene of the issue-15 table: a/f = 1e-2 (f = 50 mm, 1 mm pixels),
/// phase 30°, frames spread evenly in distance over one regime, one core.
pub struct SunlitCase {
    /// Short name of the scene.
    pub name: String,
    /// Its configuration (TOML).
    pub toml: String,
    /// µs per frame measured on main before the fast path (commit 97e09d3), with
    /// `RAYON_NUM_THREADS=1 LUNACAM_BENCH=sunlit lunacam bench`, fastest of the repeats; None if not measured.
    pub main_us: Option<f64>,
}

/// The transition, plateau and falloff windows for a/f = 1e-2: the plateau ends at
/// d/R = √(1 + 1/(2·10⁻⁴)) = 70.71 and the falloff starts at √(1 + 10⁴) = 100.005.
const SUNLIT_WINDOWS: [(&str, f64, f64, &str); 3] = [
    ("transition", 71.0, 99.9, "linear"),
    ("plateau", 1.001, 70.0, "log"),
    ("falloff", 101.0, 1.0e6, "log"),
];

/// Today's main, µs per frame (see `SunlitCase::main_us`): (law, window, tolerance, µs).
const MAIN_US: &[(&str, &str, f64, f64)] = &[
    ("lambertian", "transition", 1e-10, 436.93),
    ("lambertian", "transition", 1e-12, 592.30),
    ("lambertian", "plateau", 1e-12, 67.70),
    ("lambertian", "falloff", 1e-12, 85.34),
    ("lommel-seeliger", "transition", 1e-10, 1427.99),
    ("lommel-seeliger", "transition", 1e-12, 2520.90),
    ("lommel-seeliger", "plateau", 1e-12, 1322.79),
    ("lommel-seeliger", "falloff", 1e-12, 2856.12),
    ("lunar-lambert", "transition", 1e-10, 1435.42),
    ("lunar-lambert", "transition", 1e-12, 2580.20),
    ("lunar-lambert", "plateau", 1e-12, 1308.51),
    ("lunar-lambert", "falloff", 1e-12, 3171.61),
];

/// The sunlit scenes: every law in the transition at tolerances 1e-10 and 1e-12, and every law
/// on the plateau and in the falloff at 1e-12.
pub fn sunlit_cases() -> Vec<SunlitCase> {
    let radius = 1737.4e3;
    let mut out = Vec::new();
    for law in crate::scene::surface::Surface::SUNLIT_NAMES {
        for (window, lo, hi, spacing) in SUNLIT_WINDOWS {
            let tols: &[f64] = if window == "transition" {
                &[1e-10, 1e-12]
            } else {
                &[1e-12]
            };
            for &tol in tols {
                let count = if window == "transition" { 1000 } else { 2000 };
                let toml = format!(
                    r#"name = "sunlit-bench"
[body]
radius_m = {radius}
[surface]
model = "{law}"
albedo = 0.12
[sun]
irradiance_w_m2 = 1361.0
phase_angle_deg = 30.0
[camera]
focal_length_m = 0.05
pixel_pitch_m = 1.0e-3
[trajectory]
kind = "linear"
start_distance_m = {start}
speed_m_s = 1000.0
[frames]
count = {count}
spacing = "{spacing}"
from_distance_m = {from}
to_distance_m = {to}
[integrator]
method = "adaptive"
tolerance = {tol:e}
"#,
                    start = 1.0005 * radius,
                    from = lo * radius,
                    to = hi * radius,
                );
                let main_us = MAIN_US
                    .iter()
                    .find(|(l, w, t, _)| *l == law && *w == window && *t == tol)
                    .map(|m| m.3);
                out.push(SunlitCase {
                    name: format!(
                        "{law}, {window} (d/R {lo}…{hi}), g=30°, tol {tol:e}, {count} frames"
                    ),
                    toml,
                    main_us,
                });
            }
        }
    }
    out
}

/// The sunlit table on one thread: µs per frame (fastest repeat and median), radiance
/// evaluations per frame (pixel and whole-disk irradiance together) and the speed-up against
/// today's main (`MAIN_US`).
pub fn run_sunlit(min_total_s: f64) -> (Vec<BenchResult>, String) {
    run_sunlit_law(min_total_s, None)
}

/// [`run_sunlit`] for the scenes of one law only (`Some("lambertian")`), or of every law.
pub fn run_sunlit_law(min_total_s: f64, law: Option<&str>) -> (Vec<BenchResult>, String) {
    let mut results = Vec::new();
    let mut md = String::from("| scene | µs/frame (fastest) | µs/frame (median) | radiance evaluations/frame | main µs/frame | speed-up |\n|---|---|---|---|---|---|\n");
    for c in sunlit_cases() {
        if law.is_some_and(|l| !c.name.starts_with(&format!("{l},"))) {
            continue;
        }
        let plan = parse_plan(&c.toml, Path::new("<bench>")).expect("benchmark config is valid");
        let r = time_plan(&c.name, &plan, 1, min_total_s);
        let fastest_us = r.min_s / r.frames as f64 * 1e6;
        let (main, speedup) = match c.main_us {
            Some(m) => (format!("{m:.1}"), format!("{:.0}×", m / fastest_us)),
            None => ("—".into(), "—".into()),
        };
        md.push_str(&format!(
            "| {} | {:.2} | {:.2} | {:.0} | {} | {} |\n",
            r.name,
            fastest_us,
            r.median_s / r.frames as f64 * 1e6,
            r.evaluations_per_frame,
            main,
            speedup
        ));
        results.push(r);
    }
    (results, md)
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

/// One scene of the sensor-overhead table: the same scene without and with `[sensor]`,
/// timed as a whole `lunacam run` (frames, curve.csv, plots, run.json, into a temporary
/// folder) or as the frame sequence alone.
pub struct OverheadCase {
    /// Short name of the scene.
    pub name: &'static str,
    /// Its configuration without `[sensor]` (TOML).
    pub without: String,
    /// The same configuration with the sensor (fixed exposure, no PSF, no motion blur).
    pub with: String,
    /// Whether a whole run is timed (else only [`run_frames`]).
    pub whole_run: bool,
}

/// The shipped lander camera (configs/lander-camera.toml) with `count` frames, with and
/// without its `[sensor]` table.
fn lander_camera(count: u64) -> (String, String) {
    let text = include_str!("../../configs/lander-camera.toml");
    let with = text.replace("count = 400\n", &format!("count = {count}\n"));
    assert!(
        with != text,
        "the lander camera's frame count is where the bench expects it"
    );
    let without = with[..with
        .find("[sensor]")
        .expect("the lander camera has a sensor")]
        .to_string();
    (without, with)
}

/// The scenes of the sensor-overhead table (issue #13: without PSF and motion blur the sensor
/// adds at most 10 % to a run's time): whole runs of the shipped lander camera (at 200 000
/// frames, and at 2000, where the run's fixed part dominates) and of the sequence table's two
/// sensor scenes, and those two scenes' frame sequences alone.
pub fn overhead_cases() -> Vec<OverheadCase> {
    let by_name = |n: &str| {
        cases()
            .into_iter()
            .find(|c| c.name == n)
            .map(|c| c.toml)
            .expect("a scene of the sequence table")
    };
    let (lander_without, lander_with) = lander_camera(200_000);
    let (small_without, small_with) = lander_camera(2000);
    let uniform = "uniform, exact, 100000 frames";
    let sunlit = "lambertian g=60°, adaptive 1e-10, 10000 frames";
    let pair = |n: &str| (by_name(n), by_name(&format!("{n}, [sensor]")));
    let (u0, u1) = pair(uniform);
    let (s0, s1) = pair(sunlit);
    vec![
        OverheadCase {
            name: "lander camera (uniform, exact), 200000 frames",
            without: lander_without,
            with: lander_with,
            whole_run: true,
        },
        // so few frames that the time is mostly the run's fixed part: the plots and run.json
        OverheadCase {
            name: "lander camera (uniform, exact), 2000 frames",
            without: small_without,
            with: small_with,
            whole_run: true,
        },
        OverheadCase {
            name: uniform,
            without: u0.clone(),
            with: u1.clone(),
            whole_run: true,
        },
        OverheadCase {
            name: sunlit,
            without: s0.clone(),
            with: s1.clone(),
            whole_run: true,
        },
        OverheadCase {
            name: uniform,
            without: u0,
            with: u1,
            whole_run: false,
        },
        OverheadCase {
            name: sunlit,
            without: s0,
            with: s1,
            whole_run: false,
        },
    ]
}

/// A measured pair of the sensor-overhead table.
#[derive(Debug, Clone, Serialize)]
pub struct OverheadResult {
    /// The scene.
    pub name: String,
    /// `whole run` or `frames only`.
    pub timed: &'static str,
    /// Threads of the pool.
    pub threads: usize,
    /// Frames per run.
    pub frames: u64,
    /// Every repeat's wall time without the sensor, in the order measured \[s\].
    pub without_s: Vec<f64>,
    /// Every repeat's wall time with the sensor, each measured right after the same index of
    /// `without_s` \[s\].
    pub with_s: Vec<f64>,
    /// Median of the paired ratios with/without, minus 1.
    pub overhead_median: f64,
    /// Fastest with over fastest without, minus 1.
    pub overhead_fastest: f64,
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Wall time of one whole `run` of `plan` into a fresh temporary folder (prepared, run,
/// committed and removed; the removal is not timed).
fn time_whole_run(plan: &Plan, cancel: &AtomicBool) -> anyhow::Result<f64> {
    let tmp = tempfile::tempdir()?;
    let target = tmp.path().join("out");
    let t0 = Instant::now();
    let dir = crate::output::OutputDir::prepare(
        &target,
        "run",
        false,
        true,
        &["curve.csv", "curve.png", "curve.svg", "run.json"],
    )?;
    let report = super::run::run(plan, Some(&dir), cancel, false)?;
    if report.interrupted {
        anyhow::bail!("interrupted");
    }
    dir.commit()?;
    Ok(t0.elapsed().as_secs_f64())
}

/// Time `case` without and with the sensor, alternating (without, with, without, …) so that
/// a change of the machine's load falls on both, at least `min_repeats` pairs and until
/// `min_total_s` has passed (at most 50 pairs).
pub fn time_overhead(
    case: &OverheadCase,
    threads: usize,
    min_total_s: f64,
    min_repeats: usize,
) -> anyhow::Result<OverheadResult> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| anyhow::anyhow!("cannot start {threads} worker threads: {e}"))?;
    let plans = [&case.without, &case.with]
        .map(|t| parse_plan(t, Path::new("<bench>")).expect("benchmark config is valid"));
    let cancel = AtomicBool::new(false);
    let time = |plan: &Plan| -> anyhow::Result<f64> {
        pool.install(|| {
            if case.whole_run {
                time_whole_run(plan, &cancel)
            } else {
                let t0 = Instant::now();
                run_frames::<crate::trajectory::TrajectoryError>(plan, &cancel, |_| Ok(()))?;
                Ok(t0.elapsed().as_secs_f64())
            }
        })
    };
    let (mut without, mut with) = (Vec::new(), Vec::new());
    let start = Instant::now();
    while without.len() < min_repeats
        || (start.elapsed().as_secs_f64() < min_total_s && without.len() < 50)
    {
        if crate::cancel::requested() && !without.is_empty() {
            break; // a stop: the caller reports it
        }
        without.push(time(&plans[0])?);
        with.push(time(&plans[1])?);
    }
    let ratios: Vec<f64> = with.iter().zip(&without).map(|(a, b)| a / b).collect();
    let fastest = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(OverheadResult {
        name: case.name.to_string(),
        timed: if case.whole_run {
            "whole run"
        } else {
            "frames only"
        },
        threads,
        frames: plans[0].frames.count,
        overhead_median: median(&ratios) - 1.0,
        overhead_fastest: fastest(&with) / fastest(&without) - 1.0,
        without_s: without,
        with_s: with,
    })
}

/// The sensor-overhead table on one thread ([`overhead_cases`]); a markdown table.
pub fn run_overhead(
    min_total_s: f64,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<(Vec<OverheadResult>, String)> {
    let cases = overhead_cases();
    bar.set_length(cases.len() as u64);
    let mut results = Vec::new();
    for c in &cases {
        bar.set_message(format!("sensor overhead: {}", c.name));
        results.push(time_overhead(c, 1, min_total_s, 5)?);
        bar.inc(1);
    }
    Ok((results.clone(), markdown_overhead(&results)))
}

/// The sensor-overhead table: median and fastest of the repeats without and with the sensor,
/// and the overhead (the median of the paired ratios, and fastest against fastest).
pub fn markdown_overhead(results: &[OverheadResult]) -> String {
    let mut md = String::from("| scene | timed | threads | frames | pairs | without: median [s] | with: median [s] | without: fastest [s] | with: fastest [s] | sensor overhead (median of pairs) | sensor overhead (fastest) |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    let fastest = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    for r in results {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {:+.1} % | {:+.1} % |\n",
            r.name,
            r.timed,
            r.threads,
            r.frames,
            r.without_s.len(),
            median(&r.without_s),
            median(&r.with_s),
            fastest(&r.without_s),
            fastest(&r.with_s),
            100.0 * r.overhead_median,
            100.0 * r.overhead_fastest,
        ));
    }
    md
}

/// One full-frame benchmark scene: the lecture camera (50 mm, 10 µm pixels) at n×n pixels,
/// at the distance where the Moon's disk has a radius of 0.4·n pixels, so every size shows
/// the same picture: limb and terminator pixels grow as n, all pixels as n². Two more scenes
/// isolate the parts: the Moon inside the centre pixel leaves only the per-pixel overhead, a
/// sunlit Moon filling the frame only smooth-rule pixels.
pub struct FrameCase {
    /// Short name of the scene.
    pub name: &'static str,
    /// The surface (TOML `[surface]` table).
    pub surface: String,
    /// The integrator method.
    pub integrator: &'static str,
    /// The disk's radius in pixels at n×n pixels: `radius_px(n)`.
    pub radius_px: fn(u32) -> f64,
}

/// The frame scenes of docs/performance.md.
pub fn frame_cases() -> Vec<FrameCase> {
    let lambert = |g: f64| {
        format!("[surface]\nmodel = \"lambertian\"\nalbedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = {g}\n")
    };
    vec![
        FrameCase {
            name: "uniform, exact",
            surface: "[surface]\nmodel = \"uniform\"\nradiance_w_m2_sr = 100.0\n".into(),
            integrator: "",
            radius_px: |n| 0.4 * n as f64,
        },
        FrameCase {
            name: "uniform, Moon inside the centre pixel (per-pixel overhead)",
            surface: "[surface]\nmodel = \"uniform\"\nradiance_w_m2_sr = 100.0\n".into(),
            integrator: "",
            radius_px: |_| 0.3,
        },
        FrameCase {
            name: "lambertian g=0°, tolerance 1e-9",
            surface: lambert(0.0),
            integrator: "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-9\n",
            radius_px: |n| 0.4 * n as f64,
        },
        FrameCase {
            name: "lambertian g=0°, Moon filling the frame (smooth-rule cost per pixel)",
            surface: lambert(0.0),
            integrator: "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-9\n",
            radius_px: |n| 10.0 * n as f64,
        },
        FrameCase {
            name: "lambertian g=60°, tolerance 1e-9",
            surface: lambert(60.0),
            integrator: "[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-9\n",
            radius_px: |n| 0.4 * n as f64,
        },
    ]
}

/// The plan of a frame case at n×n pixels, and the distance of the benchmark frame.
pub fn frame_plan(case: &FrameCase, n: u32) -> (Plan, f64) {
    let toml = format!(
        "name = \"frames\"\n[body]\nradius_m = 1737.4e3\n{}[camera]\nfocal_length_m = 0.05\npixel_pitch_m = 1.0e-5\nresolution = [{n}, {n}]\n[trajectory]\nkind = \"linear\"\nstart_distance_m = 1.7384e6\nspeed_m_s = 2400.0\n[frames]\ncount = 1\nstart_s = 1.0\nend_s = 1.0\n{}",
        case.surface, case.integrator
    );
    let plan = parse_plan(&toml, Path::new("<bench>")).expect("benchmark config is valid");
    let rho = (case.radius_px)(n) * 2.0 * plan.camera.half_pitch();
    let d = plan.radius_m * (1.0 + 1.0 / (rho * rho)).sqrt();
    (plan, d)
}

/// Measured cost of one full frame.
#[derive(Debug, Clone, Serialize)]
pub struct FrameBenchResult {
    /// The case's name.
    pub name: String,
    /// Frame size: n×n pixels.
    pub resolution: u32,
    /// Threads of the pool.
    pub threads: usize,
    /// Median wall time of the repeats \[s\].
    pub median_s: f64,
    /// The fastest repeat: the least disturbed by other processes on a shared machine.
    pub min_s: f64,
    /// The slowest repeat.
    pub max_s: f64,
    /// Every repeat's wall time, sorted.
    pub times_s: Vec<f64>,
    /// Number of repeats.
    pub repeats: usize,
    /// The frame's pixel and evaluation counts.
    pub stats: crate::pipeline::render::FrameStats,
}

/// Time one frame of `case` at n×n pixels on a pool of `threads`.
pub fn time_frame(case: &FrameCase, n: u32, threads: usize, min_total_s: f64) -> FrameBenchResult {
    let (plan, d) = frame_plan(case, n);
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => {
            crate::output::term::warn(&format!(
                "error: cannot start {threads} worker threads: {e}"
            ));
            std::process::exit(crate::error::exit::FAILURE);
        }
    };
    let renderer = crate::pipeline::render::FrameRenderer::new(&plan);
    let mut times = Vec::new();
    let mut stats = Default::default();
    let start = Instant::now();
    while times.len() < 3 || (start.elapsed().as_secs_f64() < min_total_s && times.len() < 50) {
        if crate::cancel::requested() && !times.is_empty() {
            break; // a stop: the caller reports it
        }
        let t0 = Instant::now();
        let img = pool.install(|| renderer.frame(d));
        times.push(t0.elapsed().as_secs_f64());
        stats = img.stats;
    }
    times.sort_by(f64::total_cmp);
    FrameBenchResult {
        name: case.name.to_string(),
        resolution: n,
        threads,
        median_s: times[times.len() / 2],
        min_s: times[0],
        max_s: times[times.len() - 1],
        times_s: times.clone(),
        repeats: times.len(),
        stats,
    }
}

/// The frame benchmark: every case at 101² … 2001² on one thread, and at 1001² on all
/// threads; returns a markdown table.
pub fn run_frame_bench(min_total_s: f64, sizes: &[u32]) -> (Vec<FrameBenchResult>, String) {
    run_frame_bench_with_progress(min_total_s, sizes, &indicatif::ProgressBar::hidden())
}

/// [`run_frame_bench`], advancing `bar` by one per measurement.
pub fn run_frame_bench_with_progress(
    min_total_s: f64,
    sizes: &[u32],
    bar: &indicatif::ProgressBar,
) -> (Vec<FrameBenchResult>, String) {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cases = frame_cases();
    let per_case = sizes.len() + usize::from(sizes.contains(&1001) && all > 1);
    bar.set_length((cases.len() * per_case) as u64);
    let mut results = Vec::new();
    for c in cases {
        for &n in sizes {
            bar.set_message(format!("{}, {n}², 1 thread", c.name));
            results.push(time_frame(&c, n, 1, min_total_s));
            bar.inc(1);
            if n == 1001 && all > 1 {
                bar.set_message(format!("{}, {n}², {all} threads", c.name));
                results.push(time_frame(&c, n, all, min_total_s));
                bar.inc(1);
            }
        }
    }
    let md = markdown_frames(&results);
    (results, md)
}

/// The frame benchmark as a markdown table: median with min and max (the spread).
pub fn markdown_frames(results: &[FrameBenchResult]) -> String {
    let mut md = String::from("| scene | pixels | threads | repeats | median s/frame | min s/frame | max s/frame | ns/pixel (min) | quadrature pixels (share) | smooth-rule pixels | radiance evaluations/frame | quadrature evaluations/quadrature pixel |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in results {
        let s = &r.stats;
        let px = s.pixels as f64;
        md.push_str(&format!(
            "| {} | {}² | {} | {} | {:.4} | {:.4} | {:.4} | {:.0} | {} ({:.2}%) | {} | {:.3e} | {:.0} |\n",
            r.name,
            r.resolution,
            r.threads,
            r.repeats,
            r.median_s,
            r.min_s,
            r.max_s,
            r.min_s / px * 1e9,
            s.quadrature,
            100.0 * s.quadrature as f64 / px,
            s.smooth_rule,
            s.evaluations as f64,
            s.quadrature_evaluations as f64 / (s.quadrature as f64).max(1.0),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::sensor::{Exposure, Psf};

    #[test]
    fn each_overhead_pair_is_one_scene_without_and_with_the_issues_sensor() {
        // The pairs must differ only by `[sensor]` (fixed exposure, no PSF, no motion blur),
        // or the overhead would measure something else.
        let cases = overhead_cases();
        assert!(cases.iter().any(|c| c.whole_run) && cases.iter().any(|c| !c.whole_run));
        for c in cases {
            let a = parse_plan(&c.without, Path::new("<bench>")).unwrap();
            let b = parse_plan(&c.with, Path::new("<bench>")).unwrap();
            assert!(a.sensor.is_none(), "{}", c.name);
            let s = b.sensor.unwrap_or_else(|| panic!("{}: no sensor", c.name));
            assert!(
                matches!(s.exposure, Exposure::Fixed { .. }) && s.noise,
                "{}",
                c.name
            );
            assert!(s.psf == Psf::None && !s.motion_blur, "{}", c.name);
            let strip = |p: &Plan| {
                let mut p = p.clone();
                p.sensor = None;
                (
                    p.frames.count,
                    format!("{:?}", (p.surface, p.camera, p.integrator)),
                )
            };
            assert_eq!(strip(&a), strip(&b), "{}", c.name);
        }
    }
}
