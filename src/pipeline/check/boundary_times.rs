//! The check `boundary-times`: when the trajectory reaches the regime boundaries, against the
//! radial Kepler time of flight (ballistic: a verification) or the inverted linear law (an
//! identity).

use super::{CheckKind, CheckResult, Checker, FailingFrame};
use crate::camera::regime::Regime;
use crate::pipeline::boundaries;

impl<'a> Checker<'a> {
    pub(super) fn boundary_time_check(&self) -> CheckResult {
        let plan = self.plan;
        let b = self.boundaries();
        let ballistic = matches!(
            plan.trajectory,
            crate::trajectory::TrajectoryPlan::Ballistic { .. }
        );
        let (kind, reference) = if ballistic {
            (
                CheckKind::Verification,
                "the radial Kepler time of flight in closed form (elliptic, parabolic or hyperbolic by the energy), independent of the Dormand–Prince integration the times were found on",
            )
        } else {
            (
                CheckKind::Identity,
                "d(t) = d₀ + v·t at the time t = (d − d₀)/v: the same closed form inverted",
            )
        };
        let tol = 1e-12;
        let c = CheckResult::new(
            "boundary-times",
            kind,
            "the times at which the trajectory reaches the plateau end and the falloff start",
            reference,
            "1e-12 relative",
        );
        let pts: Vec<(&str, boundaries::BoundaryPoint)> = [
            ("plateau end", b.plateau_end),
            ("falloff start", b.falloff_start),
        ]
        .into_iter()
        .filter_map(|(n, p)| p.map(|p| (n, p)))
        .collect();
        if pts.is_empty() {
            return c.not_applicable(
                "the frames reach neither the plateau end nor the falloff start".into(),
            );
        }
        let mut worst: f64 = 0.0;
        let mut failing_frames = Vec::new();
        let mut parts = Vec::new();
        for (name, p) in pts {
            let (reference, got) = if ballistic {
                match boundaries::kepler_time(plan, p.distance_m) {
                    Some(t) => (t, p.time_s),
                    None => continue,
                }
            } else {
                (
                    p.distance_m,
                    boundaries::distance_at(plan, p.time_s).unwrap_or(f64::NAN),
                )
            };
            let rel = ((got - reference) / reference).abs();
            worst = worst.max(rel);
            parts.push(format!(
                "{name} t = {:.15e} s ({:.1e} relative)",
                p.time_s, rel
            ));
            if rel.is_nan() || rel > tol {
                failing_frames.push(FailingFrame {
                    frame: None,
                    time_s: p.time_s,
                    distance_m: p.distance_m,
                    regime: Regime::Transition,
                    value: got,
                    reference,
                    allowance: tol * reference.abs(),
                });
            }
        }
        let failed = !failing_frames.is_empty();
        CheckResult {
            measured: worst,
            tolerance: tol,
            failing_frames,
            ..c
        }
        .verdict(failed, parts.join("; "))
    }
}
