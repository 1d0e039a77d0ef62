//! The check `plateau`: every plateau frame of a uniform emitter reads L₀ (an identity when
//! the closed form computed it).

use super::{CheckKind, CheckResult, Checker};

impl<'a> Checker<'a> {
    pub(super) fn plateau_check(&self) -> CheckResult {
        let kind = if self.closed_form {
            CheckKind::Identity
        } else {
            CheckKind::Verification
        };
        let c = CheckResult::new(
            "plateau",
            kind,
            "every plateau frame of a uniform emitter reads L₀ (radiance is conserved along a ray)",
            if self.closed_form {
                "L₀: the closed form returns L₀ on the plateau by construction"
            } else {
                "L₀"
            },
            "the value's error estimate (3σ for sampling methods) + 2 ulps",
        );
        if self.plan.surface.uniform_radiance().is_none() {
            return c
                .not_applicable("a sunlit surface has no constant plateau (see the note)".into());
        }
        let s = &self.plateau;
        if s.checked == 0 {
            return c.not_applicable("no plateau frame".into());
        }
        c.judged(
            s,
            format!(
                "{} plateau frames equal L₀ to {:.1e} relative",
                s.checked, s.worst_rel
            ),
        )
    }
}
