//! Radial ballistic flight above a central body: the distance `r(t)` of a point that moves
//! along a radius under the body's gravity alone, `r'' = −GM/r²`, from a given start distance
//! and radial speed (positive outward).
//!
//! # Method
//!
//! Dormand–Prince 5(4) (the pair of Hairer, Nørsett & Wanner's `DOPRI5`): seven stages with
//! FSAL, so six right-hand-side evaluations per step; the 5th-order solution is propagated
//! (local extrapolation) and the embedded 4th-order one only estimates the error. The step size
//! follows Hairer's PI (Lund-stabilised) controller, `β = 0.04`, safety 0.9, the new step kept
//! within `[0.2, 10]` times the old one and never larger than the last step after a rejection.
//! States at requested times are never stepped to: each accepted step stores Shampine's
//! continuous extension (Hairer's `CONTD5`, coefficients `d1…d7`), a 4th-order interpolant
//! from which any time inside the step is evaluated. Steps are chosen by the error controller
//! alone, so millions of frame times cost no more steps than a few.
//!
//! # Well-scaled variables
//!
//! The equation is not integrated in `(r, v)`. With the length unit `L = r₀` (the start
//! distance), the time unit `T = √(r₀³/GM)` and the speed unit `V = L/T = √(GM/r₀)`, write
//! `ρ = r/L`, `w = v/V`, `τ = t/T` and integrate
//!
//! ```text
//!     U = ρ^{3/2},   Q = ρ^{1/2}·w,      dU/dτ = (3/2)·Q,   dQ/dτ = (Q² − 2)/(2U),
//! ```
//!
//! an exact rewriting of `r'' = −GM/r²` (differentiate `Q = √ρ·ρ'` and use `ρ'' = −1/ρ²`).
//! The specific energy is `E/(GM/r₀) = (Q² − 2)/(2ρ)`, so `Q² − 2` *is* the energy and is
//! evaluated with one rounding (`mul_add`). Why:
//!
//! * the escape (parabolic) trajectory is the straight line `U = 1 + (3/2)√2·τ`,
//!   `Q = √2`, integrated exactly by any Runge–Kutta method; near-escape trajectories differ
//!   from it by a slowly varying term whose *own* size sets the error, not the size of `r`;
//! * the parabola is unstable to energy errors: an energy error `δE = ε·GM/r₀` grows into a
//!   relative distance error of about `(ε/5)·r/r₀`, and `r/r₀ ≈ 7.5·10⁴` at t = 10¹⁰ s for
//!   the Moon. Integrated in `(r, v)`, rounding (ε ≈ 10⁻¹⁶ per step) and local truncation
//!   errors in the energy then cost more than the 1e-10 the escape case needs (see below);
//!   in `(U, Q)` the energy is carried by `Q² − 2` at full relative precision;
//! * the fall towards the centre is regular in `(U, Q)` (`dU/dτ` stays bounded while `v`
//!   diverges), so the step that crosses the surface needs no special care.
//!
//! The output is converted back with `r = r₀·∛U²`, `v = V·Q/∛U`.
//!
//! # Tolerances
//!
//! `rtol` is the relative tolerance on each of `U` and `Q` per step (a relative error `δ` in `U`
//! is `(2/3)δ` in `r`); `atol_m` is an absolute tolerance in metres, applied in the scaled
//! variables as `atol_m/r₀` to both components (it only matters when `Q` passes through zero
//! at apogee). The error norm is Hairer's RMS over the two components. `rtol` must lie in
//! `[MIN_RTOL, 0.1]`; `1e-12` with `atol_m = 1e-6` is a good choice (see the numbers below).
//!
//! # Impact
//!
//! `r` is concave in `t` (`r'' < 0`), so it cannot dip below the surface inside a step whose
//! end points are above it. When an accepted step ends at or below the surface radius, the
//! impact time is found by bisection on the step's interpolant to the last bit; times after it
//! give [`BallisticError::Impact`], and no returned distance is ever below the surface radius.
//! [`Ballistic::predicted_impact_time_s`] gives the same time in closed form (radial Kepler
//! motion) without integrating.
//!
//! # Verification (tests at the end of this file)
//!
//! With the Moon (`GM = 4.9028e12 m³/s²`, `r₀ = 1.7384e6 m`, surface 1.7374e6 m),
//! `rtol = 1e-12`, `atol_m = 1e-6`; measured values in brackets:
//!
//! * exact escape speed against [`escape_distance_exact`] at 1000 log-spaced times from
//!   1e-3 s to 1e10 s: relative error ≤ 1e-10 required [1.0e-12, in 15 steps; the residue is
//!   the rounding of `√(2GM/r₀)` itself, an energy of ~1e-16·GM/r₀ amplified by the
//!   parabola's instability]. For comparison, the same integrator in `(r, v)` (a scratch
//!   variant, not kept) gives 1.1e-8 in 964 steps at this `rtol` and still 2.6e-9 in 2051
//!   steps at `rtol = 1e-14`;
//! * 1.5·v_esc to 1e10 s, and 0.8·v_esc up through apogee and down to just before impact:
//!   energy `v²/2 − GM/r` conserved to ≤ 1e-10 of GM/r₀ [9.8e-12 in 1081 steps; 2.2e-12 in
//!   218 steps], distance within 1e-9 of the closed-form radial Kepler solution [3.5e-12;
//!   2.3e-11];
//! * impact time against the closed form to ≤ 1e-9 relative [≤ 1e-11 for upward starts at
//!   0.3, 0.8 and 0.99·v_esc, ≤ 1e-12 for inward (bound, parabolic, hyperbolic) and
//!   zero-speed starts], and the closed form itself against 40-digit quadrature to 1e-14;
//!   random starts (proptest) from 1 m to 10⁴ km up at ±2·v_esc;
//! * the dense output against states integrated exactly to the same times with a tight
//!   tolerance [≤ 4·rtol at rtol = 1e-8 and 1e-6], and its local error shrinking as h⁵
//!   (ratio 32 per halving on the harmonic oscillator; a one-unit change in the last digit of
//!   a `d4` denominator already fails this), which checks `d1…d7`;
//! * `t = 0` returns the start state bit for bit, equal times repeat, decreasing times fail,
//!   and 10⁶ frames take exactly the steps of 10³.
//!
//! Short falls: the impact time of a fall over `Δr` is known to about `1e-16·r₀/Δr` relative
//! (the resolution of `r` near `r₀`), i.e. 1e-10 for a 1 m fall.

