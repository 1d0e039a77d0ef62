//! The sunlit Lambertian sphere with the irradiance weighting: the radial (ψ) integral of
//! every azimuth in closed form, leaving a 1-D azimuth integral on exact breakpoints
//! (docs/physics.md, "The Lambert radial integral in closed form").
//!
//! With s = sin ψ, m = cos ψ, k = sin α, c = cos α, ε = tan²α, cos θ = √(1 − k²s²) and the
//! sun s = (s_x, 0, s_z), b = s_x cos φ, the scaled integrand of `Footprint::scaled_integral`
//! is μ₀ sin ψ cos ψ dψ = μ₀ s ds, with
//!
//!   μ₀ = b·(s·cos θ − k·s·m) + s_z·(m·cos θ + k·s²),
//!
//! so that along one azimuth, from s₁ to s₂,
//!
//!   ∫ μ₀ s ds = b·[A − k·B] + s_z·[C + k·D],
//!   A = ∫ s²√(1 − k²s²) ds = Σⱼ (½ choose j)(−k²)ʲ s^{2j+3}/(2j+3),
//!   B = ∫ s²√(1 − s²) ds = ψ/8 − s·m·(m² − s²)/8,
//!   C = ∫ s·m·cos θ ds = −c·Σⱼ (½ choose j) εʲ m^{2j+3}/(2j+3)   (m² = 1 − s², cos θ = c√(1 + εm²)),
//!   D = s⁴/4.
//!
//! The series converge as εʲ (ε ≤ [`EPS_MAX`]; beyond it the caller keeps the fixed-rule path).
//! `1 − m^{2j+3}` is formed from s² (1 − m = s²/(1 + m)) without cancellation, and B by its
//! own series for small s.
//!
//! For s_z ≥ 0 the lit integral is split as max(0, μ₀) = μ₀ − min(0, μ₀):
//!
//! - **the uncut part** ∫_{pixel ∩ disk} μ₀: for a centred square the b term integrates to
//!   zero over the full circle (the region is symmetric under φ → φ + π, b changes sign), and
//!   the s_z term depends on the azimuth only through the ray's exit radius: 8 times one panel
//!   [0, min(φ_c, π/4)] (φ_c where the limb crosses the edge x = a), plus the rays that reach
//!   the limb in closed form; for the whole disk, 2π times the full ray, in closed form;
//! - **the dark part** −∫ min(0, μ₀): only the azimuths from the terminator–limb point φ_tl
//!   to π (twice, by the mirror y → −y), split at the breakpoints of
//!   `Footprint::breakpoints`; each ray's dark piece runs from the terminator ψ_t to the
//!   ray's exit.
//!
//! Both parts are non-negative, so their sum has no cancellation. Each panel is integrated by
//! a Gauss–Kronrod pair (10/21 points for the uncut panel and the whole disk, 7/15 for the
//! pixel's dark panels) with QUADPACK's error estimate from |K − G|; the segment with the
//! largest estimate is bisected until the sum of the estimates and of the closed forms'
//! rounding bounds is within the tolerance. A frame that needs more than [`MAX_SEGMENTS`]
//! segments, or lies outside the domain (Lambert, irradiance weighting or the whole disk,
//! centred square pixel, sun in the x–z plane, s_z = 0 or s_z ≥ [`MIN_SZ_OVER_SX`]·s_x,
//! tan²α ≤ [`EPS_MAX`]), goes to the general fixed-rule path. One evaluation here is one
//! closed-form ray.

// `!(x > 0.0)` on purpose throughout: a NaN takes the "not applicable" branch
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::footprint::Footprint;
use super::gauss_kronrod::{Estimate, Kronrod, K15, K21};
use crate::camera::Weighting;
use crate::scene::surface::Surface;
use std::f64::consts::{FRAC_PI_4, PI};

