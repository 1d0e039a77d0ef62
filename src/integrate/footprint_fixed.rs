//! Fixed Gauss–Legendre rules on the exact breakpoints of the footprint integral, with the
//! next rule as the error estimate: the fast path of [`Footprint::pixel_value`] and
//! [`Footprint::disk_integral`].
//!
//! Between the breakpoints of `Footprint::breakpoints` (corners, limb ∩ edges, terminator ∩
//! edges, terminator ∩ limb) the outer integrand F(φ) is analytic but for a √ at a panel end
//! where the limb meets an edge, which the cubic change of variable φ = c + h·t(3 − t²)/2
//! removes; along each azimuth the lit ψ interval has exact ends (clip, limb, terminator), and
//! the inner integrand is analytic on it (ψ below π/4, χ = π/2 − ψ above, as in the adaptive
//! rule). So a tensor Gauss–Legendre rule converges geometrically in the number of nodes, and
//! no bisection is needed. The rules form a ladder of increasing order; the first rule that
//! agrees with the one before it to the tolerance is returned, with that difference as its
//! error estimate (the difference measures the error of the *lower* rule, so the estimate is
//! conservative for the value returned). When no two rungs agree (a pixel where the terminator
//! meets the limb inside it, where Lommel–Seeliger's μ₀/(μ₀ + μ) jumps; or a tolerance near
//! the rounding floor), the caller falls back to the adaptive Gauss–Kronrod quadrature, and
//! the evaluations spent on the ladder are counted in its cost.

use super::footprint::{emission_pieces, emission_pieces_u, Footprint, PixelValue, Ray};
use super::gauss_kronrod::{integrate_with_error, Estimate, Tolerance};
use crate::camera::regime::SphereView;
use crate::camera::{Rect, Weighting};
use crate::numeric::gauss_legendre::gauss_legendre;
use crate::scene::surface::Surface;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Orders (outer φ, inner ψ) of the ladder's rungs.
const LADDER: [(usize, usize); 10] = [
    (4, 4),
    (6, 6),
    (8, 8),
    (10, 9),
    (12, 10),
    (14, 11),
    (16, 12),
    (20, 14),
    (24, 16),
    (32, 20),
];

/// The rungs to climb for a tolerance: the lowest rungs cannot reach a tight tolerance, so
/// they are skipped (they would only be spent as the first estimate).
fn ladder(rel_tol: f64) -> &'static [(usize, usize)] {
    if rel_tol < 1e-11 {
        &LADDER[2..]
    } else if rel_tol < 1e-8 {
        &LADDER[1..]
    } else {
        &LADDER[..]
    }
}

/// One Gauss–Legendre rule on [−1, 1], and the same rule under the cubic map
/// t ↦ t(3 − t²)/2 (for the outer φ panels).
struct Rule {
    x: Vec<f64>,
    w: Vec<f64>,
    /// Nodes and weights on [−1, 1] after each end map (see [`EndMap`]), indexed by it.
    mapped: [(Vec<f64>, Vec<f64>); 4],
}

/// Which ends of an azimuth panel carry a √ (the limb meeting an edge there): the variable is
/// then mapped so that dφ/dt vanishes at those ends, which makes F analytic again; a plain
/// end is left alone (a map there only slows the convergence).
#[derive(Debug, Clone, Copy, PartialEq)]
enum EndMap {
    Plain = 0,
    Left = 1,
    Right = 2,
    Both = 3,
}

impl Rule {
    fn new(n: usize) -> Rule {
        let (x, w) = gauss_legendre(n);
        let map = |f: &dyn Fn(f64) -> (f64, f64)| -> (Vec<f64>, Vec<f64>) {
            x.iter()
                .zip(&w)
                .map(|(&t, &wt)| {
                    let (y, dy) = f(t);
                    (y, wt * dy)
                })
                .unzip()
        };
        let mapped = [
            map(&|t| (t, 1.0)),
            // y = −1 + (1 + t)²/2: dy/dt = 1 + t vanishes at t = −1
            map(&|t| (-1.0 + 0.5 * (1.0 + t) * (1.0 + t), 1.0 + t)),
            // y = 1 − (1 − t)²/2
            map(&|t| (1.0 - 0.5 * (1.0 - t) * (1.0 - t), 1.0 - t)),
            // y = t(3 − t²)/2: dy/dt = 3(1 − t²)/2 vanishes at both ends
            map(&|t| (0.5 * t * (3.0 - t * t), 1.5 * (1.0 - t * t))),
        ];
        Rule { x, w, mapped }
    }
}

