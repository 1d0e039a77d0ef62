//! The regions and panels of the arcs path's ψ integral (`footprint_arcs`): where its
//! breakpoints go, how each panel's variable is mapped at a √ end or at the limb, and the
//! geometric gradings toward the near-singularities that a single Kronrod/Gauss pair would
//! resolve too slowly for its error estimate to hold.
//!
//! The arcs path's integrand Φ(ψ) (the azimuth integral in closed form, `footprint_arcs`) is
//! analytic between the ψ where the arcs change shape; this module lays the regions between
//! those points and the panels inside them, and `footprint_arcs` integrates them.

use super::footprint::{Emission, Footprint};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// How far from π/4 a breakpoint may take over as the point where the variable changes from
/// ψ to χ ([`PanelGeometry::panels`]).
const SWITCH_WINDOW: f64 = 0.25;

/// One panel of the ψ integral in the variable u = tan(x/2) from `lo` to `hi`, x = ψ or
/// χ = π/2 − ψ (`in_chi`): sin x and cos x are then rational in u, with no trigonometric call
/// at the nodes (`footprint_arcs`' `Problem::mapped`). `limb` for the panel that ends at the limb (χ = 0) of a
/// law with the χ ln χ term (u ln u in u).
#[derive(Debug, Clone, Copy)]
pub(super) struct Panel {
    lo: f64,
    hi: f64,
    pub(super) in_chi: bool,
    limb: bool,
    /// Whether the variable is mapped at the low / high end (a √ there, or the limb's
    /// χ ln χ).
    map_lo: bool,
    map_hi: bool,
}

impl Panel {
    /// The end map y(t) on [−1, 1] and 2·dy/dt (= dy/dτ).
    #[inline]
    fn end_map(&self, t: f64) -> (f64, f64) {
        match (self.map_lo, self.map_hi) {
            (false, false) => (t, 2.0),
            (true, false) => (-1.0 + 0.5 * (1.0 + t) * (1.0 + t), 2.0 * (1.0 + t)),
            (false, true) => (1.0 - 0.5 * (1.0 - t) * (1.0 - t), 2.0 * (1.0 - t)),
            (true, true) => (0.5 * t * (3.0 - t * t), 3.0 * (1.0 - t * t)),
        }
    }

    /// The region's variable u at t ∈ [−1, 1], and du/dτ.
    #[inline]
    pub(super) fn u_at(&self, t: f64) -> (f64, f64) {
        let (y, dy) = self.end_map(t);
        if self.limb {
            // u = tan(χ/2) from 0 at the limb: u = hi·w², w = (1 + y)/2
            let w = 0.5 * (1.0 + y);
            (self.hi * w * w, self.hi * w * dy)
        } else {
            let (c, h) = (0.5 * (self.lo + self.hi), 0.5 * (self.hi - self.lo));
            (c + h * y, h * dy)
        }
    }

    /// The inverse of [`Panel::u_at`]: t ∈ [−1, 1] at u = `x` (y = t(3 − t²)/2 is sin 3θ at
    /// t = 2 sin θ).
    fn local_t(&self, x: f64) -> f64 {
        let y = if self.limb {
            2.0 * (x / self.hi).max(0.0).sqrt() - 1.0
        } else {
            (x - 0.5 * (self.lo + self.hi)) / (0.5 * (self.hi - self.lo))
        }
        .clamp(-1.0, 1.0);
        match (self.map_lo, self.map_hi) {
            (false, false) => y,
            (true, false) => -1.0 + (2.0 * (1.0 + y)).sqrt(),
            (false, true) => 1.0 - (2.0 * (1.0 - y)).sqrt(),
            (true, true) => 2.0 * (y.asin() / 3.0).sin(),
        }
    }
}

