//! The checks every run performs. Each says what it verifies, against which reference, within
//! which allowance, and names every frame that fails it.
//!
//! Kinds (run.json `kind`):
//!
//! - `verification`: the run's value against a reference that shares no integration code
//!   with it (a closed form in double-double, an independent Cartesian quadrature, the
//!   radial Kepler closed form). Only these count as verification.
//! - `identity`: holds by construction of the path that computed the value (the uniform
//!   plateau equals L₀ when the closed form computed it, …). Listed, and a failure still
//!   fails the run, but they verify nothing.
//! - `property`: a physical law the curve must show, with a physical allowance (the far
//!   falloff's log-log slope).
//! - `status`: the integrator's own report (every frame converged).
//!
//! A check with nothing to check is `n/a` with the reason, and is not a pass.
//!
//! Checks stream: they see each frame once and keep O(1) state plus a bounded sample of
//! frames per regime (at least [`PER_REGIME`] spread evenly, all of them if fewer, and the
//! frames on either side of every regime change), on which the references are evaluated at
//! the end. With [`Verify::All`] every frame is verified, in parallel batches as the frames
//! stream.
//!
//! The files: this one holds the shared types (a check's kind, status and result, the failing
//! frames, [`Verify`]) and the [`Checker`] with the list of checks ([`Checker::finish`]);
//! `stream` takes in the frames, `verify` compares the chosen frames with the independent
//! references ([`reference`](mod@reference) is the Cartesian one), and each check has a file
//! of its own, named as it is in run.json.

pub mod reference;

mod body_irradiance;
mod boundary_distances;
mod boundary_times;
mod falloff_inverse_square;
mod falloff_slope;
mod integrator_converged;
mod pixel_vs_reference;
mod plateau;
mod stream;
mod verify;

pub use verify::Pair;

use crate::camera::regime::Regime;
use crate::config::Plan;
use crate::pipeline::boundaries;
use crate::pipeline::sequence::FrameRecord;
use serde::Serialize;
use verify::{PairStats, Thinned};

/// What a check is (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum CheckKind {
    #[default]
    /// The value against an independent reference.
    Verification,
    /// Holds by construction of the computing path.
    Identity,
    /// A physical law the curve must show.
    Property,
    /// The integrator's own report.
    Status,
}

/// A check's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub enum CheckStatus {
    #[default]
    #[serde(rename = "pass")]
    /// The check held.
    Pass,
    #[serde(rename = "fail")]
    /// The check failed.
    Fail,
    /// Nothing to check (the reason is in `detail`).
    #[serde(rename = "n/a")]
    NotApplicable,
}

impl CheckStatus {
    /// The verdict as printed: `pass`, `FAIL` or `n/a`.
    pub fn as_str(self) -> &'static str {
        match self {
            CheckStatus::Pass => "pass",
            CheckStatus::Fail => "FAIL",
            CheckStatus::NotApplicable => "n/a",
        }
    }
}

/// One frame that failed a check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FailingFrame {
    /// None for a failure that belongs to no frame (a boundary distance or time).
    pub frame: Option<u64>,
    /// Time of the frame \[s\].
    pub time_s: f64,
    /// Camera distance to the body's centre \[m\].
    pub distance_m: f64,
    /// The frame's regime.
    pub regime: Regime,
    /// The value checked.
    pub value: f64,
    /// The reference it was compared with.
    pub reference: f64,
    /// The largest |value − reference| allowed.
    pub allowance: f64,
}

impl FailingFrame {
    fn describe(&self) -> String {
        format!(
            "{} (t = {:e} s, d = {:e} m, {}): value {:e}, reference {:e}, difference {:.3e} > allowance {:.3e}",
            self.frame
                .map_or("the boundary".to_string(), |i| format!("frame {i}")),
            self.time_s,
            self.distance_m,
            self.regime.as_str(),
            self.value,
            self.reference,
            (self.value - self.reference).abs(),
            self.allowance
        )
    }
}

/// One check's verdict, with the figure measured and the tolerance it was held to.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct CheckResult {
    /// The check's name.
    pub name: String,
    /// What kind of check it is.
    pub kind: CheckKind,
    /// The verdict.
    pub status: CheckStatus,
    /// Not failed (`pass` or `n/a`): whether the run may exit 0.
    pub passed: bool,
    /// The worst figure (usually the largest relative difference).
    pub measured: f64,
    /// What it was held to (usually the largest relative allowance).
    pub tolerance: f64,
    /// Human-readable detail (the first failing frame, or why it is n/a).
    pub detail: String,
    /// What the check verifies.
    pub verifies: String,
    /// The reference the value is compared with.
    pub reference: String,
    /// How the allowance is formed.
    pub allowance: String,
    /// Frames the check looked at.
    pub frames_checked: u64,
    /// Every failing frame (the first is printed).
    pub failing_frames: Vec<FailingFrame>,
}