/// Largest ε = tan²α for which the series are used (17 terms reach 1e-17 at ε = 0.1).
pub const EPS_MAX: f64 = 0.1;
/// Below this s_z/s_x (but for s_z = 0) the general path is used (see `Lambert::new`).
pub const MIN_SZ_OVER_SX: f64 = 0.1;
/// The most series terms kept.
const MAX_TERMS: usize = 24;
/// Below this s, B is taken from its series (s² ≤ 1/16: 15 terms reach 1e-18).
const B_SERIES_BELOW: f64 = 0.25;
const B_TERMS: usize = 15;
/// The most Kronrod segments before the frame is handed back to the general path.
pub const MAX_SEGMENTS: usize = 64;
/// Rounding-error factor of one closed-form ray: a bound on the relative rounding error of
/// each term (a few dozen operations, the inputs s and m good to a few ulps), times ε.
const ROUND: f64 = 32.0 * f64::EPSILON;

/// (½ choose j) for j = 0, 1, …
const fn half_binomial(j: usize) -> f64 {
    let mut c = 1.0;
    let mut i = 0;
    while i < j {
        c *= (0.5 - i as f64) / (i as f64 + 1.0);
        i += 1;
    }
    c
}

/// (½ choose j), j < [`MAX_TERMS`], evaluated once at compile time (a frame recomputed them,
/// O(j) divisions each: ~300 divisions a frame).
const HALF_BINOMIAL: [f64; MAX_TERMS] = {
    let mut t = [0.0; MAX_TERMS];
    let mut j = 0;
    while j < MAX_TERMS {
        t[j] = half_binomial(j);
        j += 1;
    }
    t
};

/// (½ choose j)(−1)ʲ/(2j + 3): B's series in s², at compile time (the same operations as at
/// run time, so the same values).
const B_SERIES: [f64; B_TERMS] = {
    let mut t = [0.0; B_TERMS];
    let mut j = 0;
    while j < B_TERMS {
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        t[j] = sign * half_binomial(j) / (2 * j + 3) as f64;
        j += 1;
    }
    t
};

/// Per-frame constants of the closed form.
struct Lambert {
    k: f64,
    ca: f64,
    rho: f64,
    sx: f64,
    sz: f64,
    /// (½ choose j)(−k²)ʲ/(2j + 3): A's series in s²
    a: [f64; MAX_TERMS],
    na: usize,
    /// (½ choose j) εʲ/(2j + 3): C's series in m²
    c: [f64; MAX_TERMS],
    nc: usize,
    /// The full ray's s_z term, C + k·D from the centre to the limb.
    g_full: f64,
    /// A(1): A at the limb, where every ray of the whole disk exits.
    a_full: f64,
}

/// A closed-form value and a bound on its rounding error.
#[derive(Clone, Copy, Default)]
struct Val {
    v: f64,
    e: f64,
}

impl Lambert {
    fn new(fp: &Footprint) -> Option<Lambert> {
        let s = fp.sun?;
        if !matches!(fp.surface, Surface::Lambertian { .. }) || s.y != 0.0 || s.x < 0.0 {
            return None;
        }
        if s.z < 0.0 {
            return None; // the dark part would exceed the uncut part: cancellation
        }
        // the dark integrand has branch points where b² + s_z² = 0, cos φ = ±i·s_z/s_x: at
        // small s_z/s_x (g near 90°) they lie that close to φ = π/2, next to the dark
        // panels' end φ_tl, and no fixed rule there resolves them (found by
        // `lambert_closed_form_radial_integral_matches_the_adaptive_path_across_the_transition`:
        // 3e-10 at g = 89.999° with an estimate of 1e-14); g = 90° exactly has none (h = −b)
        if s.z > 0.0 && s.z < MIN_SZ_OVER_SX * s.x {
            return None;
        }
        let (k, ca, rho) = (fp.view.sin_alpha, fp.view.cos_alpha, fp.view.tan_alpha);
        let eps = rho * rho;
        if !(eps <= EPS_MAX) || !(k > 0.0) {
            return None;
        }
        let k2 = k * k;
        let mut l = Lambert {
            k,
            ca,
            rho,
            sx: s.x,
            sz: s.z,
            a: [0.0; MAX_TERMS],
            na: 0,
            c: [0.0; MAX_TERMS],
            nc: 0,
            g_full: 0.0,
            a_full: 0.0,
        };
        // terms while they exceed 2⁻⁶⁰ of the first (1/3): the rest sum to less than
        // 2⁻⁵⁹ of it, since |x| ≤ 1/10 and |(½ choose j)| ≤ 1/2
        let terms = |x: f64, out: &mut [f64; MAX_TERMS]| -> usize {
            let mut p = 1.0;
            for (j, o) in out.iter_mut().enumerate() {
                *o = HALF_BINOMIAL[j] * p / (2 * j + 3) as f64;
                if o.abs() < (1.0 / 3.0) * 2f64.powi(-60) {
                    return j + 1;
                }
                p *= x;
            }
            MAX_TERMS
        };
        l.na = terms(-k2, &mut l.a);
        l.nc = terms(eps, &mut l.c);
        if l.nc == MAX_TERMS || l.na == MAX_TERMS {
            return None;
        }
        l.g_full = ca * l.c[..l.nc].iter().sum::<f64>() + 0.25 * k;
        l.a_full = l.a_of(1.0);
        Some(l)
    }

