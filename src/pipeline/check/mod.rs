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

pub mod reference;

use crate::camera::regime::{Regime, SphereView};
use crate::camera::Weighting;
use crate::config::Plan;
use crate::integrate::dd_reference as ddref;
use crate::numeric::dd::DD;
use crate::pipeline::boundaries::{self, Boundaries};
use crate::pipeline::sequence::FrameRecord;
use rayon::prelude::*;
use serde::Serialize;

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

/// An evenly thinned sample of a stream: keeps every k-th item, doubling k whenever more
/// than 2·PER_REGIME are held, so between PER_REGIME and 2·PER_REGIME items spread evenly
/// (all of them for shorter streams).
#[derive(Debug, Clone, Default)]
struct Thinned {
    k: u64,
    seen: u64,
    items: Vec<FrameRecord>,
}

impl Thinned {
    fn push(&mut self, r: &FrameRecord) {
        if self.k == 0 {
            self.k = 1;
        }
        if self.seen % self.k == 0 {
            self.items.push(*r);
            if self.items.len() > 2 * PER_REGIME {
                self.items = self.items.iter().step_by(2).copied().collect();
                self.k *= 2;
            }
        }
        self.seen += 1;
    }
}

/// The verdict on one frame of one value/reference pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// The value checked.
    pub value: f64,
    /// The reference it is compared with.
    pub reference: f64,
    /// The largest |value − reference| allowed.
    pub allowance: f64,
    /// The reference's own error estimate (part of the allowance).
    pub reference_error: f64,
}

impl Pair {
    /// Whether the value lies outside the allowance about the reference (NaN fails).
    pub fn failed(&self) -> bool {
        let diff = (self.value - self.reference).abs();
        diff.is_nan() || self.allowance.is_nan() || diff > self.allowance
    }
    fn rel(&self) -> f64 {
        let scale = self.reference.abs().max(f64::MIN_POSITIVE);
        (self.value - self.reference).abs() / scale
    }
}

/// Accumulated verdicts of one value/reference check.
#[derive(Debug, Clone, Default)]
struct PairStats {
    checked: u64,
    per_regime: [u64; 3],
    worst_rel: f64,
    worst_allowance_rel: f64,
    worst_reference_error_rel: f64,
    failures: u64,
    failing: Vec<FailingFrame>,
}

impl PairStats {
    fn add(&mut self, r: &FrameRecord, p: &Pair) {
        self.checked += 1;
        self.per_regime[r.regime as usize] += 1;
        let scale = p.reference.abs().max(f64::MIN_POSITIVE);
        self.worst_rel = self.worst_rel.max(p.rel());
        self.worst_allowance_rel = self.worst_allowance_rel.max(p.allowance / scale);
        self.worst_reference_error_rel = self
            .worst_reference_error_rel
            .max(p.reference_error / scale);
        if p.failed() {
            self.failures += 1;
            if self.failing.len() < MAX_LISTED {
                self.failing
                    .push(failing(r, p.value, p.reference, p.allowance));
            }
        }
    }
}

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

fn ref_weighting(w: Weighting) -> ddref::RefWeighting {
    match w {
        Weighting::Irradiance => ddref::RefWeighting::Irradiance,
        Weighting::FilmArea => ddref::RefWeighting::FilmArea,
        Weighting::SolidAngle => ddref::RefWeighting::SolidAngle,
    }
}