/// The rules of every order up to the ladder's largest, built once.
fn rule(n: usize) -> &'static Rule {
    static RULES: OnceLock<Vec<Rule>> = OnceLock::new();
    let rules = RULES.get_or_init(|| (0..=32).map(Rule::new).collect());
    &rules[n]
}

/// The footprint integral's geometry for one frame, computed once for every rung.
struct Prepared<'f, 'a> {
    fp: &'f Footprint<'a>,
    /// The azimuth panels between consecutive breakpoints, with their end maps.
    panels: Vec<(f64, f64, EndMap)>,
    /// Per panel: whether its left / right end is an azimuth where the terminator meets the
    /// limb (only looked for with a ratio law, whose integrand is discontinuous there).
    corners: Vec<(bool, bool)>,
    mult: f64,
    sz: f64,
    /// Whole disk with the sun on the axis: every azimuth alike, one ray times 2π.
    axial: bool,
    /// Whether the law has the ratio μ₀/(μ₀ + μ) (Lommel–Seeliger, lunar-Lambert).
    ratio_law: bool,
}

impl<'f, 'a> Prepared<'f, 'a> {
    fn new(fp: &'f Footprint<'a>, whole_disk: bool) -> Self {
        let sz = fp.sun.map_or(1.0, |s| s.z);
        let ratio_law = matches!(
            fp.surface,
            Surface::LommelSeeliger { .. } | Surface::LunarLambert { .. }
        ) && fp.sun.is_some();
        let axial = whole_disk
            && (!fp.surface.is_sunlit() || fp.sun.is_none_or(|s| s.x == 0.0 && s.y == 0.0));
        if axial {
            return Prepared {
                fp,
                panels: Vec::new(),
                corners: Vec::new(),
                mult: 2.0 * PI,
                sz,
                axial,
                ratio_law,
            };
        }
        let (lo, hi, mult) = fp.azimuth_range();
        let breaks = fp.breakpoints(lo, hi, whole_disk);
        // an end where the ray leaves the rectangle exactly at the limb: the limb crosses an
        // edge there (or passes through a corner), and F(φ) has a √ at it
        let rho = fp.view.tan_alpha;
        let limb_end = |phi: f64| {
            !whole_disk
                && fp
                    .clip(phi)
                    .is_some_and(|(_, r_out)| (r_out - rho).abs() <= 1e-9 * rho)
        };
        let ends: Vec<bool> = breaks.iter().map(|&p| limb_end(p)).collect();
        let panels = breaks
            .windows(2)
            .zip(ends.windows(2))
            .filter(|(w, _)| w[1] > w[0])
            .map(|(w, e)| {
                let map = match (e[0], e[1]) {
                    (false, false) => EndMap::Plain,
                    (true, false) => EndMap::Left,
                    (false, true) => EndMap::Right,
                    (true, true) => EndMap::Both,
                };
                (w[0], w[1], map)
            })
            .collect::<Vec<_>>();
        let term_limb = if ratio_law {
            terminator_limb_azimuths(fp)
        } else {
            Vec::new()
        };
        let is_corner = |p: f64| {
            term_limb.iter().any(|&q| {
                [-2.0, 0.0, 2.0]
                    .iter()
                    .any(|k| (p - (q + k * PI)).abs() <= 1e-12 * (1.0 + p.abs()))
            })
        };
        let corners = panels
            .iter()
            .map(|&(a, b, _)| (is_corner(a), is_corner(b)))
            .collect();
        Prepared {
            fp,
            panels,
            corners,
            mult,
            sz,
            axial,
            ratio_law,
        }
    }

    /// ∫ (L/L_max)(W dA/dψ dφ)/sin²α dψ along one ray by the inner rule.
    #[inline]
    fn inner(&self, ray: &Ray, inner: &Rule, evaluations: &mut u64) -> f64 {
        self.inner_pieces(ray, inner, Pieces::All, evaluations)
    }