    /// A(s) = ∫₀ˢ t²√(1 − k²t²) dt.
    #[inline]
    fn a_of(&self, s: f64) -> f64 {
        let s2 = s * s;
        let mut acc = 0.0;
        for &c in self.a[..self.na].iter().rev() {
            acc = acc * s2 + c;
        }
        acc * s2 * s
    }

    /// B(ψ) = ∫₀ˢ t²√(1 − t²) dt (s = sin ψ, m = cos ψ).
    #[inline]
    fn b_of(&self, s: f64, m: f64) -> f64 {
        if s < B_SERIES_BELOW {
            let s2 = s * s;
            let mut acc = 0.0;
            for &c in B_SERIES.iter().rev() {
                acc = acc * s2 + c;
            }
            return acc * s2 * s;
        }
        let psi = s.atan2(m);
        0.125 * (psi - s * m * ((m - s) * (m + s)))
    }

    /// (B(ψ₂), B(ψ₁)) up to a common constant, with one arctangent: above [`B_SERIES_BELOW`] the
    /// ψ/8 terms are kept as the difference ψ₂ − ψ₁ = atan2(s₂m₁ − m₂s₁, m₂m₁ + s₂s₁) (on
    /// the second), the constant being ψ₁/8.
    #[inline]
    fn b_pair(&self, s2: f64, m2: f64, s1: f64, m1: f64) -> (f64, f64) {
        if s1 < B_SERIES_BELOW || s2 < B_SERIES_BELOW {
            return (self.b_of(s2, m2), self.b_of(s1, m1));
        }
        // 0 ≤ ψ₂ − ψ₁ ≤ π/2, so the cosine is ≥ 0 and atan of the ratio is the angle (one
        // rounding more than atan2, measured ~2× faster here; x = 0 gives atan(∞) = π/2)
        let d = ((s2 * m1 - m2 * s1) / (m2 * m1 + s2 * s1)).atan();
        let rest = |s: f64, m: f64| -0.125 * (s * m * ((m - s) * (m + s)));
        (0.125 * d + rest(s2, m2), rest(s1, m1))
    }

    /// C(s) + k·D(s) from the centre: c·Σⱼ cⱼ(1 − m^{2j+3}) + k s⁴/4, each 1 − mⁿ formed
    /// from s² (no cancellation near the centre).
    #[inline]
    fn g_of(&self, s: f64, m: f64) -> f64 {
        let s2 = s * s;
        let m2 = m * m;
        // 1 − m³ = (1 − m) + m(1 − m²), 1 − m = s²/(1 + m)
        let mut om = s2 / (1.0 + m) + m * s2;
        let mut p = m * m2;
        let mut acc = 0.0;
        for &c in &self.c[..self.nc] {
            acc += c * om;
            om += p * s2;
            p *= m2;
        }
        self.ca * acc + 0.25 * self.k * s2 * s2
    }

    /// (s, m) of the ray's exit at image radius r (the limb if r ≥ ρ).
    #[inline]
    fn exit(&self, r: f64) -> (f64, f64) {
        if r >= self.rho {
            return (1.0, 0.0);
        }
        let q = (1.0 + r * r).sqrt();
        let s = r / (q * self.k);
        let m = self.ca * ((self.rho - r) * (self.rho + r)).sqrt() / (q * self.k);
        (s.min(1.0), m)
    }

