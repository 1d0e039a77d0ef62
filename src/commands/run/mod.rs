//! The whole `run` / `check` pipeline in one place: plan (checked to keep the camera outside) → frames (streamed to
//! curve.csv and the checks) → plots and run.json → summary.

use crate::camera::regime::Regime;
use crate::config::Plan;
use crate::output::csv::CurveWriter;
use crate::output::frame_sink::{FrameSink, FramesReport};
use crate::output::plot::{self, CurvePlot};
use crate::output::OutputDir;
use crate::pipeline::boundaries::Boundaries;
use crate::pipeline::check::{CheckKind, CheckResult, CheckStatus, Checker, Verify};
use crate::pipeline::sequence::{run_frames_from, FrameRecord, SequenceStats};
use anyhow::{Context, Result};
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Largest number of frames kept for the plots (a stride thins longer runs evenly).
pub const PLOT_POINTS: u64 = 4000;

/// What a run measured, for the terminal summary and run.json.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// The lunacam version that ran (`CARGO_PKG_VERSION`).
    pub lunacam_version: &'static str,
    /// The git revision of the build, where known.
    pub git_revision: Option<String>,
    /// When the run finished, UTC (RFC 3339, seconds).
    pub timestamp_utc: String,
    /// The machine that ran it: cores and CPU model.
    pub machine: super::Machine,
    /// The configuration's name.
    pub name: String,
    /// Path of the configuration file.
    pub config_file: String,
    /// Wall time of the run \[s\].
    pub wall_time_s: f64,
    /// Frames computed.
    pub frames: u64,
    /// Frames per second of wall time.
    pub frames_per_second: f64,
    /// The integrator's label.
    pub integrator: String,
    /// Radiance evaluations spent over all frames.
    pub radiance_evaluations: u64,
    /// Largest integrator error estimate of the centre pixel [W m⁻² sr⁻¹].
    pub max_error_estimate_w_m2_sr: f64,
    /// Largest error estimate relative to the pixel's radiance.
    pub max_relative_error_estimate: f64,
    /// Median integrator error estimate of the centre pixel [W m⁻² sr⁻¹].
    pub median_error_estimate_w_m2_sr: f64,
    /// Distance where the plateau ends \[m\] (closed form).
    pub plateau_end_distance_m: f64,
    /// Distance where the falloff starts \[m\] (closed form).
    pub falloff_start_distance_m: f64,
    /// Time when the plateau ends \[s\] (`null` when the frames never reach it).
    pub plateau_end_time_s: Option<f64>,
    /// Time when the falloff starts \[s\] (`null` when the frames never reach it).
    pub falloff_start_time_s: Option<f64>,
    /// The exact boundaries: distance in closed form, time from the trajectory (`null` when
    /// the frames never reach it).
    pub boundaries: Boundaries,
    /// Which frames the references checked, and what that cost.
    pub verification: VerificationReport,
    /// Frames per regime, by name.
    pub regime_frames: RegimeFrames,
    /// The frame a resumed run continued from (its wall time covers only the rest).
    pub resumed_from_frame: Option<u64>,
    /// Luminous efficacy and its source, when photometry is enabled.
    pub photometry: Option<PhotometryReport>,
    /// The first and the last frame: pixel radiance and what the whole body delivers.
    pub first_frame: Option<FrameSummary>,
    /// The last frame.
    pub last_frame: Option<FrameSummary>,
    /// Whether the run was interrupted before the last frame.
    pub interrupted: bool,
    /// What the trajectory cost and how accurate it was.
    pub trajectory: TrajectoryReport,
    /// Every check and its outcome.
    pub checks: Vec<CheckResult>,
    /// Notes for the reader (e.g. frames that never leave the plateau).
    pub notes: Vec<String>,
    /// Whether every check passed.
    pub all_checks_passed: bool,
    /// The validated plan that ran.
    pub plan: Plan,
    /// The configuration file's text, verbatim.
    pub config_toml: String,
    /// The full frames written (`[outputs] frames`), if any.
    pub frame_files: Option<FramesReport>,
    /// What the camera records (`[sensor]`): photon-transfer constants and the saturation
    /// and SNR distances. Absent without a sensor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor: Option<crate::pipeline::sensor::SensorReport>,
}

/// run.json `verification`: the frames checked against the independent references.
#[derive(Debug, Clone, Serialize)]
pub struct VerificationReport {
    /// "sample" (≥ 8 frames per regime and those beside each boundary) or "all".
    pub mode: Verify,
    /// Frames checked against the references.
    pub frames_verified: u64,
    /// Wall time of the references \[s\] (excluded from the golden hashes with the other wall
    /// times).
    pub wall_time_s: f64,
    /// Checks of each kind that passed, failed, or had nothing to check.
    pub verification_passed: usize,
    /// Verification checks that failed.
    pub verification_failed: usize,
    /// Checks (of any kind) that had nothing to check.
    pub not_applicable: usize,
}

/// How many frames fell in each regime (run.json `regime_frames`; the names are stable).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct RegimeFrames {
    /// Frames in the plateau.
    pub plateau: u64,
    /// Frames in the transition.
    pub transition: u64,
    /// Frames in the falloff.
    pub falloff: u64,
}

impl From<[u64; 3]> for RegimeFrames {
    /// From counts indexed by `Regime as usize` (plateau, transition, falloff).
    fn from(n: [u64; 3]) -> Self {
        RegimeFrames {
            plateau: n[Regime::Plateau as usize],
            transition: n[Regime::Transition as usize],
            falloff: n[Regime::Falloff as usize],
        }
    }
}