    /// As `inner`, on the pieces selected (ψ below π/4, χ above, or both).
    fn inner_pieces(&self, ray: &Ray, inner: &Rule, which: Pieces, evaluations: &mut u64) -> f64 {
        let Some((a, b)) = ray.piece else {
            return 0.0;
        };
        let mut total = 0.0;
        // each piece in u = tan(x/2) (`Footprint::integrand_half_tan`): two tangents per
        // piece instead of a sine and cosine per node
        let mut rule_on = |u_lo: f64, u_hi: f64, in_chi: bool| {
            let (c, h) = (0.5 * (u_lo + u_hi), 0.5 * (u_hi - u_lo));
            let mut s = 0.0;
            for (x, w) in inner.x.iter().zip(&inner.w) {
                s += w * self
                    .fp
                    .integrand_half_tan(c + h * x, in_chi, ray.b, self.sz);
            }
            *evaluations += inner.x.len() as u64;
            s * h
        };
        for ((lo, hi, in_chi), (u_lo, u_hi, _)) in
            emission_pieces(a, b).zip(emission_pieces_u(a, b))
        {
            if (which == Pieces::Psi && in_chi) || (which == Pieces::Chi && !in_chi) {
                continue;
            }
            if !(in_chi && self.ratio_law) {
                total += rule_on(u_lo, u_hi, in_chi);
                continue;
            }
            // μ₀/(μ₀ + μ) has a pole where μ₀ + μ = 0, a distance ≈ (μ₀ + μ)/2 or more beyond
            // an end where both are small (near the limb at small phase, near the terminator
            // as it meets the limb): grade the piece geometrically toward that end, so that
            // every sub-piece sees the pole at least twice its own half-length away
            let len = hi - lo;
            let dist = |x: f64| {
                let (m0, m) = self.fp.mu_pair_at(x, true, ray.b, self.sz);
                0.5 * (m0.max(0.0) + m)
            };
            let (d_lo, d_hi) = (dist(lo), dist(hi));
            let (delta, from_lo) = if d_lo <= d_hi {
                (d_lo, true)
            } else {
                (d_hi, false)
            };
            if delta >= len {
                total += rule_on(u_lo, u_hi, in_chi);
                continue;
            }
            // sub-pieces of lengths δ, δ, 2δ, 4δ, … (ends at δ·2^k) from the small end
            let mut near = 0.0;
            // (at most 53 sub-pieces: δ is floored at ε of the piece)
            let mut step = delta.max(len * f64::EPSILON);
            while near < len {
                let far = step.min(len);
                let (x0, x1) = if from_lo {
                    (lo + near, lo + far)
                } else {
                    (hi - far, hi - near)
                };
                total += rule_on((0.5 * x0).tan(), (0.5 * x1).tan(), in_chi);
                near = far;
                step *= 2.0;
            }
        }
        total
    }

    /// The scaled integral (as `Footprint::scaled_integral`) by one tensor rule.
    fn tensor(&self, outer_n: usize, inner_n: usize, evaluations: &mut u64) -> f64 {
        let inner = rule(inner_n);
        if self.axial {
            return self.mult * self.inner(&self.fp.ray(0.0), inner, evaluations);
        }
        let mut total = 0.0;
        for k in 0..self.panels.len() {
            total += self.panel_rung(k, (outer_n, inner_n), evaluations);
        }
        total * self.mult
    }
}

