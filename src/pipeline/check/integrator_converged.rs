//! The check `integrator-converged`: every frame's pixel and whole-body integrals met the
//! requested tolerance (the integrator's own report, a status).

use super::{CheckKind, CheckResult, Checker};

impl<'a> Checker<'a> {
    pub(super) fn converged_check(&self) -> CheckResult {
        let c = CheckResult::new(
            "integrator-converged",
            CheckKind::Status,
            "every frame's pixel and whole-body integrals met the requested tolerance within their panel budgets",
            "the integrator's own report",
            "0 unconverged frames",
        );
        if self.frames == 0 {
            return c.not_applicable("no frame".into());
        }
        CheckResult {
            frames_checked: self.frames,
            measured: self.unconverged_count as f64,
            tolerance: 0.0,
            failing_frames: self.unconverged.clone(),
            ..c
        }
        .verdict(
            self.unconverged_count > 0,
            format!(
                "{} of {} frame(s) did not reach the requested tolerance (largest relative error estimate {:.1e})",
                self.unconverged_count, self.frames, self.max_rel_error_estimate
            ),
        )
    }
}