use super::ode::{dopri_attempt, error_estimate, Segment, BETA, EXPO1, FACC1, FACC2, SAFE, Y};
use crate::numeric::series::{sinh_minus_x, x_minus_sin};
use thiserror::Error;

/// Inputs of one radial flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallisticParams {
    /// Gravitational parameter GM of the central body, m³/s².
    pub gm_m3_s2: f64,
    /// Distance from the body's centre at t = 0, m (at or above the surface).
    pub start_distance_m: f64,
    /// Radial speed at t = 0, m/s, positive outward.
    pub speed_m_s: f64,
    /// Radius of the surface the point may hit, m (> 0).
    pub surface_radius_m: f64,
    /// Relative tolerance per step, in `[MIN_RTOL, 0.1]`.
    pub rtol: f64,
    /// Absolute tolerance per step, m (≥ 0).
    pub atol_m: f64,
}

/// Distance from the centre and radial speed (positive outward) at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadialState {
    /// Distance from the body's centre, m.
    pub distance_m: f64,
    /// Radial speed, m/s, positive outward.
    pub speed_m_s: f64,
}

/// Why a state could not be produced.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BallisticError {
    /// The requested time lies after the point has hit the surface.
    #[error("the camera reaches the surface at t = {impact_time_s} s")]
    Impact {
        /// Time the camera reaches the surface \[s\].
        impact_time_s: f64,
    },
    /// Requested times must not decrease from one call to the next.
    #[error("requested time {requested_s} s is before the previous request {previous_s} s")]
    TimeNotMonotone {
        /// The previous request \[s\].
        previous_s: f64,
        /// This request \[s\].
        requested_s: f64,
    },
    /// The controller asked for a step that no longer advances time.
    #[error("step size underflow at t = {t_s} s (step {step_s} s)")]
    StepSizeUnderflow {
        /// Time reached \[s\].
        t_s: f64,
        /// The step asked for \[s\].
        step_s: f64,
    },
    /// The state or step size became infinite or NaN.
    #[error("non-finite state or step at t = {t_s} s")]
    NonFinite {
        /// Time reached \[s\].
        t_s: f64,
    },
    /// A parameter is out of range (see [`BallisticParams`]).
    #[error("invalid ballistic parameter {name} = {value}")]
    InvalidParameter {
        /// The parameter's field name in [`BallisticParams`].
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A requested time is negative, infinite or NaN.
    #[error("invalid time t = {t_s} s (must be finite and >= 0)")]
    InvalidTime {
        /// The requested time \[s\].
        t_s: f64,
    },
}

