//! Reference values for the stress table, computed in double-double ([`DD`]) and arranged
//! differently from the f64 code under test, so that an error in either shows as a
//! disagreement. Nothing here calls `geometry`, `camera`, `integrate` or `scene`.
//!
//! Units: sphere radius 1, focal length 1, camera at distance D = d/R on the axis, centre
//! pixel [−u, u]², u = a/f. Every function returns the pixel value divided by a radiance
//! scale: L₀ for a uniform emitter, A·E/π for a sunlit Lambertian sphere.
//!
//! - [`uniform_coverage`]: the closed forms of PHYSICS.md in the arrangement printed there
//!   (P(r) with its separate acos and atan terms; the film-area segment formula; the solid
//!   angle of the cap as 4π·sin²(α/2) with α = atan2(sin α, cos α), and of the sliver as
//!   asin(t/(ρ·s)) − acos(u/ρ)·cos α, derived in polar coordinates about the axis), with
//!   the pixel's solid angle as 4·asin(u²/(1 + u²)). The f64 code uses rearranged forms
//!   with the O(1) terms cancelled by hand; here the 32 digits absorb the cancellation
//!   (at worst 18 digits for u = 1e-9, leaving 14).
//! - [`sunlit_whole_disk`]: a Lambertian sphere wholly inside the pixel, as an integral over
//!   the sphere's surface in the colatitude γ about the sub-camera point, with the azimuthal
//!   integral of max(0, μ₀) done in closed form; a 1-D Gauss–Legendre rule with the kinks
//!   (terminator tangent to a circle γ = const) as breakpoints and a τ² substitution at each.
//! - [`sunlit_image_plane`]: a sunlit pixel whose lit part is bounded by the limb, the pixel's
//!   edges and at most the line x = 0 (the terminator at g = 90°), as an iterated
//!   Gauss–Legendre rule on the image plane with x = ρ·sin β, y = √(ρ²−x²)·sin η so that the
//!   limb's square root is smooth; hit points from the sphere's geometry in closed form.
//! - [`far_field_lambert`]: (2/3)·sin²α·Φ(g)/N, Φ(g) = (sin g + (π − g) cos g)/π, exact to
//!   O(α) relative (1e-15 at d/R = 1e15).

use crate::numeric::dd::DD;

/// The three weightings by name (a local copy, so the reference does not depend on
/// `camera::Weighting`'s formulas).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefWeighting {
    /// W = cos⁴θ/f²: the irradiance a physical sensor integrates.
    Irradiance = 0,
    /// W = 1: mean radiance over film area.
    FilmArea = 1,
    /// W = cos³θ/f²: mean radiance over the pixel's solid angle.
    SolidAngle = 2,
}

/// The sphere seen from the camera, in DD.
#[derive(Debug, Clone, Copy)]
pub struct RefView {
    /// D = d/R
    pub d: DD,
    /// sin α = R/d
    pub sin_a: DD,
    /// cos α = √(d² − R²)/d
    pub cos_a: DD,
    /// ρ = tan α = R/√(d² − R²)
    pub rho: DD,
}

impl RefView {
    /// From the f64 inputs as given: d² − R² formed from the exact DD squares.
    pub fn new(radius: f64, distance: f64) -> RefView {
        let r = DD::from_f64(radius);
        let d = DD::from_f64(distance);
        let h2 = d.sqr() - r.sqr();
        let h = h2.sqrt();
        RefView {
            d: d / r,
            sin_a: r / d,
            cos_a: h / d,
            rho: r / h,
        }
    }

    /// α itself.
    pub fn alpha(&self) -> DD {
        DD::atan2(self.sin_a, self.cos_a)
    }
}

/// ∫ W dA over the centre pixel [−u, u]² (f = 1).
pub fn pixel_weight(w: RefWeighting, u: DD) -> DD {
    let u2 = u.sqr();
    match w {
        // 4·(u/s)·atan(u/s), s = √(1 + u²)
        RefWeighting::Irradiance => {
            let s = (DD::ONE + u2).sqrt();
            (u / s) * (u / s).atan() * 4.0
        }
        RefWeighting::FilmArea => u2 * 4.0,
        // the solid angle of a square pyramid: 4·asin(sin a·sin b), tan a = tan b = u
        RefWeighting::SolidAngle => (u2 / (DD::ONE + u2)).asin() * 4.0,
    }
}