/// Photometry of a run, for run.json and the summary.
#[derive(Debug, Clone, Serialize)]
pub struct PhotometryReport {
    /// Where the luminous efficacy comes from, in words.
    pub source: String,
    /// The spectrum it was computed from, if any.
    pub spectrum: Option<crate::photometry::Spectrum>,
    /// K: luminance = K · radiance, illuminance = K · irradiance.
    pub luminous_efficacy_lm_w: f64,
    /// The sun's illuminance at the body, K · E (sunlit surfaces).
    pub sun_illuminance_lux: Option<f64>,
}

impl PhotometryReport {
    /// The run's photometry, or None when photometry is disabled.
    fn new(plan: &Plan) -> Option<PhotometryReport> {
        let p = plan.photometry?;
        Some(PhotometryReport {
            source: p.description(),
            spectrum: p.spectrum,
            luminous_efficacy_lm_w: p.luminous_efficacy_lm_w,
            sun_illuminance_lux: plan
                .sun
                .map(|s| s.irradiance_w_m2 * p.luminous_efficacy_lm_w),
        })
    }
}

/// One frame's headline numbers.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct FrameSummary {
    /// Frame index.
    pub frame: u64,
    /// Time of the frame \[s\].
    pub time_s: f64,
    /// Camera distance from the body's centre \[m\].
    pub distance_m: f64,
    /// Centre pixel radiance [W m⁻² sr⁻¹].
    pub radiance_w_m2_sr: f64,
    /// Irradiance the whole body delivers at the camera [W m⁻²].
    pub body_irradiance_w_m2: f64,
    /// Centre pixel luminance [cd m⁻²] (with photometry).
    pub luminance_cd_m2: Option<f64>,
    /// Illuminance the whole body delivers at the camera \[lx\] (with photometry).
    pub body_illuminance_lux: Option<f64>,
}

impl FrameSummary {
    /// One frame's headline numbers; photometric values when `efficacy_lm_w` is given [lm W⁻¹].
    fn new(r: &FrameRecord, efficacy_lm_w: Option<f64>) -> FrameSummary {
        FrameSummary {
            frame: r.frame,
            time_s: r.time_s,
            distance_m: r.distance_m,
            radiance_w_m2_sr: r.pixel.value,
            body_irradiance_w_m2: r.body_irradiance.value,
            luminance_cd_m2: efficacy_lm_w.map(|k| k * r.pixel.value),
            body_illuminance_lux: efficacy_lm_w.map(|k| k * r.body_irradiance.value),
        }
    }
}

/// What the trajectory cost and how accurate it was (run.json `trajectory`).
#[derive(Debug, Clone, Serialize)]
pub struct TrajectoryReport {
    /// "linear" or "ballistic".
    pub kind: &'static str,
    /// Ballistic: Dormand–Prince steps accepted by the error test.
    pub accepted_steps: Option<u64>,
    /// Ballistic: attempts rejected.
    pub rejected_steps: Option<u64>,
    /// Ballistic: right-hand-side evaluations.
    pub function_evaluations: Option<u64>,
    /// Ballistic: the largest local error estimate of an accepted step relative to the
    /// solution (the controller keeps it ≤ `tolerance`).
    pub max_local_error_rel: Option<f64>,
    /// Ballistic: the same in controller units (≤ 1).
    pub max_error_norm: Option<f64>,
    /// Ballistic: when a sub-escape start falls back onto the surface (closed form), s.
    pub impact_time_s: Option<f64>,
    /// Whether the sequence ended at the surface (`stop_at_impact = true`) before its last
    /// planned frame.
    pub stopped_at_impact: bool,
    /// Frames the schedule asked for (more than `frames` when stopped at impact).
    pub frames_planned: u64,
}

impl TrajectoryReport {
    fn new(plan: &Plan, stats: &SequenceStats) -> TrajectoryReport {
        let ballistic = stats.trajectory;
        let predicted = match plan.trajectory {
            crate::trajectory::TrajectoryPlan::Ballistic {
                start_distance_m,
                speed_m_s,
                gm_m3_s2,
                tolerance,
                ..
            } => crate::trajectory::ballistic::Ballistic::predicted_impact_time_s(
                &crate::trajectory::ballistic::BallisticParams {
                    gm_m3_s2,
                    start_distance_m,
                    speed_m_s,
                    surface_radius_m: plan.radius_m,
                    rtol: tolerance,
                    atol_m: tolerance * plan.radius_m * 1e-3,
                },
            ),
            _ => None,
        };
        TrajectoryReport {
            kind: match plan.trajectory {
                crate::trajectory::TrajectoryPlan::Linear { .. } => "linear",
                crate::trajectory::TrajectoryPlan::Ballistic { .. } => "ballistic",
            },
            accepted_steps: ballistic.map(|b| b.accepted_steps),
            rejected_steps: ballistic.map(|b| b.rejected_steps),
            function_evaluations: ballistic.map(|b| b.function_evaluations),
            max_local_error_rel: ballistic.map(|b| b.max_local_error_rel),
            max_error_norm: ballistic.map(|b| b.max_error_norm),
            impact_time_s: stats.stopped_at_impact_s.or(predicted),
            stopped_at_impact: stats.stopped_at_impact_s.is_some(),
            frames_planned: plan.frames.count,
        }
    }
}

/// The frames kept for the plot.
#[derive(Default)]
struct PlotSample {
    distance: Vec<f64>,
    time: Vec<f64>,
    value: Vec<f64>,
    exact: Vec<f64>,
    regime: Vec<Regime>,
    /// With a sensor: (dn, dn_mean, σ in DN) per sampled frame.
    sensor: Vec<(f64, f64, f64)>,
}

fn git_revision() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Everything a run learns from its frames, fed one frame at a time (also when a resumed
/// run replays the frames already written).
struct Observer<'a> {
    plan: &'a Plan,
    checker: Checker<'a>,
    stride: u64,
    sample: PlotSample,
    regime_frames: [u64; 3],
    prev: Option<FrameRecord>,
    first: Option<FrameRecord>,
}