/// Work done so far by one [`Ballistic`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BallisticStats {
    /// Steps accepted by the error test.
    pub accepted_steps: u64,
    /// Attempts rejected (error estimate > 1, or a non-finite stage).
    pub rejected_steps: u64,
    /// Right-hand-side evaluations: f(y₀), the one of the initial step-size guess and six per
    /// attempted step (FSAL).
    pub function_evaluations: u64,
    /// Largest error estimate of an accepted step in controller units (≤ 1).
    pub max_error_norm: f64,
    /// The same times `rtol`: the largest local error estimate relative to the solution.
    pub max_local_error_rel: f64,
    /// End of the last accepted step, s.
    pub t_reached_s: f64,
    /// Size of the last accepted step, s.
    pub last_step_s: f64,
}

/// Smallest accepted `rtol`; below it the error estimate is rounding noise.
pub const MIN_RTOL: f64 = 1e-14;
/// Largest accepted `rtol`.
pub const MAX_RTOL: f64 = 0.1;

/// Escape speed `√(2GM/r)` at distance `r`, m/s.
pub fn escape_speed_m_s(gm_m3_s2: f64, distance_m: f64) -> f64 {
    (2.0 * gm_m3_s2 / distance_m).sqrt()
}

/// Distance at time `t` of a point leaving `r0` at exactly the escape speed (parabolic radial
/// orbit): `r^{3/2} = r0^{3/2} + (3/2)·√(2GM)·t`.
pub fn escape_distance_exact(r0: f64, gm: f64, t: f64) -> f64 {
    let u = r0 * r0.sqrt() + 1.5 * (2.0 * gm).sqrt() * t;
    let c = u.cbrt();
    c * c
}

/// `(dU/dτ, dQ/dτ)`; `Q² − 2` with a single rounding because it is the energy.
fn rhs(y: &Y) -> Y {
    [1.5 * y[1], y[1].mul_add(y[1], -2.0) / (2.0 * y[0])]
}

/// Streaming evaluator of one radial flight (see the module documentation).
#[derive(Debug, Clone)]
pub struct Ballistic {
    params: BallisticParams,
    /// T = √(r₀³/GM), s.
    t_scale_s: f64,
    /// V = √(GM/r₀), m/s.
    v_scale_m_s: f64,
    /// U at the surface, (R/r₀)^{3/2}.
    u_surface: f64,
    /// Scaled absolute tolerance atol_m/r₀.
    atol: f64,
    /// Scaled time at the end of the last accepted step.
    tau: f64,
    /// State and derivative (FSAL) at `tau`.
    y: Y,
    k1: Y,
    /// Proposed next step (0 before the first step: use Hairer's initial guess).
    h: f64,
    facold: f64,
    last_rejected: bool,
    segment: Option<Segment>,
    last_request_s: f64,
    impact_time_s: Option<f64>,
    stats: BallisticStats,
}