/// The scaled footprint integral (`Footprint::scaled_integral`'s quantity, whole disk or
/// pixel) by the ladder of fixed rules, panel by panel: each azimuth panel climbs the ladder
/// until two consecutive rungs agree to 0.9·`rel_tol` of the panel's value (the integrand is
/// non-negative, so the panels' relative errors add up to at most that of the total) or to
/// a tenth of the tolerance's share of the whole; a panel where no two rungs agree is
/// integrated by the adaptive Gauss–Kronrod quadrature to the same share. The ladder's
/// evaluations are counted whether kept or not.
pub(super) fn scaled_integral(fp: &Footprint, rel_tol: f64, whole_disk: bool) -> Estimate {
    // the azimuth integral in closed form (`footprint_arcs`) where it is the cheaper path: a
    // ratio law's centred pixel or whole disk, a Lambertian pixel wholly on the disk
    let arcs = |evaluations: &mut u64| -> Option<Estimate> {
        match super::footprint_arcs::scaled_integral(fp, rel_tol, whole_disk) {
            Some(Ok(e)) => Some(Estimate {
                evaluations: e.evaluations + *evaluations,
                ..e
            }),
            Some(Err(spent)) => {
                *evaluations += spent;
                None
            }
            None => None,
        }
    };
    let mut evaluations = 0;
    let arcs_first = super::footprint_arcs::preferred(fp, whole_disk);
    if arcs_first {
        if let Some(e) = arcs(&mut evaluations) {
            return e;
        }
    }
    // a sunlit Lambertian sphere: the radial integral in closed form where it applies, else
    // (outside its domain) the arcs path
    match super::footprint_lambert::scaled_integral(fp, rel_tol, whole_disk) {
        Some(Ok(e)) => {
            return Estimate {
                evaluations: e.evaluations + evaluations,
                ..e
            }
        }
        Some(Err(spent)) => evaluations += spent,
        None if !arcs_first => {
            if let Some(e) = arcs(&mut evaluations) {
                return e;
            }
        }
        None => {}
    }
    let prep = Prepared::new(fp, whole_disk);
    if prep.axial {
        let e = prep.axial_ray(rel_tol);
        return Estimate {
            evaluations: e.evaluations + evaluations,
            ..e
        };
    }
    let panels = &prep.panels;
    let rungs = ladder(rel_tol);
    let first: Vec<f64> = (0..panels.len())
        .map(|k| prep.panel_rung(k, rungs[0], &mut evaluations))
        .collect();
    let scale: f64 = first.iter().map(|v| v.abs()).sum();
    let share = 0.1 * rel_tol * scale / panels.len().max(1) as f64;
    let (mut value, mut error, mut converged) = (0.0, 0.0, true);
    for (k, (&(a, b, _), &q0)) in panels.iter().zip(&first).enumerate() {
        let mut done = None;
        let mut seen = vec![q0];
        for &rung in &rungs[1..] {
            let cur = prep.panel_rung(k, rung, &mut evaluations);
            seen.push(cur);
            if let Some(err) = spread(&seen) {
                if err <= 0.9 * rel_tol * cur.abs() || err <= share {
                    done = Some((cur, err));
                    break;
                }
            }
        }
        let (v, e) = done.unwrap_or_else(|| {
            let e = prep.adaptive_panel(a, b, 0.9 * rel_tol, share);
            evaluations += e.evaluations;
            converged &= e.converged;
            (e.value, e.error)
        });
        value += v;
        error += e;
    }
    if whole_disk {
        // the geometry's own rounding (a thin crescent's value is ill-conditioned in it): no
        // quadrature removes it, so the tolerance is met only if it fits too
        let base: f64 = first.iter().sum();
        let geometry = prep.geometry_rounding(rungs[0], base, &mut evaluations);
        if geometry > 0.0 {
            error += geometry;
            converged &= error <= rel_tol * value.abs();
        }
    }
    Estimate {
        value: value * prep.mult,
        error: error * prep.mult,
        evaluations,
        converged,
    }
}

/// Below this largest μ₀ over the visible cap the whole disk's lit part is a thin crescent
/// and [`Prepared::geometry_rounding`] is measured; above it the value's sensitivity to the
/// geometry is of order one (≲ 3/μ₀: below 100ε of the value).
const THIN_CRESCENT_MU0: f64 = 0.05;

/// The finite-difference step of [`Prepared::geometry_rounding`], relative: small beside the
/// crescent's width wherever the sensitivity matters (w ≳ 1e-6 rad), large beside the
/// rounding of the rule's value (its noise, ~ε of it, enters the term as ε/H of that).
const GEOMETRY_STEP: f64 = 1.0 / (1u64 << 27) as f64;

/// The largest μ₀ over the visible cap (the sub-camera point's cap of half-angle π/2 − α):
/// 1 when the sub-solar point is on it, else μ₀ at the limb point nearest the sun.
fn cap_max_mu0(fp: &Footprint, s: glam::DVec3) -> f64 {
    let g = s.x.hypot(s.y).atan2(s.z);
    let gamma_max = 0.5 * PI - fp.view.angular_radius_rad();
    if g <= gamma_max {
        1.0
    } else {
        (g - gamma_max).cos().max(0.0)
    }
}