    /// The uncut ray to the exit (s, m): its s_z term.
    #[inline]
    fn uncut(&self, s: f64, m: f64) -> Val {
        let v = self.g_of(s, m);
        Val { v, e: ROUND * v }
    }

    /// The dark piece of the ray of azimuth cos φ = `cp` exiting at (s, m): −∫ min(0, μ₀) s ds
    /// (≥ 0), 0 when the terminator is not on the ray before its exit.
    #[inline]
    fn dark(&self, cp: f64, s_out: f64, m_out: f64) -> Val {
        let b = self.sx * cp;
        let (k, ca, sz) = (self.k, self.ca, self.sz);
        // the terminator is visible on this ray when −b·c > k·s_z (cos α·b = −s_z sin α at
        // the terminator–limb point); tan ψ_t = s_z/(−b − k·h), h = |(b, s_z)|, the
        // denominator as the product (−b c − k s_z)(−b c + k s_z)/(−b + k h)
        let t = (-b).mul_add(ca, -k * sz);
        if !(t > 0.0) {
            return Val::default();
        }
        let h = (b * b + sz * sz).sqrt();
        let cpt = t * (-b).mul_add(ca, k * sz) / (-b + k * h);
        let n = (sz * sz + cpt * cpt).sqrt();
        let (st, mt) = (sz / n, cpt / n);
        // the dark piece is [ψ_t, ψ_out] if ψ_t < ψ_out
        if !(st * m_out < s_out * mt) {
            return Val::default();
        }
        // at the limb (m = 0, s = 1) A is the frame's A(1)
        let a2 = if m_out == 0.0 {
            self.a_full
        } else {
            self.a_of(s_out)
        };
        let a1 = self.a_of(st);
        let (b2, b1) = self.b_pair(s_out, m_out, st, mt);
        // at the limb (the whole disk, most of a transition pixel's dark rays) C + kD is the
        // full ray's, computed once
        let g2 = if m_out == 0.0 {
            self.g_full
        } else {
            self.g_of(s_out, m_out)
        };
        let g1 = self.g_of(st, mt);
        let v = b * ((a2 - a1) - k * (b2 - b1)) + sz * (g2 - g1);
        let e = ROUND * ((-b) * (a2 + a1 + k * (b2.abs() + b1.abs() + 1.0)) + sz * (g2 + g1));
        Val { v: -v, e }
    }
}

/// How a panel's variable is mapped: y(t) on [−1, 1] with dy/dt vanishing at the ends that
/// carry a √ (the limb meeting an edge), as in `footprint_fixed`.
#[derive(Clone, Copy, PartialEq, Debug)]
enum EndMap {
    Plain,
    Left,
    Right,
    Both,
}

impl EndMap {
    #[inline]
    fn map(self, t: f64) -> (f64, f64) {
        match self {
            EndMap::Plain => (t, 1.0),
            EndMap::Left => (-1.0 + 0.5 * (1.0 + t) * (1.0 + t), 1.0 + t),
            EndMap::Right => (1.0 - 0.5 * (1.0 - t) * (1.0 - t), 1.0 - t),
            EndMap::Both => (0.5 * t * (3.0 - t * t), 1.5 * (1.0 - t * t)),
        }
    }
}

/// One azimuth panel [a, b] of an integrand, with its end map and its weight (multiplicity).
#[derive(Clone, Copy)]
struct Panel {
    a: f64,
    b: f64,
    map: EndMap,
    mult: f64,
    /// which integrand: the uncut pixel ray (true) or the dark piece (false)
    uncut: bool,
    /// a dark panel of the whole disk (every ray to the limb)
    whole: bool,
}

/// One Kronrod segment: t ∈ [t0, t1] of a panel.
#[derive(Clone, Copy)]
struct Segment {
    panel: usize,
    t0: f64,
    t1: f64,
    value: f64,
    /// |K₂₁ − G₁₀|
    quad: f64,
    /// the closed forms' rounding bounds, weighted
    round: f64,
}

