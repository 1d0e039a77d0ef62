//! The checks' independent reference for sunlit (and any) surfaces: the pixel integral
//! ∫ L W dA over pixel ∩ disk on the image plane in Cartesian coordinates, by iterated
//! Gauss–Legendre with every non-smooth place of the integrand as a panel end.
//!
//! Nothing is shared with the footprint quadrature ([`crate::integrate::footprint`]): no
//! polar coordinates, no emission-angle variable, no azimuth breakpoints, no adaptivity, no
//! ray–sphere intersection code. What it shares is the model itself: the surface law
//! ([`Surface::relative_radiance`]), the weight W ([`Weighting::weight`], ∫W over the pixel by
//! [`Weighting::rect_integral`]) and the sphere's angles ([`SphereView`]).
//!
//! - Outer x = ρ·sin β, inner y = c·sin η on the chord |y| ≤ c = √(ρ² − x²): the limb's
//!   square root is smooth in (β, η).
//! - The hit point's normal in closed form (unit sphere, camera at D = 1/sin α, f = 1, q² =
//!   1 + r², σ = cos β·cos η = √(1 − r²/ρ²)): n = ((D − σ)·x, (D − σ)·y, σ + D·r²)/q², with
//!   D − σ = (D − 1) + 2 sin²(β/2) + 2 cos β·sin²(η/2) and D − 1 = cos²α/((1 + sin α)·sin α),
//!   so nothing cancels a hair above the surface; μ = σ/q.
//! - Inner panels end where the chord meets the terminator (the plane through the camera and
//!   the image line x = const meets the terminator's plane s·X = 0 in a line, which meets the
//!   sphere in at most two points, in closed form), and are graded in |y| on the scale 1 of W.
//! - Outer panels end where the limb crosses the pixel's edges y = ±u, where the terminator
//!   crosses those edges, meets the limb, or has a vertical tangent (each a linear equation
//!   in the terminator's parameter, closed form), graded in |x|; each panel takes the cubic
//!   map x = c + h·t(3 − t²)/2, whose derivative vanishes at both ends and turns the square
//!   roots F(x) has there into analytic behaviour.
//!
//! Two rules (20 and 30 nodes per panel in each direction) give the value (the 30-node one)
//! and its error estimate |I₃₀ − I₂₀| + 16ε·I. The tests hold it against the double-double
//! references of `lunacam stress` where those apply.

use crate::camera::regime::SphereView;
use crate::camera::{Rect, Weighting};
use crate::scene::surface::Surface;
use glam::DVec3;

/// A reference value with its error estimate (absolute).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// The reference value.
    pub value: f64,
    /// Its estimated absolute error.
    pub error: f64,
}

/// The problem: what is looked at through which rectangle.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    /// The sphere as seen from the camera.
    pub view: SphereView,
    /// The pixel on the image plane, f = 1.
    pub rect: Rect,
    /// How the footprint is weighted over the pixel.
    pub weighting: Weighting,
    /// The surface's radiance model.
    pub surface: &'a Surface,
    /// Unit vector toward the sun in the camera frame; None when the surface is self-luminous.
    pub sun: Option<DVec3>,
}

const N_LO: usize = 20;
const N_HI: usize = 30;

fn rule(n: usize) -> &'static [(f64, f64)] {
    use std::sync::OnceLock;
    static LO: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    static HI: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    let cell = if n == N_LO { &LO } else { &HI };
    cell.get_or_init(|| crate::integrate::dd_reference::gauss_legendre(n))
}

/// The pixel value (∫ L W dA / ∫ W dA over the rectangle) with its error estimate.
pub fn pixel_value(p: &Problem) -> Reference {
    let norm = p.weighting.rect_integral(&p.rect);
    let (lo, hi) = (integral(p, rule(N_LO)), integral(p, rule(N_HI)));
    let scale = p.surface.max_radiance();
    Reference {
        value: scale * (hi / norm),
        error: scale * (((hi - lo).abs() + 16.0 * f64::EPSILON * hi.abs()) / norm),
    }
}

