//! The checks every run performs: the plateau, the 1/d² falloff, the transition distances
//! and the agreement of every computed value with an independent second computation.
//!
//! Checks stream: they see each frame once and keep O(1) state, plus a bounded sample of
//! frames (spread over each regime) on which the independent references are evaluated.

use crate::camera::regime::{falloff_start_distance, plateau_end_distance, Regime, SphereView};
use crate::config::Plan;
use crate::integrate::raycast::iterated_pixel_value;
use crate::pipeline::sequence::{FrameRecord, PixelEvaluator};
use serde::Serialize;

/// One check's verdict, with the figure measured and the tolerance it was held to.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckResult {
    pub name: String,
    pub passed: bool,
    pub measured: f64,
    pub tolerance: f64,
    pub detail: String,
}

/// Frames sampled per regime for the independent references.
const SAMPLES_PER_REGIME: usize = 24;

/// Streaming state of the checks.
pub struct Checker<'a> {
    plan: &'a Plan,
    eval: PixelEvaluator<'a>,
    d_plateau_end: f64,
    d_falloff_start: f64,
    // plateau
    plateau_frames: u64,
    plateau_max_dev: f64,
    plateau_first_last: Option<(f64, f64)>,
    // falloff
    falloff_frames: u64,
    d2v_min: f64,
    d2v_max: f64,
    tail: Vec<(f64, f64)>,
    // regime consistency
    regime_mismatches: u64,
    // exact vs quadrature: the sample reservoir (deterministic stride per regime)
    samples: Vec<FrameRecord>,
    seen: [u64; 3],
    stride: [u64; 3],
    // integrator honesty
    pub max_error_estimate: f64,
    pub max_rel_error_estimate: f64,
    error_estimates: Vec<f64>,
    unconverged: u64,
    // the whole body's irradiance: convergence, and pixel × G_pix in the falloff
    body_unconverged: u64,
    body_falloff_frames: u64,
    body_falloff_worst: f64,
    body_falloff_failures: u64,
    /// A sampling integrator: checks hold values to their error bars.
    sampling: bool,
}

fn regime_index(r: Regime) -> usize {
    match r {
        Regime::Plateau => 0,
        Regime::Transition => 1,
        Regime::Falloff => 2,
    }
}

impl<'a> Checker<'a> {
    pub fn new(plan: &'a Plan) -> Self {
        let u = plan.camera.half_pitch();
        let n = plan.frames.count;
        let stride = (
            (n / SAMPLES_PER_REGIME as u64).max(1),
            (n / SAMPLES_PER_REGIME as u64).max(1),
        );
        Checker {
            plan,
            eval: PixelEvaluator::new(plan),
            d_plateau_end: plateau_end_distance(plan.radius_m, u),
            d_falloff_start: falloff_start_distance(plan.radius_m, u),
            plateau_frames: 0,
            plateau_max_dev: 0.0,
            plateau_first_last: None,
            falloff_frames: 0,
            d2v_min: f64::INFINITY,
            d2v_max: f64::NEG_INFINITY,
            tail: Vec::new(),
            regime_mismatches: 0,
            samples: Vec::new(),
            seen: [0; 3],
            stride: [stride.0, stride.1, stride.1],
            max_error_estimate: 0.0,
            max_rel_error_estimate: 0.0,
            error_estimates: Vec::new(),
            unconverged: 0,
            body_unconverged: 0,
            body_falloff_frames: 0,
            body_falloff_worst: 0.0,
            body_falloff_failures: 0,
            sampling: plan.integrator.method.is_sampling(),
        }
    }