struct Problem<'f, 'a> {
    fp: &'f Footprint<'a>,
    l: Lambert,
    whole_disk: bool,
    panels: Vec<Panel>,
    evaluations: u64,
}

impl Problem<'_, '_> {
    /// The integrand of panel `p` at one azimuth φ (counted as an evaluation).
    fn probe(&mut self, p: Panel, phi: f64) -> Val {
        self.evaluations += 1;
        let (sp, cp) = phi.sin_cos();
        self.eval(p, sp, cp)
    }

    /// The integrand of panel `p` at azimuth φ with (sin φ, cos φ) = (`sp`, `cp`).
    #[inline]
    fn eval(&self, p: Panel, sp: f64, cp: f64) -> Val {
        if p.uncut {
            // the edge x = a of the centred square, φ ∈ [0, π/4]
            let r = self.fp.rect.x1 / cp;
            let (s, m) = self.l.exit(r);
            return self.l.uncut(s, m);
        }
        let (s, m) = if p.whole {
            (1.0, 0.0)
        } else {
            // the centred square [−a, a]²: the ray leaves it at a/max(|cos φ|, |sin φ|) (the
            // limb if that is beyond ρ)
            self.l.exit(self.fp.rect.x1 / cp.abs().max(sp.abs()))
        };
        self.l.dark(cp, s, m)
    }

    /// Segment [t0, t1] of panel `panel`: the pixel's dark panels (small beside the uncut
    /// part, cut short by the pixel's edges) by the 15-point rule, the others by the
    /// 21-point rule (measured: fewer evaluations each way).
    fn segment(&mut self, panel: usize, t0: f64, t1: f64) -> Segment {
        let p = self.panels[panel];
        let rule = if p.uncut || p.whole { &K21 } else { &K15 };
        self.segment_with(rule, panel, t0, t1)
    }

    fn segment_with(&mut self, rule: &Kronrod, panel: usize, t0: f64, t1: f64) -> Segment {
        let p = self.panels[panel];
        let (c, h) = (0.5 * (p.a + p.b), 0.5 * (p.b - p.a));
        let (tc, th) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
        let last = rule.x.len() - 1;
        // the nodes in two passes, their azimuths' sines and cosines and then the closed
        // forms: node by node each waited on its own chain of library calls and divisions,
        // pass by pass the processor overlaps consecutive nodes'. Node j at 2j (−x) and
        // 2j + 1 (+x); the centre (x = 0) at 2·last: slots 0 ..= 2·last.
        let slots = 2 * last + 1;
        self.evaluations += slots as u64;
        let mut trig = [(0.0f64, 0.0f64, 0.0f64); 21];
        for (slot, t) in trig.iter_mut().enumerate().take(slots) {
            let x = rule.x[slot / 2];
            let xx = if slot % 2 == 0 { -x } else { x };
            let (y, dy) = p.map.map(tc + th * xx);
            let (sp, cp) = (c + h * y).sin_cos();
            *t = (sp, cp, dy);
        }
        let mut fv = [Val::default(); 22];
        for (f, &(sp, cp, dy)) in fv.iter_mut().zip(&trig).take(slots) {
            let e = self.eval(p, sp, cp);
            *f = Val {
                v: e.v * dy,
                e: e.e * dy,
            };
        }
        let (mut k, mut g, mut r) = (0.0, 0.0, 0.0);
        for (j, &wk) in rule.wk.iter().enumerate() {
            let (v, e) = if j == last {
                let f = fv[2 * j];
                (f.v, f.e)
            } else {
                let (f1, f2) = (fv[2 * j], fv[2 * j + 1]);
                (f1.v + f2.v, f1.e + f2.e)
            };
            k += wk * v;
            r += wk * e;
            if j % 2 == 1 {
                g += rule.wg[j / 2] * v;
            }
        }
        // QUADPACK's estimate of the Kronrod value's error from |K − G| (the Gauss value's
        // error), relative to the integrand's variation about its mean (resasc)
        let mean = 0.5 * k;
        let mut resasc = 0.0;
        for (j, (&x, &wk)) in rule.x.iter().zip(rule.wk).enumerate() {
            let _ = x;
            resasc += wk
                * if j == last {
                    (fv[2 * j].v - mean).abs()
                } else {
                    (fv[2 * j].v - mean).abs() + (fv[2 * j + 1].v - mean).abs()
                };
        }
        let mut quad = (k - g).abs();
        if resasc != 0.0 && quad != 0.0 {
            // x^{3/2} as x·√x (pow was 1 % of a sunlit frame)
            let x = 200.0 * quad / resasc;
            quad = resasc * (x * x.sqrt()).min(1.0);
        }
        let w = (h * th).abs() * p.mult;
        Segment {
            panel,
            t0,
            t1,
            value: k * w,
            quad: quad * w,
            round: r * w,
        }
    }
}

