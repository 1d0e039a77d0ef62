//! The check `pixel-vs-reference`: every verified frame's centre-pixel value against the
//! independent reference (closed forms in double-double for a uniform emitter, the Cartesian
//! quadrature of [`super::reference`] for a sunlit one).

use super::{CheckKind, CheckResult, Checker};

impl<'a> Checker<'a> {
    pub(super) fn pixel_check(&self) -> CheckResult {
        let plan = self.plan;
        let s = &self.pixel_pairs;
        let (reference, allowance) = match plan.surface.uniform_radiance() {
            Some(_) => (
                "PHYSICS.md's closed forms in the arrangement printed there (P(r) with separate acos and atan terms, the segment formula, 4π·sin²(α/2)), in double-double (integrate/dd_reference.rs); the run's f64 closed forms are rearranged differently",
                "|value − reference| ≤ the value's error estimate (3σ for sampling methods) + the reference's DD rounding 1e-31·(1 + (f/a)²) + 8 ulps",
            ),
            None => (
                "iterated Gauss–Legendre on the image plane in Cartesian coordinates (x = ρ sin β, y = c sin η), panels split at the limb–edge crossings and at the terminator in closed form, 20 vs 30 nodes (pipeline/check/reference.rs); shares no integration code with the polar (φ, ψ) footprint quadrature",
                "|value − reference| ≤ the value's error estimate (3σ for sampling methods) + the reference's |I₃₀ − I₂₀| + 16ε + 8 ulps",
            ),
        };
        let c = CheckResult::new(
            "pixel-vs-reference",
            CheckKind::Verification,
            "every checked frame's centre-pixel value",
            reference,
            allowance,
        );
        if s.checked == 0 {
            return c.not_applicable("no frame to check".into());
        }
        let detail = format!(
            "{}; largest relative difference {:.1e}, largest relative allowance {:.1e}, reference's own error ≤ {:.1e} relative",
            self.coverage_text(s),
            s.worst_rel,
            s.worst_allowance_rel,
            s.worst_reference_error_rel,
        );
        c.judged(s, detail)
    }
}
