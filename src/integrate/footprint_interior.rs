//! The interior fast path of [`Footprint::pixel_value`]: a sunlit pixel wholly on the disk and
//! wholly on the day side (the plateau), by tensor Gauss–Legendre rules in the image-plane
//! coordinates (x, y) themselves.
//!
//! On such a pixel no node is dark and none is past the limb, so the integrand L·W is the
//! restriction of one analytic function of (x, y) (the clamp max(0, μ₀) is never active, and
//! the night side's kink is not seen). Its singularities off the pixel are: the limb
//! (σ = √(1 − r²/ρ²) branches on x² + y² = ρ²), the weight's poles at r² = −1 and, for the
//! ratio laws, the pole of μ₀/(μ₀ + μ) where μ₀ + μ = 0, which lies beyond the terminator
//! (μ₀ = −μ < 0). A tensor rule of n points per side then converges like ϱ^(−2n), where ϱ is
//! the Bernstein-ellipse parameter of the nearest singularity. The order to start from is
//! chosen a priori from the limb's and the weight's distance to the pixel; the rules then
//! climb (n, n + 1, n + 2, …) until three consecutive rules agree, and the value is returned
//! with the largest difference of the last rule from the two before it as its error estimate
//! (the criterion of the polar ladder, `footprint_fixed::spread`): the estimate measures the
//! error of the *lowest* of the three rules, so it is conservative for the value returned.
//! A ratio law's pole close to the pixel (a terminator just outside it) shows as a slow climb:
//! past the last order the pixel is left to the polar path, with the evaluations counted.
//!
//! (μ₀, μ) at an image point come from the hit point's normal in closed form (as the
//! renderer's interior rule has them): with q² = 1 + r², σ = √(1 − r²/ρ²) and D = 1/sin α,
//! n = (m·x, m·y, (D·r² + σ)/q²) with m = ((D − 1) + (r²/ρ²)/(1 + σ))/q², and μ = σ/q;
//! D − 1 = cos²α/((1 + sin α)·sin α) carries no cancellation near the surface.

use super::footprint::{Footprint, PixelValue};
use crate::numeric::gauss_legendre::gauss_legendre;
use glam::DVec3;
use std::sync::OnceLock;

/// The highest order per side tried before the pixel is left to the polar path.
const MAX_ORDER: usize = 32;

/// The least distance from the pixel to the limb, in pixel half-widths: closer, the rule
/// would need more than [`MAX_ORDER`] points per side (ϱ ≈ 1.86 at 0.2).
const MIN_LIMB_MARGIN: f64 = 0.2;

/// The Gauss–Legendre rules of 0 … [`MAX_ORDER`] points on [−1, 1], built once.
fn rules() -> &'static [(Vec<f64>, Vec<f64>)] {
    static RULES: OnceLock<Vec<(Vec<f64>, Vec<f64>)>> = OnceLock::new();
    RULES.get_or_init(|| (0..=MAX_ORDER).map(gauss_legendre).collect())
}

/// The Bernstein-ellipse parameter ϱ = x + √(x² − 1) of a singularity a distance `gap`
/// beyond the end of an interval of half-length `h` along its line (x = 1 + gap/h).
fn bernstein_real(gap: f64, h: f64) -> f64 {
    let x = 1.0 + gap / h;
    x + ((x - 1.0) * (x + 1.0)).sqrt()
}

/// The same for a singularity a distance `b` off the interval's line, over its middle:
/// ϱ = b/h + √(1 + (b/h)²).
fn bernstein_imag(b: f64, h: f64) -> f64 {
    let y = b / h;
    y + y.hypot(1.0)
}

/// The view's constants for (μ₀, μ) at image points.
struct Interior {
    rho2: f64,
    d: f64,
    d_minus_1: f64,
    sun: DVec3,
}

impl Interior {
    /// (μ₀, μ) at image point (x, y), r² < ρ².
    #[inline]
    fn cosines(&self, x: f64, y: f64) -> (f64, f64) {
        let r2 = x * x + y * y;
        let q2 = 1.0 + r2;
        let t = r2 / self.rho2;
        let sigma = (1.0 - t).max(0.0).sqrt();
        let m = (self.d_minus_1 + t / (1.0 + sigma)) / q2;
        let nz = (self.d * r2 + sigma) / q2;
        let s = self.sun;
        (m * (x * s.x + y * s.y) + nz * s.z, sigma / q2.sqrt())
    }
}