/// The whole disk's irradiance at the camera, ∫_disk L cos θ dω = ∫ L W dA with irradiance
/// weighting over any rectangle holding the disk (f = 1) [W m⁻²].
pub fn body_irradiance(view: SphereView, surface: &Surface, sun: Option<DVec3>) -> Reference {
    let p = Problem {
        view,
        rect: holding_the_disk(view),
        weighting: Weighting::Irradiance,
        surface,
        sun,
    };
    let (lo, hi) = (integral(&p, rule(N_LO)), integral(&p, rule(N_HI)));
    let scale = surface.max_radiance();
    Reference {
        value: scale * hi,
        error: scale
            * ((hi - lo).abs() + 16.0 * f64::EPSILON * hi.abs() + geometry_rounding(&p, lo)),
    }
}

/// The square [−2 tan α, 2 tan α]² on the image plane (f = 1): it holds the whole disk.
fn holding_the_disk(view: SphereView) -> Rect {
    let r = 2.0 * view.tan_alpha;
    Rect {
        x0: -r,
        x1: r,
        y0: -r,
        y1: r,
    }
}

/// The whole disk's error from the rounding of its geometry, which neither rule sees: the
/// angular radius α to an ε of the smaller of α and π/2 − α, the sun's direction to
/// ε·(a + |s⊥ s_z|) rad (a its angle from the nearest of 0°, 90°, 180°, from which
/// `Sun::direction` computes it; |s⊥ s_z| the rounding of its components). Where the lit
/// part is a thin crescent (the largest μ₀ on the visible cap below 0.05) the value goes as
/// the crescent's width w to the 5/2 and moves by ~5ε/(2w) relative for an ε of either angle
/// (1e-13 at w = 1e-3), far beyond |I₃₀ − I₂₀|. Measured as the product does
/// (`footprint_fixed`), by one-sided differences of the 20-node rule (value `base`) with a
/// step H, scaled to the rounding, as independent errors: √(ΔI_α² + ΔI_g²)·ε/H; written
/// here again, on this reference's own integral.
fn geometry_rounding(p: &Problem, base: f64) -> f64 {
    use std::f64::consts::FRAC_PI_2;
    let Some(s) = p.sun.filter(|_| p.surface.is_sunlit()) else {
        return 0.0;
    };
    let perp = s.x.hypot(s.y);
    let g = perp.atan2(s.z);
    let alpha = p.view.sin_alpha.atan2(p.view.cos_alpha);
    let gamma_max = FRAC_PI_2 - alpha;
    if g <= gamma_max || (g - gamma_max).cos() >= 0.05 {
        return 0.0;
    }
    let h = 1.0 / (1u64 << 27) as f64;
    let whole = |view: SphereView, sun: DVec3| {
        let q = Problem {
            view,
            rect: holding_the_disk(view),
            sun: Some(sun),
            ..*p
        };
        integral(&q, rule(N_LO))
    };
    let d_alpha = (whole(p.view.alpha_nudged(h), s) - base).abs();
    let turned = crate::scene::sun::turned_by_rounding(s, h);
    let d_sun = (whole(p.view, turned) - base).abs();
    d_alpha.hypot(d_sun) * (f64::EPSILON / h)
}

/// Solutions t ∈ (−π, π] of A·cos t + B·sin t = C.
fn harmonic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let r = a.hypot(b);
    if r == 0.0 || c.abs() > r {
        return Vec::new();
    }
    let phase = b.atan2(a);
    let delta = (c / r).clamp(-1.0, 1.0).acos();
    vec![phase + delta, phase - delta]
}

/// Grading points ±0.25·2^k inside (lo, hi): W varies on the scale r ~ 1 (f = 1).
fn grading(lo: f64, hi: f64, pts: &mut Vec<f64>) {
    let mut h = 0.25;
    while h < hi.abs().max(lo.abs()) {
        for p in [-h, h] {
            if p > lo && p < hi {
                pts.push(p);
            }
        }
        h *= 2.0;
    }
}