fn validate(p: &BallisticParams) -> Result<(), BallisticError> {
    let bad =
        |name: &'static str, value: f64| Err(BallisticError::InvalidParameter { name, value });
    if !(p.gm_m3_s2.is_finite() && p.gm_m3_s2 > 0.0) {
        return bad("gm_m3_s2", p.gm_m3_s2);
    }
    if !(p.surface_radius_m.is_finite() && p.surface_radius_m > 0.0) {
        return bad("surface_radius_m", p.surface_radius_m);
    }
    if !(p.start_distance_m.is_finite() && p.start_distance_m >= p.surface_radius_m) {
        return bad("start_distance_m", p.start_distance_m);
    }
    if !p.speed_m_s.is_finite() {
        return bad("speed_m_s", p.speed_m_s);
    }
    if !(MIN_RTOL..=MAX_RTOL).contains(&p.rtol) {
        return bad("rtol", p.rtol);
    }
    if !(p.atol_m.is_finite() && p.atol_m >= 0.0) {
        return bad("atol_m", p.atol_m);
    }
    Ok(())
}

impl Ballistic {
    /// Validates the parameters and prepares the integration (one right-hand-side evaluation).
    pub fn new(p: BallisticParams) -> Result<Self, BallisticError> {
        validate(&p)?;
        let r0 = p.start_distance_m;
        let v_scale_m_s = (p.gm_m3_s2 / r0).sqrt();
        let t_scale_s = r0 / v_scale_m_s;
        let y = [1.0, p.speed_m_s / v_scale_m_s];
        let ratio = p.surface_radius_m / r0;
        let impact_time_s =
            (p.start_distance_m == p.surface_radius_m && p.speed_m_s <= 0.0).then_some(0.0);
        Ok(Ballistic {
            params: p,
            t_scale_s,
            v_scale_m_s,
            u_surface: ratio * ratio.sqrt(),
            atol: p.atol_m / r0,
            tau: 0.0,
            y,
            k1: rhs(&y),
            h: 0.0,
            facold: 1e-4,
            last_rejected: false,
            segment: None,
            last_request_s: 0.0,
            impact_time_s,
            stats: BallisticStats {
                function_evaluations: 1,
                ..BallisticStats::default()
            },
        })
    }

    /// The parameters this flight was built from.
    pub fn params(&self) -> &BallisticParams {
        &self.params
    }

    /// State at time `t_s` (s, finite, ≥ 0, not less than the previous request). Steps forward
    /// only as far as needed and interpolates inside the current step; `t = 0` returns the
    /// start state exactly. After the surface has been reached, later times give
    /// [`BallisticError::Impact`]; the distance returned is never below the surface radius.
    pub fn state_at(&mut self, t_s: f64) -> Result<RadialState, BallisticError> {
        if !(t_s.is_finite() && t_s >= 0.0) {
            return Err(BallisticError::InvalidTime { t_s });
        }
        if t_s < self.last_request_s {
            return Err(BallisticError::TimeNotMonotone {
                previous_s: self.last_request_s,
                requested_s: t_s,
            });
        }
        self.last_request_s = t_s;
        let start = RadialState {
            distance_m: self.params.start_distance_m,
            speed_m_s: self.params.speed_m_s,
        };
        if t_s == 0.0 {
            return Ok(start);
        }
        let tau = t_s / self.t_scale_s;
        while self.impact_time_s.is_none() && tau > self.tau {
            self.step(f64::INFINITY)?;
        }
        if let Some(impact_time_s) = self.impact_time_s {
            if t_s > impact_time_s {
                return Err(BallisticError::Impact { impact_time_s });
            }
        }
        let Some(seg) = self.segment else {
            // t so small that t/T rounds to 0.
            return Ok(start);
        };
        let theta = ((tau - seg.tau0) / seg.h).clamp(0.0, 1.0);
        self.physical(&seg.eval(theta), t_s)
    }