impl Prepared<'_, '_> {
    /// The whole disk's error from the rounding of the geometry it is computed from, which no
    /// quadrature removes: the angular radius α (from sin α = R/d, cos α and tan α, each
    /// rounded) to an ε of the smaller of α and π/2 − α, and the sun's direction to
    /// ε·(a + |s⊥ s_z|) rad, a the angle `Sun::direction` reduced it to (its distance from
    /// 0°, 90° or 180°) and |s⊥ s_z| the rounding of its two components. Where the lit part is
    /// a thin crescent of width w = (π − g) − α (the terminator just inside the limb) the value
    /// goes as w^{5/2}, and its relative sensitivity to either angle is 5/(2w) per radian: 2e3
    /// at w = 1e-3, so that an ε of either moves it by ~1e-13 relative while every rung
    /// agrees to 1e-16 (bug A: Lommel–Seeliger at g = 150°, d/R = 2.043, a true error 10× the
    /// quadrature estimate). Measured by one-sided differences of the rung `rung` (the
    /// ladder's first, whose value `base` is known) under each perturbation, scaled from the
    /// step H to the rounding and added as independent errors: √(ΔI_α² + ΔI_g²)·ε/H (their
    /// plain sum flagged a Lambertian crescent unconverged at 1e-12 where the true error was
    /// 6e-15). Only where the crescent is thin
    /// (`THIN_CRESCENT_MU0`); its evaluations are counted.
    fn geometry_rounding(&self, rung: (usize, usize), base: f64, evaluations: &mut u64) -> f64 {
        let fp = self.fp;
        let Some(s) = fp.sun.filter(|_| fp.surface.is_sunlit()) else {
            return 0.0;
        };
        if self.axial || cap_max_mu0(fp, s) >= THIN_CRESCENT_MU0 {
            return 0.0;
        }
        let h = GEOMETRY_STEP;
        let whole = |view: SphereView, sun: glam::DVec3, evaluations: &mut u64| -> f64 {
            let p = Footprint {
                view,
                rect: Rect::centred(2.0 * view.tan_alpha),
                sun: Some(sun),
                ..*fp
            };
            let prep = Prepared::new(&p, true);
            let v: f64 = (0..prep.panels.len())
                .map(|k| prep.panel_rung(k, rung, evaluations))
                .sum();
            // the scaled integral is over sin²α: compare the integrals themselves
            let r = view.sin_alpha / fp.view.sin_alpha;
            v * r * r
        };
        // α moved by H of the smaller of α and π/2 − α, and the sun turned away from the
        // camera by H·(a + |s⊥ s_z|)
        let d_alpha = (whole(fp.view.alpha_nudged(h), s, evaluations) - base).abs();
        let turned = crate::scene::sun::turned_by_rounding(s, h);
        let d_sun = (whole(fp.view, turned, evaluations) - base).abs();
        // the two roundings are independent: their root sum of squares
        d_alpha.hypot(d_sun) * (f64::EPSILON / h)
    }
}

/// Which pieces of a ray's lit interval to integrate.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Pieces {
    All,
    Psi,
    Chi,
}

/// The width of the corner part of a panel [a, b] at a terminator–limb end: half the panel
/// (a quarter at each end when both are corners). Measured on the Lommel–Seeliger disk at
/// g = 30°: with a quarter, the Duffy rule converged ~10× per rung (the corner square's
/// aspect), with a half ~100×.
fn corner_width(a: f64, b: f64, both: bool) -> f64 {
    (b - a) * if both { 0.25 } else { 0.5 }
}

/// The azimuths where the terminator meets the limb (as in `Footprint::breakpoints`):
/// cos α (s_x cos φ + s_y sin φ) = −s_z sin α.
fn terminator_limb_azimuths(fp: &Footprint) -> Vec<f64> {
    let Some(s) = fp.sun else {
        return Vec::new();
    };
    let (sa, ca) = (fp.view.sin_alpha, fp.view.cos_alpha);
    let (aa, bb, cc) = (s.x * ca, s.y * ca, -s.z * sa);
    let m = aa.hypot(bb);
    if m > 0.0 && cc.abs() <= m {
        let base = bb.atan2(aa);
        let off = (cc / m).acos();
        vec![base + off, base - off]
    } else {
        Vec::new()
    }
}

/// The error estimate of the last of a ladder's values: its largest difference from the two
/// rungs before it, None before three rungs. One difference alone estimates the error of the
/// lower rule when the convergence is geometric; where it is slower (a √ not wholly removed,
/// a near-singularity close to a panel), two close rungs can agree better than either is
/// accurate (found by `quadrature_of_a_uniform_sphere_matches_the_closed_forms`: solid-angle
/// weighting, a/f = 2, ρ = 1.41·a, true error 4.3e-13 against a one-difference estimate of
/// 2.3e-13), and the difference from two rungs back covers that.
fn spread(seen: &[f64]) -> Option<f64> {
    let [.., q2, q1, q0] = seen else {
        return None;
    };
    Some((q0 - q1).abs().max((q0 - q2).abs()))
}