/// Points ±half·cos h, h = δ·2^k from δ = sin α/4 to π/4: graded toward the chord's ends at
/// ±half, where the limb is (in the angle variable, h is the distance from the end).
fn limb_grading(half: f64, sin_alpha: f64, pts: &mut Vec<f64>) {
    let mut h = 0.25 * sin_alpha;
    while h < std::f64::consts::FRAC_PI_4 {
        let x = half * h.cos();
        pts.extend([-x, x]);
        h *= 2.0;
    }
}

/// Points x_c ± w·4^−k·/2 (w the distance from x_c to the range's end on that side, down to
/// `CORNER_FLOOR`·ρ) around each abscissa x_c in [xa, xb] where the terminator meets the
/// limb. A ratio law's μ₀/(μ₀ + μ) is 0/0 at that corner of the lit region: on the chords
/// beside it the limb layer (`layer_grading`) is ∝ |x − x_c| wide, and its integral gives the
/// outer integrand an (x − x_c)·ln|x − x_c| term, which the cubic map alone leaves to
/// converge as a power of the node count: |I₃₀ − I₂₀| was then 3.3e-13 of the value while
/// I₃₀ was 4.3e-13 off (bug B: Lommel–Seeliger at g = 90°, where the terminator is the
/// line x = 0 and the chords beside it are lit from end to end, so that no terminator cut
/// shortens their layers either). On the geometric panels [δ, 4δ] the corner is 2/3 of a
/// half-width beyond the end (the rules converge as 3^−2n: 1e-19 at 20 nodes); on the last
/// panel, 1e-6·ρ wide, the (x − x_c)·ln term is ~1e-11 of the value and the rule's error on
/// it a small part of that.
const CORNER_FLOOR: f64 = 1e-6;

fn corner_grading(corners: &[f64], xa: f64, xb: f64, rho: f64, pts: &mut Vec<f64>) {
    for &xc in corners {
        if !(xc >= xa && xc <= xb) {
            continue;
        }
        for (end, dir) in [(xb, 1.0), (xa, -1.0)] {
            let span = (end - xc) * dir;
            if span <= 0.0 {
                continue;
            }
            let mut h = 0.5 * span;
            while h > CORNER_FLOOR * rho {
                pts.push(xc + dir * h);
                h *= 0.25;
            }
        }
    }
}

/// Panel ends in η graded toward each lit end of the chord at x (η = ±π/2, the limb) down to
/// the width of a ratio law's layer there: near the limb μ = cos β·cos η/q ≈ cos β·h/q (h =
/// π/2 − |η|), so μ₀/(μ₀ + μ) changes on h ~ μ₀·q/cos β, with a pole that far beyond the
/// end. `limb_grading` stops at sin α/4, which is that width away from the terminator; next
/// to the corner where the terminator meets the limb μ₀ at the chord's end goes to 0, and so
/// does the layer (see `corner_grading`). The points are in η, not y: y = c·cos h would round
/// to the end for h < 1e-8.
fn layer_grading(x: f64, c: f64, cb: f64, rho: f64, d: f64, s: DVec3, pts: &mut Vec<f64>) {
    let q2 = 1.0 + rho * rho;
    for sign in [-1.0, 1.0] {
        // the limb point (x, ±c): σ = 0, n = D·(x, y, ρ²)/q²
        let mu0 = d * (x * s.x + sign * c * s.y + rho * rho * s.z) / q2;
        if mu0 <= 0.0 || cb <= 0.0 {
            continue;
        }
        let width = mu0 * q2.sqrt() / cb;
        // from the sin α/4 of `limb_grading` down to half the layer's width (at most 60)
        let mut h = 0.125 / d;
        let mut n = 0;
        while h > 0.5 * width && n < 60 {
            pts.push(sign * (std::f64::consts::FRAC_PI_2 - h));
            h *= 0.25;
            n += 1;
        }
    }
}

