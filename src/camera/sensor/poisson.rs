//! Exact Poisson deviates from a counter-based stream.
//!
//! Why hand-written: `rand_distr::Poisson` (0.5) uses Knuth's product method below λ = 10 and
//! Ahrens & Dieter's PD (1982) above, whose acceptance test evaluates ln k! through a
//! 10-coefficient polynomial printed to ~10 digits — exact in distribution only to that
//! approximation — and it would pull `rand`, `rand_distr` and `num-traits` in for one
//! function. The two methods here are exact up to f64 rounding of the acceptance test and
//! consume uniforms from a [`PixelStream`], so each draw is keyed by (seed, frame, pixel):
//!
//! - λ < 10: inversion by sequential search, N = min{k : u ≤ F(k)}, one uniform per draw.
//! - λ ≥ 10: PTRS, the transformed rejection with squeeze of W. Hörmann, "The transformed
//!   rejection method for generating Poisson random variables", Insurance: Mathematics and
//!   Economics 12 (1993) 39–45. The hat dominates the pmf for λ ≥ 10 (Hörmann's Theorem), so
//!   the constants only set the acceptance rate (~0.9); exactness rests on the acceptance test
//!   ln V + ln(1/α) − ln(a/u_s² + b) ≤ ln p(k), and ln p(k) = k − λ − k·ln(k/λ) − ½ ln 2πk − c(k)
//!   is evaluated as −λ·g(δ/λ) − ½ ln 2πk − c(k) with g(x) = (1+x)ln(1+x) − x from a series near
//!   0: no cancellation of k·ln λ against ln k!, so it stays exact at any λ (not only ≲ 1e7).

use super::rng::{uniform, PixelStream};
use super::special::{floor, ln_factorial, one_plus_x_ln_one_plus_x_minus_x, stirling_correction};

/// Below this mean, inversion; at or above it, PTRS.
pub const INVERSION_LIMIT: f64 = 10.0;

/// ln P(N = k) for N ~ Poisson(λ), k ≥ 0 integer-valued, λ > 0, accurate at any λ.
pub fn ln_pmf(k: f64, lambda: f64) -> f64 {
    if k < 30.0 {
        return -lambda + k * lambda.ln() - ln_factorial(k);
    }
    let x = (k - lambda) / lambda;
    -lambda * one_plus_x_ln_one_plus_x_minus_x(x)
        - 0.5 * (2.0 * std::f64::consts::PI * k).ln()
        - stirling_correction(k)
}

/// One exact Poisson(λ) deviate (λ ≥ 0) as an integer-valued f64.
pub fn sample(lambda: f64, rng: &mut PixelStream) -> f64 {
    if lambda <= 0.0 {
        return 0.0;
    }
    if lambda < INVERSION_LIMIT {
        inversion(lambda, rng.uniform())
    } else {
        Ptrs::new(lambda).sample(rng)
    }
}

/// [`sample`] from a stream primed with the two words `first` ([`PixelStream::primed`]), bit
/// for bit, without building that stream for the common draw: an inversion takes its one
/// uniform from `first[0]`, a PTRS draw its first attempt's two from `first`, and only a
/// second attempt (one PTRS draw in seven in the 200 000-frame lander run) calls `rest` for the
/// stream that continues it (the primed stream after its two words: its purpose's blocks from
/// block 0).
/// Most draws are then arithmetic on two words, where the stream cost a dozen stores to build
/// and a load, a test and a store of its position per uniform.
#[inline]
pub fn sample_primed(lambda: f64, first: [u64; 2], rest: impl FnOnce() -> PixelStream) -> f64 {
    if lambda <= 0.0 {
        return 0.0;
    }
    if lambda < INVERSION_LIMIT {
        return inversion(lambda, uniform(first[0]));
    }
    let ptrs = Ptrs::new(lambda);
    match ptrs.attempt(uniform(first[0]), uniform(first[1])) {
        Some(k) => k,
        None => ptrs.sample(&mut rest()),
    }
}