    /// Impact time, s, once the integration has reached the surface (or `Some(0.0)` for a start
    /// on the surface with a non-positive speed).
    pub fn impact_time_s(&self) -> Option<f64> {
        self.impact_time_s
    }

    /// Work done so far.
    pub fn stats(&self) -> BallisticStats {
        self.stats
    }

    /// Closed-form impact time, s, of the radial Kepler orbit given by `p` (no integration), or
    /// `None` if the point never returns to the surface (outward at or above escape speed) or
    /// `p` is invalid.
    ///
    /// Let `E = v₀²/2 − GM/r₀`, `v_s` the impact speed (`v_s² = v₀² + 2GM(1/R − 1/r₀)`),
    /// `a = GM/(2|E|)`, `c = √(a/GM)` and `w = c·|v|` at a point of the orbit.
    /// * Bound (`E < 0`): `r = a(1 − cos η)`, `t = √(a³/GM)(η − sin η)`. Along the orbit
    ///   `cot(η/2) = c·v`, so the time from a point to apogee is `√(a³/GM)·(2γ + sin 2γ)` with
    ///   `γ = atan w`. Outward starts add the climb from `r₀` and the fall to `R`; inward
    ///   starts take the difference, formed from `β = atan2(1, w)` and
    ///   `tan(γ_s − γ₀) = c(|v_s| − |v₀|)/(1 + w₀w_s)` without cancellation.
    /// * Inward at exactly escape speed (`E = 0`): `t = (r₀^{3/2} − R^{3/2}) / ((3/2)√(2GM))`.
    /// * Inward above it (`E > 0`): `r = a(cosh η − 1)`, `t = √(a³/GM)(sinh η − η)`,
    ///   `coth(η/2) = c·v` (η < 0 on the way in), the swept half-angle from
    ///   `tanh(Δη/2) = c(|v_s| − |v₀|)/(w₀w_s − 1)` with `w² − 1 = 2a/r`.
    ///
    /// `2E·r₀ = v₀²r₀ − 2GM` is formed with error-free products, and no angle is ever taken
    /// as a difference of two nearly equal angles, so the result keeps its relative precision
    /// for short falls, falls from apogee and near-escape speeds alike (the tests check it to
    /// 1e-14 against 40-digit quadrature of `t = ∫dr/|v|`).
    pub fn predicted_impact_time_s(p: &BallisticParams) -> Option<f64> {
        validate(p).ok()?;
        let gm = p.gm_m3_s2;
        let (r0, v0, rs) = (p.start_distance_m, p.speed_m_s, p.surface_radius_m);
        if r0 == rs && v0 <= 0.0 {
            return Some(0.0);
        }
        // n = v₀²r₀ − 2GM = 2E·r₀, with error-free products.
        let sq = v0 * v0;
        let sq_err = v0.mul_add(v0, -sq);
        let prod = sq * r0;
        let prod_err = sq.mul_add(r0, -prod);
        let n = (prod - 2.0 * gm) + (prod_err + sq_err * r0);
        if n >= 0.0 && v0 >= 0.0 {
            return None;
        }
        // v_s² − v₀² = 2GM(1/R − 1/r₀) ≥ 0, and |v_s| − |v₀| without cancellation.
        let dv2 = 2.0 * gm * ((r0 - rs) / (r0 * rs));
        let speed0 = v0.abs();
        let speed_s = (sq + dv2).sqrt();
        let gain = dv2 / (speed_s + speed0);
        if n == 0.0 {
            // r₀^{3/2} − R^{3/2} = (r₀ − R)(r₀ + √(r₀R) + R)/(√r₀ + √R).
            let (s0, ss) = (r0.sqrt(), rs.sqrt());
            let du = (r0 - rs) * (r0 + s0 * ss + rs) / (s0 + ss);
            return Some(du / (1.5 * (2.0 * gm).sqrt()));
        }
        let a = r0 * gm / n.abs();
        let c = (a / gm).sqrt();
        let time_unit = a * c;
        let (w0, ws) = (c * speed0, c * speed_s);
        if n < 0.0 {
            // Time to apogee / √(a³/GM) from a point with w = c|v|: 2γ + sin 2γ, γ = atan w.
            let to_apogee = |w: f64| {
                let g = w.atan();
                2.0 * g + (2.0 * g).sin()
            };
            let delta = if v0 >= 0.0 {
                to_apogee(w0) + to_apogee(ws)
            } else {
                // f(γ_s) − f(γ₀) with f(γ) = 2γ + sin 2γ, δ = γ_s − γ₀, σ = γ_s + γ₀ = π − β₀ − β_s:
                // 2δ + 2cos σ·sin δ = 4δ·sin²((β₀+β_s)/2) + 2cos(β₀+β_s)·(δ − sin δ).
                let b = 1.0_f64.atan2(w0) + 1.0_f64.atan2(ws);
                let d = (c * gain).atan2(1.0 + w0 * ws);
                let s = (0.5 * b).sin();
                4.0 * d * s * s + 2.0 * b.cos() * x_minus_sin(d)
            };
            Some(time_unit * delta)
        } else {
            // w − 1 = (2a/r)/(w + 1) from w² − 1 = 2a/r; |η|/2 = atanh(1/w) = ½·ln(1 + 2/(w − 1)).
            let (w0m1, wsm1) = (2.0 * a / r0 / (w0 + 1.0), 2.0 * a / rs / (ws + 1.0));
            let eta0 = -(2.0 / w0m1).ln_1p();
            let z = c * gain / (w0m1 * ws + wsm1);
            let x = if z < 0.5 {
                z.atanh()
            } else {
                0.5 * ((w0 + 1.0) * wsm1 / (w0m1 * (ws + 1.0))).ln()
            };
            // h(η_s) − h(η₀), h(η) = sinh η − η, with x = (η_s − η₀)/2 and m = (η_s + η₀)/2:
            // 4x·sinh²(m/2) + 2cosh m·(sinh x − x).
            let m = eta0 + x;
            let s = (0.5 * m).sinh();
            Some(time_unit * (4.0 * x * s * s + 2.0 * m.cosh() * sinh_minus_x(x)))
        }
    }