impl Prepared<'_, '_> {
    /// One panel [a, b] of the outer integral by the tensor rule `(outer, inner)`.
    fn panel(
        &self,
        a: f64,
        b: f64,
        map: EndMap,
        rung: (usize, usize),
        evaluations: &mut u64,
    ) -> f64 {
        self.panel_pieces(a, b, map, rung, Pieces::All, evaluations)
    }

    fn panel_pieces(
        &self,
        a: f64,
        b: f64,
        map: EndMap,
        (outer_n, inner_n): (usize, usize),
        which: Pieces,
        evaluations: &mut u64,
    ) -> f64 {
        // a ratio law's inner integrand keeps a pole near the limb-side end of the χ piece
        // (graded toward, but still within a few sub-piece lengths): the inner rule then
        // needs the outer rule's order (measured: with the lower inner orders the ladder
        // converged only as fast as the inner rule)
        let inner_n = if self.ratio_law { outer_n } else { inner_n };
        let (outer, inner) = (rule(outer_n), rule(inner_n));
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        let (xs, ws) = &outer.mapped[map as usize];
        let mut panel = 0.0;
        for (xi, wi) in xs.iter().zip(ws) {
            let ray = self.fp.ray(c + h * xi);
            panel += wi * self.inner_pieces(&ray, inner, which, evaluations);
        }
        panel * h
    }

    /// Panel `k` by one rung. A panel with an end where the terminator meets the limb (with
    /// a ratio law) is split: the part within `corner_width` of that end has its χ pieces
    /// integrated by the Duffy rule [`Self::duffy`] and its ψ pieces by the plain rule; the
    /// rest of the panel by the plain rule.
    fn panel_rung(&self, k: usize, rung: (usize, usize), evaluations: &mut u64) -> f64 {
        let (a, b, map) = self.panels[k];
        let (left, right) = self.corners[k];
        if !(left || right) {
            return self.panel(a, b, map, rung, evaluations);
        }
        let w = corner_width(a, b, left && right);
        let mut total = 0.0;
        let (rest_a, rest_b) = (if left { a + w } else { a }, if right { b - w } else { b });
        // the rest keeps the √ map of an end that is not a corner
        let rest_map = match (map, left, right) {
            (EndMap::Both, true, false) | (EndMap::Right, true, false) => EndMap::Right,
            (EndMap::Both, false, true) | (EndMap::Left, false, true) => EndMap::Left,
            _ => EndMap::Plain,
        };
        total += self.panel(rest_a, rest_b, rest_map, rung, evaluations);
        for (is, phi_b, dir) in [(left, a, 1.0), (right, b, -1.0)] {
            if is {
                let (lo, hi) = if dir > 0.0 { (a, a + w) } else { (b - w, b) };
                total += self.panel_pieces(lo, hi, EndMap::Plain, rung, Pieces::Psi, evaluations);
                total += self.duffy(phi_b, dir * w, rung.0, evaluations);
            }
        }
        total
    }

