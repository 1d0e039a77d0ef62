//! Surface reflectance laws: the radiance a visible surface point sends toward the camera,
//! given μ₀ = n·s (cosine to the sun) and μ = n·v (cosine to the camera).
//!
//! Adding a law is one enum arm here, its `radiance` formula and its geometric-albedo factor;
//! everything else (validation, the quadrature and its splitting at the terminator, the checks,
//! `compare`) asks only the methods below. docs/photometry.md gives every normalisation.

use serde::Serialize;
use std::f64::consts::PI;

/// How the surface emits or reflects: a uniform emitter, or a sunlit reflectance law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum Surface {
    /// A self-luminous Lambertian emitter: the same radiance in every direction, no sun.
    Uniform {
        /// L₀ [W m⁻² sr⁻¹].
        radiance_w_m2_sr: f64,
    },
    /// Sunlit Lambertian reflector: L = A/π · E · max(0, μ₀). Geometric albedo p = 2A/3.
    Lambertian {
        /// A, the Lambert albedo.
        albedo: f64,
        /// E: the Sun's irradiance at the body, on a surface facing it [W m⁻²].
        irradiance_w_m2: f64,
    },
    /// Sunlit Lommel–Seeliger (single isotropic scattering, A the single-scattering albedo):
    /// L = A/(4π) · E · μ₀/(μ₀ + μ) for μ₀ > 0. Geometric albedo p = A/8.
    LommelSeeliger {
        /// A, the single-scattering albedo.
        albedo: f64,
        /// E: the Sun's irradiance at the body, on a surface facing it [W m⁻²].
        irradiance_w_m2: f64,
    },
    /// Sunlit lunar-Lambert (McEwen 1991): L = A/π · E · [2β·μ₀/(μ₀+μ) + (1−β)·μ₀] for μ₀ > 0,
    /// with β = exp(−g/60°) fixed at plan time from the phase angle g. Geometric albedo p = A.
    LunarLambert {
        /// A, the normal albedo (p = A).
        albedo: f64,
        /// E: the Sun's irradiance at the body, on a surface facing it [W m⁻²].
        irradiance_w_m2: f64,
        /// β = exp(−g/60°), the Lommel–Seeliger weight in [0, 1].
        beta: f64,
    },
}

impl Surface {
    /// The sunlit laws, as written in configurations (`surface.model`) and `--models`.
    pub const SUNLIT_NAMES: [&'static str; 3] = ["lambertian", "lommel-seeliger", "lunar-lambert"];

    /// The sunlit law `name` with albedo parameter `albedo`, lit by `irradiance_w_m2` at phase
    /// angle `phase_angle_deg`; None for a name that is not a sunlit law.
    pub fn sunlit(
        name: &str,
        albedo: f64,
        irradiance_w_m2: f64,
        phase_angle_deg: f64,
    ) -> Option<Surface> {
        Some(match name {
            "lambertian" => Surface::Lambertian {
                albedo,
                irradiance_w_m2,
            },
            "lommel-seeliger" => Surface::LommelSeeliger {
                albedo,
                irradiance_w_m2,
            },
            "lunar-lambert" => Surface::LunarLambert {
                albedo,
                irradiance_w_m2,
                beta: lunar_lambert_beta(phase_angle_deg),
            },
            _ => return None,
        })
    }

    /// The configuration name (`surface.model`), e.g. `"lommel-seeliger"`.
    pub fn name(&self) -> &'static str {
        match self {
            Surface::Uniform { .. } => "uniform",
            Surface::Lambertian { .. } => "lambertian",
            Surface::LommelSeeliger { .. } => "lommel-seeliger",
            Surface::LunarLambert { .. } => "lunar-lambert",
        }
    }

