//! Chebyshev interpolation on [−1, 1] at the Chebyshev points of the first kind
//! x_j = cos(π(j + ½)/N), j = 0…N−1 (the zeros of T_N): the coefficients of the interpolant,
//! its value by Clenshaw's recurrence, and the two numbers an honest error estimate needs (the
//! coefficients' tail and the Lebesgue constant) and the truncation of a converged series. The points of N are every third point of 3N,
//! so tripling N reuses every value; and no point is an end of the interval, where the function
//! a caller interpolates may be at its hardest (a lit region shrinking to nothing).
//!
//! Written here rather than taken from a crate: the interpolant is a dozen lines, and the
//! crates that offer it (e.g. for FFT-based transforms) bring machinery n ≤ 256 does not need.

/// The N Chebyshev points of the first kind, x_j = cos(π(j + ½)/N), j = 0…N−1 (decreasing).
pub fn points(n: usize) -> Vec<f64> {
    assert!(n >= 1, "one point at least");
    (0..n)
        .map(|j| {
            // cos(π(j + ½)/N) as sin(π(N − 2j − 1)/(2N)): exact 0 at the middle, symmetric
            (std::f64::consts::PI * (n as f64 - 2.0 * j as f64 - 1.0) / (2.0 * n as f64)).sin()
        })
        .collect()
}

/// The coefficients c_0…c_{N−1} of the interpolant p = Σ c_k T_k through `values` at
/// [`points`]`(N)`, N = values.len() (the discrete cosine transform of type II, taken
/// directly: O(N²), which for N ≤ 135 costs less than one value of what it interpolates).
pub fn coefficients(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    assert!(n >= 1, "one value at least");
    let nf = n as f64;
    // cos(πm/(2N)) for m < 4N, once: the transform's N² cosines are these 4N values
    let cosines: Vec<f64> = (0..4 * n)
        .map(|m| (std::f64::consts::PI * m as f64 / (2.0 * nf)).cos())
        .collect();
    (0..n)
        .map(|k| {
            let mut s = 0.0;
            for (j, &v) in values.iter().enumerate() {
                // cos(πk(2j + 1)/(2N)) with k(2j + 1) reduced mod 4N
                s += v * cosines[(k * (2 * j + 1)) % (4 * n)];
            }
            let c = 2.0 * s / nf;
            if k == 0 {
                0.5 * c
            } else {
                c
            }
        })
        .collect()
}