/// The panels of the azimuth integral (into `prob.panels`) and the part of the uncut
/// integral that is a closed form (returned); None if the pixel is degenerate.
fn build_panels(prob: &mut Problem) -> Option<f64> {
    let (fp, whole_disk) = (prob.fp, prob.whole_disk);
    let (sx, sz, rho) = (prob.l.sx, prob.l.sz, prob.l.rho);
    // the uncut part: closed form where the rays reach the limb, one panel where they exit
    // through the edge x = a
    let closed = if whole_disk {
        2.0 * PI * sz * prob.l.g_full
    } else {
        let a = fp.rect.x1;
        if !(a > 0.0) {
            return None;
        }
        if rho <= a {
            2.0 * PI * sz * prob.l.g_full
        } else {
            let (phi_c, map) = if rho * rho >= 2.0 * a * a {
                (FRAC_PI_4, EndMap::Plain)
            } else {
                // the limb crosses x = a at y = √(ρ² − a²)
                let w = ((rho - a) * (rho + a)).sqrt();
                (w.atan2(a).min(FRAC_PI_4), EndMap::Right)
            };
            if sz > 0.0 {
                prob.panels.push(Panel {
                    a: 0.0,
                    b: phi_c,
                    map,
                    mult: 8.0 * sz,
                    uncut: true,
                    whole: false,
                });
            }
            8.0 * sz * prob.l.g_full * (FRAC_PI_4 - phi_c)
        }
    };
    // the dark part: azimuths from the terminator–limb point to π, twice
    if sx > 0.0 && rho * sz < sx {
        let phi_tl = ((sx - rho * sz) * (sx + rho * sz)).sqrt().atan2(-rho * sz);
        // a pixel that holds the whole disk (ρ ≤ a) is the whole disk
        let inside = whole_disk || rho <= fp.rect.x1;
        let mut breaks = if inside {
            vec![phi_tl, PI]
        } else {
            let mut b = fp.breakpoints(phi_tl, PI, false);
            // the general list carries its own copy of φ_tl (by acos): keep ours. (A corner
            // outside the disk is no kink, but dropping it cost evaluations: measured 128 vs
            // 125 a frame on the bench's transition, the merged panel needs the cubic map.)
            b.retain(|&p| p == phi_tl || p - phi_tl > 1e-9);
            b
        };
        breaks.dedup();
        let limb_end = |phi: f64| {
            !inside
                && fp
                    .clip(phi)
                    .is_some_and(|(_, r_out)| (r_out - rho).abs() <= 1e-9 * rho)
        };
        for w in breaks.windows(2) {
            if !(w[1] > w[0]) {
                continue;
            }
            let map = match (limb_end(w[0]), limb_end(w[1])) {
                (false, false) => EndMap::Plain,
                (true, false) => EndMap::Left,
                (false, true) => EndMap::Right,
                (true, true) => EndMap::Both,
            };
            prob.panels.push(Panel {
                a: w[0],
                b: w[1],
                map,
                mult: 2.0,
                uncut: false,
                whole: inside,
            });
        }
    }
    Some(closed)
}

