//! The azimuth integral in closed form for the ratio laws (Lommel–Seeliger, lunar-Lambert):
//! the footprint integral of a centred pixel, or of the whole disk, as one 1-D quadrature in
//! the emission angle ψ.
//!
//! On the circle of emission angle ψ (image radius r = tan θ, sin θ = sin α sin ψ) every hit
//! point has the same μ = cos ψ, the same colatitude γ from the sub-camera point and the same
//! weight J(ψ) = sin ψ cos ψ (÷ cos θ, ÷ cos⁴θ for the other weightings); only μ₀ changes,
//! and linearly in cos φ′ (φ′ the azimuth from the sun's): μ₀ = A cos φ′ + B with
//! A = s⊥ sin γ, B = s_z cos γ. A ratio law's radiance c_r·μ₀/(μ₀ + μ) + c_l·μ₀ then has an
//! elementary antiderivative in φ′:
//!
//! - ∫ μ₀ dφ′ = A sin φ′ + B φ′,
//! - ∫ μ₀/(μ₀ + μ) dφ′ = φ′ − μ·∫ dφ′/(p + q cos φ′), p = B + μ, q = A,
//!   and with t = tan(φ′/2), a = p + q, c = p − q, k = c/a:
//!   ∫₀^φ′ dφ′/(p + q cos φ′) = (2/a)·G(t, k), G = atan(√k t)/√k (k > 0),
//!   atanh(√−k t)/√−k (k < 0), t (k = 0).
//!
//! The lit part of the circle is the arc |φ′| ≤ φ_t, cos φ_t = −B/A (the whole circle when
//! B ≥ A, none when A + B ≤ 0); the pixel's part is four arcs cut by the edges
//! (cos φ = h_x/r, sin φ = h_y/r and their mirror images). So the inner integral Φ(ψ) is a sum
//! of antiderivatives at exact arc ends, with no quadrature error, and the pixel is
//! ∫ J(ψ) Φ(ψ) dψ: a 1-D Gauss–Kronrod quadrature (`gauss_kronrod::integrate_with_error`)
//! on the panels between the ψ where the arcs change shape (laid, mapped and graded by
//! `footprint_arcs_grading`):
//!
//! - the circle tangent to an edge line (r = h_x, h_y: the cut arc ends move as a √),
//! - the circle through the corners (r = √(h_x² + h_y²)),
//! - the terminator tangent to the circle (A = |B|: φ_t moves as a √),
//! - the terminator crossing an edge (an arc end changes from an edge to the terminator),
//! - ψ = π/4 (below it the variable is ψ, above it χ = π/2 − ψ, each where it keeps its
//!   digits, as in the polar quadrature),
//!
//! with the cubic map x = c + h·τ(3 − τ²)/2 on every panel (dx/dτ vanishes at both ends, which
//! turns the √ ends into analytic ones). Next to the limb μ → 0 and, where the terminator meets
//! the limb, ∫ dφ′/(μ₀ + μ) grows like ln(1/μ): Φ has a χ ln χ term there, which the limb
//! panel's map χ = χ_k·y² (y the cubic map on [0, 1]) makes smooth to high order.
//!
//! Rounding: the antiderivatives are differences of O(1) terms (Φ cancels where μ₀ ≪ μ over
//! the whole arc), so every node also returns a rounding bound (the size of the terms times
//! 8ε, the arc ends' conditioning next to a tangency, and the sensitivity of G to the rounding
//! of k), which the quadrature folds into its error estimate. When the total does not meet
//! the tolerance the caller falls back to the polar path and counts these evaluations.

use super::footprint::Footprint;
use super::footprint_arcs_grading::{Panel, PanelGeometry};
use super::gauss_kronrod::{integrate_nodes, Estimate, Nodes, Tolerance, K21};
use crate::camera::Weighting;
use crate::scene::surface::Surface;
use std::f64::consts::{FRAC_PI_2, PI};

const EPS: f64 = f64::EPSILON;

/// The least max μ₀ along the limb for which a ratio law takes this path where the region
/// reaches the limb (see [`scaled_integral`]); below it the layer χ ~ μ₀ at the limb is
/// narrower than the limb panel.
const MIN_LIMB_MU0: f64 = 0.05;

/// The radiance law as c_r·μ₀/(μ₀ + μ) + c_l·μ₀ on the lit side (relative to its maximum).
#[derive(Debug, Clone, Copy)]
struct Law {
    c_ratio: f64,
    c_lin: f64,
}