/// Below these relative distances δ the gradings of [`grade_from_tangency`] and
/// [`grade_toward_limb`] are not needed: the near-singularity's amplitude is of order δ³ (the
/// tangency) or δ⁴·ln(1/δ) (the limb) of the region's integral, ≤ 1e-17 here, and a rule's
/// error a small fraction of that (measured ~1e-3 of it where the grading was missing).
const GRADE_FLOOR: f64 = 1e-6;
const LIMB_GRADE_FLOOR: f64 = 3e-5;

/// Grading above the terminator's tangency ψ* (g near 90°: ψ* small). Φ(ψ) there holds
/// √(A² − B²) (A = s⊥ sin γ, B = s_z cos γ), whose branch points are ψ* (mapped: a region
/// end) and its mirror image −ψ* (γ is odd in ψ), 2ψ* below the region [ψ*, …]. A region
/// much longer than ψ* then sees a singularity at a relative distance ~ψ*/L from its end: its
/// amplitude is small ((ψ*/L)³ of the region), so K21 and G10 differ little, but neither
/// converges geometrically, and QUADPACK's (200·|K − G|/resasc)^{3/2} shrinks that small
/// difference a thousandfold below the true error (Lambert, g = 89.999°, a/f = 1e-4,
/// d/R = 252: 2.3e-13 relative, the estimate 2.28e-13 from rounding alone, the
/// `pixel-vs-reference` check failed; with the regions graded 7e-15). Points at
/// ψ* + 2ψ*·(2ᵏ − 1), k ≥ 1: each region [ψ*(2ᵏ − 1), ψ*(2ᵏ⁺¹ − 1)] then lies a
/// half-length or more from both branch points (Bernstein ϱ ≥ 2 + √3).
fn grade_from_tangency(tangent: Emission, top: Emission, pts: &mut Vec<(Emission, bool)>) {
    let (psi, end) = (tangent.psi, top.psi);
    // (false for a NaN as well)
    let applies = psi > 0.0 && psi < FRAC_PI_4 && end > 3.0 * psi;
    if !applies {
        return;
    }
    if psi < GRADE_FLOOR * end {
        return; // g = 90° (ψ* = 0 but for the rounding of η*) or within ~1e-4° of it
    }
    let mut x = 3.0 * psi;
    while x < 0.5 * end.min(FRAC_PI_2) {
        let (s, c) = x.sin_cos();
        pts.push((Emission::new(s, c), false));
        x = 2.0 * x + psi;
    }
}

/// Grading toward the limb at the scale cot α (a camera a hair above the surface, cot α ≈
/// √(2(d − R)/R)): cos θ = √(cos²α + sin²α sin²χ) has branch points at sin χ = ±i·cot α, a
/// distance c = asinh(cot α) from the limb χ = 0, across the limb region, whose length is
/// ~π/4. Their amplitude is small (~c⁴), so K21 and G10 differ little while neither
/// converges geometrically, and QUADPACK's (200·|K − G|/resasc)^{3/2} shrinks the difference
/// ~20–80× below the true error (Lambert's whole disk at d/R − 1 = 5e-7 … 1.5e-5: up to
/// 4.3e-12 relative against an estimate of 2e-13; the body-irradiance check failed at
/// d/R − 1 = 1e-6). Points at χ = c·2ᵏ below π/8 (χ ≤ π/8 stays clear of the ψ–χ switch):
/// each region [c·2ᵏ, c·2ᵏ⁺¹] lies its own length or more from both branch points.
/// (The ratio laws' limb panel, mapped as χ = χ_k·y², resolves them already.)
fn grade_toward_limb(cot_alpha: f64, pts: &mut Vec<(Emission, bool)>) {
    let c = cot_alpha.asinh();
    let near = c < 0.25 * std::f64::consts::FRAC_PI_8; // false for a NaN
    if !near {
        return;
    }
    let mut x = c.max(LIMB_GRADE_FLOOR);
    while x < std::f64::consts::FRAC_PI_8 {
        // χ = x: (sin ψ, cos ψ) = (cos χ, sin χ)
        let (s, co) = x.sin_cos();
        pts.push((Emission::new(co, s), false));
        x *= 2.0;
    }
}