    /// Scaled state → physical state at `t_s`, the distance kept at or above the surface.
    fn physical(&self, y: &Y, t_s: f64) -> Result<RadialState, BallisticError> {
        let c = y[0].cbrt();
        let distance_m = self.params.start_distance_m * c * c;
        let speed_m_s = self.v_scale_m_s * y[1] / c;
        if !(distance_m.is_finite() && speed_m_s.is_finite()) {
            return Err(BallisticError::NonFinite { t_s });
        }
        Ok(RadialState {
            distance_m: distance_m.max(self.params.surface_radius_m),
            speed_m_s,
        })
    }

    fn error_scale(&self, a: f64, b: f64) -> f64 {
        self.atol + self.params.rtol * a.abs().max(b.abs())
    }

    /// Hairer's initial step guess (`HINIT`, order 5), in scaled time.
    fn initial_step(&mut self) -> f64 {
        let (y0, f0) = (self.y, self.k1);
        let sk: Y = std::array::from_fn(|i| self.atol + self.params.rtol * y0[i].abs());
        let dnf: f64 = (0..2).map(|i| (f0[i] / sk[i]).powi(2)).sum();
        let dny: f64 = (0..2).map(|i| (y0[i] / sk[i]).powi(2)).sum();
        let h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        let y1: Y = std::array::from_fn(|i| y0[i] + h * f0[i]);
        let f1 = rhs(&y1);
        self.stats.function_evaluations += 1;
        let der2 = (0..2)
            .map(|i| ((f1[i] - f0[i]) / sk[i]).powi(2))
            .sum::<f64>()
            .sqrt()
            / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        (100.0 * h).min(h1)
    }

