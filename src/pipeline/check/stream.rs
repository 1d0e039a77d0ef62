//! The checks' streaming side: a [`Checker`] is built from the plan, takes in every frame once
//! ([`Checker::observe`]: O(1) state per check plus the bounded sample for the references) and
//! answers what the run reports beside the verdicts (boundaries, error estimates, notes).
//! Separate from the checks themselves, which only read what was gathered here.

use super::verify::{Pair, PairStats};
use super::{failing, Checker, Verify, BATCH, MAX_LISTED};
use crate::camera::regime::Regime;
use crate::camera::Weighting;
use crate::config::Plan;
use crate::integrate::dd_reference as ddref;
use crate::numeric::dd::DD;
use crate::pipeline::boundaries::{self, Boundaries};
use crate::pipeline::sequence::FrameRecord;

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
    pub(super) fn bar(&self, error: f64) -> f64 {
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