/// Grading on the fully lit side of the terminator's tangency χ* (in χ = π/2 − ψ) when the
/// tangency lies near the limb (g within a few degrees above α: the terminator touches the
/// visible cap's edge). With the sun above the sub-camera point's horizon (s_z > 0) the
/// circles with γ < γ* are lit all round, and there a ratio law's Φ holds
/// 2π·μ/√((B + μ)² − A²) (∫ dφ′/(p + q cos φ′) over the whole circle): analytic at χ*, since
/// B + μ − A = μ > 0 there, but with a branch point where B + μ = A, on the other side of χ*,
/// where the pole μ₀ = −μ of μ₀/(μ₀ + μ) reaches the circle's point opposite the sun. With
/// s⊥ = sin η, s_z = cos η, B − A = cos(γ + η), so the branch point solves
/// F(χ) = 2χ + θ(χ) = η (θ the image angle, sin θ = sin α cos χ), while the tangency solves
/// χ + θ(χ) = η, i.e. F(χ*) = η + χ*: as 1 ≤ F′ ≤ 2 (θ′ = −sin α sin χ/cos θ ∈ [−1, 0]),
/// the branch point lies in [0, χ*/2], χ*/2 or more below χ*. Its amplitude is not small
/// (~√(χ*/B)), yet a region [χ*, π/4] sees it at a relative distance ~χ*/(2L): K21 and G10
/// then agree early while neither converges geometrically, and QUADPACK's
/// (200·|K − G|/resasc)^{3/2} under-reports (Lommel–Seeliger's whole disk at g = 60°,
/// d/R = 1.1561, χ* = 2.1e-3: 4.4e-12 relative off mpmath against an estimate of 1.2e-12, the
/// `body-irradiance` check failed at tolerance 1e-11). Points at χ*/2 + (to − χ*/2)/3ᵏ,
/// k ≥ 1, down to the first within 3·(from − χ*/2) of χ*/2: each region [χ*/2 + D/3,
/// χ*/2 + D] then lies its own half-length or more from the branch point (Bernstein
/// ϱ ≥ 2 + √3), and so does the last, [from, …]; a region [from, to] that does already gets
/// no point. `from` is the lowest χ of the lit side inside the region (χ*, or the pixel's
/// top where that lies beyond the tangency), `to` the χ where the variable changes to ψ.
fn grade_lit_side(chi_t: f64, from: f64, to: f64, pts: &mut Vec<(Emission, bool)>) {
    let branch = 0.5 * chi_t;
    let near = from - branch;
    let mut d = to - branch;
    // (false for a NaN as well)
    while d > 3.0 * near {
        d /= 3.0;
        // d > near: the point lies above `from`; χ = x: (sin ψ, cos ψ) = (cos χ, sin χ)
        let (s, c) = (branch + d).sin_cos();
        pts.push((Emission::new(c, s), false));
    }
}

/// What [`PanelGeometry::panels`] needs of the arcs path's problem (`footprint_arcs`'
/// `Problem`, which builds it): the footprint, the angular radius's sine and cosine, the
/// sun's components across and along the view, and the centred pixel's half-widths (None for
/// the whole disk). Its own type so that this module does not import the problem, which
/// imports its panels.
#[derive(Clone, Copy)]
pub(super) struct PanelGeometry<'f, 'a> {
    pub(super) fp: &'f Footprint<'a>,
    pub(super) sa: f64,
    pub(super) ca: f64,
    pub(super) s_perp: f64,
    pub(super) sz: f64,
    pub(super) half: Option<(f64, f64)>,
}