    /// ∫ over φ from φ_b to φ_b + w (w of either sign) of the χ piece's integral, by the Duffy
    /// rule: in (Δ = |φ − φ_b|/|w|, x ∈ [0, 1] along the χ piece from its limb-side end) the
    /// integrand near the corner (0, 0) is μ₀/(μ₀ + μ)·(Jacobian) with μ₀ and μ both linear in
    /// (Δ, x), homogeneous of degree 0 (times degree 1): discontinuous at the corner, smooth
    /// along every ray from it. Splitting the square along its diagonal and mapping each
    /// triangle to the unit square by (s, t) ↦ (s, s·t) (Jacobian s) blows the corner up into
    /// an edge, and the integrand becomes analytic: an n × n Gauss–Legendre rule on each
    /// triangle converges geometrically, but for the ratio law's pole μ₀ + μ = 0 beyond the
    /// limb-side end of each column of the first triangle, which is graded toward where it
    /// lies close (a terminator grazing the limb).
    fn duffy(&self, phi_b: f64, w: f64, n: usize, evaluations: &mut u64) -> f64 {
        let g = rule(n);
        let node = |x: f64| 0.5 * (1.0 + x);
        // a ray's χ piece in u = tan(χ/2) (as the inner rule has it): (u_lo, u_hi, b), None
        // where the ray has none
        let piece = |phi: f64| -> Option<(f64, f64, f64)> {
            let ray = self.fp.ray(phi);
            let (a, b) = ray.piece?;
            let (u_lo, u_hi, _) = emission_pieces_u(a, b).find(|p| p.2)?;
            Some((u_lo, u_hi, ray.b))
        };
        // the χ integrand at x ∈ [0, 1] along the piece, times the piece's length in u
        let value = |(u_lo, u_hi, b): (f64, f64, f64), x: f64| -> f64 {
            (u_hi - u_lo)
                * self
                    .fp
                    .integrand_half_tan(u_lo + x * (u_hi - u_lo), true, b, self.sz)
        };
        let mut total = 0.0;
        // triangle x ≤ Δ: Δ = s, x = s·t (the ray depends on s alone)
        for (&si, &wi) in g.x.iter().zip(&g.w) {
            let sv = node(si);
            let Some(p) = piece(phi_b + w * sv) else {
                continue;
            };
            // The pole μ₀ + μ = 0 lies (μ₀ + μ)/2 or more beyond the piece's limb-side end (as
            // in `inner_pieces`), which is a distance ε = that/(s·length) in t: where the
            // terminator meets the limb at a grazing angle (g a hair above α, far out) μ₀ and
            // μ are far from homogeneous of one scale in (Δ, x), and ε ~ 1e-5 is a
            // near-singularity at t = 0 that the rule converges to slowly while its rungs
            // agree (Lommel–Seeliger's whole disk at g = α + 0.001°, d = 1e8 m: 1.3e-12
            // off, 6.3× its estimate). Graded geometrically from t = 0 there: sub-pieces
            // ε, ε, 2ε, 4ε, …, each seeing the pole at least its own length away.
            // (no pole, so nothing to grade toward, for Lambert: ε = ∞, the μ's not computed)
            let eps = if self.ratio_law {
                let (u_lo, u_hi, b) = p;
                let (m0, m) = self.fp.mu_pair_at(2.0 * u_lo.atan(), true, b, self.sz);
                // the distance in χ, in u = tan(χ/2) (du/dχ = (1 + u²)/2), then in t
                let dist_u = 0.25 * (m0.max(0.0) + m) * (1.0 + u_lo * u_lo);
                dist_u / (sv * (u_hi - u_lo))
            } else {
                f64::INFINITY
            };
            let mut col = 0.0;
            if eps < 1.0 {
                let (mut near, mut step) = (0.0, eps.max(f64::EPSILON));
                while near < 1.0 {
                    let far = step.min(1.0);
                    for (&tj, &wj) in g.x.iter().zip(&g.w) {
                        col += wj * (far - near) * value(p, sv * (near + (far - near) * node(tj)));
                    }
                    if near > 0.0 {
                        *evaluations += n as u64;
                    }
                    near = far;
                    step *= 2.0;
                }
            } else {
                for (&tj, &wj) in g.x.iter().zip(&g.w) {
                    col += wj * value(p, sv * node(tj));
                }
            }
            total += wi * sv * col;
        }
        // triangle x ≥ Δ: x = s, Δ = s·t
        for (&si, &wi) in g.x.iter().zip(&g.w) {
            let sv = node(si);
            let mut col = 0.0;
            for (&tj, &wj) in g.x.iter().zip(&g.w) {
                if let Some(p) = piece(phi_b + w * sv * node(tj)) {
                    col += wj * value(p, sv);
                }
            }
            total += wi * sv * col;
        }
        *evaluations += 2 * (n * n) as u64;
        // each rule is on [0, 1]², weights sum to 4 on [−1, 1]²; dφ = |w| dΔ
        0.25 * total * w.abs()
    }

