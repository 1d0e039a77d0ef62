//! Special functions the sensor needs and the standard library lacks (`f64::erf` is unstable):
//! erf/erfc, the normal CDF, Bessel J₀ and J₁, ln k!, and Gauss–Legendre rules. Each is
//! accurate to a few ulps over the range used here; the tests pin them against mpmath values.

use std::f64::consts::{FRAC_2_SQRT_PI, PI, SQRT_2};
use std::sync::OnceLock;

/// erf(x) and erfc(x) together.
///
/// |x| < 2.5: erf x = (2/√π)·x·e^{−x²}·Σ (2x²)ⁿ / (1·3·…·(2n+1)), a series of positive terms
/// (no cancellation). |x| ≥ 2.5: erfc x = e^{−x²}/√π · 1/(x + ½/(x + 1/(x + 3/2/(x + …)))),
/// the Laplace continued fraction by the modified Lentz method.
fn erf_erfc(x: f64) -> (f64, f64) {
    if x.is_nan() {
        return (f64::NAN, f64::NAN);
    }
    let ax = x.abs();
    if ax < 2.5 {
        let x2 = ax * ax;
        let mut term = ax;
        let mut sum = ax;
        let mut n = 0.0;
        loop {
            n += 1.0;
            term *= 2.0 * x2 / (2.0 * n + 1.0);
            sum += term;
            if term <= sum * 1e-17 {
                break;
            }
        }
        let e = FRAC_2_SQRT_PI * (-x2).exp() * sum;
        let (e, c) = (e, 1.0 - e);
        if x < 0.0 {
            (-e, 2.0 - c)
        } else {
            (e, c)
        }
    } else {
        if ax > 27.3 {
            // erfc(27.3) < 1e-325: zero in f64.
            return if x > 0.0 { (1.0, 0.0) } else { (-1.0, 2.0) };
        }
        // f = x + a1/(x + a2/(x + …)), a_n = n/2.
        let tiny = 1e-300;
        let mut f = ax;
        let mut c = ax;
        let mut d = 0.0;
        for n in 1..500 {
            let a = n as f64 * 0.5;
            d = ax + a * d;
            if d.abs() < tiny {
                d = tiny;
            }
            c = ax + a / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = c * d;
            f *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        let ec = (-ax * ax).exp() / (f * PI.sqrt());
        if x > 0.0 {
            (1.0 - ec, ec)
        } else {
            (ec - 1.0, 2.0 - ec)
        }
    }
}

/// The error function.
pub fn erf(x: f64) -> f64 {
    erf_erfc(x).0
}

/// The complementary error function 1 − erf x, accurate in the tail (x ≥ 2.5).
pub fn erfc(x: f64) -> f64 {
    erf_erfc(x).1
}

/// Standard normal CDF Φ(z) = ½ erfc(−z/√2).
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / SQRT_2)
}

/// Standard normal upper tail Q(z) = 1 − Φ(z) = ½ erfc(z/√2).
pub fn normal_sf(z: f64) -> f64 {
    0.5 * erfc(z / SQRT_2)
}

/// Standard normal density φ(z).
pub fn normal_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * PI).sqrt()
}