/// ∫_{rect ∩ disk} (L/L_max) W dA with the rule `r`.
fn integral(p: &Problem, r: &[(f64, f64)]) -> f64 {
    let v = p.view;
    let rho = v.tan_alpha;
    let d = 1.0 / v.sin_alpha;
    let d_minus_1 = v.cos_alpha * v.cos_alpha / ((1.0 + v.sin_alpha) * v.sin_alpha);
    let sunlit = p.surface.is_sunlit();
    let s = if sunlit {
        p.sun.unwrap_or(DVec3::Z)
    } else {
        DVec3::Z
    };
    let rect = p.rect;
    let xa = rect.x0.max(-rho);
    let xb = rect.x1.min(rho);
    if xb <= xa {
        return 0.0;
    }
    let mut cuts = vec![xa, xb];
    let edges = [rect.y0, rect.y1];
    // the limb crossing the edges y = e
    for e in edges {
        if e.abs() < rho {
            let c = ((rho - e.abs()) * (rho + e.abs())).sqrt();
            cuts.extend([-c, c]);
            // the limb passing just beyond the range's ends: panels graded toward it
            let span = xb - xa;
            for (x_s, end, dir) in [(c, xb, -1.0), (-c, xa, 1.0)] {
                let delta = (x_s - end).abs();
                if (dir < 0.0 && x_s > xb || dir > 0.0 && x_s < xa) && delta < 0.25 * span {
                    let mut h = delta;
                    while h < 0.25 * span {
                        cuts.push(end + h * dir);
                        h *= 2.0;
                    }
                }
            }
        }
    }
    if xa < 0.0 && xb > 0.0 {
        cuts.push(0.0);
    }
    // the terminator: P(t) = cos t·e1 + sin t·e2 on the great circle s·P = 0
    let mut corners = Vec::new();
    if sunlit {
        let e1 = if s.x.hypot(s.y) > 0.0 {
            DVec3::new(s.y, -s.x, 0.0).normalize()
        } else {
            DVec3::X
        };
        let e2 = s.cross(e1);
        let image_x = |t: f64| {
            let pt = t.cos() * e1 + t.sin() * e2;
            pt.x / (d - pt.z)
        };
        let mut ts = Vec::new();
        for e in edges {
            ts.extend(harmonic_roots(e1.y + e * e1.z, e2.y + e * e2.z, e * d));
        }
        // the terminator meeting the limb: the corners of the lit region where a ratio law's
        // μ₀/(μ₀ + μ) is 0/0 (see `corner_grading`)
        for t in harmonic_roots(e1.z, e2.z, v.sin_alpha) {
            corners.push(image_x(t));
            ts.push(t);
        }
        ts.extend(harmonic_roots(
            e2.x,
            -e1.x,
            -(e1.x * e2.z - e2.x * e1.z) / d,
        ));
        for t in ts {
            if (t.cos() * e1 + t.sin() * e2).z >= v.sin_alpha * (1.0 - 1e-12) {
                cuts.push(image_x(t));
            }
        }
    }
    grading(xa, xb, &mut cuts);
    // laws with μ in the denominator (Lommel–Seeliger, lunar-Lambert) change on the scale
    // μ ~ μ₀ ~ sin α near the limb: panels graded geometrically toward it
    let limb_layer = sunlit && !matches!(p.surface, Surface::Lambertian { .. });
    if limb_layer {
        limb_grading(rho, v.sin_alpha, &mut cuts);
        corner_grading(&corners, xa, xb, rho, &mut cuts);
    }
    cuts.retain(|x| *x >= xa && *x <= xb && x.is_finite());
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let beta = |x: f64| (x / rho).clamp(-1.0, 1.0).asin();
    let mut total = 0.0;
    for w in cuts.windows(2) {
        let (b0, b1) = (beta(w[0]), beta(w[1]));
        if b1 <= b0 {
            continue;
        }
        let (bc, bh) = (0.5 * (b0 + b1), 0.5 * (b1 - b0));
        let mut panel = 0.0;
        for &(t, wt) in r {
            let xi = 0.5 * t * (3.0 - t * t);
            let wi = wt * 1.5 * (1.0 - t * t);
            let b = bc + bh * xi;
            let (sb, cb) = b.sin_cos();
            let x = rho * sb;
            let c = rho * cb;
            let ya = rect.y0.max(-c);
            let yb = rect.y1.min(c);
            if yb <= ya {
                continue;
            }
            let mut ycuts = vec![ya, yb];
            grading(ya, yb, &mut ycuts);
            if limb_layer {
                limb_grading(c, v.sin_alpha, &mut ycuts);
            }
            if sunlit {
                ycuts.extend(chord_terminator(x, s, d, v.sin_alpha));
            }
            ycuts.retain(|y| *y >= ya && *y <= yb && y.is_finite());
            // the panel ends in η = asin(y/c), the inner variable
            let eta = |y: f64| (y / c).clamp(-1.0, 1.0).asin();
            let (eta_a, eta_b) = (eta(ya), eta(yb));
            let mut ecuts: Vec<f64> = ycuts.iter().map(|&y| eta(y)).collect();
            if limb_layer {
                layer_grading(x, c, cb, rho, d, s, &mut ecuts);
                ecuts.retain(|e| *e >= eta_a && *e <= eta_b);
            }
            ecuts.sort_by(f64::total_cmp);
            ecuts.dedup();
            let sb2 = (0.5 * b).sin();
            let mut inner = 0.0;
            for ew in ecuts.windows(2) {
                let (e0, e1) = (ew[0], ew[1]);
                let (ec, eh) = (0.5 * (e0 + e1), 0.5 * (e1 - e0));
                if eh <= 0.0 {
                    continue;
                }
                let mut sum = 0.0;
                for &(tj, wj) in r {
                    let e = ec + eh * tj;
                    let (se, ce) = e.sin_cos();
                    let y = c * se;
                    let r2 = x * x + y * y;
                    let q2 = 1.0 + r2;
                    let sigma = cb * ce;
                    let se2 = (0.5 * e).sin();
                    let d_minus_sigma = d_minus_1 + 2.0 * sb2 * sb2 + 2.0 * cb * se2 * se2;
                    let mu = sigma / q2.sqrt();
                    let l = if sunlit {
                        let n =
                            DVec3::new(d_minus_sigma * x, d_minus_sigma * y, sigma + d * r2) / q2;
                        let mu0 = n.dot(s);
                        if mu0 <= 0.0 {
                            continue;
                        }
                        p.surface.relative_radiance(mu0, mu)
                    } else {
                        1.0
                    };
                    sum += wj * l * p.weighting.weight(r2) * c * ce;
                }
                inner += sum * eh;
            }
            panel += wi * inner * rho * cb;
        }
        total += panel * bh;
    }
    total
}