impl Law {
    fn of(surface: &Surface) -> Option<Law> {
        match *surface {
            Surface::LommelSeeliger { .. } => Some(Law {
                c_ratio: 1.0,
                c_lin: 0.0,
            }),
            Surface::LunarLambert { beta, .. } => Some(Law {
                c_ratio: 2.0 * beta / (1.0 + beta),
                c_lin: (1.0 - beta) / (1.0 + beta),
            }),
            Surface::Lambertian { .. } => Some(Law {
                c_ratio: 0.0,
                c_lin: 1.0,
            }),
            _ => None,
        }
    }
}

/// One end of an arc on the circle of a node: the azimuth φ′ from the sun's, its cosine and
/// sine, and whether it is the terminator (μ₀ = 0 there exactly).
#[derive(Debug, Clone, Copy)]
struct End {
    ang: f64,
    c: f64,
    s: f64,
    terminator: bool,
    /// The arc end's own rounding in φ′ (ε times its conditioning).
    slack: f64,
}

impl End {
    fn zero() -> End {
        End {
            ang: 0.0,
            c: 1.0,
            s: 0.0,
            terminator: false,
            slack: 0.0,
        }
    }
}

/// Per node: the circle's constants for the antiderivative.
#[derive(Debug, Clone, Copy)]
struct Circle {
    a_coef: f64,
    b_coef: f64,
    mu: f64,
    /// a = A + B + μ, k = (B + μ − A)/a, and the rounding of k.
    a: f64,
    k: f64,
    /// √|k|.
    rk: f64,
    dk: f64,
}

impl Circle {
    /// μ₀ + μ at the arc end `e` (μ exactly at a terminator end, where μ₀ = 0).
    #[inline]
    fn denominator(&self, e: &End) -> f64 {
        if e.terminator {
            self.mu
        } else {
            (self.a_coef * e.c + self.b_coef).max(0.0) + self.mu
        }
    }

    /// G(t₂, k) − G(t₁, k) of the module docs between the arc ends `lo` and `hi`, by one
    /// transcendental call (the difference formulas of atan and atanh), and a bound on its
    /// rounding from that of k.
    fn delta_g(&self, lo: &End, hi: &End) -> (f64, f64) {
        let k = self.k;
        let (s1, c1) = half_angle(lo);
        let (s2, c2) = half_angle(hi);
        // t₂ − t₁ = (S₂C₁ − S₁C₂)/(C₁C₂)
        let cross = s2 * c1 - s1 * c2;
        if k.abs() < 1e-300 {
            return (cross / (c1 * c2), 0.0);
        }
        let rk = self.rk;
        if k > 0.0 {
            // atan x₂ − atan x₁ = atan2(x₂ − x₁, 1 + x₁x₂), x = √k·S/C (exact at C = 0)
            let dg = (rk * cross).atan2(c1 * c2 + k * s1 * s2) / rk;
            // |∂G/∂k| ≤ min(|t|³/3, π/(4 k^{3/2})) at each end
            let cap = PI / (4.0 * k * rk);
            let sens = |s: f64, c: f64| {
                if c > 0.0 {
                    ((s / c).abs().powi(3) / 3.0).min(cap)
                } else {
                    cap
                }
            };
            return (dg, (sens(s1, c1) + sens(s2, c2)) * self.dk);
        }
        // k < 0: x = √−k·t with |x| < 1 on a lit arc (no φ′ = ±π there, so C > 0);
        // atanh x₂ − atanh x₁ = ½ ln(1 + 2(x₂ − x₁)/((1 − x₂)(1 + x₁))), with 1 − x² from
        // μ₀ + μ next to ±1: 1 − x² = (μ₀ + μ)(1 + t²)/a
        let (t1, t2) = (s1 / c1, s2 / c2);
        let (x1, x2) = (rk * t1, rk * t2);
        let m = |e: &End, x: f64, t: f64| {
            if x.abs() < 0.5 {
                (1.0 - x) * (1.0 + x)
            } else {
                self.denominator(e) * (1.0 + t * t) / self.a
            }
        };
        let (m1, m2) = (m(lo, x1, t1), m(hi, x2, t2));
        let one_minus_x2 = if x2 > 0.5 { m2 / (1.0 + x2) } else { 1.0 - x2 };
        let one_plus_x1 = if x1 < -0.5 { m1 / (1.0 - x1) } else { 1.0 + x1 };
        let dx = rk * cross / (c1 * c2);
        let dg = 0.5 * (2.0 * dx / (one_minus_x2 * one_plus_x1)).ln_1p() / rk;
        let sens = |t: f64, m: f64| {
            let m = m.clamp(f64::MIN_POSITIVE, 1.0);
            t.abs().powi(3) / (3.0 * m * m)
        };
        (dg, (sens(t1, m1) + sens(t2, m2)) * self.dk)
    }

