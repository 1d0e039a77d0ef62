//! Motion blur: the pixel value averaged over the exposure along the trajectory,
//! L̄_blur(t) = (1/T)∫ L̄(d(s)) ds over [t − T/2, t + T/2].
//!
//! L̄ is smooth inside a regime but only continuous (with kinks in its derivatives) where the
//! outline crosses the pixel's edge or corner, so the time interval is first split where d(s)
//! crosses those distances ([`crossing_times`]); each piece is integrated by adaptive
//! Gauss–Legendre (20 points against 10, bisection until they agree to the tolerance).

use super::special::gl_rule;

/// The mean of a function over an interval and an estimate of its error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mean {
    /// The mean.
    pub value: f64,
    /// |Q₂₀ − Q₁₀| summed over the accepted panels (an upper estimate of the error of Q₂₀).
    pub error: f64,
    /// Evaluations of the integrand.
    pub evaluations: usize,
}

fn gl(f: &mut dyn FnMut(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let (x, w) = gl_rule(n);
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut s = 0.0;
    for (xi, wi) in x.iter().zip(w) {
        s += wi * f(c + h * xi);
    }
    s * h
}

fn adaptive(
    f: &mut dyn FnMut(f64) -> f64,
    a: f64,
    b: f64,
    abs_tol: f64,
    depth: u32,
    out: &mut Mean,
) -> f64 {
    let q20 = gl(f, a, b, 20);
    let q10 = gl(f, a, b, 10);
    out.evaluations += 30;
    let err = (q20 - q10).abs();
    if err <= abs_tol || depth >= 40 || (b - a) <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
        out.error += err;
        return q20;
    }
    let m = 0.5 * (a + b);
    adaptive(f, a, m, 0.5 * abs_tol, depth + 1, out)
        + adaptive(f, m, b, 0.5 * abs_tol, depth + 1, out)
}

/// The mean of `value_at(time)` over [t0, t1], split at `splits` (times inside the interval
/// where the integrand is not smooth; others are ignored), to relative tolerance `rel_tol`
/// of the mean's magnitude (estimated from a first pass). t0 = t1 gives value_at(t0).
pub fn mean_over<F: FnMut(f64) -> f64>(
    mut value_at: F,
    t0: f64,
    t1: f64,
    splits: &[f64],
    rel_tol: f64,
) -> Mean {
    let mut out = Mean {
        value: 0.0,
        error: 0.0,
        evaluations: 0,
    };
    if t1 <= t0 {
        out.value = value_at(t0);
        out.evaluations = 1;
        return out;
    }
    let mut cuts: Vec<f64> = vec![t0];
    let mut inner: Vec<f64> = splits
        .iter()
        .copied()
        .filter(|&s| s > t0 && s < t1)
        .collect();
    inner.sort_by(f64::total_cmp);
    cuts.extend(inner);
    cuts.push(t1);
    // A first pass for the scale of the integral, then the adaptive pass per piece.
    let f: &mut dyn FnMut(f64) -> f64 = &mut value_at;
    let scale: f64 = cuts.windows(2).map(|w| gl(f, w[0], w[1], 10).abs()).sum();
    let abs_tol = (rel_tol * scale).max(f64::MIN_POSITIVE);
    let mut total = 0.0;
    for w in cuts.windows(2) {
        let share = abs_tol * (w[1] - w[0]) / (t1 - t0);
        total += adaptive(f, w[0], w[1], share, 0, &mut out);
    }
    let len = t1 - t0;
    out.value = total / len;
    out.error /= len;
    out.evaluations += 10 * (cuts.len() - 1);
    out
}

/// The times in [t0, t1] where `distance_at(time)` crosses one of `distances`: found as sign
/// changes of d(s) − d_b on 64 equal steps, each refined by bisection to the last bit.
pub fn crossing_times<D: FnMut(f64) -> f64>(
    mut distance_at: D,
    t0: f64,
    t1: f64,
    distances: &[f64],
) -> Vec<f64> {
    const STEPS: usize = 64;
    let mut out = Vec::new();
    if t1 <= t0 {
        return out;
    }
    let ts: Vec<f64> = (0..=STEPS)
        .map(|i| t0 + (t1 - t0) * i as f64 / STEPS as f64)
        .collect();
    let ds: Vec<f64> = ts.iter().map(|&t| distance_at(t)).collect();
    for &db in distances {
        for i in 0..=STEPS {
            if ds[i] == db {
                out.push(ts[i]);
            }
        }
        for i in 0..STEPS {
            let (ga, gb) = (ds[i] - db, ds[i + 1] - db);
            if ga * gb >= 0.0 {
                continue; // no strict sign change (an exact hit is recorded above)
            }
            let (mut a, mut b) = (ts[i], ts[i + 1]);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if m <= a || m >= b {
                    break;
                }
                if (distance_at(m) - db).signum() == ga.signum() {
                    a = m;
                } else {
                    b = m;
                }
            }
            out.push(0.5 * (a + b));
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// Closed form for uniform linear motion at speed v in the falloff with the irradiance
/// weighting (L̄ = K/d²): the blurred value is L̄(d)·d²/((d − vT/2)(d + vT/2)).
pub fn inverse_square_blur_factor(distance_m: f64, speed_m_s: f64, exposure_s: f64) -> f64 {
    let h = 0.5 * speed_m_s * exposure_s;
    distance_m / (distance_m - h) * (distance_m / (distance_m + h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn falloff_blur_matches_the_mean_of_one_over_d_squared() {
        for &(d, v, t) in &[(1e7, 2400.0, 1e-3), (2e6, 2.4e5, 1.0), (3e6, 1e6, 2.0)] {
            let k = 7.5;
            let m = mean_over(|s| k / (d + v * s).powi(2), -0.5 * t, 0.5 * t, &[], 1e-14);
            let exact = k / (d * d) * inverse_square_blur_factor(d, v, t);
            assert!(
                (m.value / exact - 1.0).abs() < 1e-13,
                "{} vs {exact}",
                m.value
            );
        }
    }

    #[test]
    fn crossings_split_a_kinked_integrand() {
        // max(1, (d_b/d)²): flat, then 1/d², kink at d = d_b. Exact mean by hand.
        let (d0, v, db) = (1.0, 1.0, 1.3);
        let f = |s: f64| {
            let d = d0 + v * s;
            if d <= db {
                1.0
            } else {
                (db / d).powi(2)
            }
        };
        let splits = crossing_times(|s| d0 + v * s, 0.0, 1.0, &[db]);
        assert_eq!(splits.len(), 1);
        assert!((splits[0] - 0.3).abs() < 1e-15);
        let m = mean_over(f, 0.0, 1.0, &splits, 1e-14);
        // ∫₀^0.3 1 ds + ∫_{1.3}^{2} 1.69/d² dd = 0.3 + 1.69·(1/1.3 − 1/2)
        let exact = 0.3 + 1.69 * (1.0 / 1.3 - 0.5);
        assert!((m.value - exact).abs() < 1e-14, "{} vs {exact}", m.value);
    }
}