impl Footprint<'_> {
    /// The pixel value by the interior rule (see the module), or Err(evaluations spent) when
    /// it does not apply (the pixel touches the limb or lies within [`MIN_LIMB_MARGIN`]
    /// half-widths of it, the terminator crosses it, it is dark, or the surface is not sunlit)
    /// or when its rules do not agree by [`MAX_ORDER`].
    pub(super) fn interior_value(&self, rel_tol: f64) -> Result<PixelValue, u64> {
        let Some(sun) = self.sun.filter(|_| self.surface.is_sunlit()) else {
            return Err(0);
        };
        let scale = self.surface.max_radiance();
        let rho = self.rho();
        let r = self.rect;
        let (_, r_max) = r.radius_range();
        let (cx, hx) = (0.5 * (r.x0 + r.x1), 0.5 * (r.x1 - r.x0));
        let (cy, hy) = (0.5 * (r.y0 + r.y1), 0.5 * (r.y1 - r.y0));
        let h = hx.max(hy);
        // (written so that a NaN declines)
        let room = h > 0.0 && rho - r_max >= MIN_LIMB_MARGIN * h;
        if scale == 0.0 || !room {
            return Err(0);
        }
        let mut crossed = false;
        self.terminator_edge_crossings(sun, &mut |_, _| crossed = true);
        if crossed {
            return Err(0);
        }
        let (sa, ca) = (self.view.sin_alpha, self.view.cos_alpha);
        let geom = Interior {
            rho2: rho * rho,
            d: 1.0 / sa,
            d_minus_1: ca * ca / ((1.0 + sa) * sa),
            sun,
        };
        // wholly on one side of the terminator: which one is decided at the centre
        let lit = geom.cosines(cx, cy).0 > 0.0;
        if !lit {
            return Err(0);
        }
        // the a-priori start: the lowest of three agreeing rules must itself meet the
        // tolerance, ϱ^(−2n)·C ≤ tol for the limb (along an edge line, beyond the nearest
        // corner) and for the weight's poles (r² = −1: at least 1 off every real line). The
        // constants C = 10², 10⁴ are measured (a 3-point rule misses 1e-12 by 1.6× at
        // d/R = 1.001, u = 0.01, where ϱ ≈ 200 is the weight's); a start too low only costs
        // rules, never accuracy.
        let tol = rel_tol.max(f64::EPSILON);
        let order = |rb: f64, c: f64| ((c / tol).ln() / (2.0 * rb.ln())).ceil();
        let n0 = order(bernstein_real(rho - r_max, h), 1e2)
            .max(order(bernstein_imag(1.0, h), 1e4))
            .max(2.0);
        let n0 = if n0.is_finite() {
            n0 as usize
        } else {
            MAX_ORDER
        };
        if n0 + 2 > MAX_ORDER {
            return Err(0);
        }
        let w = self.weighting;
        let surface = self.surface;
        let rules = rules();
        let tensor = |n: usize| -> f64 {
            let (nodes, weights) = &rules[n];
            let mut total = 0.0;
            for (xi, wi) in nodes.iter().zip(weights) {
                let x = cx + hx * xi;
                let mut col = 0.0;
                for (yj, wj) in nodes.iter().zip(weights) {
                    let y = cy + hy * yj;
                    let (mu0, mu) = geom.cosines(x, y);
                    col += wj * surface.relative_radiance(mu0, mu) * w.weight(x * x + y * y);
                }
                total += wi * col;
            }
            total
        };
        let mut evaluations = 0u64;
        let mut seen: [f64; 3] = [0.0; 3];
        for (k, n) in (n0..=MAX_ORDER).enumerate() {
            let cur = tensor(n);
            evaluations += (n * n) as u64;
            seen = [seen[1], seen[2], cur];
            if k < 2 {
                continue;
            }
            let err = (cur - seen[1]).abs().max((cur - seen[0]).abs());
            if err <= rel_tol * cur.abs() {
                // value = L_max · hx·hy·Σ / ∫W dA: the last two factors of order one
                let ratio = hx * hy / w.rect_integral(&r);
                return Ok(PixelValue {
                    value: scale * (cur * ratio),
                    error: scale * (err * ratio),
                    evaluations,
                    converged: true,
                });
            }
        }
        Err(evaluations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::regime::SphereView;
    use crate::camera::{Rect, Weighting};
    use crate::scene::surface::Surface;
    use crate::scene::Sun;

    #[test]
    fn the_interior_rule_matches_the_adaptive_path_and_its_estimate_covers_the_truth() {
        // Every law and weighting, phases 0–150°, pixels from deep inside the disk to 0.2
        // half-widths from the limb, centred and off the axis (a terminator near but outside
        // the pixel at g = 90°). Tolerance: the value within 1e-12 relative of the adaptive
        // path at 1e-12 (within both estimates), and its true error (against the adaptive path
        // at 1e-14, whose own estimate is allowed on top) within its estimate + 8ε.
        let (mut applied, mut worst) = (0, 0.0f64);
        for name in Surface::SUNLIT_NAMES {
            for &g in &[0.0, 30.0, 90.0, 150.0] {
                let surface = Surface::sunlit(name, 0.12, 1361.0, g).unwrap();
                let sun = Sun {
                    irradiance_w_m2: 1361.0,
                    phase_angle_deg: g,
                }
                .direction();
                for w in Weighting::ALL {
                    for &(d, rect) in &[
                        (1.001, Rect::centred(0.01)),
                        (1.0 + 1e-9, Rect::centred(1e-9)),
                        (10.0, Rect::centred(0.01)),
                        (60.0, Rect::centred(0.01)),
                        (3.0, Rect::new(0.05, 0.06, -0.2, -0.19)),
                        (3.0, Rect::new(-0.2, -0.1, 0.05, 0.15)),
                        (1.001, Rect::new(0.5, 0.6, 0.1, 0.2)),
                        (3.0, Rect::new(0.002, 0.012, -0.005, 0.005)),
                        (1.5, Rect::centred(0.4)),
                    ] {
                        let fp = Footprint {
                            view: SphereView::new(1.0, d),
                            rect,
                            weighting: w,
                            surface: &surface,
                            sun: Some(sun),
                        };
                        let case = format!("{name} g={g} {w:?} d={d} {rect:?}");
                        let Ok(new) = fp.interior_value(1e-12) else {
                            continue;
                        };
                        applied += 1;
                        assert!(new.converged, "{case}");
                        let norm = w.rect_integral(&rect);
                        let old = fp.integral(1e-12);
                        let truth = fp.integral(1e-14);
                        let (old_v, truth_v) = (old.value / norm, truth.value / norm);
                        let floor = 8.0 * f64::EPSILON * truth_v.abs();
                        let diff = (new.value - old_v).abs();
                        assert!(diff <= 1e-12 * old_v.abs() + floor, "{case}: {diff:e}");
                        assert!(
                            diff <= new.error + old.error / norm + floor,
                            "{case}: |new − old| {diff:e} > estimates {:e}",
                            new.error
                        );
                        let err = (new.value - truth_v).abs();
                        let allowed = new.error + truth.error / norm + floor;
                        assert!(
                            err <= allowed,
                            "{case}: true error {err:e} > estimate {:e}",
                            new.error
                        );
                        worst = worst.max(err / allowed);
                    }
                }
            }
        }
        // the path must have been taken on most cases (else the test proves nothing)
        assert!(
            applied >= 150,
            "interior rule applied on {applied} cases only"
        );
        println!("{applied} cases; worst true error / allowed {worst:.2e}");
    }

    #[test]
    fn the_interior_rule_declines_pixels_it_cannot_certify() {
        // crossed by the terminator (g = 90°: the terminator is the line x = 0 at the
        // centre), touching the limb, and dark: all left to the polar path
        let surface = Surface::sunlit("lommel-seeliger", 0.12, 1361.0, 90.0).unwrap();
        let sun = |g: f64| {
            Sun {
                irradiance_w_m2: 1361.0,
                phase_angle_deg: g,
            }
            .direction()
        };
        let fp = |d: f64, rect: Rect, g: f64| Footprint {
            view: SphereView::new(1.0, d),
            rect,
            weighting: Weighting::Irradiance,
            surface: &surface,
            sun: Some(sun(g)),
        };
        assert!(fp(2.0, Rect::centred(0.01), 90.0)
            .interior_value(1e-12)
            .is_err());
        assert!(fp(70.0, Rect::centred(0.01), 30.0)
            .interior_value(1e-12)
            .is_err());
        assert!(fp(2.0, Rect::new(-0.3, -0.2, 0.0, 0.1), 90.0)
            .interior_value(1e-12)
            .is_err());
        assert!(fp(2.0, Rect::new(0.2, 0.3, 0.0, 0.1), 90.0)
            .interior_value(1e-12)
            .is_ok());
    }
}
