//! The whole `run` / `check` pipeline in one place: plan (checked to keep the camera outside) → frames (streamed to
//! curve.csv and the checks) → plots and run.json → summary.

use crate::camera::regime::Regime;
use crate::config::Plan;
use crate::output::csv::CurveWriter;
use crate::output::frame_sink::{FrameSink, FramesReport};
use crate::output::plot::{self, CurvePlot, RegimeTag};
use crate::output::OutputDir;
use crate::pipeline::check::{CheckResult, Checker};
use crate::pipeline::sequence::{run_frames_from, FrameRecord, SequenceStats};
use anyhow::{Context, Result};
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Largest number of frames kept for the plots (a stride thins longer runs evenly).
const PLOT_POINTS: u64 = 4000;

/// What a run measured, for the terminal summary and run.json.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub lunacam_version: &'static str,
    pub git_revision: Option<String>,
    pub name: String,
    pub config_file: String,
    pub wall_time_s: f64,
    pub frames: u64,
    pub frames_per_second: f64,
    pub integrator: String,
    pub radiance_evaluations: u64,
    pub max_error_estimate_w_m2_sr: f64,
    pub max_relative_error_estimate: f64,
    pub median_error_estimate_w_m2_sr: f64,
    pub plateau_end_distance_m: f64,
    pub falloff_start_distance_m: f64,
    pub plateau_end_time_s: Option<f64>,
    pub falloff_start_time_s: Option<f64>,
    pub regime_frames: [u64; 3],
    /// The frame a resumed run continued from (its wall time covers only the rest).
    pub resumed_from_frame: Option<u64>,
    /// Luminous efficacy and its source, when photometry is enabled.
    pub photometry: Option<PhotometryReport>,
    /// The first and the last frame: pixel radiance and what the whole body delivers.
    pub first_frame: Option<FrameSummary>,
    pub last_frame: Option<FrameSummary>,
    pub interrupted: bool,
    pub trajectory: TrajectoryReport,
    pub checks: Vec<CheckResult>,
    pub notes: Vec<String>,
    pub all_checks_passed: bool,
    pub plan: Plan,
    pub config_toml: String,
    /// The full frames written (`[outputs] frames`), if any.
    pub frame_files: Option<FramesReport>,
    /// What the camera records (`[sensor]`): photon-transfer constants and the saturation
    /// and SNR distances. Absent without a sensor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor: Option<crate::pipeline::sensor::SensorReport>,
}

/// Photometry of a run, for run.json and the summary.
#[derive(Debug, Clone, Serialize)]
pub struct PhotometryReport {
    pub source: String,
    pub spectrum: Option<crate::photometry::Spectrum>,
    /// K: luminance = K · radiance, illuminance = K · irradiance.
    pub luminous_efficacy_lm_w: f64,
    /// The sun's illuminance at the body, K · E (sunlit surfaces).
    pub sun_illuminance_lux: Option<f64>,
}

impl PhotometryReport {
    pub fn new(plan: &Plan) -> Option<PhotometryReport> {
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
    pub frame: u64,
    pub time_s: f64,
    pub distance_m: f64,
    pub radiance_w_m2_sr: f64,
    pub body_irradiance_w_m2: f64,
    pub luminance_cd_m2: Option<f64>,
    pub body_illuminance_lux: Option<f64>,
}

impl FrameSummary {
    pub fn new(r: &FrameRecord, efficacy_lm_w: Option<f64>) -> FrameSummary {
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
    regime: Vec<RegimeTag>,
    /// With a sensor: (dn, dn_mean, σ in DN) per sampled frame.
    sensor: Vec<(f64, f64, f64)>,
}

fn tag(r: Regime) -> RegimeTag {
    match r {
        Regime::Plateau => RegimeTag::Plateau,
        Regime::Transition => RegimeTag::Transition,
        Regime::Falloff => RegimeTag::Falloff,
    }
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
    t_plateau_end: Option<f64>,
    t_falloff_start: Option<f64>,
}

impl<'a> Observer<'a> {
    fn new(plan: &'a Plan) -> Self {
        Observer {
            plan,
            checker: Checker::new(plan),
            stride: plan.frames.count.div_ceil(PLOT_POINTS).max(1),
            sample: PlotSample::default(),
            regime_frames: [0; 3],
            prev: None,
            first: None,
            t_plateau_end: None,
            t_falloff_start: None,
        }
    }