    /// One line for summaries, e.g. "sunlit Lommel–Seeliger, albedo 0.96 (geometric 0.12)".
    pub fn describe(&self) -> String {
        let p = self
            .geometric_albedo()
            .map(|p| format!(" (geometric albedo {})", round_sig(p, 6)))
            .unwrap_or_default();
        match *self {
            Surface::Uniform { radiance_w_m2_sr } => {
                format!(
                    "uniform emitter, L₀ = {} W m⁻² sr⁻¹",
                    crate::numeric::fmt::human(radiance_w_m2_sr)
                )
            }
            Surface::Lambertian {
                albedo,
                irradiance_w_m2,
            } => format!("sunlit Lambertian, albedo {albedo}{p}, E = {irradiance_w_m2} W m⁻²"),
            Surface::LommelSeeliger {
                albedo,
                irradiance_w_m2,
            } => format!("sunlit Lommel–Seeliger, albedo {albedo}{p}, E = {irradiance_w_m2} W m⁻²"),
            Surface::LunarLambert {
                albedo,
                irradiance_w_m2,
                beta,
            } => format!(
                "sunlit lunar-Lambert, albedo {albedo}{p}, β = {}, E = {irradiance_w_m2} W m⁻²",
                round_sig(beta, 6)
            ),
        }
    }

    /// The constant radiance of a surface that has one (then closed forms apply).
    pub fn uniform_radiance(&self) -> Option<f64> {
        match *self {
            Surface::Uniform { radiance_w_m2_sr } => Some(radiance_w_m2_sr),
            _ => None,
        }
    }

    /// Whether the radiance depends on the emission cosine μ (not only on μ₀): such laws
    /// vary on the scale μ ~ μ₀ next to the limb.
    pub fn depends_on_mu(&self) -> bool {
        matches!(
            self,
            Surface::LommelSeeliger { .. } | Surface::LunarLambert { .. }
        )
    }

    /// Whether the law is lit by the sun, and therefore zero on the night side (μ₀ ≤ 0): the
    /// quadrature then splits at the terminator and never evaluates the dark side.
    pub fn is_sunlit(&self) -> bool {
        !matches!(self, Surface::Uniform { .. })
    }

    /// Radiance toward the camera [W m⁻² sr⁻¹]: the law's scale [`Surface::max_radiance`]
    /// times its shape [`Surface::relative_radiance`]. For sunlit laws the caller passes
    /// μ₀ > 0 (the dark side is never evaluated); a rounding-negative μ₀ still gives 0.
    #[inline]
    pub fn radiance(&self, mu0: f64, mu: f64) -> f64 {
        self.max_radiance() * self.relative_radiance(mu0, mu)
    }

    /// L/L_max, the law's dimensionless shape in [0, 1]. The integrators work with it so that
    /// no product of the radiance scale with geometry ever forms: a scale near the ends of
    /// the f64 range (E = 1e-308, L₀ = 1e300) would otherwise underflow or overflow, and
    /// 1/L_max itself overflows for a subnormal scale.
    ///
    /// μ₀/(μ₀ + μ) looks singular where the terminator meets the limb (μ₀ = μ = 0): with μ₀ > 0
    /// and μ ≥ 0 the denominator is positive and the ratio lies in (0, 1], so the integrand
    /// stays bounded (it is discontinuous only at that one point).
    #[inline]
    pub fn relative_radiance(&self, mu0: f64, mu: f64) -> f64 {
        match *self {
            Surface::Uniform { .. } => 1.0,
            Surface::Lambertian { .. } => mu0.max(0.0),
            Surface::LommelSeeliger { .. } => {
                if mu0 <= 0.0 {
                    return 0.0;
                }
                mu0 / (mu0 + mu.max(0.0))
            }
            Surface::LunarLambert { beta, .. } => {
                if mu0 <= 0.0 {
                    return 0.0;
                }
                let ls = mu0 / (mu0 + mu.max(0.0));
                (2.0 * beta * ls + (1.0 - beta) * mu0) / (1.0 + beta)
            }
        }
    }