/// Inversion by sequential search for the uniform `u`: N = min{k : u ≤ F(k)}.
#[inline]
fn inversion(lambda: f64, u: f64) -> f64 {
    let mut k = 0.0;
    let mut p = (-lambda).exp();
    let mut cdf = p;
    // F(k) reaches 1 − 1e-16 by k ≈ 40 for λ < 10; the cap only guards rounding of the sum.
    while u > cdf && k < 200.0 {
        k += 1.0;
        p *= lambda / k;
        cdf += p;
    }
    k
}

/// PTRS for one λ: Hörmann's constants b, a and v_r (the squeeze's bound on V), computed once
/// per draw and shared by its attempts.
struct Ptrs {
    lambda: f64,
    a: f64,
    b: f64,
    vr: f64,
}

impl Ptrs {
    #[inline]
    fn new(lambda: f64) -> Ptrs {
        let slam = lambda.sqrt();
        let b = 0.931 + 2.53 * slam;
        let a = -0.059 + 0.02483 * b;
        let vr = 0.9277 - 3.6224 / (b - 2.0);
        Ptrs { lambda, a, b, vr }
    }

    /// Attempts from `rng`, two uniforms (U, then V) each, until one is accepted.
    fn sample(&self, rng: &mut PixelStream) -> f64 {
        loop {
            let u = rng.uniform();
            let v = rng.uniform();
            if let Some(k) = self.attempt(u, v) {
                return k;
            }
        }
    }

    /// One attempt with the uniforms `u` and `v`: its candidate k when accepted (by the squeeze,
    /// or off it by the exact test), None when rejected.
    #[inline]
    fn attempt(&self, u: f64, v: f64) -> Option<f64> {
        let (lambda, a, b) = (self.lambda, self.a, self.b);
        let u = u - 0.5;
        let us = 0.5 - u.abs();
        let k = floor((2.0 * a / us + b) * u + lambda + 0.43);
        if us >= 0.07 && v <= self.vr {
            return Some(k);
        }
        if k < 0.0 || (us < 0.013 && v > us) {
            return None;
        }
        ptrs_accepts(lambda, k, us, v, a, b).then_some(k)
    }
}

