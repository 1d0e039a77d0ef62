//! Closed forms for the centre pixel looking at a sphere of uniform radiance.
//!
//! The pixel value is L₀ times the *coverage*: the weighted fraction of the pixel that the
//! disk covers, ∫_{pixel ∩ disk} W dA / ∫_{pixel} W dA. The disk (radius ρ = tan α at f = 1)
//! and the square [−u, u]² are concentric, so the part of the disk outside the square is
//! eight copies of the octant sliver {u < r < ρ, 0 < φ < acos(u/r)}.
//!
//! Every formula is arranged so that no two O(1) terms cancel when u and α are tiny (a
//! 1e-9 rad pixel, a Moon 1e15 radii away): each term is written as an explicit multiple of
//! sin²α or u², and acos(u/r) is taken as atan2(√((r−u)(r+u)), u), exact as r → u.

use crate::camera::regime::{Regime, SphereView};
use crate::camera::Weighting;
use std::f64::consts::PI;

/// Weighted fraction of the centre pixel [−u, u]² covered by the sphere's disk.
///
/// 1 on the plateau; below 1 in the transition and the falloff. `u` > 0 finite.
pub fn coverage(weighting: Weighting, u: f64, view: &SphereView) -> f64 {
    let regime = Regime::classify(view.tan_alpha, u);
    if regime == Regime::Plateau {
        return 1.0;
    }
    let covered = match weighting {
        Weighting::Irradiance => cap_projected_solid_angle(view) - 8.0 * sliver_irradiance(u, view),
        Weighting::FilmArea => disk_area(view) - 8.0 * sliver_area(u, view),
        Weighting::SolidAngle => cap_solid_angle(view) - 8.0 * sliver_solid_angle(u, view),
    };
    // The sliver is zero in the falloff (ρ ≤ u) by construction of t below.
    (covered / weighting.centre_pixel_integral(u)).clamp(0.0, 1.0)
}

/// Projected solid angle of the visible cap: π sin²α (the same as π ρ²/(1+ρ²)).
pub fn cap_projected_solid_angle(view: &SphereView) -> f64 {
    PI * view.sin_alpha * view.sin_alpha
}

/// Solid angle of the cap: 2π(1 − cos α) = 2π sin²α/(1 + cos α).
pub fn cap_solid_angle(view: &SphereView) -> f64 {
    2.0 * PI * view.one_minus_cos_alpha
}

/// Image-plane area of the disk: π tan²α (f = 1).
pub fn disk_area(view: &SphereView) -> f64 {
    PI * view.tan_alpha * view.tan_alpha
}

/// t = √((ρ−u)(ρ+u)) (0 when ρ ≤ u) and acos(u/ρ) = atan2(t, u).
fn sliver_angles(u: f64, rho: f64) -> (f64, f64) {
    if rho <= u {
        return (0.0, 0.0);
    }
    let t = ((rho - u) * (rho + u)).sqrt();
    (t, t.atan2(u))
}

/// Projected solid angle of one octant sliver, the P(ρ) of PHYSICS.md rearranged:
/// P(ρ) = ½·acos(u/ρ)·sin²α − (u/(2s))·atan(t/s), s = √(u²+1)
/// (using ρ²/(ρ²+1) = sin²α, and atan(t/u) = acos(u/ρ) to cancel the O(1) terms exactly).
fn sliver_irradiance(u: f64, view: &SphereView) -> f64 {
    let (t, phi) = sliver_angles(u, view.tan_alpha);
    if t == 0.0 {
        return 0.0;
    }
    let s = u.hypot(1.0);
    0.5 * phi * view.sin_alpha * view.sin_alpha - 0.5 * (u / s) * (t / s).atan()
}

/// Area of one octant sliver: ½·(ρ²·acos(u/ρ) − u·t).
fn sliver_area(u: f64, view: &SphereView) -> f64 {
    let (t, phi) = sliver_angles(u, view.tan_alpha);
    let rho = view.tan_alpha;
    0.5 * (rho * rho * phi - u * t)
}

/// Solid angle of one octant sliver, ∫_u^ρ acos(u/r)·r/(1+r²)^{3/2} dr in closed form:
/// Q(ρ) = acos(u/ρ)·sin²α/(1+cos α) − asin(t·u·cos α/(s·(1+cos α))), s = √(u²+1).
/// (By parts, then asin(x) − asin(y) folded into one asin so the O(1) parts cancel exactly.)
fn sliver_solid_angle(u: f64, view: &SphereView) -> f64 {
    let (t, phi) = sliver_angles(u, view.tan_alpha);
    if t == 0.0 {
        return 0.0;
    }
    let s = u.hypot(1.0);
    let c = view.cos_alpha;
    phi * view.one_minus_cos_alpha - (t * u * c / (s * (1.0 + c))).asin()
}