/// The scaled footprint integral (`Footprint::scaled_integral`'s quantity) of a sunlit
/// Lambertian sphere by the closed-form radial integral: the centred pixel with the irradiance
/// weighting (`whole_disk` false) or the whole disk (`whole_disk` true). None outside the
/// domain of the module docs, and Some(Err(evaluations)) when the rule did not converge within
/// [`MAX_SEGMENTS`] (the caller then uses the general path and counts those evaluations).
pub(super) fn scaled_integral(
    fp: &Footprint,
    rel_tol: f64,
    whole_disk: bool,
) -> Option<Result<Estimate, u64>> {
    if !whole_disk && (fp.weighting != Weighting::Irradiance || !fp.rect.is_centred()) {
        return None;
    }
    let l = Lambert::new(fp)?;
    let mut prob = Problem {
        fp,
        l,
        whole_disk,
        panels: Vec::new(),
        evaluations: 0,
    };
    let closed = build_panels(&mut prob)?;
    // global adaptive Kronrod on the panels
    let mut segs: Vec<Segment> = Vec::with_capacity(prob.panels.len() + 8);
    for i in 0..prob.panels.len() {
        let p = prob.panels[i];
        // between consecutive breakpoints the terminator crosses no edge and not the limb, so
        // a ray's dark piece exists on the whole panel or on none of it: two interior rays
        // tell which
        // (a dark panel of the whole disk always has its dark pieces: the terminator is
        // visible there by construction)
        if !p.uncut && !p.whole {
            let (c, h) = (0.5 * (p.a + p.b), 0.5 * (p.b - p.a));
            if prob.probe(p, c - 0.5 * h).v == 0.0 && prob.probe(p, c + 0.5 * h).v == 0.0 {
                continue;
            }
        }
        segs.push(prob.segment(i, -1.0, 1.0));
    }
    loop {
        let value = closed + segs.iter().map(|s| s.value).sum::<f64>();
        let quad: f64 = segs.iter().map(|s| s.quad).sum();
        let round: f64 = segs.iter().map(|s| s.round).sum::<f64>() + ROUND * closed.abs();
        let error = quad + round;
        if error <= rel_tol * value.abs() {
            return Some(Ok(Estimate {
                value,
                error,
                evaluations: prob.evaluations,
                converged: true,
            }));
        }
        let worst = segs
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.quad.total_cmp(&b.1.quad));
        let Some((i, _)) =
            worst.filter(|_| segs.len() < MAX_SEGMENTS && round <= 0.5 * rel_tol * value.abs())
        else {
            return Some(Err(prob.evaluations));
        };
        let s = segs.swap_remove(i);
        let mid = 0.5 * (s.t0 + s.t1);
        segs.push(prob.segment(s.panel, s.t0, mid));
        segs.push(prob.segment(s.panel, mid, s.t1));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::regime::SphereView;
    use crate::camera::Rect;
    use crate::scene::Sun;

    const LAMBERT: Surface = Surface::Lambertian {
        albedo: 0.12,
        irradiance_w_m2: 1361.0,
    };

    fn footprint(d: f64, u: f64, g: f64) -> Footprint<'static> {
        Footprint {
            view: SphereView::new(1.0, d),
            rect: Rect::centred(u),
            weighting: Weighting::Irradiance,
            surface: &LAMBERT,
            sun: Some(
                Sun {
                    irradiance_w_m2: 1361.0,
                    phase_angle_deg: g,
                }
                .direction(),
            ),
        }
    }

    /// ∫ max(0, μ₀) sin ψ cos ψ dψ along azimuth φ by a 60-point Gauss rule on the general
    /// integrand of `Footprint` (its own sin γ, cos γ and clip), on the lit and the dark
    /// piece separately (each smooth): (lit, dark) with dark = −∫ min(0, μ₀).
    fn ray_by_gauss(fp: &Footprint, phi: f64, whole_disk: bool) -> (f64, f64) {
        let (x, w) = crate::numeric::gauss_legendre::gauss_legendre(60);
        let fp = if whole_disk {
            Footprint {
                rect: Rect::centred(2.0 * fp.view.tan_alpha),
                ..*fp
            }
        } else {
            *fp
        };
        let ray = fp.ray(phi);
        let s = fp.sun.unwrap();
        let psi_out = match fp.clip(phi) {
            Some((_, r)) if r < fp.view.tan_alpha => {
                let q = 1.0 + r * r;
                let sp = r / q.sqrt();
                let cp = ((fp.view.tan_alpha - r) * (fp.view.tan_alpha + r)
                    / (q * (1.0 + fp.view.tan_alpha * fp.view.tan_alpha)))
                    .sqrt();
                sp.atan2(cp)
            }
            _ => std::f64::consts::FRAC_PI_2,
        };
        let lit_hi = ray.piece.map_or(0.0, |(_, hi)| hi.psi);
        let rule = |lo: f64, hi: f64, sign: f64| {
            let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            let mut t = 0.0;
            for (xi, wi) in x.iter().zip(&w) {
                let psi = c + h * xi;
                // the general integrand is (L/L_max)·sin ψ cos ψ with L/L_max = max(0, μ₀):
                // for the dark piece use −μ₀ through the mirrored sun
                let v = if sign > 0.0 {
                    fp.integrand_at(psi, false, ray.b, s.z)
                } else {
                    fp.integrand_at(psi, false, -ray.b, -s.z)
                };
                t += wi * v;
            }
            t * h
        };
        let lit = if lit_hi > 0.0 {
            rule(0.0, lit_hi, 1.0)
        } else {
            0.0
        };
        let dark = if lit_hi < psi_out {
            rule(lit_hi, psi_out, -1.0)
        } else {
            0.0
        };
        (lit, dark)
    }

    #[test]
    fn the_closed_form_ray_matches_a_gauss_rule_along_the_ray() {
        // Each ray's closed form (uncut s_z term, dark piece) against a 60-point Gauss rule
        // of the general integrand on the same ray: lit = uncut − dark·… is checked as
        // s_z·uncut(ray) + b·(odd part) — so compare lit − dark (= ∫ μ₀) and dark directly.
        for &g in &[0.0, 10.0, 30.0, 60.0, 84.0, 90.0] {
            for &(d, u) in &[
                (85.0, 1e-2),
                (71.0, 1e-2),
                (3.5, 0.05),
                (1e4, 1e-4),
                (30.0, 1e-2),
            ] {
                let fp = footprint(d, u, g);
                let l = Lambert::new(&fp).expect("in the closed form's domain");
                for wd in [false, true] {
                    for i in 0..50 {
                        let phi = PI * (i as f64 + 0.5) / 50.0;
                        let (lit, dark) = ray_by_gauss(&fp, phi, wd);
                        let (sp, cp) = phi.sin_cos();
                        let (s, m) = if wd {
                            (1.0, 0.0)
                        } else {
                            l.exit(u / cp.abs().max(sp.abs()))
                        };
                        let got_dark = l.dark(cp, s, m).v;
                        // ∫ μ₀ along the ray: s_z·(C + kD) + b·(A − kB) from the centre
                        let b = l.sx * cp;
                        let odd = l.a_of(s) - l.k * l.b_of(s, m);
                        let got_all = l.sz * l.g_of(s, m) + b * odd;
                        let scale = lit + dark;
                        let case = format!("g={g} d={d} u={u} disk={wd} φ={phi}");
                        assert!(
                            (got_dark - dark).abs() <= 1e-14 * scale,
                            "{case}: dark {got_dark:e} vs {dark:e}"
                        );
                        assert!(
                            (got_all - (lit - dark)).abs() <= 1e-14 * scale,
                            "{case}: ∫μ₀ {got_all:e} vs {:e}",
                            lit - dark
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_bench_transition_frames_take_the_closed_form() {
        // The issue-15 bench scene (a/f = 1e-2, g = 30°, d/R 71…99.9, tolerance 1e-12): the
        // pixel and the disk converge on this path within 200 evaluations each (a change that
        // sends them back to the general path, or to many bisections, fails here).
        for i in 0..=40 {
            let d = 71.0 + (99.9 - 71.0) * i as f64 / 40.0;
            let fp = footprint(d, 1e-2, 30.0);
            for wd in [false, true] {
                match scaled_integral(&fp, 1e-12, wd) {
                    Some(Ok(e)) => assert!(e.evaluations <= 200, "d={d} disk={wd}: {e:?}"),
                    other => panic!("d={d} disk={wd}: {:?}", other.map(|r| r.err())),
                }
            }
        }
    }
}
