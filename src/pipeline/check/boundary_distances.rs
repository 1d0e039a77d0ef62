//! The check `boundary-distances`: the plateau end and falloff start in f64 against the same
//! closed forms in double-double, and every frame's regime against those distances.

use super::{CheckKind, CheckResult, Checker, FailingFrame};
use crate::camera::regime::Regime;
use crate::numeric::dd::DD;

impl<'a> Checker<'a> {
    pub(super) fn boundary_distance_check(&self) -> CheckResult {
        let plan = self.plan;
        let u = DD::from_f64(plan.camera.half_pitch());
        let r = DD::from_f64(plan.radius_m);
        let inv_u2 = DD::ONE / u.sqr();
        let want1 = (r * (DD::ONE + inv_u2 * 0.5).sqrt()).to_f64();
        let want2 = (r * (DD::ONE + inv_u2).sqrt()).to_f64();
        let dev1 = (self.d_plateau_end / want1 - 1.0).abs();
        let dev2 = (self.d_falloff_start / want2 - 1.0).abs();
        let tol = 4.0 * f64::EPSILON;
        let c = CheckResult::new(
            "boundary-distances",
            CheckKind::Verification,
            "the plateau end d = R·√(1 + f²/(2a²)) and falloff start d = R·√(1 + f²/a²) in f64, and every frame's regime (from ρ = tan α against a/f) against them",
            "the same closed forms in double-double; the boundary distances for each frame's regime",
            "4 ulps on the distances; frames within 4 ulps of a boundary may fall either way",
        );
        let mut failing = self.regime_mismatches.clone();
        let mut bad = self.regime_mismatch_count > 0;
        for (got, want) in [(self.d_plateau_end, want1), (self.d_falloff_start, want2)] {
            if (got / want - 1.0).abs() > tol {
                bad = true;
                failing.insert(
                    0,
                    FailingFrame {
                        frame: None,
                        time_s: f64::NAN,
                        distance_m: got,
                        regime: Regime::Transition,
                        value: got,
                        reference: want,
                        allowance: tol * want,
                    },
                );
            }
        }
        let c = CheckResult {
            frames_checked: self.frames,
            measured: dev1.max(dev2),
            tolerance: tol,
            failing_frames: failing,
            ..c
        };
        c.verdict(
            bad,
            format!(
                "plateau end {:.17e} m, falloff start {:.17e} m ({:.1e}, {:.1e} relative from double-double); {} of {} frames classified against another regime",
                self.d_plateau_end, self.d_falloff_start, dev1, dev2, self.regime_mismatch_count, self.frames
            ),
        )
    }
}
