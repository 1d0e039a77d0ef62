//! Replicated estimators: Random, Stratified and Sobol', each replica with its own seed; the
//! standard error comes from the spread of the replica means.

use super::rules::isqrt;
use super::{chunked_totals, Rect, SampleEstimate, Sampler, MAX_SOBOL_PER_REPLICA};
use crate::numeric::rng::{derive, mix64, u64_to_unit, Xoshiro256pp};
use crate::numeric::sobol::{gray_step, sobol_scramblers, sobol_u64};
use crate::numeric::sum::Neumaier;

/// Seed of replica `r` of a run with user seed `seed`.
pub(super) fn replica_seed(seed: u64, r: u64) -> u64 {
    derive(mix64(seed ^ 0x6c62_272e_07bb_0142), r)
}

/// Per-replica Sobol' count: `target` rounded to the nearest power of two (ties
/// downwards), within [1, MAX_SOBOL_PER_REPLICA].
pub(super) fn sobol_count(target: u64) -> u64 {
    let t = target.clamp(1, MAX_SOBOL_PER_REPLICA);
    let lo = 1u64 << (63 - t.leading_zeros());
    if lo == t || t - lo <= 2 * lo - t {
        lo
    } else {
        2 * lo
    }
}

pub(super) fn replicated_estimate<F: Fn(f64, f64) -> f64 + Sync>(
    f: &F,
    rect: Rect,
    kind: Sampler,
    samples: u64,
    replicas: u32,
    seed: u64,
) -> SampleEstimate {
    let r_count = u64::from(replicas);
    let target = (samples / r_count).max(1);
    let (per, side) = match kind {
        Sampler::Stratified => {
            let side = isqrt(target).max(1);
            (side * side, side)
        }
        Sampler::Sobol => (sobol_count(target), 0),
        _ => (target, 0),
    };
    let (wx, wy) = (rect.x1 - rect.x0, rect.y1 - rect.y0);

    let chunk = |r: u64, c: u64, start: u64, end: u64| -> Neumaier {
        let rs = replica_seed(seed, r);
        let mut acc = Neumaier::default();
        match kind {
            Sampler::Random => {
                let mut rng = Xoshiro256pp::seed_from_u64(derive(rs, c));
                for _ in start..end {
                    let u = rng.next_f64();
                    let v = rng.next_f64();
                    acc.add(f(rect.x0 + u * wx, rect.y0 + v * wy));
                }
            }
            Sampler::Stratified => {
                let mut rng = Xoshiro256pp::seed_from_u64(derive(rs, c));
                let sf = side as f64;
                for k in start..end {
                    let (i, j) = ((k / side) as f64, (k % side) as f64);
                    let u = (i + rng.next_f64()) / sf;
                    let v = (j + rng.next_f64()) / sf;
                    acc.add(f(rect.x0 + u * wx, rect.y0 + v * wy));
                }
            }
            _ => {
                let sc = sobol_scramblers(rs);
                let mut p = sobol_u64(start);
                for idx in start..end {
                    let u = u64_to_unit(sc[0].apply(p[0]));
                    let v = u64_to_unit(sc[1].apply(p[1]));
                    acc.add(f(rect.x0 + u * wx, rect.y0 + v * wy));
                    gray_step(&mut p, idx);
                }
            }
        }
        acc
    };

    // Replica means arrive in order: Neumaier sum for the mean, Welford for the
    // variance.
    let mut sum = Neumaier::default();
    let (mut count, mut w_mean, mut m2) = (0.0f64, 0.0f64, 0.0f64);
    chunked_totals(r_count, per, chunk, |_, total| {
        let m = total.total() / per as f64;
        sum.add(m);
        count += 1.0;
        let delta = m - w_mean;
        w_mean += delta / count;
        m2 += delta * (m - w_mean);
    });
    let mean = sum.total() / count;
    let std_error = (m2 / (count - 1.0)).sqrt() / count.sqrt();
    SampleEstimate {
        mean,
        std_error,
        samples: per * r_count,
        replicas,
    }
}