/// Where the chord of the image line x (camera at (0, 0, D), f = 1) crosses the visible
/// terminator: image y of at most two points.
fn chord_terminator(x: f64, s: DVec3, d: f64, sin_alpha: f64) -> Vec<f64> {
    // the plane through the camera and the line {(x, y, −1)}: n1·P = x·D, n1 = (1, 0, x)
    let n1 = DVec3::new(1.0, 0.0, x);
    let h1 = x * d;
    let m = n1.cross(s);
    let det = m.length_squared(); // |n1|²|s|² − (n1·s)²
    if det <= 1e-300 {
        return Vec::new();
    }
    let p0 = (n1 - n1.dot(s) * s) * (h1 / det);
    let rem = 1.0 - p0.length_squared();
    if rem < 0.0 {
        return Vec::new();
    }
    let m = m / det.sqrt();
    let l = rem.sqrt();
    [p0 + l * m, p0 - l * m]
        .into_iter()
        .filter(|p| p.z > sin_alpha)
        .map(|p| p.y / (d - p.z))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::dd_reference as dd;
    use crate::numeric::dd::DD;
    use crate::scene::Sun;

    const LAMBERT: Surface = Surface::Lambertian {
        albedo: 1.0,
        irradiance_w_m2: std::f64::consts::PI,
    };

    fn sun(g: f64) -> DVec3 {
        Sun {
            irradiance_w_m2: 1.0,
            phase_angle_deg: g,
        }
        .direction()
    }

    fn ref_w(w: Weighting) -> dd::RefWeighting {
        match w {
            Weighting::Irradiance => dd::RefWeighting::Irradiance,
            Weighting::FilmArea => dd::RefWeighting::FilmArea,
            Weighting::SolidAngle => dd::RefWeighting::SolidAngle,
        }
    }

    fn assert_close(got: Reference, want: f64, what: &str) {
        if want == 0.0 {
            // the visible cap is all night side (g = 150° from close by)
            assert_eq!(got.value, 0.0, "{what}");
            return;
        }
        let rel = (got.value - want).abs() / want.abs();
        let est = got.error / want.abs();
        assert!(est < 1e-13, "{what}: error estimate {est:e}");
        assert!(
            rel <= est.max(4.0 * f64::EPSILON),
            "{what}: {rel:e} > estimate {est:e}"
        );
    }

    #[test]
    fn the_whole_disk_matches_the_double_double_surface_integral_at_every_phase() {
        // the body irradiance (any phase, any distance) against the DD integral over the
        // sphere's surface in colatitude: no image plane at all
        for &dist in &[1.0006, 1.5, 30.0, 1e4] {
            let view = SphereView::new(1.0, dist);
            let rv = dd::RefView::new(1.0, dist);
            for g in [0.0, 30.0, 60.0, 90.0, 150.0] {
                let want =
                    dd::sunlit_whole_disk(dd::RefWeighting::Irradiance, &rv, Some(g), 40).to_f64();
                let got = body_irradiance(view, &LAMBERT, Some(sun(g)));
                assert_close(got, want, &format!("D={dist} g={g}"));
            }
        }
    }

    #[test]
    fn the_pixel_matches_the_double_double_references_in_every_regime() {
        let u = 0.01;
        for w in [
            Weighting::Irradiance,
            Weighting::FilmArea,
            Weighting::SolidAngle,
        ] {
            // plateau, transition (both sides of the corner), falloff: ρ/u
            for k in [3.0, 1.41, 1.2, 1.0001, 0.5] {
                let rho: f64 = k * u;
                let dist = (1.0 + 1.0 / (rho * rho)).sqrt();
                let view = SphereView::new(1.0, dist);
                let rv = dd::RefView::new(1.0, dist);
                let norm = dd::pixel_weight(ref_w(w), DD::from_f64(u));
                for g in [0.0, 90.0] {
                    let want = (dd::sunlit_image_plane(ref_w(w), &rv, u, g, 40) / norm).to_f64();
                    let got = pixel_value(&Problem {
                        view,
                        rect: Rect::centred(u),
                        weighting: w,
                        surface: &LAMBERT,
                        sun: Some(sun(g)),
                    });
                    assert_close(got, want, &format!("{w:?} k={k} g={g}"));
                }
                if k < 1.0 {
                    // falloff at any phase: the whole disk in the pixel
                    for g in [30.0, 60.0, 150.0] {
                        let want =
                            (dd::sunlit_whole_disk(ref_w(w), &rv, Some(g), 40) / norm).to_f64();
                        let got = pixel_value(&Problem {
                            view,
                            rect: Rect::centred(u),
                            weighting: w,
                            surface: &LAMBERT,
                            sun: Some(sun(g)),
                        });
                        assert_close(got, want, &format!("{w:?} k={k} g={g}"));
                    }
                }
            }
        }
    }

    #[test]
    fn a_uniform_pixel_matches_the_closed_forms() {
        let uniform = Surface::Uniform {
            radiance_w_m2_sr: 1.0,
        };
        let u = 1e-4;
        for w in [
            Weighting::Irradiance,
            Weighting::FilmArea,
            Weighting::SolidAngle,
        ] {
            for k in [1.41, 1.2, 1.0001, 0.7] {
                let rho: f64 = k * u;
                let dist = (1.0 + 1.0 / (rho * rho)).sqrt();
                let want = dd::uniform_coverage(ref_w(w), u, &dd::RefView::new(1.0, dist)).to_f64();
                let got = pixel_value(&Problem {
                    view: SphereView::new(1.0, dist),
                    rect: Rect::centred(u),
                    weighting: w,
                    surface: &uniform,
                    sun: None,
                });
                assert_close(got, want, &format!("{w:?} k={k}"));
            }
        }
    }
}