/// The weighted integral of the *whole* disk ∫_disk W dA for a weighting (f = 1).
pub fn disk_weight(weighting: Weighting, view: &SphereView) -> f64 {
    match weighting {
        Weighting::Irradiance => cap_projected_solid_angle(view),
        Weighting::FilmArea => disk_area(view),
        Weighting::SolidAngle => cap_solid_angle(view),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Radial reference: the coverage as a 1-D integral ∫ W(r)·arc(r)·r dr with the angle
    /// arc(r) of the circle of radius r inside the square (2π for r ≤ u, 2π − 8·acos(u/r)
    /// beyond), by composite Gauss–Legendre on panels split at u and ρ. Independent of the
    /// sliver algebra above.
    fn radial_reference(w: Weighting, u: f64, view: &SphereView) -> f64 {
        let rho = view.tan_alpha;
        let rmax = rho.min(2f64.sqrt() * u);
        let arc = |r: f64| {
            if r <= u {
                2.0 * PI
            } else {
                2.0 * PI - 8.0 * (u / r).acos()
            }
        };
        let g = |r: f64| w.weight(r * r) * arc(r) * r;
        // substitution r = u + (rmax−u)·(1 − cos β)… keeps it simple: composite GL with a
        // square-root-clustering map near r = u where arc(r) has a √ singularity.
        let mut total = gl_composite(&g, 0.0, u.min(rmax), 200);
        if rmax > u {
            // r = u + (rmax − u)·τ², τ ∈ [0,1]: removes the √(r − u) behaviour of acos(u/r).
            let span = rmax - u;
            let h = |tau: f64| g(u + span * tau * tau) * 2.0 * span * tau;
            total += gl_composite(&h, 0.0, 1.0, 200);
        }
        total / w.centre_pixel_integral(u)
    }

    fn gl_composite(f: &dyn Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
        // 5-point Gauss–Legendre
        const X: [f64; 5] = [
            0.0,
            -0.538_469_310_105_683_1,
            0.538_469_310_105_683_1,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_47,
            0.478_628_670_499_366_47,
            0.236_926_885_056_189_08,
            0.236_926_885_056_189_08,
        ];
        let h = (b - a) / panels as f64;
        let mut s = 0.0;
        for p in 0..panels {
            let c = a + (p as f64 + 0.5) * h;
            for k in 0..5 {
                s += W[k] * f(c + 0.5 * h * X[k]);
            }
        }
        s * 0.5 * h
    }

    #[test]
    fn closed_forms_match_a_radial_quadrature_in_every_regime() {
        // Tolerance 1e-12 relative: the reference is a 1000-node Gauss rule on smooth panels.
        for w in Weighting::ALL {
            for &u in &[1e-6, 1e-2, 0.3, 2.0] {
                for &k in &[0.2, 0.7, 0.999, 1.0, 1.001, 1.2, 1.414, 1.4143, 1.5, 3.0] {
                    // choose the distance so that ρ = k·u
                    let rho: f64 = k * u;
                    let d = (1.0 + 1.0 / (rho * rho)).sqrt();
                    let view = SphereView::new(1.0, d);
                    let c = coverage(w, u, &view);
                    let r = radial_reference(w, u, &view);
                    assert!(
                        (c - r).abs() <= 1e-12 * r.abs().max(1e-300),
                        "{w:?} u={u} k={k}: closed {c} vs radial {r}"
                    );
                }
            }
        }
    }

    #[test]
    fn coverage_is_continuous_at_the_corner_and_the_edge() {
        for w in Weighting::ALL {
            let u = 0.01;
            for &k in &[1.0, 2f64.sqrt()] {
                let rho: f64 = k * u;
                let d = (1.0 + 1.0 / (rho * rho)).sqrt();
                let lo = coverage(w, u, &SphereView::new(1.0, d * (1.0 - 1e-13)));
                let hi = coverage(w, u, &SphereView::new(1.0, d * (1.0 + 1e-13)));
                assert!((lo - hi).abs() < 1e-11, "{w:?} k={k}: {lo} vs {hi}");
            }
        }
    }

    #[test]
    fn falloff_with_irradiance_weighting_is_exactly_inverse_square() {
        let u = 1e-3;
        let g = Weighting::Irradiance.centre_pixel_integral(u);
        for &d in &[2e3, 1e5, 1e9, 1e15] {
            let c = coverage(Weighting::Irradiance, u, &SphereView::new(1.0, d));
            let expected = PI / (d * d * g);
            // about six roundings separate the two expressions: allow 8 ulp.
            assert!(
                (c / expected - 1.0).abs() < 8.0 * f64::EPSILON,
                "d={d}: {c} vs {expected}"
            );
        }
    }
}
