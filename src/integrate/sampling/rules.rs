//! Deterministic rules: the n×n midpoint and Gauss–Legendre product rules, with a coarser
//! rule's difference as the error.

use super::{chunked_totals, Rect, SampleEstimate, Sampler};
use crate::numeric::gauss_legendre::gauss_legendre;
use crate::numeric::sum::Neumaier;

/// A 1-D rule mapped onto one side of the rectangle: nodes and weights summing to 1.
pub(super) struct Rule1d {
    x: Vec<f64>,
    w: Vec<f64>,
}

/// The n-point rule of `kind` mapped onto [x0, x1] and onto [y0, y1] (the
/// Gauss–Legendre nodes are computed once for both).
pub(super) fn rules_for(kind: Sampler, n: usize, rect: Rect) -> (Rule1d, Rule1d) {
    let (t, w): (Vec<f64>, Vec<f64>) = match kind {
        Sampler::GaussLegendre => gauss_legendre(n),
        _ => {
            let nf = n as f64;
            (
                (0..n).map(|i| (2.0 * i as f64 + 1.0) / nf - 1.0).collect(),
                vec![2.0 / nf; n],
            )
        }
    };
    let map = |a: f64, b: f64| {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        Rule1d {
            x: t.iter().map(|&t| c + h * t).collect(),
            w: w.iter().map(|&w| 0.5 * w).collect(),
        }
    };
    (map(rect.x0, rect.x1), map(rect.y0, rect.y1))
}

/// n×n product rule: Σᵢ Σⱼ wᵢ wⱼ f(xᵢ, yⱼ).
pub(super) fn product_rule_mean<F: Fn(f64, f64) -> f64 + Sync>(
    f: &F,
    rect: Rect,
    kind: Sampler,
    n: usize,
) -> f64 {
    let (rx, ry) = rules_for(kind, n, rect);
    let nn = n as u64;
    let mut mean = 0.0;
    chunked_totals(
        1,
        nn * nn,
        |_, _, start, end| {
            let mut acc = Neumaier::default();
            let mut k = start;
            while k < end {
                let i = (k / nn) as usize;
                let j0 = (k % nn) as usize;
                let j1 = n.min(j0 + (end - k) as usize);
                let xi = rx.x[i];
                let mut row = Neumaier::default();
                for j in j0..j1 {
                    row.add(ry.w[j] * f(xi, ry.x[j]));
                }
                acc.add(rx.w[i] * row.sum);
                acc.add(rx.w[i] * row.comp);
                k += (j1 - j0) as u64;
            }
            acc
        },
        |_, total| mean = total.total(),
    );
    mean
}

pub(super) fn product_rule_estimate<F: Fn(f64, f64) -> f64 + Sync>(
    f: &F,
    rect: Rect,
    kind: Sampler,
    samples: u64,
) -> SampleEstimate {
    let n = (isqrt(samples).max(1)) as usize;
    let fine = product_rule_mean(f, rect, kind, n);
    let m = n.div_ceil(2);
    let (std_error, evaluations) = if m < n {
        let coarse = product_rule_mean(f, rect, kind, m);
        ((fine - coarse).abs(), (n * n + m * m) as u64)
    } else {
        (f64::INFINITY, (n * n) as u64)
    };
    SampleEstimate {
        mean: fine,
        std_error,
        samples: evaluations,
        replicas: 1,
    }
}

/// ⌊√n⌋ exactly.
pub(super) fn isqrt(n: u64) -> u64 {
    let mut r = (n as f64).sqrt() as u64;
    while r.checked_mul(r).is_none_or(|sq| sq > n) {
        r -= 1;
    }
    while (r + 1).checked_mul(r + 1).is_some_and(|sq| sq <= n) {
        r += 1;
    }
    r
}