/// Bessel function of the first kind Jₙ(x), n = 0 or 1, x ≥ 0.
///
/// x ≤ 25: Bessel's integral Jₙ(x) = (1/2π)∫₀^{2π} cos(nτ − x sin τ) dτ by the trapezoid rule
/// with 96 points, which for a periodic analytic integrand errs by about J₉₆₋ₙ(x) < 1e-40.
/// x > 25: Hankel's asymptotic expansion, summed until the terms stop decreasing or fall below
/// 1e-17 (at x = 25 the smallest term is ~e^{−2x}); the phase is applied as
/// cos x·cos φ + sin x·sin φ so that no rounding of x − φ enters.
pub fn bessel_j(n: u32, x: f64) -> f64 {
    debug_assert!(n <= 1);
    let x = x.abs();
    let nf = n as f64;
    if x <= 25.0 {
        const M: usize = 96;
        let mut s = 0.0;
        for k in 0..M {
            let tau = 2.0 * PI * k as f64 / M as f64;
            s += (nf * tau - x * tau.sin()).cos();
        }
        return s / M as f64;
    }
    let mu = 4.0 * nf * nf;
    // P = Σ (−1)^k a_{2k}/x^{2k}, Q = Σ (−1)^k a_{2k+1}/x^{2k+1},
    // a_k = (μ−1²)(μ−3²)…(μ−(2k−1)²)/(k!·8^k).
    let mut p = 1.0;
    let mut q = 0.0;
    let mut term = 1.0;
    let mut last = f64::INFINITY;
    for k in 1..200 {
        let kf = k as f64;
        let odd = 2.0 * kf - 1.0;
        term *= (mu - odd * odd) / (kf * 8.0 * x);
        if term.abs() >= last || term.abs() < 1e-17 {
            break;
        }
        last = term.abs();
        match k % 4 {
            1 => q += term,
            2 => p -= term,
            3 => q -= term,
            _ => p += term,
        }
    }
    // χ = x − (2n+1)π/4: cos χ = cos x cos φ + sin x sin φ, sin χ = sin x cos φ − cos x sin φ.
    let phi = (2.0 * nf + 1.0) * PI / 4.0;
    let (sx, cx) = x.sin_cos();
    let (sp, cp) = phi.sin_cos();
    let cos_chi = cx * cp + sx * sp;
    let sin_chi = sx * cp - cx * sp;
    (2.0 / (PI * x)).sqrt() * (p * cos_chi - q * sin_chi)
}

/// ⌊x⌋, bit for bit `f64::floor` (a unit test compares them): through an integer conversion
/// below 2⁵², where every f64 of a fraction is. Without SSE4.1 (the build's baseline x86-64
/// target) `f64::floor` is a call into the runtime's software floor; the draws' floors (the
/// PTRS candidate, the ADC) take it once or twice a pixel.
///
/// The integer nearest x is (x + c) − c with c = ±2⁵² of x's sign: x + c lies where the f64s
/// are the integers, so the sum rounds x to its nearest integer and the difference is exact.
/// One less where that is above x; the sign of a zero kept (⌊−0⌋ = −0). Two additions where
/// `x as i64` took a conversion and the five instructions of its saturation and NaN checks,
/// which the compiler keeps although |x| < 2⁵² rules both out.
#[inline]
pub fn floor(x: f64) -> f64 {
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    if x.abs() < TWO_52 {
        let c = TWO_52.copysign(x);
        let nearest = (x + c) - c;
        if nearest > x {
            nearest - 1.0
        } else {
            nearest.copysign(x)
        }
    } else {
        x.floor()
    }
}