impl CheckResult {
    fn new(name: &str, kind: CheckKind, verifies: &str, reference: &str, allowance: &str) -> Self {
        CheckResult {
            name: name.into(),
            kind,
            verifies: verifies.into(),
            reference: reference.into(),
            allowance: allowance.into(),
            passed: true,
            ..Default::default()
        }
    }

    fn not_applicable(mut self, reason: String) -> Self {
        self.status = CheckStatus::NotApplicable;
        self.passed = true;
        self.detail = reason;
        self
    }

    /// The verdict of a value/reference check from its accumulated `s`: the frames checked,
    /// the worst relative difference against the worst relative allowance, the failing frames.
    fn judged(self, s: &PairStats, detail: String) -> Self {
        CheckResult {
            frames_checked: s.checked,
            measured: s.worst_rel,
            tolerance: s.worst_allowance_rel,
            failing_frames: s.failing.clone(),
            ..self
        }
        .verdict(s.failures > 0, detail)
    }

    fn verdict(mut self, failed: bool, detail: String) -> Self {
        self.status = if failed {
            CheckStatus::Fail
        } else {
            CheckStatus::Pass
        };
        self.passed = !failed;
        self.detail = detail;
        if let Some(f) = self.failing_frames.first() {
            self.detail = format!(
                "{}; {} failing frame(s), the first: {}",
                self.detail,
                self.failing_frames.len(),
                f.describe()
            );
        }
        self
    }
}

/// Which frames get the independent references.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verify {
    /// At least [`PER_REGIME`] frames per regime and the frames beside each boundary.
    #[default]
    Sample,
    /// Every frame.
    All,
}

/// Frames kept per regime for the references (at least this many, at most twice).
pub const PER_REGIME: usize = 8;
/// Frames verified per parallel batch with [`Verify::All`].
const BATCH: usize = 4096;
/// Failing frames kept per check (the count is exact; the list stops here).
const MAX_LISTED: usize = 100_000;

fn failing(r: &FrameRecord, value: f64, reference: f64, allowance: f64) -> FailingFrame {
    FailingFrame {
        frame: Some(r.frame),
        time_s: r.time_s,
        distance_m: r.distance_m,
        regime: r.regime,
        value,
        reference,
        allowance,
    }
}

/// Streaming state of the checks.
pub struct Checker<'a> {
    plan: &'a Plan,
    verify: Verify,
    d_plateau_end: f64,
    d_falloff_start: f64,
    sun_dir: Option<glam::DVec3>,
    sampling: bool,
    /// The value came from the closed form (uniform surface, method auto or exact).
    closed_form: bool,
    // sample of frames for the references
    thinned: [Thinned; 3],
    beside_boundaries: Vec<FrameRecord>,
    prev: Option<FrameRecord>,
    pending: Vec<FrameRecord>,
    pixel_pairs: PairStats,
    body_pairs: PairStats,
    verify_seconds: f64,
    // regimes and boundaries
    regime_frames: [u64; 3],
    regime_mismatches: Vec<FailingFrame>,
    regime_mismatch_count: u64,
    boundary_tracker: boundaries::BoundaryTracker,
    // plateau (uniform): every frame against L₀
    plateau: PairStats,
    plateau_first_last: Option<(f64, f64)>,
    // falloff (uniform, irradiance): every frame's (d/R)²·v/L₀ against π/G
    inverse_square: PairStats,
    tail: Vec<(f64, f64)>,
    // integrator honesty
    /// Largest per-frame error estimate of the centre pixel [W m⁻² sr⁻¹].
    pub max_error_estimate: f64,
    /// Largest per-frame error estimate relative to the value.
    pub max_rel_error_estimate: f64,
    error_estimates: Vec<f64>,
    unconverged: Vec<FailingFrame>,
    unconverged_count: u64,
    frames: u64,
}

impl<'a> Checker<'a> {
    /// Evaluate the checks (verifies the sampled frames first).
    pub fn finish(&mut self) -> Vec<CheckResult> {
        if self.verify == Verify::Sample {
            let mut s: Vec<FrameRecord> = self
                .thinned
                .iter()
                .flat_map(|t| t.items.iter().copied())
                .chain(self.beside_boundaries.iter().copied())
                .chain(self.prev)
                .collect();
            s.sort_by_key(|r| r.frame);
            s.dedup_by_key(|r| r.frame);
            self.pending = s;
            // every frame is held once: the thinned sample is consumed
            self.thinned = Default::default();
            self.beside_boundaries.clear();
        }
        self.flush();
        let mut out = vec![self.pixel_check()];
        if self.plan.surface.is_sunlit() {
            out.push(self.body_check());
        }
        out.push(self.boundary_distance_check());
        out.push(self.boundary_time_check());
        out.push(self.plateau_check());
        out.push(self.inverse_square_check());
        out.push(self.slope_check());
        out.push(self.converged_check());
        out
    }
}