/// Weighted fraction of the centre pixel covered by a uniform sphere's disk.
pub fn uniform_coverage(w: RefWeighting, u: f64, v: &RefView) -> DD {
    let u = DD::from_f64(u);
    let rho = v.rho;
    let rho2 = rho.sqr();
    let u2 = u.sqr();
    if rho2 >= u2 * 2.0 {
        return DD::ONE;
    }
    let n = pixel_weight(w, u);
    let inside = rho <= u;
    // t = √(ρ² − u²) and φ = acos(u/ρ), the sliver beyond the edge x = u, per octant. φ is
    // taken as atan2(t, u) wherever PHYSICS.md writes acos(u/ρ) or atan(t/u): near the edge
    // ρ − u carries a relative error ε_DD·ρ/(ρ − u) from ρ's last bit, and two separately
    // rounded evaluations of the same angle would not cancel in P(ρ) (1e-8 at u = 1e-9,
    // ρ/u − 1 = 1e-12).
    let t = if inside { DD::ZERO } else { (rho2 - u2).sqrt() };
    let phi = if inside { DD::ZERO } else { DD::atan2(t, u) };
    let covered = match w {
        RefWeighting::Irradiance => {
            let cap = DD::PI * v.sin_a.sqr();
            if inside {
                cap
            } else {
                // PHYSICS.md: P(r) = −acos(u/r)/(2(r²+1)) + (u/2)(atan(t/u)/u − atan(t/s)/s),
                // with its first two terms (both ≈ φ/2) combined by hand, φ·ρ²/(2(ρ² + 1)):
                // left to the DD rounding they leave 1e-32/u² relative (8e-15 at u = 1e-9)
                let s = (DD::ONE + u2).sqrt();
                let p = phi * rho2 / ((rho2 + 1.0) * 2.0) - (u * 0.5) * (t / s).atan() / s;
                cap - p * 8.0
            }
        }
        RefWeighting::FilmArea => {
            let disk = DD::PI * rho2;
            if inside {
                disk
            } else {
                disk - (rho2 * phi - u * t) * 4.0
            }
        }
        RefWeighting::SolidAngle => {
            let half = v.alpha() * 0.5;
            let (sh, _) = half.sin_cos();
            let cap = DD::PI * sh.sqr() * 4.0;
            if inside {
                cap
            } else {
                // Q = asin(t/(ρ s)) − φ·cos α = [asin(x/s) − asin x] + φ·(1 − cos α), x = t/ρ =
                // sin φ, and by asin a − asin b = asin(a√(1−b²) − b√(1−a²)):
                // asin(x/s) − asin x = −asin(x·u²/(s·(√(1−x²) + √(s²−x²)))), √(1−x²) = u/ρ —
                // no difference of two O(φ) angles (that left 1e-13 at u = 1e-9)
                let s = (DD::ONE + u2).sqrt();
                let x = t / rho;
                let den = s * (u / rho + (s.sqr() - x.sqr()).sqrt());
                let q = phi * sh.sqr() * 2.0 - (x * u2 / den).asin();
                cap - q * 8.0
            }
        }
    };
    covered / n
}

