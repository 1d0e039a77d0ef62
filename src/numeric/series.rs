//! Differences that cancel for small arguments, summed as series there: `x − sin x` and
//! `sinh x − x` (the radial Kepler problem's time of flight; the ballistic trajectory and the
//! check's closed-form boundary times both use them).

/// The odd series x³/3! ∓ x⁵/5! + … for |x| < 0.5 (terms past the tenth are below an ulp);
/// `sign` = −1 for `x − sin x`, +1 for `sinh x − x`.
fn odd_series(x: f64, sign: f64) -> f64 {
    let x2 = x * x;
    let mut term = x * x2 / 6.0;
    let mut sum = term;
    for n in 2..=10 {
        let n = f64::from(n);
        term *= sign * x2 / ((2.0 * n) * (2.0 * n + 1.0));
        sum += term;
    }
    sum
}

/// `x − sin x` without cancellation.
pub fn x_minus_sin(x: f64) -> f64 {
    if x.abs() < 0.5 {
        odd_series(x, -1.0)
    } else {
        x - x.sin()
    }
}

/// `sinh x − x` without cancellation.
pub fn sinh_minus_x(x: f64) -> f64 {
    if x.abs() < 0.5 {
        odd_series(x, 1.0)
    } else {
        x.sinh() - x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_arguments_keep_their_digits_and_the_branches_meet() {
        // x − sin x ≈ x³/6 for tiny x, where the direct form would give 0
        for f in [x_minus_sin, sinh_minus_x] {
            assert!((f(1e-8) / (1e-24 / 6.0) - 1.0).abs() < 1e-15);
        }
        // the series and the direct forms agree where they meet
        for x in [0.499_999_999, -0.499_999_999] {
            assert!((odd_series(x, -1.0) / (x - x.sin()) - 1.0).abs() < 1e-13);
            assert!((odd_series(x, 1.0) / (x.sinh() - x) - 1.0).abs() < 1e-13);
        }
    }
}