    /// Largest radiance anywhere on the surface: the law's scale (see `relative_radiance`).
    pub fn max_radiance(&self) -> f64 {
        match *self {
            Surface::Uniform { radiance_w_m2_sr } => radiance_w_m2_sr,
            Surface::Lambertian {
                albedo,
                irradiance_w_m2,
            } => albedo / PI * irradiance_w_m2,
            // μ₀/(μ₀+μ) → 1 at the limb
            Surface::LommelSeeliger {
                albedo,
                irradiance_w_m2,
            } => albedo / (4.0 * PI) * irradiance_w_m2,
            // bounded by 2β + (1 − β) = 1 + β
            Surface::LunarLambert {
                albedo,
                irradiance_w_m2,
                beta,
            } => albedo / PI * irradiance_w_m2 * (1.0 + beta),
        }
    }

    /// The albedo parameter A of a sunlit law.
    pub fn albedo(&self) -> Option<f64> {
        match *self {
            Surface::Uniform { .. } => None,
            Surface::Lambertian { albedo, .. }
            | Surface::LommelSeeliger { albedo, .. }
            | Surface::LunarLambert { albedo, .. } => Some(albedo),
        }
    }

    /// p/A: the geometric albedo p of a sphere obeying the law, per unit albedo parameter A.
    ///
    /// p is the sphere's brightness at phase 0 over that of a white Lambertian disk of the same
    /// cross-section: p = ∫_disk L dA⊥ / (E·R²). At g = 0, μ₀ = μ on the disk (far field) and
    /// dA⊥ = 2πR²·μ dμ, so (docs/photometry.md):
    /// - Lambertian: L = A E μ/π        → p = 2∫μ²dμ·A = 2A/3
    /// - Lommel–Seeliger: L = A E/(8π)  → p = A/8
    /// - lunar-Lambert (β(0) = 1): L = A E/π → p = A
    ///
    /// None for the self-luminous surface. The law's behaviour at g = 0 is what counts, so
    /// lunar-Lambert's factor does not depend on the configured phase angle.
    pub fn geometric_albedo_factor(&self) -> Option<f64> {
        match self {
            Surface::Uniform { .. } => None,
            Surface::Lambertian { .. } => Some(2.0 / 3.0),
            Surface::LommelSeeliger { .. } => Some(1.0 / 8.0),
            Surface::LunarLambert { .. } => Some(1.0),
        }
    }

    /// The sphere's geometric albedo p = A · (p/A).
    pub fn geometric_albedo(&self) -> Option<f64> {
        Some(self.albedo()? * self.geometric_albedo_factor()?)
    }

    /// The same law with its albedo parameter replaced.
    pub fn with_albedo(&self, albedo: f64) -> Surface {
        let mut s = *self;
        match &mut s {
            Surface::Uniform { .. } => {}
            Surface::Lambertian { albedo: a, .. }
            | Surface::LommelSeeliger { albedo: a, .. }
            | Surface::LunarLambert { albedo: a, .. } => *a = albedo,
        }
        s
    }
}

/// McEwen's lunar-Lambert weight β = exp(−g/60°).
fn lunar_lambert_beta(phase_angle_deg: f64) -> f64 {
    (-phase_angle_deg / 60.0).exp()
}

fn round_sig(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let e = digits - 1 - v.abs().log10().floor() as i32;
    let m = 10f64.powi(e);
    (v * m).round() / m
}

#[cfg(test)]
mod tests {
    use super::*;

    const E: f64 = 1361.0;

    fn ls(a: f64) -> Surface {
        Surface::sunlit("lommel-seeliger", a, E, 0.0).unwrap()
    }

    #[test]
    fn every_sunlit_name_builds_its_law_and_reports_its_name() {
        for name in Surface::SUNLIT_NAMES {
            let s = Surface::sunlit(name, 0.3, E, 40.0).unwrap();
            assert_eq!(s.name(), name);
            assert!(s.is_sunlit());
            assert_eq!(s.albedo(), Some(0.3));
            assert_eq!(s.with_albedo(0.7).albedo(), Some(0.7));
        }
        assert!(Surface::sunlit("uniform", 0.3, E, 0.0).is_none());
    }

