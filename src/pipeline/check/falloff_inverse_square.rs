//! The check `falloff-inverse-square`: every falloff frame of a uniform emitter with
//! irradiance weighting obeys (d/R)²·value/L₀ = π/G_pix exactly.

use super::{CheckKind, CheckResult, Checker};
use crate::camera::Weighting;

impl<'a> Checker<'a> {
    pub(super) fn inverse_square_check(&self) -> CheckResult {
        let kind = if self.closed_form {
            CheckKind::Identity
        } else {
            CheckKind::Verification
        };
        let c = CheckResult::new(
            "falloff-inverse-square",
            kind,
            "every falloff frame of a uniform emitter with irradiance weighting: (d/R)²·value/L₀ = π/G_pix, exact 1/d²",
            if self.closed_form {
                "π/G_pix in double-double; the closed form is L₀·π(R/d)²/G_pix by construction"
            } else {
                "π/G_pix in double-double"
            },
            "the value's relative error estimate (3σ for sampling methods) + 6 ulps",
        );
        let plan = self.plan;
        if plan.surface.uniform_radiance().is_none()
            || plan.camera.weighting != Weighting::Irradiance
        {
            return c.not_applicable(
                "exact only for a uniform emitter with irradiance weighting".into(),
            );
        }
        let s = &self.inverse_square;
        if s.checked == 0 {
            return c.not_applicable("no falloff frame".into());
        }
        c.judged(
            s,
            format!(
                "(d/R)²·value/L₀ over {} falloff frames equals π/G_pix to {:.1e} relative",
                s.checked, s.worst_rel
            ),
        )
    }
}
