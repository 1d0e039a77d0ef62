//! The sensor-overhead table of issue 13 (`LUNACAM_BENCH=sensor`): whole `lunacam run`s and
//! frame sequences without and with `[sensor]`, alternating. Separate from the sequence table:
//! it times pairs and whole runs.

use super::*;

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
    let text = include_str!("../../../configs/lander-camera.toml");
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
    /// How a whole run's curve.csv reached the kernel: by a thread of its own (`own thread`,
    /// more than one core: [`crate::output::csv::writes_in_background`]), or from the run's
    /// thread (`inline`, one core); `—` for the frames alone.
    pub csv_writer: &'static str,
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
    let report = crate::commands::run::run(plan, Some(&dir), cancel, false)?;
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
        csv_writer: match (case.whole_run, crate::output::csv::writes_in_background()) {
            (false, _) => "—",
            (true, true) => "own thread",
            (true, false) => "inline",
        },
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
    let mut md = String::from("| scene | timed | threads | curve.csv writer | frames | pairs | without: median [s] | with: median [s] | without: fastest [s] | with: fastest [s] | sensor overhead (median of pairs) | sensor overhead (fastest) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let fastest = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    for r in results {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {:+.1} % | {:+.1} % |\n",
            r.name,
            r.timed,
            r.threads,
            r.csv_writer,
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
