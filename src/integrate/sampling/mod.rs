//! Estimators of the mean of a 2-D function over an axis-aligned rectangle.
//!
//! These are the ways a general renderer and a numerics course would integrate a
//! pixel footprint, behind one entry point, [`estimate_mean`]:
//!
//! | [`Sampler`] | points | `std_error` means |
//! | --- | --- | --- |
//! | `Grid` | n×n midpoint rule, n = ⌊√samples⌋ | Richardson-style difference \|Q(n) − Q(⌈n/2⌉)\| |
//! | `GaussLegendre` | n×n Gauss–Legendre product rule, n = ⌊√samples⌋ | \|Q(n) − Q(⌈n/2⌉)\| with the coarser Gauss rule |
//! | `Random` | independent uniform points, one evaluation each (a box-filtered pixel in Mitsuba or pbrt) | std. error of the mean over replicas |
//! | `Stratified` | jittered n×n per replica, n = ⌊√(samples/replicas)⌋ | std. error of the mean over replicas |
//! | `Sobol` | Owen-scrambled 2-D Sobol' net of 2^m points per replica | std. error of the mean over replicas |
//!
//! # Error estimates
//!
//! * **Grid / GaussLegendre** are deterministic. Their `std_error` is *not* a
//!   standard deviation but the Richardson-style difference between the rule and the
//!   same rule with ⌈n/2⌉ nodes per axis. For a smooth integrand and the midpoint
//!   rule (error ∝ h²) it overestimates the fine rule's error by about 3×; for
//!   Gauss–Legendre (exponential convergence) it is essentially the error of the
//!   *coarse* rule, so very conservative. For a discontinuous integrand the error of
//!   a fixed rule is erratic and the difference is an order-of-magnitude indicator
//!   only. With n = 1 there is no coarser rule and `std_error` is `f64::INFINITY`.
//!   The coarse rule costs ⌈n/2⌉² extra evaluations; the reported `samples` counts
//!   all evaluations, n² + ⌈n/2⌉², and `replicas` is 1.
//! * **Random / Stratified / Sobol** run `replicas` independent replicas (each with
//!   about samples/replicas points and its own seed). `mean` is the average of the
//!   replica means and `std_error` is the sample standard deviation of the replica
//!   means divided by √replicas. It never uses the spread of the points themselves,
//!   which is wrong for stratified and quasi-Monte Carlo points. At least 2 replicas
//!   are needed; fewer are raised to 2 (the returned `replicas` says what was used).
//!   With R replicas `(mean − true)/std_error` follows roughly a Student t with R − 1
//!   degrees of freedom, so a ±3σ band covers ≈ 80 % of runs for R = 2, ≈ 94 % for
//!   R = 4, ≈ 98 % for R = 8 and ≈ 99 % for R = 16: use 8 or more replicas when the
//!   error bar matters. Every replica gets at least one point.
//! * Either kind of error bar is only as good as the points' view of f: when every
//!   replica (or both rules) misses a small feature — e.g. the four corners, 2·10⁻⁴
//!   of the area, cut off a pixel by a disk of radius 0.7 when each replica has a
//!   few hundred points — all estimates agree and `std_error` is 0 or far too small.
//!   Give each replica enough points to resolve the integrand.
//!
//! # Sobol' points
//!
//! Dimension 1 has generator matrix the identity (bit reversal, van der Corput base
//! 2); dimension 2 has the direction numbers of the primitive polynomial x + 1 with
//! m₁ = 1 (so m_k = 1, 3, 5, 15, 17, 51, …; its generator matrix is Pascal's triangle
//! mod 2). Points are enumerated in Gray-code order (Antonov–Saleev), the order of the
//! standard tables (Bratley–Fox, Joe–Kuo): point i is the XOR of the direction numbers
//! of the set bits of gray(i) = i ⊕ (i ≫ 1), so dimension 1 of point i is the van der
//! Corput radical inverse of gray(i). The first points are
//! (0, 0), (½, ½), (¾, ¼), (¼, ¾), (⅜, ⅜), (⅞, ⅞), (⅝, ⅛), (⅛, ⅝), …
//! The first 2^m points are the same set in either order, and the two dimensions form
//! a (0, 2)-sequence: every block of 2^m consecutive points is a (0, m, 2)-net.
//!
//! Indices and direction numbers are 64-bit, and every coordinate is a 64-bit
//! integer fraction scrambled over all 64 bits, so the f64 coordinates carry the full
//! 53-bit resolution and nets of up to 2^32 points per replica (the cap) stay exact.
//! (A 32-bit implementation quantises every coordinate to 2^-32 and its index wraps
//! at 2^32, so points repeat; one with 16-bit tables degrades beyond 2^16 points.)
//!
//! Scrambling is a nested uniform (Owen) scramble in hash form, independent per
//! replica and per dimension: the top 32 bits get Burley's (2020, "Practical
//! Hash-based Owen Scrambling") reverse-bits / Laine–Karras-style permutation with
//! Vegdahl's improved hash; the low 32 bits get the same permutation with a seed
//! hashed from the top 32 bits, so every bit is flipped by a function of the bits
//! above it only — the structure of a nested scramble, which keeps the net property.
//! Owen-scrambled nets are best at power-of-two counts, so the per-replica count is
//! rounded to the nearest power of two (ties downwards, at most 2^32) and the
//! reported `samples` is the number actually used.
//!
//! # Determinism, threads, memory
//!
//! Results are bit-for-bit identical for a given `(kind, samples, replicas, seed)`
//! whatever the size of the rayon pool: work is cut into fixed chunks of
//! [`CHUNK`] points, each summed in order with Neumaier's compensated summation from
//! its own deterministically derived random stream, and chunk sums are combined in
//! chunk order. Replica seeds come from SplitMix64 applied to `(seed, replica)`;
//! random numbers come from xoshiro256++ seeded by SplitMix64 (self-contained: the
//! module needs no random-number crate). Memory is O(√samples) for the rules and
//! O(1) in the number of points otherwise (a fixed batch of chunk sums).