/// Units in the last place allowed on top of both error estimates: the rounding of the
/// value's own evaluation (closed forms: a few operations, each ≤ ½ ulp, conditioned near 1).
const ULPS: f64 = 8.0 * f64::EPSILON;
/// The same near the bottom of the f64 range, where a subnormal value has an absolute
/// resolution of 4.9e-324: 8 of those (a radiance scale of 1e-300 puts the far falloff there).
const SUBNORMAL_ULPS: f64 = 8.0 * 5e-324;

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
    /// A checker with the default verification mode ([`Verify::Sample`]).
    pub fn new(plan: &'a Plan) -> Self {
        Self::with_verify(plan, Verify::Sample)
    }

    /// A checker with the given verification mode.
    pub fn with_verify(plan: &'a Plan, verify: Verify) -> Self {
        let (d1, d2) = boundaries::distances(plan);
        let m = plan.integrator.method;
        use crate::config::IntegratorMethod as M;
        Checker {
            plan,
            verify,
            d_plateau_end: d1,
            d_falloff_start: d2,
            sun_dir: plan.sun.map(|s| s.direction()),
            sampling: m.is_sampling(),
            closed_form: plan.surface.uniform_radiance().is_some()
                && matches!(m, M::Auto | M::Exact),
            thinned: Default::default(),
            beside_boundaries: Vec::new(),
            prev: None,
            pending: Vec::new(),
            pixel_pairs: PairStats::default(),
            body_pairs: PairStats::default(),
            verify_seconds: 0.0,
            regime_frames: [0; 3],
            regime_mismatches: Vec::new(),
            regime_mismatch_count: 0,
            boundary_tracker: boundaries::BoundaryTracker::new(plan),
            plateau: PairStats::default(),
            plateau_first_last: None,
            inverse_square: PairStats::default(),
            tail: Vec::new(),
            max_error_estimate: 0.0,
            max_rel_error_estimate: 0.0,
            error_estimates: Vec::new(),
            unconverged: Vec::new(),
            unconverged_count: 0,
            frames: 0,
        }
    }

    /// Closed-form distance where the plateau ends \[m\].
    pub fn plateau_end_distance_m(&self) -> f64 {
        self.d_plateau_end
    }
    /// Closed-form distance where the falloff starts \[m\].
    pub fn falloff_start_distance_m(&self) -> f64 {
        self.d_falloff_start
    }

    /// The exact boundaries the frames reached.
    pub fn boundaries(&self) -> Boundaries {
        self.boundary_tracker.finish(self.plan)
    }

    /// Wall time spent on the references \[s\].
    pub fn verify_seconds(&self) -> f64 {
        self.verify_seconds
    }

    /// Frames verified against the references.
    pub fn frames_verified(&self) -> u64 {
        self.pixel_pairs.checked
    }

    /// The verification mode.
    pub fn verify_mode(&self) -> Verify {
        self.verify
    }

    /// Median of the per-frame error estimates (over a bounded sample of frames).
    pub fn median_error_estimate(&self) -> f64 {
        let mut v = self.error_estimates.clone();
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    }

    /// The error bar of a value: its estimate for the deterministic methods (a bound), three
    /// standard errors for the sampling ones.
    fn bar(&self, error: f64) -> f64 {
        if self.sampling {
            3.0 * error
        } else {
            error
        }
    }

    /// Take in one frame (in order).
    pub fn observe(&mut self, r: &FrameRecord) {
        self.frames += 1;
        let v = r.pixel.value;
        let d = r.distance_m;
        self.max_error_estimate = self.max_error_estimate.max(r.pixel.error);
        if v > 0.0 {
            self.max_rel_error_estimate = self.max_rel_error_estimate.max(r.pixel.error / v);
        }
        if !r.pixel.converged || !r.body_irradiance.converged {
            self.unconverged_count += 1;
            if self.unconverged.len() < MAX_LISTED {
                let (value, err) = if r.pixel.converged {
                    (r.body_irradiance.value, r.body_irradiance.error)
                } else {
                    (r.pixel.value, r.pixel.error)
                };
                self.unconverged.push(failing(r, value, value, err));
            }
        }
        if self.error_estimates.len() < 100_000 {
            self.error_estimates.push(r.pixel.error);
        }
        self.boundary_tracker.observe(r.time_s, d);
        self.regime_frames[r.regime as usize] += 1;
        // the frame's regime (from ρ = tan α against u) against the boundary distances;
        // frames within 4 ulps of a boundary may fall either way
        let near = |b: f64| ((d - b) / b).abs() <= 4.0 * f64::EPSILON;
        let expected = if d <= self.d_plateau_end {
            Regime::Plateau
        } else if d >= self.d_falloff_start {
            Regime::Falloff
        } else {
            Regime::Transition
        };
        if expected != r.regime && !near(self.d_plateau_end) && !near(self.d_falloff_start) {
            self.regime_mismatch_count += 1;
            if self.regime_mismatches.len() < MAX_LISTED {
                self.regime_mismatches.push(failing(
                    r,
                    r.regime as u8 as f64,
                    expected as u8 as f64,
                    0.0,
                ));
            }
        }
        match r.regime {
            Regime::Plateau => {
                if let Some(l0) = self.plan.surface.uniform_radiance() {
                    let p = Pair {
                        value: v,
                        reference: l0,
                        allowance: self.bar(r.pixel.error) + 2.0 * f64::EPSILON * l0.abs(),
                        reference_error: 0.0,
                    };
                    self.plateau.add(r, &p);
                }
                let fl = self.plateau_first_last.get_or_insert((v, v));
                fl.1 = v;
            }
            Regime::Falloff => {
                let plan = self.plan;
                if let (Some(l0), Weighting::Irradiance) =
                    (plan.surface.uniform_radiance(), plan.camera.weighting)
                {
                    // (d/R)²·v/L₀ = π/G exactly; the reference π/G in double-double
                    let q = d / plan.radius_m;
                    let k = DD::PI
                        / ddref::pixel_weight(
                            ddref::RefWeighting::Irradiance,
                            DD::from_f64(plan.camera.half_pitch()),
                        );
                    let k = k.to_f64();
                    let got = q * q * (v / l0);
                    let p = Pair {
                        value: got,
                        reference: k,
                        allowance: got.abs()
                            * (self.bar(r.pixel.error) / v.abs().max(f64::MIN_POSITIVE))
                            + 6.0 * f64::EPSILON * k,
                        reference_error: 0.0,
                    };
                    self.inverse_square.add(r, &p);
                }
                if v > 0.0 {
                    if self.tail.len() >= 4096 {
                        let kept: Vec<_> = self.tail.iter().step_by(2).copied().collect();
                        self.tail = kept;
                    }
                    self.tail.push((d, v));
                }
            }
            Regime::Transition => {}
        }
        // the sample for the references
        match self.verify {
            Verify::All => {
                self.pending.push(*r);
                if self.pending.len() >= BATCH {
                    self.flush();
                }
            }
            Verify::Sample => {
                self.thinned[r.regime as usize].push(r);
                if let Some(p) = self.prev {
                    if p.regime != r.regime && self.beside_boundaries.len() < 64 {
                        self.beside_boundaries.push(p);
                        self.beside_boundaries.push(*r);
                    }
                }
            }
        }
        self.prev = Some(*r);
    }

    /// Verify the pending frames (in parallel) and fold their verdicts in.
    fn flush(&mut self) {
        if self.pending.is_empty() {
            return;
        }
        let t0 = std::time::Instant::now();
        let frames = std::mem::take(&mut self.pending);
        let verdicts: Vec<(Pair, Option<Pair>)> =
            frames.par_iter().map(|r| self.verify_frame(r)).collect();
        for (r, (pixel, body)) in frames.iter().zip(&verdicts) {
            self.pixel_pairs.add(r, pixel);
            if let Some(b) = body {
                self.body_pairs.add(r, b);
            }
        }
        self.verify_seconds += t0.elapsed().as_secs_f64();
    }

    /// The references of one frame: the pixel value, and (sunlit) the whole body's irradiance.
    /// The same comparison the run makes on every frame it verifies.
    pub fn verify_frame(&self, r: &FrameRecord) -> (Pair, Option<Pair>) {
        let plan = self.plan;
        let u = plan.camera.half_pitch();
        let view = SphereView::new(plan.radius_m, r.distance_m);
        let v = r.pixel.value;
        let pixel = match plan.surface.uniform_radiance() {
            Some(l0) => {
                // PHYSICS.md's closed forms as printed there, in double-double
                let rv = ddref::RefView::new(plan.radius_m, r.distance_m);
                let c = ddref::uniform_coverage(ref_weighting(plan.camera.weighting), u, &rv);
                let reference = l0 * c.to_f64();
                // the DD rounding, amplified by the cancellation at u ≪ 1 (module docs)
                let reference_error = reference.abs() * 1e-31 * (1.0 + 1.0 / (u * u));
                Pair {
                    value: v,
                    reference,
                    allowance: self.bar(r.pixel.error)
                        + reference_error
                        + ULPS * v.abs().max(reference.abs())
                        + SUBNORMAL_ULPS,
                    reference_error,
                }
            }
            None => {
                let p = reference::Problem {
                    view,
                    rect: crate::camera::Rect::centred(u),
                    weighting: plan.camera.weighting,
                    surface: &plan.surface,
                    sun: self.sun_dir,
                };
                let rf = reference::pixel_value(&p);
                Pair {
                    value: v,
                    reference: rf.value,
                    allowance: self.bar(r.pixel.error)
                        + rf.error
                        + ULPS * v.abs().max(rf.value.abs())
                        + SUBNORMAL_ULPS,
                    reference_error: rf.error,
                }
            }
        };
        let body = (plan.surface.is_sunlit()).then(|| {
            let b = &r.body_irradiance;
            let rf = reference::body_irradiance(view, &plan.surface, self.sun_dir);
            Pair {
                value: b.value,
                reference: rf.value,
                allowance: b.error
                    + rf.error
                    + ULPS * b.value.abs().max(rf.value.abs())
                    + SUBNORMAL_ULPS,
                reference_error: rf.error,
            }
        });
        (pixel, body)
    }

    /// Observations that are not pass/fail: the sunlit plateau's droop.
    pub fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        if self.plan.surface.uniform_radiance().is_none() {
            if let Some((first, last)) = self.plateau_first_last {
                notes.push(format!(
                    "plateau of a sunlit surface: first frame {first:.6e}, last frame {last:.6e} W m⁻² sr⁻¹ (last/first {}): the pixel averages the surface radiance under a footprint that grows with distance",
                    ratio_text(if first > 0.0 { last / first } else { f64::NAN })
                ));
            }
        }
        notes
    }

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

    fn coverage_text(&self, s: &PairStats) -> String {
        let names = ["plateau", "transition", "falloff"];
        let parts: Vec<String> = (0..3)
            .filter(|&k| self.regime_frames[k] > 0)
            .map(|k| {
                let all = if s.per_regime[k] == self.regime_frames[k] {
                    " (all)"
                } else {
                    ""
                };
                format!(
                    "{} {} of {}{all}",
                    names[k], s.per_regime[k], self.regime_frames[k]
                )
            })
            .collect();
        let how = match self.verify {
            Verify::All => "every frame".to_string(),
            Verify::Sample => {
                format!("≥ {PER_REGIME} per regime and the frames beside each boundary")
            }
        };
        format!("{} frames checked ({how}: {})", s.checked, parts.join(", "))
    }

    fn pixel_check(&self) -> CheckResult {
        let plan = self.plan;
        let s = &self.pixel_pairs;
        let (reference, allowance) = match plan.surface.uniform_radiance() {
            Some(_) => (
                "PHYSICS.md's closed forms in the arrangement printed there (P(r) with separate acos and atan terms, the segment formula, 4π·sin²(α/2)), in double-double (integrate/dd_reference.rs); the run's f64 closed forms are rearranged differently",
                "|value − reference| ≤ the value's error estimate (3σ for sampling methods) + the reference's DD rounding 1e-31·(1 + (f/a)²) + 8 ulps",
            ),
            None => (
                "iterated Gauss–Legendre on the image plane in Cartesian coordinates (x = ρ sin β, y = c sin η), panels split at the limb–edge crossings and at the terminator in closed form, 20 vs 30 nodes (pipeline/check/reference.rs); shares no integration code with the polar (φ, ψ) footprint quadrature",
                "|value − reference| ≤ the value's error estimate (3σ for sampling methods) + the reference's |I₃₀ − I₂₀| + 16ε + 8 ulps",
            ),
        };
        let c = CheckResult::new(
            "pixel-vs-reference",
            CheckKind::Verification,
            "every checked frame's centre-pixel value",
            reference,
            allowance,
        );
        let mut c = CheckResult {
            frames_checked: s.checked,
            measured: s.worst_rel,
            tolerance: s.worst_allowance_rel,
            failing_frames: s.failing.clone(),
            ..c
        };
        if s.checked == 0 {
            return c.not_applicable("no frame to check".into());
        }
        c.failing_frames = s.failing.clone();
        let detail = format!(
            "{}; largest relative difference {:.1e}, largest relative allowance {:.1e}, reference's own error ≤ {:.1e} relative",
            self.coverage_text(s),
            s.worst_rel,
            s.worst_allowance_rel,
            s.worst_reference_error_rel,
        );
        c.verdict(s.failures > 0, detail)
    }

    fn body_check(&self) -> CheckResult {
        let s = &self.body_pairs;
        let c = CheckResult::new(
            "body-irradiance",
            CheckKind::Verification,
            "the whole disk's irradiance at the camera, ∫ L cos θ dω (the footprint quadrature over the disk)",
            "the Cartesian iterated Gauss–Legendre reference over a square holding the disk, irradiance weighting (W dA = cos θ dω)",
            "|value − reference| ≤ both error estimates + 8 ulps",
        );
        let mut c = CheckResult {
            frames_checked: s.checked,
            measured: s.worst_rel,
            tolerance: s.worst_allowance_rel,
            failing_frames: s.failing.clone(),
            ..c
        };
        if s.checked == 0 {
            return c.not_applicable("no frame to check".into());
        }
        c.failing_frames = s.failing.clone();
        let detail = format!(
            "{} frames checked; largest relative difference {:.1e}, largest relative allowance {:.1e}, reference's own error ≤ {:.1e} relative",
            s.checked, s.worst_rel, s.worst_allowance_rel, s.worst_reference_error_rel
        );
        c.verdict(s.failures > 0, detail)
    }

    fn boundary_distance_check(&self) -> CheckResult {
        let plan = self.plan;
        let u = DD::from_f64(plan.camera.half_pitch());
        let r = DD::from_f64(plan.radius_m);
        let inv_u2 = DD::ONE / u.sqr();
        let want1 = (r * (DD::ONE + inv_u2 * 0.5).sqrt()).to_f64();
        let want2 = (r * (DD::ONE + inv_u2).sqrt()).to_f64();
        let dev1 = (self.d_plateau_end / want1 - 1.0).abs();
        let dev2 = (self.d_falloff_start / want2 - 1.0).abs();
        let tol = 4.0 * f64::EPSILON;
        let c = CheckResult::new(
            "boundary-distances",
            CheckKind::Verification,
            "the plateau end d = R·√(1 + f²/(2a²)) and falloff start d = R·√(1 + f²/a²) in f64, and every frame's regime (from ρ = tan α against a/f) against them",
            "the same closed forms in double-double; the boundary distances for each frame's regime",
            "4 ulps on the distances; frames within 4 ulps of a boundary may fall either way",
        );
        let mut failing = self.regime_mismatches.clone();
        let mut bad = self.regime_mismatch_count > 0;
        for (got, want) in [(self.d_plateau_end, want1), (self.d_falloff_start, want2)] {
            if (got / want - 1.0).abs() > tol {
                bad = true;
                failing.insert(
                    0,
                    FailingFrame {
                        frame: None,
                        time_s: f64::NAN,
                        distance_m: got,
                        regime: Regime::Transition,
                        value: got,
                        reference: want,
                        allowance: tol * want,
                    },
                );
            }
        }
        let c = CheckResult {
            frames_checked: self.frames,
            measured: dev1.max(dev2),
            tolerance: tol,
            failing_frames: failing,
            ..c
        };
        c.verdict(
            bad,
            format!(
                "plateau end {:.17e} m, falloff start {:.17e} m ({:.1e}, {:.1e} relative from double-double); {} of {} frames classified against another regime",
                self.d_plateau_end, self.d_falloff_start, dev1, dev2, self.regime_mismatch_count, self.frames
            ),
        )
    }

    fn boundary_time_check(&self) -> CheckResult {
        let plan = self.plan;
        let b = self.boundaries();
        let ballistic = matches!(
            plan.trajectory,
            crate::trajectory::TrajectoryPlan::Ballistic { .. }
        );
        let (kind, reference) = if ballistic {
            (
                CheckKind::Verification,
                "the radial Kepler time of flight in closed form (elliptic, parabolic or hyperbolic by the energy), independent of the Dormand–Prince integration the times were found on",
            )
        } else {
            (
                CheckKind::Identity,
                "d(t) = d₀ + v·t at the time t = (d − d₀)/v: the same closed form inverted",
            )
        };
        let tol = 1e-12;
        let c = CheckResult::new(
            "boundary-times",
            kind,
            "the times at which the trajectory reaches the plateau end and the falloff start",
            reference,
            "1e-12 relative",
        );
        let pts: Vec<(&str, boundaries::BoundaryPoint)> = [
            ("plateau end", b.plateau_end),
            ("falloff start", b.falloff_start),
        ]
        .into_iter()
        .filter_map(|(n, p)| p.map(|p| (n, p)))
        .collect();
        if pts.is_empty() {
            return c.not_applicable(
                "the frames reach neither the plateau end nor the falloff start".into(),
            );
        }
        let mut worst: f64 = 0.0;
        let mut failing_frames = Vec::new();
        let mut parts = Vec::new();
        for (name, p) in pts {
            let (reference, got) = if ballistic {
                match boundaries::kepler_time(plan, p.distance_m) {
                    Some(t) => (t, p.time_s),
                    None => continue,
                }
            } else {
                (
                    p.distance_m,
                    boundaries::distance_at(plan, p.time_s).unwrap_or(f64::NAN),
                )
            };
            let rel = ((got - reference) / reference).abs();
            worst = worst.max(rel);
            parts.push(format!(
                "{name} t = {:.15e} s ({:.1e} relative)",
                p.time_s, rel
            ));
            if rel.is_nan() || rel > tol {
                failing_frames.push(FailingFrame {
                    frame: None,
                    time_s: p.time_s,
                    distance_m: p.distance_m,
                    regime: Regime::Transition,
                    value: got,
                    reference,
                    allowance: tol * reference.abs(),
                });
            }
        }
        let failed = !failing_frames.is_empty();
        CheckResult {
            measured: worst,
            tolerance: tol,
            failing_frames,
            ..c
        }
        .verdict(failed, parts.join("; "))
    }

    fn plateau_check(&self) -> CheckResult {
        let kind = if self.closed_form {
            CheckKind::Identity
        } else {
            CheckKind::Verification
        };
        let c = CheckResult::new(
            "plateau",
            kind,
            "every plateau frame of a uniform emitter reads L₀ (radiance is conserved along a ray)",
            if self.closed_form {
                "L₀: the closed form returns L₀ on the plateau by construction"
            } else {
                "L₀"
            },
            "the value's error estimate (3σ for sampling methods) + 2 ulps",
        );
        if self.plan.surface.uniform_radiance().is_none() {
            return c
                .not_applicable("a sunlit surface has no constant plateau (see the note)".into());
        }
        let s = &self.plateau;
        if s.checked == 0 {
            return c.not_applicable("no plateau frame".into());
        }
        CheckResult {
            frames_checked: s.checked,
            measured: s.worst_rel,
            tolerance: s.worst_allowance_rel,
            failing_frames: s.failing.clone(),
            ..c
        }
        .verdict(
            s.failures > 0,
            format!(
                "{} plateau frames equal L₀ to {:.1e} relative",
                s.checked, s.worst_rel
            ),
        )
    }

    fn inverse_square_check(&self) -> CheckResult {
        let kind = if self.closed_form {
            CheckKind::Identity
        } else {
            CheckKind::Verification
        };
        let c = CheckResult::new(
            "falloff-inverse-square",
            kind,
            "every falloff frame of a uniform emitter with irradiance weighting: (d/R)²·value/L₀ = π/G_pix, exact 1/d²",
            if self.closed_form {
                "π/G_pix in double-double; the closed form is L₀·π(R/d)²/G_pix by construction"
            } else {
                "π/G_pix in double-double"
            },
            "the value's relative error estimate (3σ for sampling methods) + 6 ulps",
        );
        let plan = self.plan;
        if plan.surface.uniform_radiance().is_none()
            || plan.camera.weighting != Weighting::Irradiance
        {
            return c.not_applicable(
                "exact only for a uniform emitter with irradiance weighting".into(),
            );
        }
        let s = &self.inverse_square;
        if s.checked == 0 {
            return c.not_applicable("no falloff frame".into());
        }
        CheckResult {
            frames_checked: s.checked,
            measured: s.worst_rel,
            tolerance: s.worst_allowance_rel,
            failing_frames: s.failing.clone(),
            ..c
        }
        .verdict(
            s.failures > 0,
            format!(
                "(d/R)²·value/L₀ over {} falloff frames equals π/G_pix to {:.1e} relative",
                s.checked, s.worst_rel
            ),
        )
    }

    fn slope_check(&self) -> CheckResult {
        let plan = self.plan;
        let uniform = plan.surface.uniform_radiance().is_some();
        let c = CheckResult::new(
            "falloff-slope",
            CheckKind::Property,
            "the far falloff's least-squares log-log slope tends to −2",
            "−2",
            if uniform {
                "20·(R/d)² (the corrections of film-area and solid-angle weighting)"
            } else {
                "20·R/d (a sunlit sphere's near side is R closer than its centre)"
            },
        );
        let Some((slope, d_lo, n)) = self.tail_slope() else {
            return c.not_applicable("fewer than two falloff frames to fit".into());
        };
        let r_over_d = plan.radius_m / d_lo;
        let tol = if uniform {
            (20.0 * r_over_d * r_over_d).max(1e-9)
        } else {
            (20.0 * r_over_d).max(1e-9)
        };
        CheckResult {
            frames_checked: n as u64,
            measured: slope,
            tolerance: tol,
            ..c
        }
        .verdict(
            (slope + 2.0).is_nan() || (slope + 2.0).abs() > tol,
            format!(
                "log-log slope {slope:.12} fitted over {n} far-falloff frames from d = {d_lo:.3e} m (allowed |slope + 2| ≤ {tol:.1e})"
            ),
        )
    }

    fn converged_check(&self) -> CheckResult {
        let c = CheckResult::new(
            "integrator-converged",
            CheckKind::Status,
            "every frame's pixel and whole-body integrals met the requested tolerance within their panel budgets",
            "the integrator's own report",
            "0 unconverged frames",
        );
        if self.frames == 0 {
            return c.not_applicable("no frame".into());
        }
        CheckResult {
            frames_checked: self.frames,
            measured: self.unconverged_count as f64,
            tolerance: 0.0,
            failing_frames: self.unconverged.clone(),
            ..c
        }
        .verdict(
            self.unconverged_count > 0,
            format!(
                "{} of {} frame(s) did not reach the requested tolerance (largest relative error estimate {:.1e})",
                self.unconverged_count, self.frames, self.max_rel_error_estimate
            ),
        )
    }

    /// Least-squares slope of ln v against ln d over the far falloff tail.
    fn tail_slope(&self) -> Option<(f64, f64, usize)> {
        let far: Vec<_> = self
            .tail
            .iter()
            .filter(|p| p.0 >= 10.0 * self.d_falloff_start)
            .copied()
            .collect();
        let pts = if far.len() >= 2 {
            far
        } else {
            self.tail.clone()
        };
        if pts.len() < 2 {
            return None;
        }
        let n = pts.len() as f64;
        let (mx, my) = pts
            .iter()
            .fold((0.0, 0.0), |a, p| (a.0 + p.0.ln() / n, a.1 + p.1.ln() / n));
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for p in &pts {
            let dx = p.0.ln() - mx;
            sxy += dx * (p.1.ln() - my);
            sxx += dx * dx;
        }
        if sxx <= 0.0 {
            return None;
        }
        let d_lo = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        Some((sxy / sxx, d_lo, pts.len()))
    }
}

/// A ratio for a note: four decimals between 0.01 and 100 (0.8123), three significant
/// digits in scientific notation beyond (3.53e6, 2.10e-5), never "3531793.8201".
fn ratio_text(r: f64) -> String {
    if r.is_finite() && r != 0.0 && !(0.01..100.0).contains(&r.abs()) {
        format!("{r:.2e}")
    } else {
        format!("{r:.4}")
    }
}

#[cfg(test)]
mod ratio_text_tests {
    #[test]
    fn far_ratios_keep_significant_digits_not_decimals() {
        assert_eq!(super::ratio_text(3531793.8201), "3.53e6");
        assert_eq!(super::ratio_text(0.81234), "0.8123");
        assert_eq!(super::ratio_text(2.1e-5), "2.10e-5");
    }
}