/// Direction to the sun (sin g, 0, cos g) in DD, g in degrees (0°, 90° and 180° exact).
pub fn sun_direction(phase_deg: f64) -> (DD, DD) {
    if phase_deg == 0.0 {
        return (DD::ZERO, DD::ONE);
    }
    if phase_deg == 90.0 {
        return (DD::ONE, DD::ZERO);
    }
    if phase_deg == 180.0 {
        return (DD::ZERO, -DD::ONE);
    }
    let g = DD::from_f64(phase_deg) * DD::PI / 180.0;
    g.sin_cos()
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on the three-term recurrence; written
/// here rather than shared with the sampling integrators).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0f64, x);
            for j in 2..=n {
                let p2 = ((2 * j - 1) as f64 * x * p1 - (j - 1) as f64 * p0) / j as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// The same rule in DD: each f64 node polished by two Newton steps in DD, weights
/// 2/((1 − x²)·P′ₙ(x)²) in DD, so the rule itself is exact to ~1e-31.
pub fn gauss_legendre_dd(n: usize) -> Vec<(DD, DD)> {
    let legendre = |x: DD| {
        let (mut p0, mut p1) = (DD::ONE, x);
        for j in 2..=n {
            let p2 = (x * p1 * (2 * j - 1) as f64 - p0 * (j - 1) as f64) / j as f64;
            p0 = p1;
            p1 = p2;
        }
        // P′ₙ = n (x Pₙ − Pₙ₋₁)/(x² − 1)
        let dp = (x * p1 - p0) * n as f64 / (x.sqr() - 1.0);
        (p1, dp)
    };
    gauss_legendre(n)
        .into_iter()
        .map(|(x0, _)| {
            let mut x = DD::from_f64(x0);
            for _ in 0..2 {
                let (p, dp) = legendre(x);
                x = x - p / dp;
            }
            let (_, dp) = legendre(x);
            let w = DD::from_f64(2.0) / ((DD::ONE - x.sqr()) * dp.sqr());
            (x, w)
        })
        .collect()
}

/// ∫_a^b f over [a, b] by `panels` equal panels of an n-point rule (f at DD points).
fn gl_dd(f: &mut impl FnMut(DD) -> DD, a: DD, b: DD, rule: &[(DD, DD)], panels: usize) -> DD {
    let h = (b - a) / panels as f64;
    let mut total = DD::ZERO;
    for p in 0..panels {
        let lo = a + h * p as f64;
        let c = lo + h * 0.5;
        let mut s = DD::ZERO;
        for &(x, w) in rule {
            s = s + f(c + h * x * 0.5) * w;
        }
        total = total + s * 0.5;
    }
    total * h
}

/// ∫ max(0, a·cos φ + b) dφ over the full circle, a ≥ 0.
fn azimuthal_lit(a: DD, b: DD) -> DD {
    if b >= a {
        return DD::PI * b * 2.0;
    }
    if b <= -a {
        return DD::ZERO;
    }
    // lit for |φ| < φ_t, cos φ_t = −b/a: 2a·sin φ_t + 2b·φ_t
    let root = ((a - b) * (a + b)).sqrt();
    let phi_t = DD::atan2(root, -b);
    root * 2.0 + b * phi_t * 2.0
}

/// ∫_{disk} L W dA / (A·E/π) for a Lambertian sphere (or, with `phase_deg = None`, a uniform
/// one: L/L₀ = 1) whose whole visible disk lies inside the pixel. Integral over the sphere:
/// for the surface point at colatitude γ about the sub-camera point, r² = (D−1)² + 4D·sin²(γ/2)
/// is its squared distance to the camera, μ = (D cos γ − 1)/r, cos θ = ((D−1) + 2 sin²(γ/2))/r,
/// dω = μ dA/r², and W dA_image = cos θ dω (irradiance), dω (solid angle), dω/cos³θ (film).
pub fn sunlit_whole_disk(w: RefWeighting, v: &RefView, phase_deg: Option<f64>, n: usize) -> DD {
    let d = v.d;
    let dm1 = d - 1.0;
    let gmax = DD::atan2((dm1 * (d + 1.0)).sqrt(), DD::ONE); // acos(1/D)
    let sun = phase_deg.map(sun_direction);
    let mut f = |gamma: DD| -> DD {
        let (sg, cg) = gamma.sin_cos();
        let (sh, _) = (gamma * 0.5).sin_cos();
        let sh2 = sh.sqr();
        let r2 = dm1.sqr() + d * sh2 * 4.0;
        let r = r2.sqrt();
        let mu = (d * cg - 1.0) / r;
        let cos_t = (dm1 + sh2 * 2.0) / r;
        let weight = match w {
            RefWeighting::Irradiance => cos_t,
            RefWeighting::SolidAngle => DD::ONE,
            RefWeighting::FilmArea => DD::ONE / (cos_t * cos_t.sqr()),
        };
        let phi_integral = match sun {
            None => DD::PI * 2.0,
            Some((sx, sz)) => azimuthal_lit(sx * sg, sz * cg),
        };
        sg * mu / r2 * weight * phi_integral
    };
    // breakpoints: the kinks γ = π/2 − g and γ = g − π/2, and a geometric grading toward
    // γ = 0 where, close to the surface, the integrand varies on the scale D − 1
    let mut kinks = Vec::new();
    if let (Some(g), Some(_)) = (phase_deg, sun) {
        let g = DD::from_f64(g) * DD::PI / 180.0;
        for k in [DD::FRAC_PI_2 - g, g - DD::FRAC_PI_2] {
            if k.hi > 0.0 && k < gmax {
                kinks.push(k);
            }
        }
    }
    let mut pts = vec![DD::ZERO, gmax];
    let mut h = dm1 * 0.25;
    while h < gmax * 0.5 {
        pts.push(h);
        h = h * 2.0;
    }
    pts.extend(kinks.iter().copied());
    pts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    pts.dedup_by(|a, b| (*a - *b).abs().hi <= 0.0);
    let rule = gauss_legendre_dd(n);
    let mut total = DD::ZERO;
    for win in pts.windows(2) {
        let (a, b) = (win[0], win[1]);
        let a_kink = kinks.contains(&a);
        let b_kink = kinks.contains(&b);
        let len = b - a;
        total = total
            + if a_kink {
                // γ = a + len·τ², dγ = 2·len·τ dτ
                gl_dd(
                    &mut |tau: DD| f(a + len * tau.sqr()) * len * tau * 2.0,
                    DD::ZERO,
                    DD::ONE,
                    &rule,
                    4,
                )
            } else if b_kink {
                gl_dd(
                    &mut |tau: DD| f(b - len * tau.sqr()) * len * tau * 2.0,
                    DD::ZERO,
                    DD::ONE,
                    &rule,
                    4,
                )
            } else {
                gl_dd(&mut f, a, b, &rule, 2)
            };
    }
    total
}

/// Whether [`sunlit_image_plane`] applies: the terminator either misses the visible disk
/// (g ≤ α: all lit; or g − π/2 ≥ π/2 − α: all dark) or is the image line x = 0 (g = 90°).
pub fn image_plane_applies(v: &RefView, phase_deg: f64) -> bool {
    if phase_deg == 90.0 || phase_deg == 180.0 || phase_deg == 0.0 {
        return true;
    }
    let g = DD::from_f64(phase_deg) * DD::PI / 180.0;
    let a = v.alpha();
    g <= a || (g - DD::FRAC_PI_2) >= (DD::FRAC_PI_2 - a)
}

/// ∫_{pixel ∩ disk} L W dA / (A·E/π) for a sunlit Lambertian sphere, by iterated
/// Gauss–Legendre on the image plane (see the module documentation); `n` nodes per panel in
/// each direction. Only where [`image_plane_applies`].
pub fn sunlit_image_plane(w: RefWeighting, v: &RefView, u: f64, phase_deg: f64, n: usize) -> DD {
    sunlit_image_plane_all(v, u, phase_deg, n)[w as usize]
}

/// [`sunlit_image_plane`] for the three weightings at once, indexed by `RefWeighting as
/// usize` (one pass over the nodes: the weightings differ only in W).
pub fn sunlit_image_plane_all(v: &RefView, u: f64, phase_deg: f64, n: usize) -> [DD; 3] {
    let (sx, sz) = sun_direction(phase_deg);
    let u = DD::from_f64(u);
    let rho = v.rho;
    let x_lit = if phase_deg == 90.0 { DD::ZERO } else { -rho };
    let xa = (-u).max(-rho).max(x_lit);
    let xb = u.min(rho);
    if xb <= xa {
        return [DD::ZERO; 3];
    }
    let mut cuts = vec![xa, xb];
    // where the limb crosses the edges y = ±u: the chord's end η₁ = asin(u/c) has a square
    // root there, and the inner integral a (x − x₀)^{3/2} term; panels next to these points
    // take x's angle β = β₀ ± Δ·τ², which makes it smooth in τ
    let mut singular = Vec::new();
    if u < rho {
        let c = (rho.sqr() - u.sqr()).sqrt();
        for x in [-c, c] {
            if x >= xa && x <= xb {
                cuts.push(x);
                singular.push(x);
            }
        }
        if singular.len() == 2 && xa < DD::ZERO && xb > DD::ZERO {
            cuts.push(DD::ZERO); // one singular end per panel
        }
        // the limb passing just outside the corners (ρ a little above √2·u): the same square
        // root sits a distance δ beyond the end of the range; panels graded geometrically
        // from δ keep each panel's integrand analytic on a disk of about its own width
        let span = xb - xa;
        for (x_s, end, dir) in [(c, xb, -1.0), (-c, xa, 1.0)] {
            let delta = (x_s - end).abs();
            if (dir < 0.0 && x_s > xb || dir > 0.0 && x_s < xa) && delta < span * 0.25 {
                let mut h = delta;
                while h < span * 0.25 {
                    cuts.push(end + h * dir);
                    h = h * 2.0;
                }
            }
        }
    }
    // W falls off on the scale r ~ 1 (f = 1): for a wide disk, panels graded in |x| and |y|
    let grading = |lo: DD, hi: DD, pts: &mut Vec<DD>| {
        let mut h = DD::from_f64(0.25);
        while h < hi.abs().max(lo.abs()) {
            for p in [-h, h] {
                if p > lo && p < hi {
                    pts.push(p);
                }
            }
            h = h * 2.0;
        }
    };
    grading(xa, xb, &mut cuts);
    cuts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    cuts.dedup();
    let rule = gauss_legendre_dd(n);
    let beta = |x: DD| (x / rho).asin();
    let mut total = [DD::ZERO; 3];
    for win in cuts.windows(2) {
        let (b0, b1) = (beta(win[0]), beta(win[1]));
        let len = b1 - b0;
        let from_left = singular.contains(&win[0]);
        let from_right = !from_left && singular.contains(&win[1]);
        let mut outer = [DD::ZERO; 3];
        for &(xi, wi) in &rule {
            // (β, dβ/dτ·weight) for τ = (1 + xi)/2 ∈ (0, 1)
            let tau = (xi + 1.0) * 0.5;
            let (b, wi) = if from_left {
                (b0 + len * tau.sqr(), wi * len * tau)
            } else if from_right {
                (b1 - len * tau.sqr(), wi * len * tau)
            } else {
                (b0 + len * tau, wi * len * 0.5)
            };
            let (sb, cb) = b.sin_cos();
            let x = rho * sb;
            let c = rho * cb;
            let ya = (-u).max(-c);
            let yb = u.min(c);
            if yb <= ya {
                continue;
            }
            let mut ycuts = vec![ya, yb];
            grading(ya, yb, &mut ycuts);
            ycuts.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let mut inner = [DD::ZERO; 3];
            for ywin in ycuts.windows(2) {
                let (e0, e1) = ((ywin[0] / c).asin(), (ywin[1] / c).asin());
                let ec = (e0 + e1) * 0.5;
                let eh = (e1 - e0) * 0.5;
                let mut panel = [DD::ZERO; 3];
                for &(xj, wj) in &rule {
                    let e = ec + eh * xj;
                    let (se, ce) = e.sin_cos();
                    let y = c * se;
                    let r2 = x.sqr() + y.sqr();
                    let q = DD::ONE + r2;
                    let sq = q.sqrt();
                    // sin θ = r/√q, cos θ = 1/√q, sin ψ = D sin θ, cos ψ = cos β cos η/√q
                    let r = r2.sqrt();
                    let sin_t = r / sq;
                    let cos_t = DD::ONE / sq;
                    let sin_p = v.d * sin_t;
                    let cos_p = cb * ce / sq;
                    let sin_g = sin_p * cos_t - cos_p * sin_t;
                    let cos_g = cos_p * cos_t + sin_p * sin_t;
                    let nx = if r.is_zero() { DD::ZERO } else { sin_g * x / r };
                    let mu0 = sx * nx + sz * cos_g;
                    if mu0.hi <= 0.0 {
                        continue;
                    }
                    let f = mu0 * c * ce * wj;
                    let w_irr = DD::ONE / q.sqr();
                    panel[RefWeighting::Irradiance as usize] =
                        panel[RefWeighting::Irradiance as usize] + f * w_irr;
                    panel[RefWeighting::FilmArea as usize] =
                        panel[RefWeighting::FilmArea as usize] + f;
                    panel[RefWeighting::SolidAngle as usize] =
                        panel[RefWeighting::SolidAngle as usize] + f * w_irr * sq;
                }
                for k in 0..3 {
                    inner[k] = inner[k] + panel[k] * eh;
                }
            }
            for k in 0..3 {
                outer[k] = outer[k] + inner[k] * rho * cb * wi;
            }
        }
        for k in 0..3 {
            total[k] = total[k] + outer[k];
        }
    }
    total
}

/// The far-field value of a Lambertian sphere wholly inside the pixel, divided by A·E/π:
/// π·(2/3)·sin²α·Φ(g)/N with Lambert's disk-integrated phase function
/// Φ(g) = (sin g + (π − g)·cos g)/π. Exact to O(α).
pub fn far_field_lambert(w: RefWeighting, v: &RefView, u: f64, phase_deg: f64) -> DD {
    let (sg, cg) = sun_direction(phase_deg);
    let g = DD::from_f64(phase_deg) * DD::PI / 180.0;
    let phase = (sg + (DD::PI - g) * cg) / DD::PI;
    DD::PI * v.sin_a.sqr() * phase * (2.0 / 3.0) / pixel_weight(w, DD::from_f64(u))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: DD, b: DD) -> f64 {
        ((a - b) / b).abs().to_f64()
    }

    #[test]
    fn the_surface_integral_of_a_uniform_sphere_gives_the_cap_integrals() {
        // irradiance: π sin²α; solid angle: 4π sin²(α/2); film area: π tan²α — three closed
        // forms against the 1-D surface integral, near the surface and far away.
        for &d in &[1.0 + 1e-6, 1.5, 1e3, 1e15] {
            let v = RefView::new(1.0, d);
            let sh = (v.alpha() * 0.5).sin_cos().0;
            for (w, want) in [
                (RefWeighting::Irradiance, DD::PI * v.sin_a.sqr()),
                (RefWeighting::SolidAngle, DD::PI * sh.sqr() * 4.0),
                (RefWeighting::FilmArea, DD::PI * v.rho.sqr()),
            ] {
                let got = sunlit_whole_disk(w, &v, None, 40);
                assert!(rel(got, want) < 1e-25, "{w:?} d={d}: {:e}", rel(got, want));
            }
        }
    }

    #[test]
    fn the_two_sunlit_references_agree_where_both_apply() {
        // a disk wholly inside the pixel, at full and half phase: the surface integral and the
        // image-plane integral share nothing but the Lambert law.
        for &(d, u) in &[(3.0, 0.5), (1e3, 1e-2), (1.01, 8.0)] {
            let v = RefView::new(1.0, d);
            for g in [0.0, 90.0] {
                for w in [
                    RefWeighting::Irradiance,
                    RefWeighting::SolidAngle,
                    RefWeighting::FilmArea,
                ] {
                    let a = sunlit_whole_disk(w, &v, Some(g), 40);
                    let b = sunlit_image_plane(w, &v, u, g, 40);
                    assert!(rel(a, b) < 1e-20, "{w:?} d={d} g={g}: {:e}", rel(a, b));
                }
            }
        }
    }

    #[test]
    fn the_surface_integral_approaches_the_far_field_phase_law() {
        // at d/R = 1e15 the finite-distance corrections are O(α/(π − g)): 1e-15 at small
        // phase, 6e-14·(1°/(180° − g)) near opposition to the sun (2e-13 measured at 179°)
        let v = RefView::new(1.0, 1e15);
        for (g, tol) in [
            (0.0, 1e-14),
            (30.0, 1e-14),
            (90.0, 1e-14),
            (150.0, 1e-13),
            (179.0, 1e-12),
        ] {
            let n = pixel_weight(RefWeighting::Irradiance, DD::from_f64(0.5));
            let a = sunlit_whole_disk(RefWeighting::Irradiance, &v, Some(g), 40) / n;
            let b = far_field_lambert(RefWeighting::Irradiance, &v, 0.5, g);
            assert!(rel(a, b) < tol, "g={g}: {:e}", rel(a, b));
        }
    }

    #[test]
    fn the_image_plane_reference_converges_geometrically_in_the_transition() {
        // the limb meets the pixel's edges: without the τ² map at those points the rule
        // converges only algebraically (8e-9 apart at n = 24 vs 48 for u = 1e-2, ρ = 1.2u)
        // the last two: the limb just inside and just outside the corner (1e-15 relative),
        // where the square root sits within δ of the range's end (graded panels)
        let sq2 = std::f64::consts::SQRT_2;
        for &(u, k, g) in &[
            (1e-2, 1.2, 0.0),
            (0.5, 1.4, 90.0),
            (2.0, 1.2, 90.0),
            (2.0, sq2 * (1.0 - 1e-15), 90.0),
            (2.0, sq2 * (1.0 + 1e-15), 90.0),
        ] {
            let rho: f64 = k * u;
            let v = RefView::new(1.0, (1.0 + 1.0 / (rho * rho)).sqrt());
            for w in [
                RefWeighting::Irradiance,
                RefWeighting::SolidAngle,
                RefWeighting::FilmArea,
            ] {
                let a = sunlit_image_plane(w, &v, u, g, 20);
                let b = sunlit_image_plane(w, &v, u, g, 28);
                assert!(
                    rel(a, b) < 1e-20,
                    "{w:?} u={u} k={k} g={g}: {:e}",
                    rel(a, b)
                );
            }
        }
    }

    /// The octant sliver beyond x = u as its defining polar integral, by DD Gauss–Legendre:
    /// ∫_0^{φm} ∫_{u/cos φ}^{ρ} W(r) r dr dφ, the inner integral in closed form as a
    /// difference written without cancellation. Smooth on [0, φm ≤ π/4]: geometric.
    fn sliver_by_quadrature(w: RefWeighting, u: DD, v: &RefView) -> DD {
        let rho = v.rho;
        let phim = (u / rho).acos();
        let rule = gauss_legendre_dd(30);
        let mut f = |phi: DD| {
            let (_, c) = phi.sin_cos();
            let r0 = u / c; // where the ray leaves the pixel
            let diff = (rho - r0) * (rho + r0); // ρ² − r0²
            let (a, b) = (DD::ONE + r0.sqr(), DD::ONE + rho.sqr());
            match w {
                // ½[1/(1+r0²) − 1/(1+ρ²)]
                RefWeighting::Irradiance => diff / (a * b) * 0.5,
                // 1/√(1+r0²) − 1/√(1+ρ²)
                RefWeighting::SolidAngle => {
                    let (sa, sb) = (a.sqrt(), b.sqrt());
                    diff / (sa * sb * (sa + sb))
                }
                // ½(ρ² − r0²)
                RefWeighting::FilmArea => diff * 0.5,
            }
        };
        gl_dd(&mut f, DD::ZERO, phim, &rule, 2)
    }

    #[test]
    fn the_closed_forms_match_the_defining_polar_integral_to_25_digits() {
        for w in [
            RefWeighting::Irradiance,
            RefWeighting::SolidAngle,
            RefWeighting::FilmArea,
        ] {
            for &u in &[1e-9, 1e-2, 0.5, 2.0, 1e3] {
                for &k in &[
                    1.0 + 1e-9,
                    1.01,
                    1.2,
                    1.4,
                    std::f64::consts::SQRT_2 * (1.0 - 1e-9),
                ] {
                    let rho: f64 = k * u;
                    let v = RefView::new(1.0, (1.0 + 1.0 / (rho * rho)).sqrt());
                    let ud = DD::from_f64(u);
                    let cap = match w {
                        RefWeighting::Irradiance => DD::PI * v.sin_a.sqr(),
                        RefWeighting::FilmArea => DD::PI * v.rho.sqr(),
                        RefWeighting::SolidAngle => {
                            DD::PI * (v.alpha() * 0.5).sin_cos().0.sqr() * 4.0
                        }
                    };
                    let want = (cap - sliver_by_quadrature(w, ud, &v) * 8.0) / pixel_weight(w, ud);
                    let got = uniform_coverage(w, u, &v);
                    assert!(
                        (got - want).abs().to_f64() < 1e-25,
                        "{w:?} u={u} k={k}: {:e}",
                        (got - want).to_f64()
                    );
                }
            }
        }
    }

    #[test]
    fn uniform_coverage_is_continuous_through_the_edge_and_the_corner() {
        for w in [
            RefWeighting::Irradiance,
            RefWeighting::SolidAngle,
            RefWeighting::FilmArea,
        ] {
            for &u in &[1e-9, 1e-2, 2.0] {
                for &k in &[1.0, std::f64::consts::SQRT_2] {
                    let rho = k * u;
                    let d = (1.0 + 1.0 / (rho * rho)).sqrt();
                    let a = uniform_coverage(w, u, &RefView::new(1.0, d * (1.0 - 1e-12)));
                    let b = uniform_coverage(w, u, &RefView::new(1.0, d * (1.0 + 1e-12)));
                    assert!(rel(a, b) < 1e-10, "{w:?} u={u} k={k}: {:e}", rel(a, b));
                }
            }
        }
    }
}