mod replicas;
mod rules;
#[cfg(test)]
mod tests;

use crate::numeric::sum::Neumaier;
use rayon::prelude::*;
use replicas::replicated_estimate;
use rules::product_rule_estimate;

/// How the points are chosen; see the module documentation.
pub use super::method::Sampler;

/// The axis-aligned rectangle [x0, x1] × [y0, y1]: the camera's pixel rectangle type.
pub use crate::camera::Rect;

/// Result of [`estimate_mean`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleEstimate {
    /// Estimated mean of f over the rectangle.
    pub mean: f64,
    /// Standard error over replicas (Random, Stratified, Sobol) or Richardson-style
    /// difference with a coarser rule (Grid, GaussLegendre); see the module docs.
    pub std_error: f64,
    /// Number of evaluations of f actually made.
    pub samples: u64,
    /// Number of replicas actually used (1 for the deterministic rules).
    pub replicas: u32,
}

/// Points per work chunk. Part of the definition of the random streams (each chunk
/// has its own), so changing it changes the bits of Random and Stratified results.
pub const CHUNK: u64 = 8192;
/// Chunks evaluated in parallel before their sums are combined in order.
const BATCH: usize = 64;
/// Largest number of Sobol' points per replica.
pub const MAX_SOBOL_PER_REPLICA: u64 = 1 << 32;

/// Mean of f over rect using about `samples` evaluations in total.
///
/// `replicas` and `seed` are used by Random, Stratified and Sobol only (replicas are
/// raised to at least 2); Grid and GaussLegendre are deterministic. See the module
/// documentation for what `std_error` means for each kind and how `samples` is
/// rounded.
pub fn estimate_mean<F: Fn(f64, f64) -> f64 + Sync>(
    f: &F,
    rect: Rect,
    kind: Sampler,
    samples: u64,
    replicas: u32,
    seed: u64,
) -> SampleEstimate {
    match kind {
        Sampler::Grid | Sampler::GaussLegendre => product_rule_estimate(f, rect, kind, samples),
        Sampler::Random | Sampler::Stratified | Sampler::Sobol => {
            replicated_estimate(f, rect, kind, samples, replicas.max(2), seed)
        }
    }
}

/// Evaluates `chunk(replica, chunk_index, start, end)` for every chunk of `per`
/// points of each of `replicas` replicas, in parallel batches, and hands each
/// replica's compensated total to `finish(replica, total)` in replica order. The
/// result does not depend on the number of threads.
fn chunked_totals<C, G>(replicas: u64, per: u64, chunk: C, mut finish: G)
where
    C: Fn(u64, u64, u64, u64) -> Neumaier + Sync,
    G: FnMut(u64, &Neumaier),
{
    let chunks_per = per.div_ceil(CHUNK).max(1);
    let total = replicas * chunks_per;
    let mut buf: Vec<Neumaier> = Vec::with_capacity(BATCH);
    let mut current = Neumaier::default();
    let mut current_r = 0u64;
    let mut g0 = 0u64;
    while g0 < total {
        let len = (total - g0).min(BATCH as u64) as usize;
        (0..len)
            .into_par_iter()
            .map(|k| {
                let g = g0 + k as u64;
                let (r, c) = (g / chunks_per, g % chunks_per);
                let start = c * CHUNK;
                chunk(r, c, start, (start + CHUNK).min(per))
            })
            .collect_into_vec(&mut buf);
        for (k, part) in buf.iter().enumerate() {
            let r = (g0 + k as u64) / chunks_per;
            if r != current_r {
                finish(current_r, &current);
                current = Neumaier::default();
                current_r = r;
            }
            current.merge(part);
        }
        g0 += len as u64;
    }
    finish(current_r, &current);
}
