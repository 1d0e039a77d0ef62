//! The check `body-irradiance`: the whole disk's irradiance at the camera against the
//! Cartesian reference over a square holding the disk (sunlit surfaces only).

use super::{CheckKind, CheckResult, Checker};

impl<'a> Checker<'a> {
    pub(super) fn body_check(&self) -> CheckResult {
        let s = &self.body_pairs;
        let c = CheckResult::new(
            "body-irradiance",
            CheckKind::Verification,
            "the whole disk's irradiance at the camera, ∫ L cos θ dω (the footprint quadrature over the disk)",
            "the Cartesian iterated Gauss–Legendre reference over a square holding the disk, irradiance weighting (W dA = cos θ dω)",
            "|value − reference| ≤ both error estimates + 8 ulps",
        );
        if s.checked == 0 {
            return c.not_applicable("no frame to check".into());
        }
        let detail = format!(
            "{} frames checked; largest relative difference {:.1e}, largest relative allowance {:.1e}, reference's own error ≤ {:.1e} relative",
            s.checked, s.worst_rel, s.worst_allowance_rel, s.worst_reference_error_rel
        );
        c.judged(s, detail)
    }
}