    /// ∫ (L/L_max) dφ′ over the arc [lo, hi] (F(hi) − F(lo) of the module docs, as
    /// differences), and its rounding.
    fn interval(&self, law: Law, lo: &End, hi: &End) -> (f64, f64) {
        let dphi = hi.ang - lo.ang;
        let angs = hi.ang.abs() + lo.ang.abs();
        let mut v = 0.0;
        let mut r = 0.0;
        let mut g_round = 0.0;
        if law.c_lin != 0.0 {
            v += law.c_lin * (self.a_coef * (hi.s - lo.s) + self.b_coef * dphi);
            r += law.c_lin * (self.a_coef * (hi.s.abs() + lo.s.abs()) + self.b_coef.abs() * angs);
        }
        if law.c_ratio != 0.0 {
            let (dg, sens) = self.delta_g(lo, hi);
            let dj = 2.0 / self.a * dg;
            v += law.c_ratio * (dphi - self.mu * dj);
            r += law.c_ratio * (angs + self.mu * dj.abs());
            // G's rounding through that of k is absolute already (`dk` carries its ε)
            g_round = law.c_ratio * self.mu * 2.0 / self.a * sens;
        }
        // each end's own position error times the radiance there (≤ 1; 0 at the terminator)
        let slack = |e: &End| if e.terminator { 0.0 } else { e.slack };
        (v, 8.0 * EPS * r + g_round + slack(lo) + slack(hi))
    }
}

/// (S, C) with tan(φ′/2) = S/C and C ≥ 0, from the end's cosine and sine, whichever form
/// does not cancel (exact at φ′ = ±π, where C = 0).
#[inline]
fn half_angle(e: &End) -> (f64, f64) {
    if e.c >= 0.0 {
        (e.s, 1.0 + e.c)
    } else {
        ((1.0 - e.c).copysign(e.ang), e.s.abs())
    }
}

/// The problem of one frame.
pub(super) struct Problem<'f, 'a> {
    pub(super) fp: &'f Footprint<'a>,
    law: Law,
    pub(super) sa: f64,
    pub(super) ca: f64,
    pub(super) s_perp: f64,
    pub(super) sz: f64,
    /// The sun's azimuth on the image plane, as a unit vector (1, 0) when s⊥ = 0.
    cs: f64,
    ss: f64,
    /// atan2(ss, cs): the sun's azimuth, once a frame.
    phis: f64,
    /// Half-widths of the centred pixel; None for the whole disk.
    pub(super) half: Option<(f64, f64)>,
    /// The region is symmetric about the sun's azimuth: integrate φ′ ∈ [0, φ_t], twice.
    mirror: bool,
}

/// Whether the arcs path can take this footprint (see [`scaled_integral`]): a sunlit law of
/// the form c_r·μ₀/(μ₀ + μ) + c_l·μ₀, the centred pixel or the whole disk.
pub(super) fn applies(fp: &Footprint, whole_disk: bool) -> bool {
    Law::of(fp.surface).is_some()
        && fp.sun.is_some()
        && fp.view.sin_alpha > 0.0
        && (whole_disk || fp.rect.is_centred())
}

/// Whether the arcs path is the one to try first: always for the ratio laws; for Lambert only
/// on a pixel wholly on the disk, where it replaces the interior rule's tensor, while at the
/// transition and for the whole disk the closed-form radial integral of `footprint_lambert`
/// needs fewer evaluations (125 against 180 per transition frame of
/// `LUNACAM_BENCH=sunlit:lambertian lunacam bench`; the arcs path is then Lambert's fallback
/// outside the radial integral's domain).
pub(super) fn preferred(fp: &Footprint, whole_disk: bool) -> bool {
    applies(fp, whole_disk)
        && (fp.surface.depends_on_mu() || (!whole_disk && fp.rect.radius_range().1 < fp.rho()))
}