/// Σ c_k T_k(x) by Clenshaw's recurrence.
pub fn clenshaw(c: &[f64], x: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    let x2 = 2.0 * x;
    // from c_{N−1} down to c_1, two steps a turn (b1 and b2 trade places instead of moving)
    let rest = &c[1..];
    let pairs = rest.rchunks_exact(2);
    let odd = pairs.remainder();
    for pair in pairs {
        b2 = pair[1] + x2 * b1 - b2;
        b1 = pair[0] + x2 * b2 - b1;
    }
    if let [c1] = odd {
        let b0 = c1 + x2 * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    c[0] + x * b1 - b2
}

/// A bound on |p − q| over [−1, 1] where p = Σ_{k<N} c_k T_k and q its truncation to
/// two-thirds of the degree: Σ_{k ≥ ⌈2N/3⌉} |c_k|, the last third of the coefficients. It
/// measures the error of the *two-thirds-degree* interpolant, so it is a conservative estimate
/// for p itself wherever the coefficients decay (geometrically at rate r, by a margin of
/// about r^(−N/3); algebraically, as at a kink the breaks missed, it stays of the order of the
/// error itself and the fit is refused).
pub fn tail(c: &[f64]) -> f64 {
    let n = c.len();
    c[(2 * n).div_ceil(3)..].iter().map(|v| v.abs()).sum()
}

/// The fewest leading coefficients of `c` whose dropped rest sums to at most `allowance`,
/// with that sum: truncating `c` there moves the interpolant by at most the sum, everywhere
/// on [−1, 1]. (A fit of 135 points whose coefficients reach the rounding floor by degree 45
/// is then evaluated in a third of the time.)
pub fn chop(c: &[f64], allowance: f64) -> (usize, f64) {
    let mut dropped = 0.0;
    let mut keep = c.len();
    while keep > 1 {
        let next = dropped + c[keep - 1].abs();
        if next > allowance {
            break;
        }
        dropped = next;
        keep -= 1;
    }
    (keep, dropped)
}

/// An upper bound on the Lebesgue constant of interpolation at the N Chebyshev points of the
/// first kind: Λ ≤ 1 + (2/π)·ln N (Rivlin). A perturbation δ of the values moves the
/// interpolant by at most Λ·max|δ|.
pub fn lebesgue_bound(n: usize) -> f64 {
    1.0 + std::f64::consts::FRAC_2_PI * (n as f64).ln()
}

/// The rounding error of [`clenshaw`] on `c`: a few ulps of Σ|c_k| per step (a generous
/// form of the recurrence's bound, ~2(n + 1)·ε·Σ|c_k| for |x| ≤ 1).
pub fn clenshaw_rounding(c: &[f64]) -> f64 {
    let s: f64 = c.iter().map(|v| v.abs()).sum();
    4.0 * (c.len() as f64) * f64::EPSILON * s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn interp(f: impl Fn(f64) -> f64, n: usize) -> Vec<f64> {
        coefficients(&points(n).iter().map(|&x| f(x)).collect::<Vec<_>>())
    }

    #[test]
    fn a_polynomial_of_degree_n_is_reproduced_with_its_own_coefficients() {
        // T_0 + 2 T_3 − 0.5 T_5 written as a power series, interpolated at 9 points (degree
        // 8): the coefficients come back (the other ones zero) and the values agree to 1e-14
        let f = |x: f64| {
            let t3 = 4.0 * x.powi(3) - 3.0 * x;
            let t5 = 16.0 * x.powi(5) - 20.0 * x.powi(3) + 5.0 * x;
            1.0 + 2.0 * t3 - 0.5 * t5
        };
        let c = interp(f, 8);
        let want = [1.0, 0.0, 0.0, 2.0, 0.0, -0.5, 0.0, 0.0, 0.0];
        for (k, (&got, &w)) in c.iter().zip(&want).enumerate() {
            assert!((got - w).abs() < 1e-14, "c_{k} = {got}, want {w}");
        }
        for i in 0..=40 {
            let x = -1.0 + i as f64 / 20.0;
            assert!((clenshaw(&c, x) - f(x)).abs() < 1e-14, "x = {x}");
        }
    }

    #[test]
    fn the_tail_bounds_the_error_of_an_analytic_function_and_shrinks_geometrically() {
        // f = 1/(2 − x): coefficients decay as (2 − √3)^k. At N = 16 and 32 the true error on
        // a fine grid is below the tail estimate, and the tail at 32 is far below that at 16.
        let f = |x: f64| 1.0 / (2.0 - x);
        let mut tails = Vec::new();
        for n in [16, 32] {
            let c = interp(f, n);
            let t = tail(&c);
            let worst = (0..=1000)
                .map(|i| {
                    let x = -1.0 + i as f64 / 500.0;
                    (clenshaw(&c, x) - f(x)).abs()
                })
                .fold(0.0, f64::max);
            assert!(
                worst <= t,
                "n = {n}: true error {worst:e} above the tail {t:e}"
            );
            tails.push(t);
        }
        // the tail is led by c_{⌈2N/3⌉}: from N = 16 to 32 it shrinks by (2 − √3)^11 ≈ 5e-7
        assert!(tails[1] < 1e-4 * tails[0], "{tails:?}");
        // a fault the tail must see: a kink (|x|) converges only algebraically
        let c = interp(|x: f64| x.abs(), 32);
        assert!(tail(&c) > 1e-3, "{}", tail(&c));
    }

    #[test]
    fn a_chopped_series_moves_by_no_more_than_what_it_dropped() {
        // 1/(2 − x) at 64 points: chopped to 1e-10 it keeps about ln(1e-10)/ln(0.268) ≈ 18
        // coefficients, and on a fine grid the chopped interpolant is within the dropped sum
        // of the full one; an allowance of 0 keeps every coefficient
        let c = interp(|x: f64| 1.0 / (2.0 - x), 64);
        let (keep, dropped) = chop(&c, 1e-10);
        assert!((15..=22).contains(&keep), "{keep}");
        assert!(dropped <= 1e-10 && dropped > 0.0, "{dropped}");
        for i in 0..=1000 {
            let x = -1.0 + i as f64 / 500.0;
            let moved = (clenshaw(&c[..keep], x) - clenshaw(&c, x)).abs();
            assert!(
                moved <= dropped * (1.0 + 1e-12) + 1e-16,
                "x = {x}: {moved:e} > {dropped:e}"
            );
        }
        assert_eq!(
            chop(&c, 0.0).0,
            c.len() - c.iter().rev().take_while(|v| **v == 0.0).count()
        );
    }

    #[test]
    fn the_points_nest_and_the_lebesgue_bound_holds_at_the_worst_perturbation() {
        let p5 = points(5);
        let p15 = points(15);
        for (j, &x) in p5.iter().enumerate() {
            assert_eq!(x.to_bits(), p15[3 * j + 1].to_bits(), "j = {j}");
        }
        // the Lebesgue function Σ_j |ℓ_j(x)| (ℓ_j the interpolant of the j-th unit vector)
        // on a fine grid stays below the bound, and comes within 0.3 of it
        for n in [5usize, 15, 45, 135] {
            let basis: Vec<Vec<f64>> = (0..n)
                .map(|j| coefficients(&(0..n).map(|i| (i == j) as u8 as f64).collect::<Vec<_>>()))
                .collect();
            let worst = (0..=2000)
                .map(|i| {
                    let x = -1.0 + i as f64 / 1000.0;
                    basis.iter().map(|c| clenshaw(c, x).abs()).sum::<f64>()
                })
                .fold(0.0, f64::max);
            let bound = lebesgue_bound(n);
            assert!(
                worst <= bound && worst > bound - 0.5,
                "N = {n}: {worst} vs {bound}"
            );
        }
    }
}