    fn observe(&mut self, r: &FrameRecord) {
        self.checker.observe(r);
        self.regime_frames[r.regime as usize] += 1;
        let d1 = self.checker.plateau_end_distance_m();
        let d2 = self.checker.falloff_start_distance_m();
        // the times at which the transition distances are crossed, interpolated in ln d
        if let Some(p) = self.prev {
            for (d, slot) in [
                (d1, &mut self.t_plateau_end),
                (d2, &mut self.t_falloff_start),
            ] {
                if slot.is_none()
                    && p.distance_m <= d
                    && r.distance_m >= d
                    && r.distance_m > p.distance_m
                {
                    let x = (d.ln() - p.distance_m.ln()) / (r.distance_m.ln() - p.distance_m.ln());
                    *slot = Some(p.time_s + x * (r.time_s - p.time_s));
                }
            }
        }
        self.prev = Some(*r);
        self.first.get_or_insert(*r);
        if r.frame % self.stride == 0 || r.frame + 1 == self.plan.frames.count {
            self.sample.distance.push(r.distance_m);
            self.sample.time.push(r.time_s);
            self.sample.value.push(r.pixel.value);
            self.sample.exact.push(r.exact.unwrap_or(f64::NAN));
            self.sample.regime.push(tag(r.regime));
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

/// Replay the complete rows of an interrupted run's curve.csv into `obs`, cut off a
/// half-written last row, and return the number of frames already done.
fn replay_partial(
    plan: &Plan,
    out: &OutputDir,
    obs: &mut Observer,
    mut replayed: impl FnMut(&FrameRecord) -> Result<()>,
) -> Result<u64> {
    let resume_path = out.staged(crate::output::RESUME_FILE);
    let info: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&resume_path)?)
        .with_context(|| format!("reading {}", resume_path.display()))?;
    if info["config_hash"].as_str() != Some(config_hash(&plan.source_text).as_str()) {
        anyhow::bail!(
            "--resume: the configuration changed since the interrupted run (its hash differs), so its frames cannot be continued; run again with --force to start afresh"
        );
    }
    let path = out.staged("curve.csv");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.split_inclusive('\n');
    let header_line = lines.next().unwrap_or("");
    let header: Vec<&str> = header_line.trim_end().split(',').collect();
    let mut kept = header_line.len();
    let mut done = 0u64;
    for line in lines {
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
    run_resumable(plan, out, cancel, progress, false)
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
    let start = Instant::now();
    let with_exact = plan.surface.uniform_radiance().is_some();
    let efficacy = plan.photometry.map(|p| p.luminous_efficacy_lm_w);
    let columns = crate::output::csv::CurveColumns {
        exact: with_exact,
        efficacy_lm_w: efficacy,
        sensor: plan.sensor.is_some(),
    };
    let mut obs = Observer::new(plan);
    let mut first = 0;
    // full frames only when asked for and written somewhere
    let mut frame_sink = out.and_then(|_| FrameSink::new(plan));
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
    if let Some(o) = out {
        // written first, so that an interruption at any point leaves a resumable folder
        o.write(
            crate::output::RESUME_FILE,
            serde_json::to_string_pretty(&serde_json::json!({
                "config_file": plan.source.display().to_string(),
                "config_hash": config_hash(&plan.source_text),
            }))?
            .as_bytes(),
        )?;
    }
    let bar = progress_bar(plan.frames.count, progress);
    let mut stats: SequenceStats = run_frames_from::<anyhow::Error>(plan, first, cancel, |r| {
        if let Some(w) = writer.as_mut() {
            w.write(r).context("writing curve.csv")?;
        }
        obs.observe(r);
        if let (Some(fs), Some(o)) = (frame_sink.as_mut(), out) {
            // an interrupt skips the remaining renders (a resumed run renders them); the
            // sequence stops at its next chunk
            if !cancel.load(Ordering::Relaxed) {
                fs.observe(r, o)?;
            }
        }
        if let Some(b) = &bar {
            if r.frame % 1024 == 0 {
                b.set_position(r.frame);
            }
        }
        Ok(())
    })?;
    stats.frames += first;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(w) = writer {
        w.finish().context("writing curve.csv")?;
    }
    let checker = &obs.checker;
    let mut checks = checker.finish();
    let mut notes = checker.notes();
    if let Some(t) = stats.stopped_at_impact_s {
        notes.push(format!(
            "the camera reaches the surface at t = {t:.9e} s: the sequence stops there after {} of {} frames (stop_at_impact = true)",
            stats.frames, plan.frames.count
        ));
    }
    let trajectory = TrajectoryReport::new(plan, &stats);
    let frame_files = frame_sink.map(|fs| {
        let (report, check) = fs.finish();
        checks.push(check);
        report
    });
    let wall = start.elapsed().as_secs_f64();
    let all_passed = checks.iter().all(|c| c.passed) && !stats.interrupted;
    let report = RunReport {
        lunacam_version: env!("CARGO_PKG_VERSION"),
        git_revision: git_revision(),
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
        plateau_end_time_s: obs.t_plateau_end,
        falloff_start_time_s: obs.t_falloff_start,
        regime_frames: obs.regime_frames,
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
                &crate::pipeline::sequence::PixelEvaluator::new(plan),
                a.min(b),
                a.max(b),
            )
        }),
    };
    if let (Some(o), false) = (out, report.interrupted) {
        write_plots(plan, &report, &obs.sample, o)?;
        std::fs::remove_file(o.staged(crate::output::RESUME_FILE)).ok();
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
        value_label: "centre-pixel radiance [W m⁻² sr⁻¹]".into(),
        secondary: plan
            .photometry
            .map(|p| ("luminance [cd m⁻²]".to_string(), p.luminous_efficacy_lm_w)),
    };
    out.write("curve.png", &plot::curve_png(&p, 1600, 1000)?)?;
    if let (Some(sp), Some(sr)) = (&plan.sensor, &report.sensor) {
        let dn: Vec<f64> = s.sensor.iter().map(|x| x.0).collect();
        let mean: Vec<f64> = s.sensor.iter().map(|x| x.1).collect();
        let sigma: Vec<f64> = s.sensor.iter().map(|x| x.2).collect();
        let floor = sr
            .photon_transfer
            .noise_floor_e
            .unwrap_or_else(|| sp.noise_floor_var_e2(0.0).sqrt());
        let sp_plot = plot::SensorPlot {
            title: format!("{}: what the camera records", plan.name),
            distance_m: &s.distance,
            dn: &dn,
            dn_mean: &mean,
            sigma_dn: &sigma,
            full_scale_dn: sp.full_scale_dn(),
            noise_floor_dn: sp.bias_dn as f64 + floor / sp.gain_e_per_dn,
            saturation_distance_m: sr.limits.saturation_distance_m,
            snr1_distance_m: sr.limits.snr1_distance_m,
        };
        out.write("sensor.png", &plot::sensor_png(&sp_plot, 1600, 1000)?)?;
    }
    out.write("curve.svg", plot::curve_svg(&p, 1600, 1000)?.as_bytes())?;
    Ok(())
}

fn progress_bar(n: u64, enabled: bool) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !enabled || !std::io::stderr().is_terminal() || n < 100_000 {
        return None;
    }
    let b = indicatif::ProgressBar::new(n);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames ({per_sec}, {eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(b)
}

/// The terminal summary of a run.
pub fn summary(report: &RunReport, written: Option<&std::path::Path>) -> String {
    let p = &report.plan;
    let mut s = String::new();
    let surface = match p.sun {
        Some(sun) => format!("{}, phase {}°", p.surface.describe(), sun.phase_angle_deg),
        None => p.surface.describe(),
    };
    s.push_str(&format!(
        "lunacam {} — {}\n",
        report.lunacam_version, report.name
    ));
    s.push_str(&format!(
        "  scene     sphere R = {} m; {surface}\n  camera    f = {} m, pitch = {} m (a/f = {:.3e}), {} weighting\n",
        p.radius_m,
        p.camera.focal_length_m,
        p.camera.pixel_pitch_m,
        p.camera.half_pitch(),
        p.camera.weighting.as_str()
    ));
    let t = |x: Option<f64>| {
        x.map_or("not reached by the frames".to_string(), |t| {
            format!("t = {t:.6e} s")
        })
    };
    s.push_str(&format!(
        "  regimes   plateau    d ≤ {:.6e} m (d/R ≤ {:.6e}), {} frames; ends at {}\n",
        report.plateau_end_distance_m,
        report.plateau_end_distance_m / p.radius_m,
        report.regime_frames[0],
        t(report.plateau_end_time_s)
    ));
    s.push_str(&format!(
        "            transition {} frames\n            falloff    d ≥ {:.6e} m (d/R ≥ {:.6e}), {} frames; starts at {}\n",
        report.regime_frames[1],
        report.falloff_start_distance_m,
        report.falloff_start_distance_m / p.radius_m,
        report.regime_frames[2],
        t(report.falloff_start_time_s)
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
    s.push_str("  checks\n");
    for c in &report.checks {
        s.push_str(&format!(
            "    {} {:<26} {}\n",
            if c.passed { "pass" } else { "FAIL" },
            c.name,
            c.detail
        ));
    }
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

/// `lunacam run`: compute the centre-pixel curve, check it, and write outputs/<name>/
/// (curve.csv, curve.png, curve.svg, run.json).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The TOML configuration, e.g. configs/lecture.toml
    pub config: std::path::PathBuf,
    /// Write here instead of outputs/<name>/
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
    let target = args.out.unwrap_or_else(|| super::default_out(&plan));
    let mut files = vec!["curve.csv", "curve.png", "curve.svg", "run.json"];
    if plan.outputs.renders_frames() {
        files.push(FRAMES_DIR);
    }
    let mut dir = if args.resume {
        OutputDir::resume(&target, args.force)?
    } else {
        OutputDir::prepare(&target, args.force, &files)?
    };
    dir.owns_folder(FRAMES_DIR);
    let cancel = super::cancel_flag();
    let report = run_resumable(&plan, Some(&dir), &cancel, !args.quiet, args.resume)?;
    if report.interrupted {
        let kept = dir.abandon();
        let out_flag = if target == super::default_out(&plan) {
            String::new()
        } else {
            format!(" --out {}", target.display())
        };
        eprintln!(
            "Error: interrupted after {} of {} frames; the previous results in {} are untouched; the partial curve is in {}: continue with `lunacam run {} --resume{out_flag}`",
            report.frames,
            plan.frames.count,
            target.display(),
            kept.display(),
            args.config.display(),
        );
        return Ok(crate::error::exit::FAILURE);
    }
    let written = dir.commit()?;
    if !args.quiet {
        print!("{}", summary(&report, Some(&written)));
    }
    Ok(super::verdict(report.all_checks_passed))
}