impl<'a> Observer<'a> {
    fn new(plan: &'a Plan, verify: Verify) -> Self {
        Observer {
            plan,
            checker: Checker::with_verify(plan, verify),
            stride: plan.frames.count.div_ceil(PLOT_POINTS).max(1),
            sample: PlotSample::default(),
            regime_frames: [0; 3],
            prev: None,
            first: None,
        }
    }

    fn observe(&mut self, r: &FrameRecord) {
        self.checker.observe(r);
        self.regime_frames[r.regime as usize] += 1;
        self.prev = Some(*r);
        self.first.get_or_insert(*r);
        if r.frame % self.stride == 0 || r.frame + 1 == self.plan.frames.count {
            self.sample.distance.push(r.distance_m);
            self.sample.time.push(r.time_s);
            self.sample.value.push(r.pixel.value);
            self.sample.exact.push(r.exact.unwrap_or(f64::NAN));
            self.sample.regime.push(r.regime);
            if let (Some(sr), Some(sp)) = (&r.sensor, &self.plan.sensor) {
                self.sample.sensor.push((
                    sr.dn,
                    sr.expected.dn_mean,
                    sr.expected.noise_e / sp.gain_e_per_dn,
                ));
            }
        }
    }
}

/// FNV-1a 64-bit hash of the configuration text: ties a partial run to its config.
fn config_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// What an interrupted run records in its staging folder before its first row.
fn resume_info(plan: &Plan, force: bool) -> serde_json::Value {
    serde_json::json!({
        "config_file": plan.source.display().to_string(),
        "config_hash": config_hash(&plan.source_text),
        "config_toml": plan.source_text,
        "force": force,
    })
}

/// A refusal to continue an interrupted run (exit 2); its staged frames are kept.
fn cannot_resume(out: &OutputDir, why: String) -> anyhow::Error {
    crate::output::OutputLocationError(format!(
        "--resume: {why}; the interrupted run's frames are kept in {}: undo the change and resume, or pass --force without --resume to discard them and start afresh",
        out.staging().display()
    ))
    .into()
}

/// The dotted keys whose values differ between two TOML documents (comments, spacing and
/// key order do not count).
pub fn changed_keys(old: &str, new: &str) -> Option<Vec<String>> {
    fn walk(prefix: &str, a: Option<&toml::Value>, b: Option<&toml::Value>, out: &mut Vec<String>) {
        match (a, b) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                for k in keys {
                    let p = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&p, x.get(k), y.get(k), out);
                }
            }
            (a, b) if a == b => {}
            _ => out.push(prefix.to_string()),
        }
    }
    let a: toml::Table = old.parse().ok()?;
    let b: toml::Table = new.parse().ok()?;
    let mut out = Vec::new();
    walk(
        "",
        Some(&toml::Value::Table(a)),
        Some(&toml::Value::Table(b)),
        &mut out,
    );
    Some(out)
}

/// Check that the interrupted run in `out` ran this configuration: the same text, or one
/// that differs only in comments and layout.
fn check_same_config(plan: &Plan, out: &OutputDir) -> Result<()> {
    let resume_path = out.staged(crate::output::RESUME_FILE);
    let info: serde_json::Value = std::fs::read_to_string(&resume_path)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        .map_err(|e| {
            cannot_resume(
                out,
                format!(
                    "{} is unreadable ({e}), so the configuration of the interrupted run is unknown",
                    resume_path.display()
                ),
            )
        })?;
    if info["config_hash"].as_str() == Some(config_hash(&plan.source_text).as_str()) {
        return Ok(());
    }
    match info["config_toml"]
        .as_str()
        .and_then(|old| changed_keys(old, &plan.source_text))
    {
        Some(keys) if keys.is_empty() => Ok(()), // comments or layout only
        Some(keys) => {
            let shown: Vec<String> = keys.iter().take(8).map(|k| format!("`{k}`")).collect();
            let more = if keys.len() > 8 {
                format!(" and {} more", keys.len() - 8)
            } else {
                String::new()
            };
            Err(cannot_resume(
                out,
                format!(
                    "the configuration changed since the interrupted run ({} {}{more}), so its frames cannot be continued",
                    if keys.len() == 1 { "key" } else { "keys" },
                    shown.join(", ")
                ),
            ))
        }
        None => Err(cannot_resume(
            out,
            "the configuration changed since the interrupted run (its hash differs), so its frames cannot be continued".into(),
        )),
    }
}