impl PanelGeometry<'_, '_> {
    /// The regions and panels of the ψ integral (the breakpoints of the module docs), as the
    /// regions and the breakpoints in the quadrature variable τ (region i is τ ∈ [i, i + 1]).
    ///
    /// A √ point (a tangency: the circle tangent to an edge line, or the terminator tangent to
    /// the circle) bounds a region, whose variable is mapped so that its derivative vanishes
    /// there: the map makes the integrand analytic across the *whole* region, not only on the
    /// panel next to the point (a √ just beyond a panel's end would slow every rule on it; a
    /// terminator-meets-edge kink 0.014 rad from the terminator's tangency cost 4 bisections
    /// at the transition). Kinks (the terminator crossing an edge) split a region into
    /// panels in the mapped variable; smooth ends (ψ = 0, π/4, a corner) are left unmapped,
    /// where a map would only slow the convergence.
    pub(super) fn panels(&self) -> (Vec<Panel>, Vec<f64>) {
        let rho = self.fp.rho();
        let zero = Emission::new(0.0, 1.0);
        let limb = Emission::new(1.0, 0.0);
        let mut pts: Vec<(Emission, bool)> = vec![(zero, false)];
        let top = match self.half {
            None => limb,
            Some((hx, hy)) => {
                for e in [hx, hy] {
                    if e < rho {
                        pts.push((self.fp.psi_of_r(e), true));
                    }
                }
                let rc = hx.hypot(hy);
                if rc < rho {
                    self.fp.psi_of_r(rc)
                } else {
                    limb
                }
            }
        };
        pts.push((top, false));
        // the terminator tangent to the circle: tan γ* = |s_z|/s⊥, η* = π/2 − γ*; with the sun
        // above the sub-camera point's horizon the circles inside it are lit all round
        let mut lit_tangent = None;
        if self.s_perp > 0.0 {
            let alpha = self.fp.view.angular_radius_rad();
            let eta = self.s_perp.atan2(self.sz.abs());
            if eta > alpha {
                let den = 2.0 * (0.5 * (eta + alpha)).cos() * (0.5 * (eta - alpha)).sin();
                let tangent = Emission::new(eta.cos(), den);
                pts.push((tangent, true));
                grade_from_tangency(tangent, top, &mut pts);
                lit_tangent = (self.sz > 0.0).then_some(tangent);
            }
        }
        // a camera a hair above the surface: cos θ = √(cos²α + sin²α sin²χ) has its branch
        // points at sin χ = ±i·cot α, within cot α of the limb (see `grade_toward_limb`)
        if top.chi == 0.0 && !self.fp.surface.depends_on_mu() {
            grade_toward_limb(self.ca / self.sa, &mut pts);
        }
        // where the variable changes from ψ to χ: the breakpoint nearest to π/4 within
        // (π/8, 3π/8), else π/4 itself (a panel fewer where a breakpoint lies there: measured
        // 266 → 232 evaluations a transition frame of `LUNACAM_BENCH=sunlit`). Either variable
        // keeps its digits on its side of any such point, and u = tan(x/2) ≤ tan(3π/16).
        let (lo8, hi8) = (FRAC_PI_4 - SWITCH_WINDOW, FRAC_PI_4 + SWITCH_WINDOW);
        let switch = pts
            .iter()
            .map(|p| p.0)
            .filter(|e| e.psi > lo8 && e.psi < hi8 && !top.less(*e))
            .min_by(|a, b| {
                (a.psi - FRAC_PI_4)
                    .abs()
                    .total_cmp(&(b.psi - FRAC_PI_4).abs())
            });
        let switch = switch.unwrap_or_else(|| {
            let e = Emission::new(1.0, 1.0); // π/4
            pts.push((e, false));
            e
        });
        // a ratio law's lit side of a tangency near the limb (see `grade_lit_side`), up to the
        // switch (beyond it, in ψ, the branch point lies χ*/2 ≥ 0.27 away or more)
        if let Some(t) = lit_tangent {
            let from = t.chi.max(top.chi);
            if self.fp.surface.depends_on_mu() && from < switch.chi {
                grade_lit_side(t.chi, from, switch.chi, &mut pts);
            }
        }
        let mut kinks: Vec<Emission> = Vec::new();
        if self.half.is_some() {
            if let Some(s) = self.fp.sun {
                self.fp.terminator_edge_crossings(s, &mut |ix, iy| {
                    let r = ix.hypot(iy);
                    if r < rho {
                        kinks.push(self.fp.psi_of_r(r));
                    }
                });
            }
        }
        // sort by ψ in its precise form, keep those within [0, top]; a duplicate keeps the
        // √ flag of either
        let order = |a: &Emission, b: &Emission| {
            if a.less(*b) {
                std::cmp::Ordering::Less
            } else if b.less(*a) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        };
        pts.retain(|p| !top.less(p.0));
        pts.sort_by(|a, b| order(&a.0, &b.0));
        let mut merged: Vec<(Emission, bool)> = Vec::with_capacity(pts.len());
        for p in pts {
            match merged.last_mut() {
                Some(last) if !last.0.less(p.0) => last.1 |= p.1,
                _ => merged.push(p),
            }
        }
        let mut panels = Vec::new();
        let at_limb = top.chi == 0.0;
        for w in merged.windows(2) {
            let ((a, sa), (b, sb)) = (w[0], w[1]);
            let p = if !switch.less(b) {
                Panel {
                    lo: a.u_psi,
                    hi: b.u_psi,
                    in_chi: false,
                    limb: false,
                    map_lo: sa,
                    map_hi: sb,
                }
            } else {
                // in χ the region runs from b (smaller χ) to a
                let limb = at_limb && b.chi == 0.0 && self.fp.surface.depends_on_mu();
                Panel {
                    lo: b.u_chi,
                    hi: a.u_chi,
                    in_chi: true,
                    limb,
                    map_lo: sb || limb,
                    map_hi: sa,
                }
            };
            if p.limb && p.hi > 0.0 {
                // the χ ln χ term in a panel of its own, the first quarter of the region: the limb map
                // squeezes the region's far end, where a √ end would then converge slowly
                // (G10 missed by 7e-8 on the whole region, 6e-15 on the quarter)
                let cut = 0.25 * p.hi;
                let mid = Emission::new((1.0 - cut) * (1.0 + cut), 2.0 * cut);
                panels.push((
                    Panel {
                        hi: cut,
                        map_hi: false,
                        ..p
                    },
                    mid,
                    b,
                ));
                // and the rest in two, [¼, ½] and [½, 1] of the region: each then lies at least
                // its own half-length from the χ ln χ point (Bernstein ϱ ≥ 5.8), where one
                // panel [¼, 1] (ϱ = 3) left G10 2e-10 off and cost a bisection
                let cut2 = 0.5 * p.hi;
                let mid2 = Emission::new((1.0 - cut2) * (1.0 + cut2), 2.0 * cut2);
                panels.push((
                    Panel {
                        lo: cut,
                        hi: cut2,
                        limb: false,
                        map_lo: false,
                        map_hi: false,
                        ..p
                    },
                    mid2,
                    mid,
                ));
                panels.push((
                    Panel {
                        lo: cut2,
                        limb: false,
                        map_lo: false,
                        ..p
                    },
                    a,
                    mid2,
                ));
            } else if p.hi > p.lo {
                panels.push((p, a, b));
            }
        }
        let mut breaks: Vec<f64> = (0..=panels.len()).map(|i| i as f64).collect();
        for (i, (p, a, b)) in panels.iter().enumerate() {
            for k in &kinks {
                if a.less(*k) && k.less(*b) {
                    let x = if p.in_chi { k.u_chi } else { k.u_psi };
                    let tau = i as f64 + 0.5 * (1.0 + p.local_t(x));
                    if tau > i as f64 && tau < (i + 1) as f64 {
                        breaks.push(tau);
                    }
                }
            }
        }
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        (panels.into_iter().map(|p| p.0).collect(), breaks)
    }
}