impl Footprint<'_> {
    /// Whether the centred pixel's value is taken by the arcs path (before the interior rule).
    pub(super) fn arcs_take_pixel(&self) -> bool {
        preferred(self, false)
    }
}

/// The scaled footprint integral (`Footprint::scaled_integral`'s quantity) of a ratio law,
/// centred pixel (`whole_disk` false) or whole disk (`whole_disk` true): None when the arcs
/// path does not apply ([`applies`]), Some(Err(evaluations)) when it did not converge (the
/// caller then takes the polar path and counts those evaluations).
pub(super) fn scaled_integral(
    fp: &Footprint,
    rel_tol: f64,
    whole_disk: bool,
) -> Option<Result<Estimate, u64>> {
    if !applies(fp, whole_disk) {
        return None;
    }
    let law = Law::of(fp.surface)?;
    let s = fp.sun?;
    let s_perp = s.x.hypot(s.y);
    let (cs, ss) = if s_perp > 0.0 {
        (s.x / s_perp, s.y / s_perp)
    } else {
        (1.0, 0.0)
    };
    let half = (!whole_disk).then_some((fp.rect.x1, fp.rect.y1));
    // A ratio law next to a limb where μ₀ is small all along it (phase within ~3° of 0 or of
    // 180°) changes on the scale χ ~ μ₀: μ₀/(μ₀ + μ) has a pole at χ ≈ −μ₀/2, a layer far
    // narrower than the limb panel, which K21 and G10 miss alike (2.4e-14 of the pixel with
    // an estimate of 1e-17 at g = 0, d/R = 4.4e5: the body-irradiance check of a run). The
    // polar path grades its breakpoints toward the limb for that; it takes these frames.
    let reaches_limb = whole_disk || fp.rect.radius_range().1 > fp.rho();
    let limb_mu0 = s_perp * fp.view.cos_alpha + s.z * fp.view.sin_alpha;
    if law.c_ratio != 0.0 && reaches_limb && limb_mu0 < MIN_LIMB_MU0 {
        return None;
    }
    // a centred rectangle is symmetric about the x and y axes, a square also about the
    // diagonals: the region is symmetric about the sun's azimuth on those lines
    let mirror = match half {
        None => true,
        Some((hx, hy)) => {
            s.y == 0.0 || s.x == 0.0 || (hx == hy && s.x.abs() == s.y.abs()) || s_perp == 0.0
        }
    };
    let prob = Problem {
        fp,
        law,
        sa: fp.view.sin_alpha,
        ca: fp.view.cos_alpha,
        s_perp,
        sz: s.z,
        cs,
        ss,
        phis: ss.atan2(cs),
        half,
        mirror,
    };
    let (panels, breaks) = prob.panel_geometry().panels();
    if panels.is_empty() {
        return Some(Ok(Estimate {
            converged: true,
            ..Estimate::default()
        }));
    }
    let e = integrate_nodes(
        &K21,
        |taus, out| prob.mapped(&panels, taus, out),
        &breaks,
        Tolerance {
            rel: rel_tol.max(4.0 * EPS),
            abs: 0.0,
            max_panels: 24 * breaks.len(),
        },
    );
    let mult = if prob.mirror { 2.0 } else { 1.0 };
    if !e.converged {
        return Some(Err(e.evaluations));
    }
    Some(Ok(Estimate {
        value: e.value * mult,
        error: e.error * mult,
        ..e
    }))
}

/// A node's circle (stage one of [`Problem::mapped`]).
#[derive(Debug, Clone, Copy, Default)]
struct Geom {
    sin_gamma: f64,
    cos_gamma: f64,
    mu: f64,
    /// The image radius tan θ.
    r: f64,
    /// J(ψ) of the weighting.
    jac: f64,
    /// dx/dτ of the panel's map.
    dx: f64,
}

impl<'f, 'a> Problem<'f, 'a> {
    /// What the panels of the ψ integral are laid from ([`PanelGeometry::panels`]).
    fn panel_geometry(&self) -> PanelGeometry<'f, 'a> {
        PanelGeometry {
            fp: self.fp,
            sa: self.sa,
            ca: self.ca,
            s_perp: self.s_perp,
            sz: self.sz,
            half: self.half,
        }
    }