/// Replay the complete rows of an interrupted run's curve.csv into `obs`, cut off a
/// half-written last row (or header), and return the number of frames already done.
fn replay_partial(
    plan: &Plan,
    out: &OutputDir,
    obs: &mut Observer,
    mut replayed: impl FnMut(&FrameRecord) -> Result<()>,
) -> Result<u64> {
    check_same_config(plan, out)?;
    out.remove_partial_files()?;
    let path = out.staged("curve.csv");
    let expected = crate::output::csv::curve_columns(crate::output::csv::CurveColumns {
        exact: plan.surface.uniform_radiance().is_some(),
        efficacy_lm_w: plan.photometry.map(|p| p.luminous_efficacy_lm_w),
        sensor: plan.sensor.is_some(),
    })
    .join(",")
        + "\n";
    let text = match std::fs::read(&path) {
        Ok(b) => String::from_utf8_lossy(&b).into_owned(),
        // killed before its first byte: the frames (if any) are still there, the rows not
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    if !text.starts_with(&expected) {
        if expected.starts_with(text.as_str()) {
            // no header, or one cut off by the interruption: start the rows afresh
            out.write("curve.csv", expected.as_bytes())?;
            return Ok(0);
        }
        return Err(cannot_resume(
            out,
            format!(
                "{} does not start with the header this configuration writes, so its rows cannot be read back",
                path.display()
            ),
        ));
    }
    let header: Vec<&str> = expected.trim_end().split(',').collect();
    let mut kept = expected.len();
    let mut done = 0u64;
    for line in text[expected.len()..].split_inclusive('\n') {
        if !line.ends_with('\n') {
            break; // a row cut off by the interruption
        }
        match crate::output::csv::parse_row(&header, line.trim_end(), plan.integrator.tolerance) {
            Some(r) if r.frame == done => {
                obs.observe(&r);
                replayed(&r)?;
                done += 1;
                kept += line.len();
            }
            _ => break,
        }
    }
    let f = std::fs::OpenOptions::new().write(true).open(&path)?;
    f.set_len(kept as u64)?;
    Ok(done)
}

/// Run the plan; with `out` the results are written there, without it only checked.
pub fn run(
    plan: &Plan,
    out: Option<&OutputDir>,
    cancel: &AtomicBool,
    progress: bool,
) -> Result<RunReport> {
    run_with(plan, out, cancel, progress, false, Verify::Sample)
}

/// As [`run`]; with `resume`, continue the interrupted run whose partial results are in
/// `out`'s staging folder.
pub fn run_resumable(
    plan: &Plan,
    out: Option<&OutputDir>,
    cancel: &AtomicBool,
    progress: bool,
    resume: bool,
) -> Result<RunReport> {
    run_with(plan, out, cancel, progress, resume, Verify::Sample)
}

/// As [`run_resumable`], with the frames `verify` names checked against the references.
pub fn run_with(
    plan: &Plan,
    out: Option<&OutputDir>,
    cancel: &AtomicBool,
    progress: bool,
    resume: bool,
    verify: Verify,
) -> Result<RunReport> {
    let start = Instant::now();
    let with_exact = plan.surface.uniform_radiance().is_some();
    let efficacy = plan.photometry.map(|p| p.luminous_efficacy_lm_w);
    let columns = crate::output::csv::CurveColumns {
        exact: with_exact,
        efficacy_lm_w: efficacy,
        sensor: plan.sensor.is_some(),
    };
    let mut obs = Observer::new(plan, verify);
    let mut first = 0;
    // full frames only when asked for and written somewhere
    let mut frame_sink = out.and_then(|_| FrameSink::new(plan));
    if let (Some(o), false) = (out, resume) {
        // written first, so that an interruption at any point leaves a resumable folder
        o.write_atomic(
            crate::output::RESUME_FILE,
            serde_json::to_string_pretty(&resume_info(plan, o.force()))?.as_bytes(),
        )?;
    }
    let mut writer = match out {
        Some(o) if resume => {
            // frames an interruption left unrendered are rendered as their rows replay
            first = replay_partial(plan, o, &mut obs, |r| match frame_sink.as_mut() {
                Some(fs) => fs.observe(r, o),
                None => Ok(()),
            })?;
            let f = std::fs::OpenOptions::new()
                .append(true)
                .open(o.staged("curve.csv"))?;
            Some(CurveWriter::append(f, columns))
        }
        Some(o) => Some(CurveWriter::new(
            std::fs::File::create(o.staged("curve.csv")).context("creating curve.csv")?,
            columns,
        )?),
        None => None,
    };
    if let (Some(o), true) = (out, resume) {
        // the configuration text now in use (it may differ in comments from the first run's)
        o.write_atomic(
            crate::output::RESUME_FILE,
            serde_json::to_string_pretty(&resume_info(plan, o.force()))?.as_bytes(),
        )?;
    }
    let bar = crate::output::term::progress(plan.frames.count, "frames", progress);
    bar.set_position(first);
    let mut stats: SequenceStats = run_frames_from::<anyhow::Error>(plan, first, cancel, |r| {
        if let Some(w) = writer.as_mut() {
            w.write(r).context("writing curve.csv")?;
        }
        obs.observe(r);
        if let (Some(fs), Some(o)) = (frame_sink.as_mut(), out) {
            // an interrupt skips the remaining renders (a resumed run renders them); the
            // sequence stops at its next chunk
            if !cancel.load(Ordering::Relaxed) && !crate::cancel::requested() {
                fs.observe(r, o)?;
            }
        }
        if r.frame % 64 == 0 || frame_sink.is_some() {
            bar.set_position(r.frame + 1);
        }
        Ok(())
    })?;
    stats.frames += first;
    bar.finish_and_clear();
    if let Some(w) = writer {
        w.finish().context("writing curve.csv")?;
    }
    let mut checks = obs.checker.finish();
    let checker = &obs.checker;
    let mut notes = checker.notes();
    if let Some(t) = stats.stopped_at_impact_s {
        notes.push(format!(
            "the camera reaches the surface at t = {t:.9e} s: the sequence stops there after {} of {} frames (stop_at_impact = true)",
            stats.frames, plan.frames.count
        ));
    }
    let trajectory = TrajectoryReport::new(plan, &stats);
    let frame_files = frame_sink.map(|fs| {
        let (report, mut check) = fs.finish();
        // the frame's centre pixel is the curve's evaluator's value by construction
        check.kind = CheckKind::Identity;
        check.status = if check.passed {
            CheckStatus::Pass
        } else {
            CheckStatus::Fail
        };
        checks.push(check);
        report
    });
    let wall = start.elapsed().as_secs_f64();
    let all_passed = checks.iter().all(|c| c.passed) && !stats.interrupted;
    let boundaries = checker.boundaries();
    let count = |kind: CheckKind, status: CheckStatus| {
        checks
            .iter()
            .filter(|c| c.kind == kind && c.status == status)
            .count()
    };
    let verification = VerificationReport {
        mode: checker.verify_mode(),
        frames_verified: checker.frames_verified(),
        wall_time_s: checker.verify_seconds(),
        verification_passed: count(CheckKind::Verification, CheckStatus::Pass),
        verification_failed: count(CheckKind::Verification, CheckStatus::Fail),
        not_applicable: checks
            .iter()
            .filter(|c| c.status == CheckStatus::NotApplicable)
            .count(),
    };
    let report = RunReport {
        lunacam_version: env!("CARGO_PKG_VERSION"),
        git_revision: git_revision(),
        timestamp_utc: super::timestamp_utc(std::time::SystemTime::now()),
        machine: super::Machine::this(),
        name: plan.name.clone(),
        config_file: plan.source.display().to_string(),
        wall_time_s: wall,
        frames: stats.frames,
        frames_per_second: stats.frames as f64 / wall.max(1e-9),
        integrator: plan
            .integrator
            .label(plan.surface.uniform_radiance().is_some()),
        radiance_evaluations: stats.evaluations,
        max_error_estimate_w_m2_sr: checker.max_error_estimate,
        max_relative_error_estimate: checker.max_rel_error_estimate,
        median_error_estimate_w_m2_sr: checker.median_error_estimate(),
        plateau_end_distance_m: checker.plateau_end_distance_m(),
        falloff_start_distance_m: checker.falloff_start_distance_m(),
        plateau_end_time_s: boundaries.plateau_end.map(|b| b.time_s),
        falloff_start_time_s: boundaries.falloff_start.map(|b| b.time_s),
        boundaries,
        verification,
        regime_frames: obs.regime_frames.into(),
        resumed_from_frame: (first > 0).then_some(first),
        photometry: PhotometryReport::new(plan),
        first_frame: obs.first.map(|r| FrameSummary::new(&r, efficacy)),
        last_frame: obs.prev.map(|r| FrameSummary::new(&r, efficacy)),
        interrupted: stats.interrupted,
        trajectory,
        checks,
        notes,
        all_checks_passed: all_passed,
        plan: plan.clone(),
        config_toml: plan.source_text.clone(),
        frame_files,
        sensor: crate::pipeline::sensor::SensorEvaluator::new(plan).map(|s| {
            let (a, b) = (
                obs.first.map_or(plan.radius_m, |r| r.distance_m),
                obs.prev.map_or(plan.radius_m, |r| r.distance_m),
            );
            s.report(
                &crate::pipeline::evaluator::PixelEvaluator::new(plan),
                a.min(b),
                a.max(b),
            )
        }),
    };
    if let (Some(o), false) = (out, report.interrupted) {
        // resume.json stays until the commit (which leaves it out): a run stopped between
        // here and the commit is still resumable
        write_plots(plan, &report, &obs.sample, o)?;
        o.write(
            "run.json",
            serde_json::to_string_pretty(&report)?.as_bytes(),
        )?;
    }
    Ok(report)
}

fn write_plots(plan: &Plan, report: &RunReport, s: &PlotSample, out: &OutputDir) -> Result<()> {
    let exact = if plan.surface.uniform_radiance().is_some() {
        Some(s.exact.as_slice())
    } else {
        None
    };
    let surface = match plan.surface.uniform_radiance() {
        Some(radiance_w_m2_sr) => {
            format!(
                "uniform Moon, L₀ = {} W m⁻² sr⁻¹",
                crate::numeric::fmt::human(radiance_w_m2_sr)
            )
        }
        None => format!(
            "{} Moon, phase {}°",
            plan.surface.name(),
            plan.sun.map_or(0.0, |s| s.phase_angle_deg)
        ),
    };
    let dn: Vec<f64> = s.sensor.iter().map(|x| x.0).collect();
    let mean: Vec<f64> = s.sensor.iter().map(|x| x.1).collect();
    let sigma: Vec<f64> = s.sensor.iter().map(|x| x.2).collect();
    let series = match (&plan.sensor, &report.sensor) {
        (Some(sp), Some(sr)) => {
            let floor = sr
                .photon_transfer
                .noise_floor_e
                .unwrap_or_else(|| sp.noise_floor_var_e2(0.0).sqrt());
            Some(plot::DnSeries {
                dn: &dn,
                dn_mean: &mean,
                sigma_dn: &sigma,
                full_scale_dn: sp.full_scale_dn(),
                noise_floor_dn: sp.bias_dn as f64 + floor / sp.gain_e_per_dn,
                saturation_distance_m: sr.limits.saturation_distance_m,
                snr1_distance_m: sr.limits.snr1_distance_m,
            })
        }
        _ => None,
    };
    let p = CurvePlot {
        title: format!(
            "{}: {}, {} weighting",
            plan.name,
            surface,
            plan.camera.weighting.as_str()
        ),
        subtitle: format!(
            "f = {} mm, pixel pitch = {} µm, R = {} km — {}",
            plan.camera.focal_length_m * 1e3,
            plan.camera.pixel_pitch_m * 1e6,
            plan.radius_m / 1e3,
            report.integrator
        ),
        distance_m: &s.distance,
        time_s: &s.time,
        value: &s.value,
        exact,
        regime: &s.regime,
        radius_m: plan.radius_m,
        plateau_end_distance_m: report.plateau_end_distance_m,
        falloff_start_distance_m: report.falloff_start_distance_m,
        // shorter above a DN panel, where the panel is lower (the title names the pixel)
        value_label: if series.is_some() {
            "radiance [W m⁻² sr⁻¹]".into()
        } else {
            "centre-pixel radiance [W m⁻² sr⁻¹]".into()
        },
        secondary: plan
            .photometry
            .map(|p| ("luminance [cd m⁻²]".to_string(), p.luminous_efficacy_lm_w)),
        altitude_axis: plan.outputs.x_axis.altitude(
            s.distance.iter().copied().fold(f64::INFINITY, f64::min),
            plan.radius_m,
        ),
        plateau_inset: plan.sun.is_some(),
        sensor: series,
    };
    out.write("curve.png", &plot::curve_png(&p, 1600, 1000)?)?;
    if let Some(series) = series {
        let sp_plot = plot::SensorPlot {
            title: format!("{}: what the camera records", plan.name),
            distance_m: &s.distance,
            dn: series,
        };
        out.write("sensor.png", &plot::sensor_png(&sp_plot, 1600, 1000)?)?;
    }
    out.write("curve.svg", plot::curve_svg(&p, 1600, 1000)?.as_bytes())?;
    Ok(())
}

/// The run header, printed before the work: the scene, the camera, the regimes' distances
/// (known from the plan alone) and the cost the run is about to spend.
pub fn header(plan: &Plan) -> String {
    let p = plan;
    let checker = Checker::new(plan);
    let surface = match p.sun {
        Some(sun) => format!("{}, phase {}°", p.surface.describe(), sun.phase_angle_deg),
        None => p.surface.describe(),
    };
    let mut s = format!("lunacam {} — {}\n", env!("CARGO_PKG_VERSION"), p.name);
    s.push_str(&format!(
        "  scene     sphere R = {} m; {surface}\n  camera    f = {} m, pitch = {} m (a/f = {:.3e}), {} weighting\n",
        p.radius_m,
        p.camera.focal_length_m,
        p.camera.pixel_pitch_m,
        p.camera.half_pitch(),
        p.camera.weighting.as_str()
    ));
    let (d1, d2) = (
        checker.plateau_end_distance_m(),
        checker.falloff_start_distance_m(),
    );
    s.push_str(&format!(
        "  regimes   plateau    d ≤ {d1:.6e} m (d/R ≤ {:.6e})\n            transition between\n            falloff    d ≥ {d2:.6e} m (d/R ≥ {:.6e})\n",
        d1 / p.radius_m,
        d2 / p.radius_m
    ));
    let full = p.outputs.kept_frames(p.frames.count);
    let full_frames = if full > 0 {
        let [w, h] = p.camera.resolution;
        format!(" and {full} full frames of {w}×{h} pixels")
    } else {
        String::new()
    };
    let est = estimate(plan);
    let seconds = est.frames_s + est.full_frames_s.unwrap_or(0.0);
    s.push_str(&format!(
        "  cost      estimated {} ({} centre-pixel frames{full_frames}, integrator {}; from timing {} sample frames{} on {} threads)\n",
        human_seconds(seconds),
        p.frames.count,
        p.integrator.label(p.surface.uniform_radiance().is_some()),
        est.sampled,
        if est.full_frames_s.is_some() {
            " and a window of a full frame"
        } else {
            ""
        },
        rayon::current_num_threads()
    ));
    s
}

/// What the header says the run will cost: from timing a few of its frames before the work.
struct Estimate {
    /// Frames timed.
    sampled: u64,
    /// The centre-pixel frames \[s\] (the sequence runs them in parallel).
    frames_s: f64,
    /// The full frames, when asked for \[s\].
    full_frames_s: Option<f64>,
}

/// A quick calibration: the frames spread evenly over the schedule (at most 12) timed one by
/// one, their mean cost times the frame count over the threads; with full frames, a window
/// of up to 24×24 pixels around the centre (where the limb is) rendered at the first, middle
/// and last kept frame, per pixel times every pixel of every kept frame. An estimate: the
/// checks, the references and the writing are not in it.
fn estimate(plan: &Plan) -> Estimate {
    use crate::pipeline::evaluator::PixelEvaluator;
    let n = plan.frames.count;
    let eval = PixelEvaluator::new(plan);
    let Ok(mut traj) = crate::trajectory::Trajectory::new(&plan.trajectory, plan.radius_m) else {
        return Estimate {
            sampled: 0,
            frames_s: 0.0,
            full_frames_s: None,
        };
    };
    let k = n.min(12);
    let picks: Vec<u64> = (0..k).map(|j| j * (n - 1) / (k - 1).max(1)).collect();
    let sampled: Vec<(u64, f64, f64)> = picks
        .iter()
        .filter_map(|&i| {
            plan.frames
                .position(&mut traj, i)
                .ok()
                .map(|p| (i, p.0, p.1))
        })
        .collect();
    let sensor = crate::pipeline::sensor::SensorEvaluator::new(plan);
    let start = Instant::now();
    for &(i, t, d) in &sampled {
        // what the sequence does for a frame
        let v = eval.view(d);
        let pixel = eval.pixel(&v);
        let body = eval.body_irradiance(&v);
        let rec = sensor
            .as_ref()
            .map(|s| s.record(&eval, i, t, d, pixel.value));
        std::hint::black_box((pixel, body, rec));
    }
    let positions: Vec<f64> = sampled.iter().map(|p| p.2).collect();
    let per_frame = start.elapsed().as_secs_f64() / positions.len().max(1) as f64;
    let threads = rayon::current_num_threads().max(1) as f64;
    let full = plan.outputs.kept_frames(n);
    let full_frames_s = (full > 0 && !positions.is_empty()).then(|| {
        let renderer = crate::pipeline::render::FrameRenderer::new(plan);
        let [w, h] = plan.camera.resolution;
        let (ww, wh) = (w.min(24), h.min(24));
        let grid = crate::pipeline::render::Grid::camera_window(
            &plan.camera,
            (w - ww) / 2,
            (h - wh) / 2,
            ww,
            wh,
        );
        let at = [0, positions.len() / 2, positions.len() - 1];
        let start = Instant::now();
        for &j in &at {
            std::hint::black_box(renderer.grid(positions[j], &grid));
        }
        let per_pixel = start.elapsed().as_secs_f64() / (at.len() as f64 * f64::from(ww * wh));
        per_pixel * full as f64 * f64::from(w) * f64::from(h)
    });
    Estimate {
        sampled: positions.len() as u64,
        frames_s: per_frame * n as f64 / threads,
        full_frames_s,
    }
}

/// A duration for people: "under a second", "3 s", "2.5 min", "1.2 h".
fn human_seconds(s: f64) -> String {
    if s < 1.0 {
        "under a second".into()
    } else if s < 100.0 {
        format!("about {s:.0} s")
    } else if s < 6000.0 {
        format!("about {:.1} min", s / 60.0)
    } else {
        format!("about {:.1} h", s / 3600.0)
    }
}

/// The terminal summary of a run, printed after the work (below [`header`]).
pub fn summary(report: &RunReport, written: Option<&std::path::Path>) -> String {
    let mut s = String::new();
    // a boundary the frames do not cross is said in words, not "ends at not reached"
    let rf = report.regime_frames;
    let at = |x: Option<f64>, verb: &str, within: bool| match (x, within) {
        (Some(t), _) => format!("; {verb} at t = {t:.15e} s (exact)"),
        (None, true) if verb == "ends" => "; it lasts past the last frame".to_string(),
        (None, false) if verb == "ends" => "; the frames start beyond it".to_string(),
        (None, true) => "; it holds from the first frame".to_string(),
        (None, false) => "; the frames end before it".to_string(),
    };
    s.push_str(&format!(
        "  frames    plateau    {}{}\n",
        report.regime_frames.plateau,
        at(report.plateau_end_time_s, "ends", rf.plateau > 0)
    ));
    s.push_str(&format!(
        "            transition {}\n            falloff    {}{}\n",
        report.regime_frames.transition,
        report.regime_frames.falloff,
        at(report.falloff_start_time_s, "starts", rf.falloff > 0)
    ));
    s.push_str(&format!(
        "  integrator {}: largest error estimate {:.3e} W m⁻² sr⁻¹ (relative {:.1e}), median {:.3e}\n",
        report.integrator,
        report.max_error_estimate_w_m2_sr,
        report.max_relative_error_estimate,
        report.median_error_estimate_w_m2_sr
    ));
    if let Some(ph) = &report.photometry {
        s.push_str(&format!(
            "  photometry {}: luminous efficacy K = {:.3} lm/W{}\n",
            ph.source,
            ph.luminous_efficacy_lm_w,
            ph.sun_illuminance_lux
                .map(|l| format!("; the sun gives {l:.5e} lx at the body"))
                .unwrap_or_default()
        ));
    }
    for (which, f) in [("first", &report.first_frame), ("last", &report.last_frame)] {
        if let Some(f) = f {
            let lum = |x: Option<f64>, unit: &str| {
                x.map(|v| format!(" ({v:.5e} {unit})")).unwrap_or_default()
            };
            s.push_str(&format!(
                "  {which:<5}     d = {:.6e} m: pixel {:.5e} W m⁻² sr⁻¹{}; whole body {:.5e} W m⁻²{}\n",
                f.distance_m,
                f.radiance_w_m2_sr,
                lum(f.luminance_cd_m2, "cd m⁻²"),
                f.body_irradiance_w_m2,
                lum(f.body_illuminance_lux, "lx"),
            ));
        }
    }
    if let Some(sr) = &report.sensor {
        let d = |x: Option<f64>| x.map_or("not reached".to_string(), |v| format!("{v:.4e} m"));
        s.push_str(&format!(
            "  sensor    {:.4e} e⁻/s per W m⁻² sr⁻¹, full scale {} DN; saturated until {}, SNR = 10 at {}, SNR = 1 at {} ({})\n",
            sr.photon_transfer.electrons_per_s_per_w_m2_sr,
            sr.photon_transfer.full_scale_dn,
            d(sr.limits.saturation_distance_m),
            d(sr.limits.snr10_distance_m),
            d(sr.limits.snr1_distance_m),
            sr.limits.method
        ));
    }
    if let (Some(steps), Some(err)) = (
        report.trajectory.accepted_steps,
        report.trajectory.max_local_error_rel,
    ) {
        s.push_str(&format!(
            "  trajectory ballistic, Dormand–Prince 5(4): {steps} steps ({} rejected, {} evaluations), largest local error estimate {err:.1e} relative\n",
            report.trajectory.rejected_steps.unwrap_or(0),
            report.trajectory.function_evaluations.unwrap_or(0)
        ));
    }
    for (kind, title) in [
        (
            CheckKind::Verification,
            "checks    (against independent references)",
        ),
        (CheckKind::Status, "status"),
        (
            CheckKind::Property,
            "properties (physical laws, not verification)",
        ),
        (
            CheckKind::Identity,
            "identities (hold by construction, not counted as verification)",
        ),
    ] {
        let group: Vec<&CheckResult> = report.checks.iter().filter(|c| c.kind == kind).collect();
        if group.is_empty() {
            continue;
        }
        s.push_str(&format!("  {title}\n"));
        for c in group {
            s.push_str(&format!(
                "    {:<4} {:<26} {}\n",
                c.status.as_str(),
                c.name,
                c.detail
            ));
            if kind == CheckKind::Verification && c.status != CheckStatus::NotApplicable {
                s.push_str(&format!(
                    "         {:<26} reference: {}; allowance: {}\n",
                    "", c.reference, c.allowance
                ));
            }
        }
    }
    let v = &report.verification;
    s.push_str(&format!(
        "  verified  {} verification check(s) passed, {} failed, {} n/a; {} frame(s) against the references ({}) in {:.3} s\n",
        v.verification_passed,
        v.verification_failed,
        v.not_applicable,
        v.frames_verified,
        match v.mode {
            Verify::All => "every frame",
            Verify::Sample => "sampled; --verify all checks every frame",
        },
        v.wall_time_s
    ));
    for n in &report.notes {
        s.push_str(&format!("  note      {n}\n"));
    }
    s.push_str(&format!(
        "  time      {} frames in {:.3} s ({:.3e} frames/s)\n",
        report.frames, report.wall_time_s, report.frames_per_second
    ));
    if let Some(f) = &report.frame_files {
        let t = &f.totals;
        s.push_str(&format!(
            "  frames    {} frames of {}×{} rendered in {:.3} s ({:.3} s/frame), written in {:.3} s; {:.2}% of pixels needed quadrature (limb, terminator)\n",
            f.frames_written,
            f.resolution[0],
            f.resolution[1],
            f.render_wall_s,
            f.render_wall_s / (f.frames_written as f64).max(1.0),
            f.write_wall_s,
            100.0 * t.quadrature as f64 / (t.pixels as f64).max(1.0)
        ));
    }
    if report.interrupted {
        s.push_str("  INTERRUPTED: not every frame was computed\n");
    }
    if let Some(w) = written {
        let frames = if report.frame_files.is_some() {
            ", frames/"
        } else {
            ""
        };
        s.push_str(&format!(
            "  wrote     {}/ (curve.csv, curve.png, curve.svg, run.json{frames})\n",
            w.display()
        ));
    }
    s
}

/// `lunacam run`: compute the centre-pixel curve, check it, and write `outputs/<name>/`
/// (curve.csv, curve.png, curve.svg, run.json).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The TOML configuration, e.g. configs/lecture.toml
    pub config: std::path::PathBuf,
    /// Write here instead of `outputs/<name>/`
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Replace the files lunacam writes in an existing output folder
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
    /// Continue an interrupted run of the same config from its last complete frame
    #[arg(long)]
    pub resume: bool,
}