    pub fn plateau_end_distance_m(&self) -> f64 {
        self.d_plateau_end
    }
    pub fn falloff_start_distance_m(&self) -> f64 {
        self.d_falloff_start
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

    pub fn observe(&mut self, r: &FrameRecord) {
        let v = r.pixel.value;
        let d = r.distance_m;
        self.max_error_estimate = self.max_error_estimate.max(r.pixel.error);
        if v > 0.0 {
            self.max_rel_error_estimate = self.max_rel_error_estimate.max(r.pixel.error / v);
        }
        if !r.pixel.converged {
            self.unconverged += 1;
        }
        if self.error_estimates.len() < 100_000 {
            self.error_estimates.push(r.pixel.error);
        }
        // regime consistency with the transition distances (frames within 1e-12 of a
        // boundary may fall either way)
        let near = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;
        let expected = if d <= self.d_plateau_end {
            Regime::Plateau
        } else if d >= self.d_falloff_start {
            Regime::Falloff
        } else {
            Regime::Transition
        };
        if expected != r.regime && !near(d, self.d_plateau_end) && !near(d, self.d_falloff_start) {
            self.regime_mismatches += 1;
        }
        self.observe_body(r);
        match r.regime {
            Regime::Plateau => {
                self.plateau_frames += 1;
                if let Some(l0) = self.plan.surface.uniform_radiance() {
                    // a sampling method is held to its own error bar: only the deviation
                    // beyond 3σ counts
                    let slack = if self.sampling {
                        3.0 * r.pixel.error / l0
                    } else {
                        0.0
                    };
                    let dev = ((v / l0 - 1.0).abs() - slack).max(0.0);
                    self.plateau_max_dev = self.plateau_max_dev.max(dev);
                }
                let fl = self.plateau_first_last.get_or_insert((v, v));
                fl.1 = v;
            }
            Regime::Falloff => {
                self.falloff_frames += 1;
                if self.sampling {
                    // noisy values: the excess over 3σ of the deviation from the closed form
                    if let Some(e) = r.exact.filter(|&e| e > 0.0) {
                        let dev = (((v - e).abs() - 3.0 * r.pixel.error) / e).max(0.0);
                        self.d2v_min = self.d2v_min.min(1.0);
                        self.d2v_max = self.d2v_max.max(1.0 + dev);
                    }
                } else {
                    // (d/R)²·v/L_max rather than d²·v, which overflows for L₀ = 1e300
                    let q = d / self.plan.radius_m;
                    let d2v = q * q * (v / self.plan.surface.max_radiance().max(f64::MIN_POSITIVE));
                    self.d2v_min = self.d2v_min.min(d2v);
                    self.d2v_max = self.d2v_max.max(d2v);
                }
                // keep the far tail for the slope fit: frames beyond 10× the falloff start, or
                // the last falloff frames (bounded)
                if v > 0.0 {
                    if self.tail.len() >= 4096 {
                        // thin out evenly: keep every other point
                        let kept: Vec<_> = self.tail.iter().step_by(2).copied().collect();
                        self.tail = kept;
                    }
                    self.tail.push((d, v));
                }
            }
            Regime::Transition => {}
        }
        let k = regime_index(r.regime);
        if self.seen[k] % self.stride[k] == 0
            && self.samples.iter().filter(|s| s.regime == r.regime).count() < SAMPLES_PER_REGIME
        {
            self.samples.push(*r);
        }
        self.seen[k] += 1;
    }

    /// The body's irradiance must converge; in the falloff, with irradiance weighting and a
    /// deterministic pixel method, the pixel holds the whole disk, so value · G_pix is the same
    /// integral over another rectangle and must agree within both error estimates.
    fn observe_body(&mut self, r: &FrameRecord) {
        let b = &r.body_irradiance;
        if !b.converged {
            self.body_unconverged += 1;
        }
        let cam = &self.plan.camera;
        if r.regime != Regime::Falloff
            || cam.weighting != crate::camera::Weighting::Irradiance
            || self.plan.integrator.method.is_sampling()
        {
            return;
        }
        self.body_falloff_frames += 1;
        let g = cam.weighting.centre_pixel_integral(cam.half_pitch());
        let from_pixel = r.pixel.value * g;
        let diff = (from_pixel - b.value).abs();
        let tol = self.plan.integrator.tolerance;
        let allowed = 4.0 * (r.pixel.error * g + b.error) + (10.0 * tol + 1e-14) * b.value.abs();
        if b.value > 0.0 {
            self.body_falloff_worst = self.body_falloff_worst.max(diff / b.value);
        }
        if diff > allowed {
            self.body_falloff_failures += 1;
        }
    }

    /// Observations that are not pass/fail: the sunlit plateau's droop.
    ///
    /// A ratio near 1 keeps four decimals (0.8123), a far one significant digits (3.53e6),
    /// never "3531793.8201".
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

    /// Evaluate the checks.
    pub fn finish(&self) -> Vec<CheckResult> {
        let mut out = Vec::new();
        let plan = self.plan;
        let u = plan.camera.half_pitch();
        let uniform = plan.surface.uniform_radiance();

        // 1. transition distances put the outline on the pixel's corner and edge
        let v1 = SphereView::new(plan.radius_m, self.d_plateau_end);
        let v2 = SphereView::new(plan.radius_m, self.d_falloff_start);
        let dev = (v1.tan_alpha / (2f64.sqrt() * u) - 1.0)
            .abs()
            .max((v2.tan_alpha / u - 1.0).abs());
        out.push(CheckResult {
            name: "transition-distances".into(),
            passed: dev <= 1e-12 && self.regime_mismatches == 0,
            measured: dev,
            tolerance: 1e-12,
            detail: format!(
                "ρ = √2·a at d = {:.6e} m and ρ = a at d = {:.6e} m (relative deviation of ρ {dev:.1e}); {} frame(s) classified against those distances",
                self.d_plateau_end, self.d_falloff_start, self.regime_mismatches
            ),
        });

        // 2. plateau
        if self.plateau_frames > 0 {
            if let Some(l0) = uniform {
                out.push(CheckResult {
                    name: "plateau".into(),
                    passed: self.plateau_max_dev <= 1e-12,
                    measured: self.plateau_max_dev,
                    tolerance: 1e-12,
                    detail: format!(
                        "{} plateau frames equal L₀ = {} W m⁻² sr⁻¹ (largest relative deviation {:.1e}{})",
                        self.plateau_frames,
                        crate::numeric::fmt::human(l0),
                        self.plateau_max_dev,
                        if self.sampling { " beyond 3σ of the sampling error" } else { "" }
                    ),
                });
            }
        }

        // 3. falloff: d²·value constant (uniform, irradiance) and the slope → −2
        if self.falloff_frames > 0 {
            if uniform.is_some() && plan.camera.weighting == crate::camera::Weighting::Irradiance {
                let spread = if self.d2v_max > 0.0 {
                    self.d2v_max / self.d2v_min - 1.0
                } else {
                    0.0
                };
                out.push(CheckResult {
                    name: "falloff-inverse-square".into(),
                    passed: spread <= 1e-12,
                    measured: spread,
                    tolerance: 1e-12,
                    detail: format!(
                        "d²·value over {} falloff frames is constant to {spread:.1e}{} (exact 1/d² with irradiance weighting)",
                        self.falloff_frames,
                        if self.sampling { " beyond 3σ of the sampling error" } else { "" }
                    ),
                });
            }
            if let Some((slope, d_lo, n)) = self.tail_slope() {
                // uniform sphere: corrections O((R/d)²) (film-area, solid-angle); a sunlit
                // surface's near side is R closer than its centre: corrections O(R/d)
                let r_over_d = plan.radius_m / d_lo;
                let (tol, law) = if uniform.is_some() {
                    ((20.0 * r_over_d * r_over_d).max(1e-9), "20·(R/d)²")
                } else {
                    ((20.0 * r_over_d).max(1e-9), "20·R/d")
                };
                out.push(CheckResult {
                    name: "falloff-slope".into(),
                    passed: (slope + 2.0).abs() <= tol,
                    measured: slope,
                    tolerance: tol,
                    detail: format!(
                        "log-log slope {slope:.12} fitted over {n} far-falloff frames from d = {d_lo:.3e} m (tends to −2; allowed |slope + 2| ≤ {law})"
                    ),
                });
            }
        }

        // 4. every computed value against an independent second computation
        out.push(self.pairs_check());

        // 5. the whole body's irradiance
        out.push(CheckResult {
            name: "body-irradiance".into(),
            passed: self.body_unconverged == 0 && self.body_falloff_failures == 0,
            measured: self.body_falloff_worst,
            tolerance: 10.0 * plan.integrator.tolerance,
            detail: format!(
                "{} frame(s) did not converge; in {} falloff frame(s) pixel × G_pix equals the full-disk irradiance to {:.1e} relative ({} beyond the error estimates)",
                self.body_unconverged,
                self.body_falloff_frames,
                self.body_falloff_worst,
                self.body_falloff_failures
            ),
        });

        // 6. integrator convergence
        out.push(CheckResult {
            name: "integrator-converged".into(),
            passed: self.unconverged == 0,
            measured: self.unconverged as f64,
            tolerance: 0.0,
            detail: format!(
                "{} frame(s) did not reach the requested tolerance (largest relative error estimate {:.1e})",
                self.unconverged, self.max_rel_error_estimate
            ),
        });
        out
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

    /// Sampled frames: closed form vs adaptive quadrature (uniform), or adaptive quadrature
    /// vs ray-cast Gauss–Legendre (sunlit), each within the stated tolerance.
    fn pairs_check(&self) -> CheckResult {
        let plan = self.plan;
        let tol = plan.integrator.tolerance;
        let mut worst: f64 = 0.0;
        let mut failures = Vec::new();
        let mut tolerance_used: f64 = 0.0;
        for s in &self.samples {
            let view = self.eval.view(s.distance_m);
            let fp = self.eval.footprint(view);
            if let Some(exact) = s.exact {
                // the closed form against the quadrature of the same uniform sphere
                let q = fp.quadrature_value(tol).value;
                let rel = if exact > 0.0 {
                    (q - exact).abs() / exact
                } else {
                    q.abs()
                };
                let allowed = 10.0 * tol;
                tolerance_used = tolerance_used.max(allowed);
                worst = worst.max(rel);
                if rel > allowed {
                    failures.push(format!(
                        "frame {}: exact {exact} vs quadrature {q}",
                        s.frame
                    ));
                }
                // the run's own value (any method) against the closed form
                let own = (s.pixel.value - exact).abs();
                // an error estimate is a bound for the deterministic methods and a standard
                // error (1σ) for the sampling ones: those are held to 3σ
                let bar = if self.sampling {
                    3.0 * s.pixel.error
                } else {
                    s.pixel.error
                };
                if own > bar.max(10.0 * f64::EPSILON * exact) + 10.0 * tol * exact {
                    failures.push(format!(
                        "frame {}: value {} vs exact {exact} beyond its error estimate {}",
                        s.frame, s.pixel.value, s.pixel.error
                    ));
                }
            } else {
                let (g_hi, g_lo) = (iterated_pixel_value(&fp, 48), iterated_pixel_value(&fp, 24));
                let scale = plan.surface.max_radiance().max(1e-300);
                let allowed = 4.0 * (g_hi - g_lo).abs() + 1e-9 * scale + 4.0 * s.pixel.error;
                let diff = (s.pixel.value - g_hi).abs();
                let rel = diff / scale;
                worst = worst.max(rel);
                tolerance_used = tolerance_used.max(allowed / scale);
                if diff > allowed {
                    failures.push(format!("frame {}: value {} vs ray-cast iterated Gauss–Legendre {g_hi} (allowed {allowed:.1e})", s.frame, s.pixel.value));
                }
            }
        }
        let name = if plan.surface.uniform_radiance().is_some() {
            "exact-vs-quadrature"
        } else {
            "quadrature-vs-ray-casting"
        };
        CheckResult {
            name: name.into(),
            passed: failures.is_empty(),
            measured: worst,
            tolerance: tolerance_used,
            detail: if failures.is_empty() {
                format!("{} sampled frames across the regimes agree (largest relative difference {worst:.1e})", self.samples.len())
            } else {
                format!(
                    "{} of {} sampled frames disagree: {}",
                    failures.len(),
                    self.samples.len(),
                    failures.join("; ")
                )
            },
        }
    }
}

/// A ratio for a note: four decimals between 0.01 and 100 (0.8123), three significant
/// digits in scientific notation beyond (3.53e6, 2.10e-5).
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