/// min(a, b) for a `b` that is a positive number (a plan's full well or full scale): the value
/// `a.min(b)` gives for every `a` (a NaN `a` gives `b` either way; a tie is one value, no
/// signed zero), as one `minsd`, where `f64::min`'s handling of a NaN in either argument
/// costs five instructions more.
#[inline]
pub fn min_positive(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// ln k! for k ≥ 0 (k an integer-valued f64): a table of ln of exactly rounded products below
/// 30, Stirling's series with four correction terms above (truncation < 5e-17 at k = 30).
pub fn ln_factorial(k: f64) -> f64 {
    static TABLE: OnceLock<[f64; 30]> = OnceLock::new();
    let t = TABLE.get_or_init(|| {
        let mut t = [0.0; 30];
        let mut p = 1.0f64;
        for (i, v) in t.iter_mut().enumerate().skip(1) {
            p *= i as f64;
            *v = p.ln();
        }
        t
    });
    if k < 30.0 {
        return t[k as usize];
    }
    k * k.ln() - k + 0.5 * (2.0 * PI * k).ln() + stirling_correction(k)
}

/// ln k! − (k ln k − k + ½ ln 2πk) = 1/(12k) − 1/(360k³) + 1/(1260k⁵) − 1/(1680k⁷), k ≥ 30.
pub fn stirling_correction(k: f64) -> f64 {
    let r = 1.0 / k;
    let r2 = r * r;
    r * (1.0 / 12.0 - r2 * (1.0 / 360.0 - r2 * (1.0 / 1260.0 - r2 / 1680.0)))
}

/// (1 + x)·ln(1 + x) − x for x > −1, without cancellation near 0: the series
/// Σ_{n≥2} (−x)ⁿ/(n(n−1)) for |x| < 0.1 (30 terms: 1e-32), the direct form elsewhere. The
/// series is summed by Horner's rule from its coefficients, computed once when the program is
/// built (thirty multiply-adds, where summing term by term took a division a term).
pub fn one_plus_x_ln_one_plus_x_minus_x(x: f64) -> f64 {
    if x.abs() < 0.1 {
        // x²·Σ_{n=2}^{31} cₙ xⁿ⁻², cₙ = (−1)ⁿ/(n(n−1))
        let mut s = 0.0;
        let mut i = SERIES.len();
        while i > 0 {
            i -= 1;
            s = s * x + SERIES[i];
        }
        x * x * s
    } else {
        (1.0 + x) * x.ln_1p() - x
    }
}

/// The coefficients (−1)ⁿ/(n(n−1)), n = 2 … 31, of [`one_plus_x_ln_one_plus_x_minus_x`]'s
/// series.
const SERIES: [f64; 30] = {
    let mut c = [0.0; 30];
    let mut i = 0;
    while i < 30 {
        let n = (i + 2) as f64;
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        c[i] = sign / (n * (n - 1.0));
        i += 1;
    }
    c
};

/// Gauss–Legendre nodes and weights on [−1, 1] for n points, by Newton's method on Pₙ from
/// Tricomi's initial guesses (converged to ~1 ulp).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        let mut z = (PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(n, z);
            dp = d;
            let dz = p / d;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(n, z);
        dp = if d != 0.0 { d } else { dp };
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    if n % 2 == 1 {
        x[n / 2] = 0.0;
    }
    (x, w)
}

/// (Pₙ(z), Pₙ'(z)) by the three-term recurrence.
fn legendre(n: usize, z: f64) -> (f64, f64) {
    let mut p0 = 1.0;
    let mut p1 = z;
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (z * p1 - p0) / (z * z - 1.0);
    (p1, d)
}

/// A cached Gauss–Legendre rule of 10 or 20 points (the pair the adaptive rules compare).
pub fn gl_rule(n: usize) -> &'static (Vec<f64>, Vec<f64>) {
    static R10: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    static R20: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    static R40: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    match n {
        10 => R10.get_or_init(|| gauss_legendre(10)),
        20 => R20.get_or_init(|| gauss_legendre(20)),
        40 => R40.get_or_init(|| gauss_legendre(40)),
        _ => panic!("gl_rule: only 10, 20 and 40 points are cached"),
    }
}