/// Run the command; the exit code on success (0, or 1 when a check failed).
pub fn execute(args: Args) -> Result<i32> {
    use crate::output::frame_sink::FRAMES_DIR;
    let plan = crate::config::load_plan(&args.config)?;
    let target = args
        .out
        .clone()
        .unwrap_or_else(|| super::default_out(&plan));
    let mut files = vec!["curve.csv", "curve.png", "curve.svg", "run.json"];
    if plan.outputs.renders_frames() {
        files.push(FRAMES_DIR);
    }
    let mut dir = if args.resume {
        OutputDir::resume(&target, "run", args.force)?
    } else {
        OutputDir::prepare(&target, "run", args.force, true, &files)?
    };
    if args.resume {
        // an interrupted `run --force` may replace the earlier results when it completes
        let recorded = std::fs::read_to_string(dir.staged(crate::output::RESUME_FILE))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["force"].as_bool())
            .unwrap_or(false);
        dir.set_force(args.force || recorded);
    }
    let out_flag = if target == super::default_out(&plan) {
        String::new()
    } else {
        format!(" --out {}", target.display())
    };
    let resume_cmd = format!("lunacam run {} --resume{out_flag}", args.config.display());
    let cancel = super::cancel_flag();
    // what is about to be computed, before the work; a stdout that cannot be written fails
    // the command only after the results are committed (as the summary's failure does)
    let header_printed = if args.quiet {
        Ok(())
    } else {
        crate::output::term::print(&header(&plan))
    };
    let report = match run_resumable(&plan, Some(&dir), &cancel, !args.quiet, args.resume) {
        Ok(r) => r,
        // a refusal says itself what is kept; any other failure keeps the staged frames
        Err(e) if e.is::<crate::output::OutputLocationError>() => return Err(e),
        Err(e) => {
            let kept = dir.staging().to_path_buf();
            drop(dir);
            if kept.join(crate::output::RESUME_FILE).is_file() {
                return Err(e.context(format!(
                    "the run failed; the frames computed so far are kept in {}: fix the cause and continue with `{resume_cmd}`",
                    kept.display()
                )));
            }
            return Err(e);
        }
    };
    if report.interrupted {
        let kept = dir.abandon();
        return Err(super::interrupted(format!(
            "interrupted after {} of {} frames; the previous results in {} are untouched; the partial curve is in {}: continue with `{resume_cmd}`",
            report.frames,
            plan.frames.count,
            target.display(),
            kept.display(),
        )));
    }
    let written = match dir.commit() {
        Ok(w) => w,
        Err(e) => {
            return Err(e.context(format!(
                "the results are complete but could not be moved into place; once fixed, `{resume_cmd}` moves them"
            )))
        }
    };
    header_printed?;
    if !args.quiet {
        crate::output::term::print(&summary(&report, Some(&written)))?;
    }
    Ok(super::verdict(report.all_checks_passed))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_states_an_estimated_time() {
        let plan = crate::config::load_plan(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/sunlit-frames.toml"),
        )
        .unwrap();
        let h = header(&plan);
        let cost = h.lines().find(|l| l.starts_with("  cost")).unwrap();
        assert!(cost.starts_with("  cost      estimated "), "{cost}");
        assert!(cost.contains("from timing 12 sample frames and a window of a full frame"));
        let e = estimate(&plan);
        assert_eq!(e.sampled, 12);
        assert!(e.frames_s > 0.0 && e.full_frames_s.is_some_and(|s| s > 0.0));
    }

    #[test]
    fn durations_read_as_people_say_them() {
        assert_eq!(human_seconds(0.2), "under a second");
        assert_eq!(human_seconds(42.4), "about 42 s");
        assert_eq!(human_seconds(150.0), "about 2.5 min");
        assert_eq!(human_seconds(7200.0), "about 2.0 h");
    }
}