    /// Takes one accepted step (after as many rejected attempts as needed), never past the
    /// scaled time `tau_limit`. Records the impact if the step ends at or below the surface.
    fn step(&mut self, tau_limit: f64) -> Result<(), BallisticError> {
        if self.h == 0.0 {
            self.h = self.initial_step();
        }
        loop {
            let mut h = self.h;
            if !h.is_finite() {
                return Err(BallisticError::NonFinite {
                    t_s: self.tau * self.t_scale_s,
                });
            }
            if 0.1 * h <= self.tau.abs() * f64::EPSILON {
                return Err(BallisticError::StepSizeUnderflow {
                    t_s: self.tau * self.t_scale_s,
                    step_s: h * self.t_scale_s,
                });
            }
            let landing = self.tau + h >= tau_limit;
            if landing {
                h = tau_limit - self.tau;
            }
            let (y1, k) = dopri_attempt(rhs, &self.y, &self.k1, h);
            self.stats.function_evaluations += 6;
            let ek: Y = error_estimate(&k, h);
            let err = ((0..2)
                .map(|i| (ek[i] / self.error_scale(self.y[i], y1[i])).powi(2))
                .sum::<f64>()
                / 2.0)
                .sqrt();
            if !(err.is_finite() && y1.iter().all(|v| v.is_finite())) {
                self.stats.rejected_steps += 1;
                self.last_rejected = true;
                self.h = h / FACC1;
                continue;
            }
            let fac11 = err.powf(EXPO1);
            if err <= 1.0 {
                let fac = (fac11 / self.facold.powf(BETA) / SAFE).clamp(FACC2, FACC1);
                let mut h_new = h / fac;
                if self.last_rejected {
                    h_new = h_new.min(h);
                }
                if landing {
                    // Do not let a shortened last step shrink the next proposal.
                    h_new = h_new.max(self.h);
                }
                self.facold = err.max(1e-4);
                self.last_rejected = false;
                let tau0 = self.tau;
                let seg = Segment::new(tau0, h, &self.y, &y1, &k);
                self.segment = Some(seg);
                self.tau = if landing { tau_limit } else { tau0 + h };
                self.y = y1;
                self.k1 = k[6];
                self.h = h_new;
                let s = &mut self.stats;
                s.accepted_steps += 1;
                s.max_error_norm = s.max_error_norm.max(err);
                s.max_local_error_rel = s.max_error_norm * self.params.rtol;
                s.t_reached_s = self.tau * self.t_scale_s;
                s.last_step_s = h * self.t_scale_s;
                if y1[0] <= self.u_surface {
                    self.record_impact(&seg);
                }
                return Ok(());
            }
            self.stats.rejected_steps += 1;
            self.last_rejected = true;
            self.h = h / FACC1.min(fac11 / SAFE);
        }
    }

    /// Bisection on the interpolant of `U` for the first crossing of the surface in `seg`
    /// (`U > U_s` at θ = 0, `U ≤ U_s` at θ = 1; `r` is concave, so there is one crossing).
    fn record_impact(&mut self, seg: &Segment) {
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        loop {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if seg.eval(mid)[0] > self.u_surface {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.impact_time_s = Some((seg.tau0 + hi * seg.h) * self.t_scale_s);
    }

    /// Integrates so that a step ends exactly at `t_s` and returns the state there from the
    /// 5th-order solution itself (no interpolation): the reference for the dense-output tests.
    #[cfg(test)]
    fn integrate_exactly_to(&mut self, t_s: f64) -> Result<RadialState, BallisticError> {
        let tau = t_s / self.t_scale_s;
        while self.tau < tau {
            self.step(tau)?;
        }
        assert_eq!(self.tau, tau);
        let y = self.y;
        self.physical(&y, t_s)
    }
}

#[cfg(test)]
mod tests;