    /// The integrand times dx/dτ, with its rounding bound, at a panel's nodes τ (region i is
    /// τ ∈ [i, i + 1]). In three passes over the nodes, the circles' geometry, their constants
    /// and lit ends, and then their azimuth integrals: each node is a serial chain of square roots, divisions and library
    /// calls, and the passes let consecutive nodes' chains overlap (the processor runs them
    /// side by side; node by node it waited on each).
    fn mapped(&self, panels: &[Panel], taus: &Nodes, out: &mut [(f64, f64)]) {
        let mut geom = [Geom::default(); 21];
        for (g, &tau) in geom.iter_mut().zip(taus) {
            // τ ≥ 0: the cast truncates, as floor would (without a library call)
            let i = (tau as usize).min(panels.len() - 1);
            let p = &panels[i];
            let (u, du) = p.u_at(2.0 * (tau - i as f64) - 1.0);
            // x = 2 atan u: sin x = 2u/(1 + u²), cos x = (1 − u²)/(1 + u²), dx = 2 du/(1 + u²)
            // (u ≤ tan(3π/16) on every panel: no cancellation in 1 − u²)
            let q = 1.0 / (1.0 + u * u);
            let (sx, cx, dx) = (2.0 * u * q, (1.0 - u) * (1.0 + u) * q, 2.0 * q * du);
            let (sin_psi, cos_psi) = if p.in_chi { (cx, sx) } else { (sx, cx) };
            *g = self.geometry(sin_psi, cos_psi, dx);
        }
        let mut circles: [Option<(Circle, End)>; 21] = [None; 21];
        for (c, g) in circles.iter_mut().zip(&geom) {
            *c = self.circle(g);
        }
        for ((o, g), c) in out.iter_mut().zip(&geom).zip(&circles) {
            let (phi, round) = match c {
                Some((circle, lit_hi)) => self.azimuth_integral(circle, *lit_hi, g.r),
                None => (0.0, 0.0),
            };
            // J·Φ, then × dx/dτ (the order of the products as node by node)
            *o = ((g.jac * phi) * g.dx, (g.jac * round) * g.dx.abs());
        }
    }

    /// The circle of the node (sin ψ, cos ψ): its γ, μ, image radius and J(ψ).
    #[inline]
    fn geometry(&self, sin_psi: f64, cos_psi: f64, dx: f64) -> Geom {
        let (sa, ca) = (self.sa, self.ca);
        let cos_psi = cos_psi.max(0.0);
        let sin_theta = sa * sin_psi;
        let cos_theta = (ca * ca + sa * sa * cos_psi * cos_psi).sqrt();
        // as `Footprint::integrand`: sin γ without cancellation a hair above the surface
        let sin_gamma = sin_psi * (ca * ca) / (cos_theta + sa * cos_psi);
        let cos_gamma = cos_psi * cos_theta + sin_psi * sin_theta;
        let jac = sin_psi * cos_psi;
        let jac = match self.fp.weighting {
            Weighting::Irradiance => jac,
            Weighting::SolidAngle => jac / cos_theta,
            Weighting::FilmArea => {
                let c2 = cos_theta * cos_theta;
                jac / (c2 * c2)
            }
        };
        Geom {
            sin_gamma,
            cos_gamma,
            mu: cos_psi,
            r: sin_theta / cos_theta,
            jac,
            dx,
        }
    }

    /// Stage two of a node: the circle's constants for the antiderivative and the end of its
    /// lit arc; None where the whole circle is dark.
    #[inline]
    fn circle(&self, g: &Geom) -> Option<(Circle, End)> {
        let (sin_gamma, cos_gamma, mu) = (g.sin_gamma, g.cos_gamma, g.mu);
        let a_coef = self.s_perp * sin_gamma;
        let b_coef = self.sz * cos_gamma;
        if a_coef + b_coef <= 0.0 {
            return None; // the whole circle is dark
        }
        let a = a_coef + b_coef + mu;
        let k = (b_coef + mu - a_coef) / a;
        let circle = Circle {
            a_coef,
            b_coef,
            mu,
            a,
            k,
            rk: k.abs().sqrt(),
            dk: 4.0 * EPS * (a_coef + b_coef.abs() + mu) / a,
        };
        // the lit arc |φ′| ≤ φ_t
        let lit_hi = if b_coef >= a_coef {
            End {
                ang: PI,
                c: -1.0,
                s: 0.0,
                terminator: false,
                slack: 0.0,
            }
        } else {
            let w = ((a_coef - b_coef) * (a_coef + b_coef)).sqrt();
            let ang = w.atan2(-b_coef);
            End {
                ang,
                c: -b_coef / a_coef,
                s: w / a_coef,
                terminator: true,
                slack: 0.0,
            }
        };
        Some((circle, lit_hi))
    }

