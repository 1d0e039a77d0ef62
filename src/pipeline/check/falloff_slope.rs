//! The check `falloff-slope`: the far falloff's least-squares log-log slope tends to −2 (a
//! physical property, not a verification), with the fit over the kept tail.

use super::{CheckKind, CheckResult, Checker};

impl<'a> Checker<'a> {
    pub(super) fn slope_check(&self) -> CheckResult {
        let plan = self.plan;
        let uniform = plan.surface.uniform_radiance().is_some();
        let c = CheckResult::new(
            "falloff-slope",
            CheckKind::Property,
            "the far falloff's least-squares log-log slope tends to −2",
            "−2",
            if uniform {
                "20·(R/d)² (the corrections of film-area and solid-angle weighting)"
            } else {
                "20·R/d (a sunlit sphere's near side is R closer than its centre)"
            },
        );
        let Some((slope, d_lo, n)) = self.tail_slope() else {
            return c.not_applicable("fewer than two falloff frames to fit".into());
        };
        let r_over_d = plan.radius_m / d_lo;
        let tol = if uniform {
            (20.0 * r_over_d * r_over_d).max(1e-9)
        } else {
            (20.0 * r_over_d).max(1e-9)
        };
        CheckResult {
            frames_checked: n as u64,
            measured: slope,
            tolerance: tol,
            ..c
        }
        .verdict(
            (slope + 2.0).is_nan() || (slope + 2.0).abs() > tol,
            format!(
                "log-log slope {slope:.12} fitted over {n} far-falloff frames from d = {d_lo:.3e} m (allowed |slope + 2| ≤ {tol:.1e})"
            ),
        )
    }

    /// Least-squares slope of ln v against ln d over the far falloff tail.
    fn tail_slope(&self) -> Option<(f64, f64, usize)> {
        let far: Vec<_> = self
            .tail
            .iter()
            .filter(|p| p.0 >= 10.0 * self.d_falloff_start)
            .copied()
            .collect();
        let pts = if far.len() >= 2 {
            far
        } else {
            self.tail.clone()
        };
        if pts.len() < 2 {
            return None;
        }
        let n = pts.len() as f64;
        let (mx, my) = pts
            .iter()
            .fold((0.0, 0.0), |a, p| (a.0 + p.0.ln() / n, a.1 + p.1.ln() / n));
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for p in &pts {
            let dx = p.0.ln() - mx;
            sxy += dx * (p.1.ln() - my);
            sxx += dx * dx;
        }
        if sxx <= 0.0 {
            return None;
        }
        let d_lo = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        Some((sxy / sxx, d_lo, pts.len()))
    }
}
