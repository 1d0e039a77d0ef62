//! The sphere as the pinhole sees it: the half-angle α it subtends, the image-plane radius of
//! its outline, and the regime of the centre pixel.
//!
//! Everything downstream works in units of the focal length (f = 1) on the image plane and of
//! the body radius (R = 1) in space, so only two numbers describe a frame: `u = a/f` (the
//! pixel's half pitch over the focal length) and `sin α = R/d`. The scale invariance
//! (R, d) → k·(R, d), (f, a) → k'·(f, a) is therefore exact by construction.

use serde::Serialize;

/// The sphere seen from distance `d` (centre to pinhole), R < d.
///
/// Stable forms: `cos α = √((d−R)(d+R))/d`, never `√(1 − sin²α)`, which loses every digit of
/// cos α when the camera is a hair above the surface; and the square root is taken of each
/// factor separately so that d up to ~1e300 does not overflow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereView {
    /// sin α = R/d.
    pub sin_alpha: f64,
    /// cos α = √((d−R)(d+R))/d.
    pub cos_alpha: f64,
    /// tan α = R/√(d² − R²): the outline's radius on the image plane at f = 1.
    pub tan_alpha: f64,
    /// 1 − cos α, computed as sin²α/(1 + cos α).
    pub one_minus_cos_alpha: f64,
}

impl SphereView {
    /// # Panics
    /// Never; the caller guarantees `distance_m > radius_m > 0` (the plan validates it).
    pub fn new(radius_m: f64, distance_m: f64) -> Self {
        let h = (distance_m - radius_m).sqrt() * (distance_m + radius_m).sqrt();
        let sin_alpha = radius_m / distance_m;
        let cos_alpha = h / distance_m;
        let tan_alpha = radius_m / h;
        SphereView {
            sin_alpha,
            cos_alpha,
            tan_alpha,
            one_minus_cos_alpha: sin_alpha * sin_alpha / (1.0 + cos_alpha),
        }
    }

    /// The view of angular radius α given as sin α and cos α, each with its own digits (a
    /// table's node: sin α from α near the far end, cos α from π/2 − α near the surface).
    pub fn from_sin_cos(sin_alpha: f64, cos_alpha: f64) -> Self {
        SphereView {
            sin_alpha,
            cos_alpha,
            tan_alpha: sin_alpha / cos_alpha,
            one_minus_cos_alpha: sin_alpha * sin_alpha / (1.0 + cos_alpha),
        }
    }

    /// Angular radius α of the sphere in radians (atan2 form: exact near α = π/2 too).
    pub fn angular_radius_rad(&self) -> f64 {
        self.sin_alpha.atan2(self.cos_alpha)
    }

    /// This view with α moved by `h` of the smaller of α and π/2 − α (each angle from the one
    /// that keeps its digits): the step of the estimates' one-sided differences for the
    /// rounding of α (`footprint_fixed`, the check's reference).
    pub fn alpha_nudged(&self, h: f64) -> SphereView {
        let alpha = self.angular_radius_rad();
        let (sa, ca) = if alpha <= 0.25 * std::f64::consts::PI {
            (alpha * (1.0 + h)).sin_cos()
        } else {
            let (c, s) = ((std::f64::consts::FRAC_PI_2 - alpha) * (1.0 - h)).sin_cos();
            (s, c)
        };
        SphereView::from_sin_cos(sa, ca)
    }
}

/// Which part of the curve a frame is in, by the outline radius ρ against the half pitch a.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Regime {
    /// The disk covers the whole pixel: ρ ≥ √2·a.
    Plateau,
    /// The limb crosses the pixel: a < ρ < √2·a.
    Transition,
    /// The sphere lies wholly inside the pixel: ρ ≤ a.
    Falloff,
}

impl Regime {
    /// The lower-case name used in CSV, JSON and plots: `"plateau"`, `"transition"`, `"falloff"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Regime::Plateau => "plateau",
            Regime::Transition => "transition",
            Regime::Falloff => "falloff",
        }
    }

    /// Classify by `ρ = tan α` against `u = a/f` (both in units of f). ρ ≥ √2·u is tested as
    /// ρ² ≥ 2u², which is exact at the corner up to one rounding of each square.
    pub fn classify(tan_alpha: f64, half_pitch: f64) -> Regime {
        if tan_alpha * tan_alpha >= 2.0 * half_pitch * half_pitch {
            Regime::Plateau
        } else if tan_alpha <= half_pitch {
            Regime::Falloff
        } else {
            Regime::Transition
        }
    }
}

/// Distance at which the outline passes through the pixel's corners, ρ = √2·a:
/// d = R·√(1 + f²/(2a²)). The plateau holds for d at or below it.
pub fn plateau_end_distance(radius_m: f64, half_pitch: f64) -> f64 {
    radius_m * (1.0 + 0.5 / (half_pitch * half_pitch)).sqrt()
}

/// Distance at which the outline touches the pixel's edges, ρ = a: d = R·√(1 + f²/a²). The
/// falloff holds for d at or beyond it.
pub fn falloff_start_distance(radius_m: f64, half_pitch: f64) -> f64 {
    radius_m * (1.0 + 1.0 / (half_pitch * half_pitch)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cos_alpha_keeps_its_digits_a_hair_above_the_surface() {
        // d = R(1 + 1e-12): cos α = √(2e-12 + 1e-24)/(1 + 1e-12) ≈ 1.41421356e-6. The naive
        // √(1 − sin²α) gives ~1.4142e-6 with only ~4 correct digits.
        let r = 1.0;
        let d = 1.0 + 1e-12;
        let v = SphereView::new(r, d);
        let dm = d - r; // exact in binary (Sterbenz)
        let expected = (dm * (2.0 + dm)).sqrt() / d;
        assert!((v.cos_alpha / expected - 1.0).abs() < 4e-16);
    }

    #[test]
    fn transition_distances_put_the_outline_on_the_corner_and_the_edge() {
        for &u in &[1e-9, 1e-4, 0.1, 0.5, 2.0] {
            let d1 = plateau_end_distance(1.0, u);
            let d2 = falloff_start_distance(1.0, u);
            let v1 = SphereView::new(1.0, d1);
            let v2 = SphereView::new(1.0, d2);
            assert!(
                (v1.tan_alpha / (2f64.sqrt() * u) - 1.0).abs() < 1e-14,
                "u={u}"
            );
            assert!((v2.tan_alpha / u - 1.0).abs() < 1e-14, "u={u}");
        }
    }

    #[test]
    fn far_away_sphere_has_tiny_but_exact_angles() {
        let v = SphereView::new(1.0, 1e15);
        assert_eq!(v.sin_alpha, 1e-15);
        assert!((v.tan_alpha / 1e-15 - 1.0).abs() < 1e-15);
        assert!((v.one_minus_cos_alpha / 5e-31 - 1.0).abs() < 1e-15);
    }
}
