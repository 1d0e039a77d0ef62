//! Gauss–Legendre nodes and weights on [−1, 1].

use rayon::prelude::*;

/// (Pₙ(x), Pₙ₋₁(x)) by the three-term recurrence
/// (k+1) P_{k+1} = (2k+1) x P_k − k P_{k−1}, with the integer coefficients exact
/// (a precomputed table of (2k+1)/(k+1), k/(k+1) is faster but biases the weights
/// by ~10⁻¹⁴ at n ≈ 8000).
fn legendre_pair(n: usize, x: f64) -> (f64, f64) {
    let (mut p_prev, mut p) = (1.0, x);
    for k in 1..n {
        let kf = k as f64;
        let next = ((2.0 * kf + 1.0) * x * p - kf * p_prev) / (kf + 1.0);
        p_prev = p;
        p = next;
    }
    (p, p_prev)
}

/// Gauss–Legendre nodes (ascending) and weights (summing to 2) on [−1, 1].
///
/// Each root is found by Newton's method in θ (x = cos θ) on the Legendre
/// recurrence, started from θₖ = π(4k − 1)/(4n + 2) and stopped when the step is
/// below 10⁻¹² or stops shrinking (the rounding floor); the weight is
/// w = 2 sin²θ / (n (x Pₙ − Pₙ₋₁))², which avoids forming 1 − x² near the ends.
/// Cost O(n²), parallel over roots (deterministic). Nodes are accurate to about an
/// ulp and weights to a few ulps relative (≈10⁻⁹ relative for the tiny end weights
/// at n ≈ 10⁴, i.e. ~10⁻¹⁶ absolute) for n up to several thousand.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    if n == 0 {
        return (Vec::new(), Vec::new());
    }
    let half = n.div_ceil(2);
    let nf = n as f64;
    let roots: Vec<(f64, f64)> = (1..=half)
        .into_par_iter()
        .map(|k| {
            if n % 2 == 1 && k == half {
                // Middle root x = 0: P_n(0) = 0, weight from P_{n-1}(0).
                let (_, pm1) = legendre_pair(n, 0.0);
                return (0.0, 2.0 / (nf * pm1).powi(2));
            }
            let mut theta = std::f64::consts::PI * (4.0 * k as f64 - 1.0) / (4.0 * nf + 2.0);
            let mut last = f64::INFINITY;
            for _ in 0..50 {
                let (s, x) = theta.sin_cos();
                let (p, pm1) = legendre_pair(n, x);
                // d/dθ Pₙ(cos θ) = n (x Pₙ − Pₙ₋₁) / sin θ
                let step = p * s / (nf * (x * p - pm1));
                theta -= step;
                if step.abs() <= 1e-12 || step.abs() >= last {
                    break;
                }
                last = step.abs();
            }
            let (s, x) = theta.sin_cos();
            let (p, pm1) = legendre_pair(n, x);
            let d = nf * (x * p - pm1);
            (x, 2.0 * s * s / (d * d))
        })
        .collect();
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for (k, &(xk, wk)) in roots.iter().enumerate() {
        // roots[k] is the (k+1)-th largest node; the middle one (odd n) is 0.
        x[k] = -xk;
        w[k] = wk;
        x[n - 1 - k] = xk;
        w[n - 1 - k] = wk;
    }
    (x, w)
}