    /// The panel [a, b] by the nested adaptive Gauss–Kronrod quadrature of
    /// `Footprint::scaled_integral`, to `rel` of its value or `abs`.
    fn adaptive_panel(&self, a: f64, b: f64, rel: f64, abs: f64) -> Estimate {
        let inner_tol = Tolerance {
            rel: (0.1 * rel).max(2.0 * f64::EPSILON),
            abs: 0.0,
            max_panels: 100,
        };
        let mut inner_evals = 0u64;
        let mut inner_ok = true;
        let outer = integrate_with_error(
            |phi| {
                let ray = self.fp.ray(phi);
                let (v, e, n, c) = self.fp.ray_integral(&ray, self.sz, inner_tol);
                inner_evals += n;
                inner_ok &= c;
                (v, e)
            },
            &[a, b],
            Tolerance {
                rel,
                abs,
                max_panels: 400,
            },
        );
        Estimate {
            value: outer.value,
            error: outer.error,
            evaluations: inner_evals,
            converged: outer.converged && inner_ok,
        }
    }

    /// The whole disk with the sun on the axis: 2π times one ray, by the inner rules of the
    /// ladder until two agree to `rel_tol`, else by the adaptive rule.
    fn axial_ray(&self, rel_tol: f64) -> Estimate {
        let ray = self.fp.ray(0.0);
        let mut evaluations = 0u64;
        let rungs = ladder(rel_tol);
        let mut seen = Vec::with_capacity(rungs.len());
        for &(_, n) in rungs {
            let cur = self.inner(&ray, rule(n), &mut evaluations);
            seen.push(cur);
            match spread(&seen) {
                Some(err) if err <= rel_tol * cur.abs() || (err == 0.0 && cur == 0.0) => {
                    return Estimate {
                        value: self.mult * cur,
                        error: self.mult * err,
                        evaluations,
                        converged: true,
                    };
                }
                _ => {}
            }
        }
        let tol = Tolerance {
            rel: rel_tol.max(2.0 * f64::EPSILON),
            abs: 0.0,
            max_panels: 100,
        };
        let (v, e, n, c) = self.fp.ray_integral(&ray, self.sz, tol);
        Estimate {
            value: self.mult * v,
            error: self.mult * e,
            evaluations: evaluations + n,
            converged: c,
        }
    }
}

/// One tensor rule of orders (outer, inner) on the scaled integral: for tests and studies.
pub fn scaled_tensor(
    fp: &Footprint,
    whole_disk: bool,
    outer_n: usize,
    inner_n: usize,
) -> (f64, u64) {
    let prep = Prepared::new(fp, whole_disk);
    let mut evaluations = 0u64;
    let v = prep.tensor(outer_n, inner_n, &mut evaluations);
    (v, evaluations)
}

/// The entry points that run on the fixed-rule path (kept beside it, so that the adaptive
/// footprint module does not import this one).
impl Footprint<'_> {
    /// The whole disk's irradiance at the camera, ∫_disk L cos θ dω (f = 1; the pixel and the
    /// weighting of `self` are ignored). With the sun on the axis (or no sun) every azimuth
    /// is alike and one ray integral times 2π is the answer; otherwise the azimuth integral
    /// runs with the terminator–limb breakpoints only.
    pub fn disk_integral(&self, rel_tol: f64) -> Estimate {
        let fp = Footprint {
            rect: Rect::centred(2.0 * self.rho()),
            weighting: Weighting::Irradiance,
            ..*self
        };
        let scale = fp.surface.max_radiance();
        if scale == 0.0 {
            return Estimate {
                converged: true,
                ..Estimate::default()
            };
        }
        let k = scale * fp.view.sin_alpha * fp.view.sin_alpha;
        let e = scaled_integral(&fp, rel_tol, true);
        Estimate {
            value: e.value * k,
            error: e.error * k,
            ..e
        }
    }

    /// The pixel value by the footprint quadrature even where a shortcut exists (the checks
    /// compare it with the closed forms), scaled as `pixel_value` is.
    pub fn quadrature_value(&self, rel_tol: f64) -> PixelValue {
        // L_max = 0 (albedo 0): nothing to integrate, and L/L_max would be 0/0
        let scale = self.surface.max_radiance();
        if scale == 0.0 {
            return PixelValue::exact(0.0);
        }
        // value = L_max · (sin²α/∫W dA) · ∫ (L/L_max)(W/sin²α) dA: the middle factor is of
        // the order of the coverage, the last of order one
        let norm = self.weighting.rect_integral(&self.rect);
        let ratio = self.view.sin_alpha * self.view.sin_alpha / norm;
        let e = scaled_integral(self, rel_tol, false);
        PixelValue {
            value: scale * (e.value * ratio),
            error: scale * (e.error * ratio),
            evaluations: e.evaluations,
            converged: e.converged,
        }
    }
}
