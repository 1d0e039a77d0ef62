//! `lunacam run` (and the frames `lunacam check` runs): plan (checked to keep the camera
//! outside) → frames (streamed to curve.csv and the checks) → plots and run.json → summary.
//!
//! This file holds the command and the flow itself; what the run records is in [`record`],
//! what it prints in [`report`], how an interrupted run is continued in [`resume`], and its
//! figures in `plots`.

mod plots;
pub mod record;
pub mod report;
pub mod resume;

use crate::config::Plan;
use crate::output::csv::{BackgroundWriter, CurveWriter};
use crate::output::frame_sink::FrameSink;
use crate::output::OutputDir;
use crate::pipeline::check::{CheckKind, CheckStatus, Checker, Verify};
use crate::pipeline::sequence::{run_frames_from, FrameRecord, SequenceStats};
use anyhow::{Context, Result};
use plots::{write_plots, PlotSample};
use record::{
    git_revision, FrameSummary, PhotometryReport, RunReport, TrajectoryReport, VerificationReport,
};
use report::{header, summary};
use resume::{replay_partial, resume_info};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Largest number of frames kept for the plots (a stride thins longer runs evenly).
pub const PLOT_POINTS: u64 = 4000;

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
            Some(CurveWriter::append(BackgroundWriter::new(f), columns))
        }
        Some(o) => Some(CurveWriter::new(
            BackgroundWriter::new(
                std::fs::File::create(o.staged("curve.csv")).context("creating curve.csv")?,
            ),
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
            // frame by frame: the root finding evaluates a few dozen distances, fewer than
            // a fresh evaluator's tables would cost to build
            s.report(
                &crate::pipeline::evaluator::PixelEvaluator::with_tables(plan, false),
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