    /// Stage three: Φ(ψ) = ∫ (L/L_max) dφ over the lit arcs of the circle inside the region,
    /// and its rounding, from stage two's circle and lit end; `r` is the image radius.
    fn azimuth_integral(&self, circle: &Circle, lit_hi: End, r: f64) -> (f64, f64) {
        let lit_lo = if self.mirror {
            End::zero()
        } else {
            End {
                ang: -lit_hi.ang,
                s: -lit_hi.s,
                ..lit_hi
            }
        };
        let mut value = 0.0;
        let mut round = 0.0;
        let mut add = |lo: &End, hi: &End| {
            if hi.ang > lo.ang {
                let (v, r) = circle.interval(self.law, lo, hi);
                value += v;
                round += r;
            }
        };
        let Some((hx, hy)) = self.half else {
            add(&lit_lo, &lit_hi);
            return (value, round);
        };
        if r <= hx.min(hy) {
            // the whole circle is inside the pixel
            add(&lit_lo, &lit_hi);
            return (value, round);
        }
        // quadrant-1 arc [φ_a, φ_b]: cos φ_a = h_x/r, sin φ_b = h_y/r
        let ea = if r > hx {
            let w = ((r - hx) * (r + hx)).sqrt();
            (
                hx / r,
                w / r,
                w.atan2(hx),
                EPS * (1.0 + (2.0 * r / (r - hx)).sqrt()),
            )
        } else {
            (1.0, 0.0, 0.0, 0.0)
        };
        let eb = if hy == hx {
            // a square: the mirror image of φ_a in the diagonal (φ_b = π/2 − φ_a, by one
            // rounding of a value ≥ π/4 where the arc is not empty), without a second
            // square root and atan2
            (ea.1, ea.0, FRAC_PI_2 - ea.2, ea.3)
        } else if r > hy {
            let w = ((r - hy) * (r + hy)).sqrt();
            (
                w / r,
                hy / r,
                hy.atan2(w),
                EPS * (1.0 + (2.0 * r / (r - hy)).sqrt()),
            )
        } else {
            (0.0, 1.0, FRAC_PI_2, 0.0)
        };
        if ea.2 >= eb.2 {
            return (0.0, 0.0); // beyond the corners
        }
        // the four arcs in φ, as (cos, sin, angle, slack) pairs, by mirror images of quadrant 1
        let arcs = [
            (ea, eb),
            (
                (-eb.0, eb.1, PI - eb.2, eb.3),
                (-ea.0, ea.1, PI - ea.2, ea.3),
            ),
            (
                (-ea.0, -ea.1, ea.2 - PI, ea.3),
                (-eb.0, -eb.1, eb.2 - PI, eb.3),
            ),
            ((eb.0, -eb.1, -eb.2, eb.3), (ea.0, -ea.1, -ea.2, ea.3)),
        ];
        let (cs, ss, phis) = (self.cs, self.ss, self.phis);
        let to_sun = |e: (f64, f64, f64, f64)| -> End {
            let mut ang = e.2 - phis;
            if ang > PI {
                ang -= 2.0 * PI;
            } else if ang <= -PI {
                ang += 2.0 * PI;
            }
            End {
                ang,
                c: e.0 * cs + e.1 * ss,
                s: e.1 * cs - e.0 * ss,
                terminator: false,
                slack: e.3,
            }
        };
        let pi_end = |sign: f64| End {
            ang: sign * PI,
            c: -1.0,
            s: 0.0,
            terminator: false,
            slack: 0.0,
        };
        let mut clip = |lo: End, hi: End| {
            // [lo, hi] ∩ [lit_lo, lit_hi]
            let lo = if lo.ang < lit_lo.ang { lit_lo } else { lo };
            let hi = if hi.ang > lit_hi.ang { lit_hi } else { hi };
            add(&lo, &hi);
        };
        for (lo, hi) in arcs {
            let (lo, hi) = (to_sun(lo), to_sun(hi));
            if hi.ang >= lo.ang {
                clip(lo, hi);
            } else {
                // the arc runs through φ′ = ±π
                clip(lo, pi_end(1.0));
                clip(pi_end(-1.0), hi);
            }
        }
        (value, round)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::regime::SphereView;
    use crate::camera::Rect;
    use glam::DVec3;

    /// The arcs path against the adaptive polar quadrature (`Footprint::scaled_integral`,
    /// φ outer and ψ inner, no closed form): a different order of integration and a different
    /// rule. Tolerance: both at 1e-13; the difference must lie within the two error estimates
    /// (plus 4ε of the value), and below 1e-12 relative.
    #[test]
    fn arcs_match_the_adaptive_polar_quadrature() {
        let mut worst = (0.0f64, String::new());
        let mut worst_ratio = (0.0f64, String::new());
        let mut cases = 0;
        for name in ["ls", "ll", "lambert"] {
            let surface = match name {
                "ls" => Surface::LommelSeeliger {
                    albedo: 0.3,
                    irradiance_w_m2: 1000.0,
                },
                "ll" => Surface::LunarLambert {
                    albedo: 0.3,
                    irradiance_w_m2: 1000.0,
                    beta: 0.4,
                },
                _ => Surface::Lambertian {
                    albedo: 0.3,
                    irradiance_w_m2: 1000.0,
                },
            };
            for &d in &[1.001, 1.3, 3.0, 20.0, 1e4, 4.4e5] {
                let view = SphereView::new(1.0, d);
                let rho = view.tan_alpha;
                for &g in &[
                    0.0, 1.0, 3.0, 5.0, 30.0, 60.0, 89.0, 90.0, 110.0, 150.0, 170.0, 178.0,
                ] {
                    for &az in &[0.0, 30.0, 90.0, 180.0] {
                        let (gr, ar) = (f64::to_radians(g), f64::to_radians(az));
                        let sun = DVec3::new(gr.sin() * ar.cos(), gr.sin() * ar.sin(), gr.cos());
                        for &(u, w) in &[
                            (0.0, Weighting::Irradiance),
                            (0.05, Weighting::Irradiance),
                            (0.4, Weighting::SolidAngle),
                            (0.7, Weighting::Irradiance),
                            (0.9, Weighting::FilmArea),
                            (1.2, Weighting::Irradiance),
                            (3.0, Weighting::Irradiance),
                        ] {
                            let whole = u == 0.0;
                            let fp = Footprint {
                                view,
                                rect: Rect::centred(if whole { 2.0 * rho } else { u * rho }),
                                weighting: w,
                                surface: &surface,
                                sun: Some(sun),
                            };
                            let a = match scaled_integral(&fp, 1e-13, whole) {
                                Some(Ok(e)) => e,
                                Some(Err(_)) => continue, // left to the polar path
                                None => {
                                    let limb_mu0 = sun.truncate().length() * view.cos_alpha
                                        + sun.z * view.sin_alpha;
                                    assert!(
                                        limb_mu0 < MIN_LIMB_MU0 && name != "lambert",
                                        "arcs path declined {name} d={d} g={g}"
                                    );
                                    continue;
                                }
                            };
                            let b = fp.scaled_integral(1e-13, whole);
                            assert!(b.converged);
                            cases += 1;
                            let diff = (a.value - b.value).abs();
                            let label = format!(
                                "{name} d={d} g={g} az={az} u={u} {w:?}: {} vs {}",
                                a.value, b.value
                            );
                            let rel = diff / b.value.abs().max(1e-300);
                            if rel > worst.0 {
                                worst = (rel, label.clone());
                            }
                            let allowed = a.error + b.error + 4.0 * EPS * b.value.abs();
                            let ratio = diff / allowed.max(1e-300);
                            if ratio > worst_ratio.0 {
                                worst_ratio = (ratio, label.clone());
                            }
                            assert!(
                                diff <= allowed,
                                "{label}: diff {diff:e} > estimates {:e} + {:e}",
                                a.error,
                                b.error
                            );
                            assert!(
                                rel <= 1e-12 || b.value.abs() < 1e-290,
                                "{label}: rel {rel:e}"
                            );
                        }
                    }
                }
            }
        }
        eprintln!(
            "{cases} cases; worst rel {:e} ({}); worst diff/estimate {:.3} ({})",
            worst.0, worst.1, worst_ratio.0, worst_ratio.1
        );
    }
}