    #[test]
    fn lommel_seeliger_is_flat_where_the_sun_is_behind_the_camera() {
        // μ₀ = μ (phase 0, far field): L = A E/(8π) whatever μ, i.e. a flat disk.
        let s = ls(0.96);
        let l0 = 0.96 * E / (8.0 * PI);
        for &mu in &[1.0, 0.7, 0.3, 1e-3, 1e-200] {
            assert!((s.radiance(mu, mu) / l0 - 1.0).abs() < 1e-15, "μ = {mu}");
        }
    }

    #[test]
    fn sunlit_laws_are_dark_on_the_night_side_and_bounded_at_the_terminator_meeting_the_limb() {
        for name in Surface::SUNLIT_NAMES {
            let s = Surface::sunlit(name, 0.5, E, 90.0).unwrap();
            assert_eq!(s.radiance(0.0, 0.0), 0.0, "{name}");
            assert_eq!(s.radiance(-1e-17, 0.5), 0.0, "{name}");
            assert_eq!(s.radiance(-0.5, 0.0), 0.0, "{name}");
            // μ → 0 with μ₀ → 0: finite and within the stated maximum
            for &(mu0, mu) in &[(1e-300, 0.0), (1e-300, 1e-300), (1e-12, 1e-8), (1.0, 0.0)] {
                let l = s.radiance(mu0, mu);
                assert!(l.is_finite() && l >= 0.0, "{name} {mu0} {mu}: {l}");
                assert!(l <= s.max_radiance() * (1.0 + 1e-15), "{name}: {l}");
            }
        }
    }

    #[test]
    fn lunar_lambert_is_lambert_at_beta_0_and_lommel_seeliger_at_beta_1() {
        // β = 0: A/π·E·μ₀ exactly. β = 1: A/π·E·2μ₀/(μ₀+μ), which is Lommel–Seeliger with
        // albedo 8A (the normalisations differ by 8: see geometric_albedo_factor).
        let a = 0.2;
        let lam = Surface::sunlit("lambertian", a, E, 0.0).unwrap();
        let ls8 = ls(8.0 * a);
        let ll = |beta| Surface::LunarLambert {
            albedo: a,
            irradiance_w_m2: E,
            beta,
        };
        for &(mu0, mu) in &[
            (1.0, 1.0),
            (0.8, 0.1),
            (0.05, 0.9),
            (0.3, 0.0),
            (1e-9, 1e-9),
        ] {
            let r0 = ll(0.0).radiance(mu0, mu) / lam.radiance(mu0, mu);
            let r1 = ll(1.0).radiance(mu0, mu) / ls8.radiance(mu0, mu);
            assert!((r0 - 1.0).abs() < 1e-15, "β=0 ({mu0},{mu}): {r0}");
            assert!((r1 - 1.0).abs() < 1e-15, "β=1 ({mu0},{mu}): {r1}");
        }
        // β from the phase angle: 1 at g = 0, e⁻¹ at 60°, e⁻³ at 180°
        assert_eq!(lunar_lambert_beta(0.0), 1.0);
        assert!((lunar_lambert_beta(60.0) - (-1f64).exp()).abs() < 1e-16);
        assert!((lunar_lambert_beta(180.0) - (-3f64).exp()).abs() < 1e-16);
    }

    #[test]
    fn geometric_albedo_factors_follow_from_the_disk_integral_at_phase_0() {
        // p/A = 2∫₀¹ (L(μ, μ)/(A E/π)) μ dμ, by a 2000-point midpoint rule (error ~1e-7).
        let n = 2000;
        for name in Surface::SUNLIT_NAMES {
            let s = Surface::sunlit(name, 1.0, E, 0.0).unwrap();
            let mut sum = 0.0;
            for i in 0..n {
                let mu = (i as f64 + 0.5) / n as f64;
                sum += s.radiance(mu, mu) / (E / PI) * mu;
            }
            let p = 2.0 * sum / n as f64;
            let f = s.geometric_albedo_factor().unwrap();
            assert!((p - f).abs() < 1e-6, "{name}: {p} vs {f}");
        }
    }
}