/// PTRS's acceptance test off the squeeze: ln V + ln(1/α) − ln(a/u_s² + b) ≤ ln p(k), with
/// the left side as one logarithm, ln(V·(1/α)/(a/u_s² + b)) (one `ln` where three were taken;
/// the same test up to the rounding of its left side). Its own function, not inlined: left in
/// the loop, 1/α (a constant of λ) was hoisted by the compiler in front of it and computed
/// for every draw, where most return by the squeeze (the same arithmetic either way, only
/// when it is done).
#[cold]
#[inline(never)]
fn ptrs_accepts(lambda: f64, k: f64, us: f64, v: f64, a: f64, b: f64) -> bool {
    let inv_alpha = 1.1239 + 1.1328 / (b - 3.4);
    (v * inv_alpha / (a / (us * us) + b)).ln() <= ln_pmf(k, lambda)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::sensor::rng::{first_block, Purpose};
    use std::cell::Cell;

    /// The sampler as it was written before [`Ptrs`] and [`sample_primed`] (b9cdb2f), kept as
    /// the reference they must reproduce draw for draw: inversion and the PTRS loop on one
    /// stream.
    fn reference(lambda: f64, rng: &mut PixelStream) -> f64 {
        if lambda <= 0.0 {
            return 0.0;
        }
        if lambda < INVERSION_LIMIT {
            let u = rng.uniform();
            let mut k = 0.0;
            let mut p = (-lambda).exp();
            let mut cdf = p;
            while u > cdf && k < 200.0 {
                k += 1.0;
                p *= lambda / k;
                cdf += p;
            }
            return k;
        }
        let slam = lambda.sqrt();
        let b = 0.931 + 2.53 * slam;
        let a = -0.059 + 0.02483 * b;
        let vr = 0.9277 - 3.6224 / (b - 2.0);
        loop {
            let u = rng.uniform() - 0.5;
            let v = rng.uniform();
            let us = 0.5 - u.abs();
            let k = floor((2.0 * a / us + b) * u + lambda + 0.43);
            if us >= 0.07 && v <= vr {
                return k;
            }
            if k < 0.0 || (us < 0.013 && v > us) {
                continue;
            }
            if ptrs_accepts(lambda, k, us, v, a, b) {
                return k;
            }
        }
    }

    #[test]
    fn sample_and_sample_primed_are_the_reference_draws_bit_for_bit() {
        // 120 000 draws: λ from 0.03 to 1e5 (log-spaced) and the edges (0, either side of the
        // switch to PTRS, the lander's well and plateau), 500 keys each. `sample` on a primed
        // stream must give the reference's count and leave the stream where the reference
        // does; `sample_primed` the same count from the two words, calling `rest` exactly when
        // the reference went past them. Caught: `sample_primed`'s first PTRS attempt with its two
        // words swapped, and its inversion taking the second word (tried: both fail here).
        let mut lambdas: Vec<f64> = (0..=230)
            .map(|i| 0.03 * 10f64.powf(i as f64 * 6.5 / 230.0))
            .collect();
        lambdas.extend([
            0.0,
            0.0375,
            9.999_999_999,
            10.0,
            10.000_000_001,
            13_500.0,
            17_670.28,
        ]);
        let (mut continued, mut draws) = (0, 0);
        for (li, &lambda) in lambdas.iter().enumerate() {
            for key in 0..500u32 {
                let (seed, frame, pixel) = (u64::from(key) * 7 + 1, li as u32, key ^ 0x5a5a);
                let b = first_block(seed, frame, pixel);
                let primed =
                    || PixelStream::primed(seed, frame, pixel, Purpose::Shot, [b[0], b[1]]);
                let mut want_rng = primed();
                let want = reference(lambda, &mut want_rng);
                let mut got_rng = primed();
                let got = sample(lambda, &mut got_rng);
                assert_eq!(
                    got.to_bits(),
                    want.to_bits(),
                    "sample, λ = {lambda}, key {key}"
                );
                assert_eq!(
                    got_rng.next_u64(),
                    want_rng.next_u64(),
                    "λ = {lambda}, key {key}"
                );
                let called = Cell::new(false);
                let rest = || {
                    called.set(true);
                    PixelStream::new(seed, frame, pixel, Purpose::Shot)
                };
                let fast = sample_primed(lambda, [b[0], b[1]], rest);
                assert_eq!(
                    fast.to_bits(),
                    want.to_bits(),
                    "primed, λ = {lambda}, key {key}"
                );
                // the primed stream past its two words, and whether the reference read further
                let mut used = primed();
                used.next_u64();
                used.next_u64();
                let went_past = lambda >= INVERSION_LIMIT && {
                    let mut r = primed();
                    reference(lambda, &mut r);
                    r.next_u64() != used.next_u64()
                };
                assert_eq!(called.get(), went_past, "λ = {lambda}, key {key}");
                continued += called.get() as u32;
                draws += 1;
            }
        }
        assert!(continued > 2000, "{continued} of {draws} draws continued");
    }

    #[test]
    fn ln_pmf_is_stable_at_huge_means() {
        // Σ_k p(k) over ±12σ is 1 at λ = 1e4 and λ = 1e12 (naive k ln λ − ln k! loses ~3 digits
        // of p per decade of λ beyond 1e6).
        for &lambda in &[12.0f64, 1e4, 1e12] {
            let s = lambda.sqrt();
            let lo = (lambda - 12.0 * s).max(0.0).floor();
            let hi = (lambda + 12.0 * s).ceil();
            let step = ((hi - lo) / 200_000.0).max(1.0).floor();
            // With step > 1 the sum is a Riemann sum of a smooth bell: still 1 to ~1e-12.
            let mut sum = 0.0;
            let mut k = lo;
            while k <= hi {
                sum += ln_pmf(k, lambda).exp() * step;
                k += step;
            }
            assert!((sum - 1.0).abs() < 1e-11, "λ={lambda}: Σp = {sum}");
        }
    }

    #[test]
    fn small_and_large_means_give_integer_counts() {
        let mut rng = PixelStream::new(1, 0, 0, Purpose::Shot);
        for &l in &[0.0, 0.1, 3.0, 9.99, 10.0, 1e4, 1e12] {
            let k = sample(l, &mut rng);
            assert_eq!(k, k.floor());
            assert!(k >= 0.0);
        }
    }
}
