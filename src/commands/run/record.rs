//! What a run measured: [`RunReport`] and its parts, the record written to run.json and
//! read by the terminal summary. Separate from the flow that fills it (the parent module) and
//! from the text printed from it ([`super::report`]): run.json's fields are a contract of their
//! own.

use crate::camera::regime::Regime;
use crate::config::Plan;
use crate::output::frame_sink::FramesReport;
use crate::pipeline::boundaries::Boundaries;
use crate::pipeline::check::{CheckResult, Verify};
use crate::pipeline::sequence::{FrameRecord, SequenceStats};
use serde::Serialize;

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
    pub machine: crate::commands::Machine,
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
    pub(super) fn new(plan: &Plan) -> Option<PhotometryReport> {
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
    pub(super) fn new(r: &FrameRecord, efficacy_lm_w: Option<f64>) -> FrameSummary {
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
    pub(super) fn new(plan: &Plan, stats: &SequenceStats) -> TrajectoryReport {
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

pub(super) fn git_revision() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}
