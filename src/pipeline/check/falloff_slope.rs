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
                "20·R/d (a sunlit sphere's near side is R closer than its centre), or, for g > 90° where larger, (20 + 4/(π − g − R/d))·R/d (a lit crescent of width π − g − α grows as α shrinks) carried through the fit's weights"
            },
        );
        let Some((slope, d_lo, n)) = self.tail_slope() else {
            return c.not_applicable("fewer than two falloff frames to fit".into());
        };
        let r_over_d = plan.radius_m / d_lo;
        let tol = if uniform {
            (20.0 * r_over_d * r_over_d).max(1e-9)
        } else if crescent_sensitivity(plan, r_over_d).is_none() {
            return c.not_applicable(format!(
                "the lit crescent is hidden behind the limb at the tail's start (d = {d_lo:.3e} m): no power law to fit"
            ));
        } else {
            // 20·R/d at the nearest frame as before, or, where a thin crescent's term makes
            // the bound larger, that bound carried through the fit (`fitted_bound`)
            let local = |d: f64| {
                let a = plan.radius_m / d;
                (20.0 + crescent_sensitivity(plan, a).unwrap_or(f64::INFINITY)) * a
            };
            (20.0 * r_over_d).max(self.fitted_bound(local)).max(1e-9)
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

    /// The fitted tail's points (d, v): the far tail (d ≥ 10× the falloff start) if it holds
    /// two, else the whole kept tail.
    fn tail_points(&self) -> Vec<(f64, f64)> {
        let far: Vec<_> = self
            .tail
            .iter()
            .filter(|p| p.0 >= 10.0 * self.d_falloff_start)
            .copied()
            .collect();
        if far.len() >= 2 {
            far
        } else {
            self.tail.clone()
        }
    }

    /// A bound on |slope + 2| of the least-squares fit, given a bound `local(d)` on the local
    /// slope's departure |d ln v/d ln d + 2| that decreases with d. With x = ln d sorted, the
    /// fitted slope is Σ cᵢ yᵢ, cᵢ = (xᵢ − x̄)/Sxx, so (Σ cᵢ = 0, Σ cᵢ xᵢ = 1) it equals
    /// ∫ y′(ξ) K(ξ) dξ with K = Σ_{xᵢ > ξ} cᵢ ≥ 0 on [x₀, x_last] and ∫ K = 1: a weighted mean
    /// of the local slopes, whose departure is at most Σⱼ Kⱼ·local(dⱼ)·(xⱼ₊₁ − xⱼ).
    fn fitted_bound(&self, local: impl Fn(f64) -> f64) -> f64 {
        let mut pts = self.tail_points();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let n = pts.len() as f64;
        let xs: Vec<f64> = pts.iter().map(|p| p.0.ln()).collect();
        let mx = xs.iter().sum::<f64>() / n;
        let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
        let spread = sxx > 0.0; // false for a NaN
        if !spread {
            return f64::INFINITY;
        }
        // K on (x_j, x_{j+1}) = Σ_{i > j} c_i, accumulated from the far end
        let mut k = 0.0;
        let mut bound = 0.0;
        for j in (0..xs.len().saturating_sub(1)).rev() {
            k += (xs[j + 1] - mx) / sxx;
            bound += k.max(0.0) * local(pts[j].0) * (xs[j + 1] - xs[j]);
        }
        bound
    }

    /// Least-squares slope of ln v against ln d over the far falloff tail.
    fn tail_slope(&self) -> Option<(f64, f64, usize)> {
        let pts = self.tail_points();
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

/// The lit crescent's share of the local slope's departure from −2, per unit α = R/d, at the
/// tail's start: 4/(β − α) for a phase g = π − β > 90°, 0 below; None where the crescent is
/// hidden (β ≤ α).
///
/// Past g = 90° the far-field lit part is the crescent between the limb (angular radius
/// π/2 − α about the sub-camera point) and the terminator (π/2 about the antisolar point, β
/// away): its width across the azimuth ω is w(ω) = β cos ω − α, and the flux goes as
/// ∫ w^p dω with p = 3 for Lambert (μ₀ and μ both grow across it) and p = 2 for the ratio laws
/// (μ₀/(μ₀ + μ) of order one). So d ln E/d ln d = −2 + p·α·∫w^{p−1}/∫w^p, and
/// ∫w^{p−1}/∫w^p ≤ 1.18/(β − α) for p = 2, 3 (from (π/2)/(4/3) at α ≪ β to 7/6 at α → β): the
/// departure is at most 3.6·α/(β − α) (Lambert), 4 rounds it up. mpmath (the whole-disk
/// integral of tests/mpmath/direct_path.py) at g = 179.9°, α = 9.9e-6: local slope −1.97998,
/// 3.53·α/(β − α) = 0.0201. The least-squares slope is a positively weighted mean of the
/// local slopes over the tail, so the departure at its nearest frame bounds it; below 90° the
/// crescent is wide (β ≥ π/2: 4/β < 2.6, inside the 20).
fn crescent_sensitivity(plan: &crate::config::Plan, alpha: f64) -> Option<f64> {
    let Some(sun) = plan.sun.as_ref() else {
        return Some(0.0);
    };
    let g = sun.phase_angle_deg;
    let past_half = g > 90.0; // false for a NaN
    if !past_half {
        return Some(0.0);
    }
    // β = π − g from 180° − g (exact in degrees), as the sun's direction has it
    let beta = (180.0 - g).to_radians();
    (beta > alpha).then(|| 4.0 / (beta - alpha))
}