#[cfg(test)]
// Reference values are mpmath's, printed to 17 significant digits as computed.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    #[test]
    fn the_series_by_horner_is_the_series_term_by_term() {
        // (1 + x)ln(1 + x) − x for |x| < 0.1: Horner's sum against the terms summed one by one
        // (each term's own division, smallest last) and, away from 0, against the direct form
        // in double-double-free f64 (good to ~2e-15 relative at |x| ≥ 0.05).
        let by_terms = |x: f64| {
            let mut t = [0.0; 30];
            let mut p = x * x;
            for (i, v) in t.iter_mut().enumerate() {
                let n = (i + 2) as f64;
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                *v = sign * p / (n * (n - 1.0));
                p *= x;
            }
            t.iter().rev().sum::<f64>()
        };
        let mut x = -0.0999;
        while x < 0.1 {
            for y in [x, x * 1e-3, x * 1e-9] {
                let (a, b) = (one_plus_x_ln_one_plus_x_minus_x(y), by_terms(y));
                assert!(rel(a, b) < 4.0 * f64::EPSILON, "x = {y:e}: {a:e} vs {b:e}");
            }
            if x.abs() >= 0.05 {
                let direct = (1.0 + x) * x.ln_1p() - x;
                let a = one_plus_x_ln_one_plus_x_minus_x(x);
                assert!(rel(a, direct) < 1e-14, "x = {x}: {a:e} vs {direct:e}");
            }
            x += 0.000_37;
        }
    }

    #[test]
    fn floor_is_the_standard_librarys_bit_for_bit() {
        let mut s: u64 = 0x2545_F491_4F6C_DD1D;
        let mut values = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9_007_199_254_740_993.0,
            f64::MAX,
            f64::MIN,
            5e-324,
            -5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for i in 0..1_000_000u64 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            values.push(match i % 3 {
                0 => f64::from_bits(s),
                1 => (s as i64 as f64) * 2f64.powi(-((s % 64) as i32)),
                _ => (s % 20_000) as f64 / 8.0 - 1250.0,
            });
        }
        for x in values {
            assert_eq!(floor(x).to_bits(), x.floor().to_bits(), "{x:e}");
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn erf_matches_mpmath() {
        // mpmath.erf / mpmath.erfc at 30 digits.
        let cases = [
            (1e-10, 1.1283791670955126e-10, 0.99999999988716208),
            (0.5, 0.52049987781304654, 0.47950012218695346),
            (1.0, 0.8427007929497149, 0.15729920705028513),
            (2.4, 0.99931148610335492, 6.8851389664507889e-4),
            (2.6, 0.99976396558347065, 2.3603441652934909e-4),
            (5.0, 0.9999999999984626, 1.5374597944280349e-12),
            (10.0, 1.0, 2.088487583762545e-45),
            (26.0, 1.0, 5.6631924088561428e-296),
        ];
        for &(x, e, c) in &cases {
            assert!(rel(erf(x), e) < 4e-16, "erf({x}) = {} vs {e}", erf(x));
            assert!(rel(erfc(x), c) < 2e-13, "erfc({x}) = {} vs {c}", erfc(x));
            assert!(rel(erf(-x), -e) < 4e-16);
        }
        // Tail accuracy where it matters (x ≥ 2.5): a few ulps.
        assert!(rel(erfc(5.0), 1.5374597944280349e-12) < 1e-14);
        assert!(rel(erfc(10.0), 2.088487583762545e-45) < 1e-14);
    }

    #[test]
    fn bessel_matches_mpmath() {
        // mpmath.besselj at 30 digits, on both sides of the switch at x = 25.
        let cases = [
            (0, 0.5, 0.9384698072408129),
            (1, 0.5, 0.24226845767487389),
            (0, 3.8317059702075125, -0.40275939570255297),
            (1, 10.0, 0.043472746168861437),
            (0, 24.9, 0.08324596835301549),
            (1, 25.1, -0.11463478413442257),
            (0, 100.0, 0.019985850304223122),
            (1, 1000.5, 0.016027715373203338),
        ];
        for &(n, x, v) in &cases {
            let b = bessel_j(n, x);
            assert!((b - v).abs() < 1e-15, "J{n}({x}) = {b} vs {v}");
        }
        assert!(bessel_j(1, 3.8317059702075125).abs() < 1e-15); // first zero of J₁
    }

    #[test]
    fn ln_factorial_matches_mpmath() {
        for &(k, v) in &[
            (0.0, 0.0),
            (5.0, 4.787491742782046),
            (29.0, 71.257038967168009),
            (30.0, 74.658236348830164),
            (1e4, 82108.927836814353),
            (1e12, 26631021115943.283),
        ] {
            let l = ln_factorial(k);
            assert!(
                (l - v).abs() <= 2e-16 * v.max(1.0) * 4.0,
                "ln {k}! = {l} vs {v}"
            );
        }
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        for n in [5, 10, 20, 40] {
            let (x, w) = gauss_legendre(n);
            for deg in 0..2 * n {
                let q: f64 = x
                    .iter()
                    .zip(&w)
                    .map(|(&x, &w)| w * x.powi(deg as i32))
                    .sum();
                let exact = if deg % 2 == 1 {
                    0.0
                } else {
                    2.0 / (deg as f64 + 1.0)
                };
                assert!((q - exact).abs() < 1e-14, "n={n} deg={deg}: {q} vs {exact}");
            }
        }
    }
}
