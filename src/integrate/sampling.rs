//! Estimators of the mean of a 2-D function over an axis-aligned rectangle.
//!
//! These are the ways a general renderer and a numerics course would integrate a
//! pixel footprint, behind one entry point, [`estimate_mean`]:
//!
//! | [`SamplerKind`] | points | `std_error` means |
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

use rayon::prelude::*;

/// How the points are chosen; see the module documentation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SamplerKind {
    /// n×n midpoint rule, n = ⌊√samples⌋.
    Grid,
    /// n×n Gauss–Legendre product rule, n = ⌊√samples⌋.
    GaussLegendre,
    /// Independent uniform points (plain Monte Carlo).
    Random,
    /// Jittered n×n stratification per replica.
    Stratified,
    /// Owen-scrambled 2-D Sobol' net per replica, power-of-two count.
    Sobol,
}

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
    kind: SamplerKind,
    samples: u64,
    replicas: u32,
    seed: u64,
) -> SampleEstimate {
    match kind {
        SamplerKind::Grid | SamplerKind::GaussLegendre => {
            product_rule_estimate(f, rect, kind, samples)
        }
        SamplerKind::Random | SamplerKind::Stratified | SamplerKind::Sobol => {
            replicated_estimate(f, rect, kind, samples, replicas.max(2), seed)
        }
    }
}

// ---------------------------------------------------------------------------
// Compensated summation
// ---------------------------------------------------------------------------

/// Neumaier's improved Kahan–Babuška summation.
#[derive(Debug, Clone, Copy, Default)]
struct Neumaier {
    sum: f64,
    comp: f64,
}

impl Neumaier {
    #[inline]
    fn add(&mut self, v: f64) {
        let t = self.sum + v;
        if self.sum.abs() >= v.abs() {
            self.comp += (self.sum - t) + v;
        } else {
            self.comp += (v - t) + self.sum;
        }
        self.sum = t;
    }

    fn merge(&mut self, other: &Neumaier) {
        self.add(other.sum);
        self.add(other.comp);
    }

    fn total(&self) -> f64 {
        if self.sum.is_finite() {
            self.sum + self.comp
        } else {
            self.sum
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
        if crate::cancel::requested() {
            break; // a stop requested (Ctrl-C): the caller discards this estimate
        }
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

// ---------------------------------------------------------------------------
// Deterministic rules: midpoint and Gauss–Legendre
// ---------------------------------------------------------------------------

/// A 1-D rule mapped onto one side of the rectangle: nodes and weights summing to 1.
struct Rule1d {
    x: Vec<f64>,
    w: Vec<f64>,
}

/// The n-point rule of `kind` mapped onto [x0, x1] and onto [y0, y1] (the
/// Gauss–Legendre nodes are computed once for both).
fn rules_for(kind: SamplerKind, n: usize, rect: Rect) -> (Rule1d, Rule1d) {
    let (t, w): (Vec<f64>, Vec<f64>) = match kind {
        SamplerKind::GaussLegendre => gauss_legendre(n),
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
fn product_rule_mean<F: Fn(f64, f64) -> f64 + Sync>(
    f: &F,
    rect: Rect,
    kind: SamplerKind,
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

fn product_rule_estimate<F: Fn(f64, f64) -> f64 + Sync>(
    f: &F,
    rect: Rect,
    kind: SamplerKind,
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
fn isqrt(n: u64) -> u64 {
    let mut r = (n as f64).sqrt() as u64;
    while r.checked_mul(r).is_none_or(|sq| sq > n) {
        r -= 1;
    }
    while (r + 1).checked_mul(r + 1).is_some_and(|sq| sq <= n) {
        r += 1;
    }
    r
}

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

// ---------------------------------------------------------------------------
// Random streams
// ---------------------------------------------------------------------------

const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64 output function (Stafford's Mix13): a bijection of u64.
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The (i+1)-th SplitMix64 output from state `seed`: independent-looking seeds for
/// i = 0, 1, 2, …
#[inline]
fn derive(seed: u64, i: u64) -> u64 {
    mix64(seed.wrapping_add(GOLDEN.wrapping_mul(i.wrapping_add(1))))
}

/// Seed of replica `r` of a run with user seed `seed`.
fn replica_seed(seed: u64, r: u64) -> u64 {
    derive(mix64(seed ^ 0x6c62_272e_07bb_0142), r)
}

/// xoshiro256++ (Blackman & Vigna), seeded with SplitMix64 like `rand_xoshiro`'s
/// `Xoshiro256PlusPlus::seed_from_u64`.
struct Xoshiro256pp {
    s: [u64; 4],
}

impl Xoshiro256pp {
    fn seed_from_u64(mut state: u64) -> Self {
        let mut s = [0u64; 4];
        for v in &mut s {
            state = state.wrapping_add(GOLDEN);
            *v = mix64(state);
        }
        Self { s }
    }

    #[inline]
    fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits.
    #[inline]
    fn next_f64(&mut self) -> f64 {
        u64_to_unit(self.next_u64())
    }
}

/// Top 53 bits of a 64-bit fraction as an f64 in [0, 1).
#[inline]
fn u64_to_unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

// ---------------------------------------------------------------------------
// Sobol' points and Owen scrambling
// ---------------------------------------------------------------------------

/// Direction numbers of dimension 1 (identity) and 2 (x + 1, m₁ = 1) as 64-bit
/// fractions: `SOBOL_V[d][k]` is v_{k+1}.
const SOBOL_V: [[u64; 64]; 2] = {
    let mut v = [[0u64; 64]; 2];
    let mut k = 0;
    while k < 64 {
        v[0][k] = 1u64 << (63 - k);
        v[1][k] = if k == 0 {
            1u64 << 63
        } else {
            v[1][k - 1] ^ (v[1][k - 1] >> 1)
        };
        k += 1;
    }
    v
};

/// Unscrambled 2-D Sobol' point number `index` in Gray-code order, as 64-bit
/// fractions (divide by 2^64).
pub fn sobol_u64(index: u64) -> [u64; 2] {
    let mut g = index ^ (index >> 1);
    let mut p = [0u64; 2];
    while g != 0 {
        let k = g.trailing_zeros() as usize;
        p[0] ^= SOBOL_V[0][k];
        p[1] ^= SOBOL_V[1][k];
        g &= g - 1;
    }
    p
}

/// Unscrambled 2-D Sobol' point number `index` (Gray-code order) in [0, 1)².
pub fn sobol_point(index: u64) -> [f64; 2] {
    let p = sobol_u64(index);
    [u64_to_unit(p[0]), u64_to_unit(p[1])]
}

/// Owen scramble of a bit-reversed 32-bit value (Vegdahl's improved Laine–Karras
/// hash, as in Burley 2020): output bit k depends on input bits ≤ k only.
#[inline]
fn owen_rev32(mut x: u32, seed: u32) -> u32 {
    x ^= x.wrapping_mul(0x3d20_adea);
    x = x.wrapping_add(seed);
    x = x.wrapping_mul((seed >> 16) | 1);
    x ^= x.wrapping_mul(0x0552_6c56);
    x ^= x.wrapping_mul(0x53a2_2864);
    x
}

#[inline]
fn nested_scramble32(x: u32, seed: u32) -> u32 {
    owen_rev32(x.reverse_bits(), seed).reverse_bits()
}

/// Nested uniform scramble of a 64-bit fraction for one dimension of one replica.
#[derive(Debug, Clone, Copy)]
struct Owen64 {
    hi_seed: u32,
    lo_key: u64,
}

impl Owen64 {
    fn new(key: u64) -> Self {
        Self {
            hi_seed: (derive(key, 0) >> 32) as u32,
            lo_key: derive(key, 1),
        }
    }

    #[inline]
    fn apply(&self, x: u64) -> u64 {
        let hi = (x >> 32) as u32;
        let lo = x as u32;
        let hi_s = nested_scramble32(hi, self.hi_seed);
        let lo_seed = (mix64(self.lo_key ^ u64::from(hi)) >> 32) as u32;
        let lo_s = nested_scramble32(lo, lo_seed);
        (u64::from(hi_s) << 32) | u64::from(lo_s)
    }
}

/// The two scramblers of replica seed `rs`.
fn sobol_scramblers(rs: u64) -> [Owen64; 2] {
    [Owen64::new(derive(rs, 0)), Owen64::new(derive(rs, 1))]
}

/// Per-replica Sobol' count: `target` rounded to the nearest power of two (ties
/// downwards), within [1, MAX_SOBOL_PER_REPLICA].
fn sobol_count(target: u64) -> u64 {
    let t = target.clamp(1, MAX_SOBOL_PER_REPLICA);
    let lo = 1u64 << (63 - t.leading_zeros());
    if lo == t || t - lo <= 2 * lo - t {
        lo
    } else {
        2 * lo
    }
}

// ---------------------------------------------------------------------------
// Replicated estimators: Random, Stratified, Sobol
// ---------------------------------------------------------------------------

fn replicated_estimate<F: Fn(f64, f64) -> f64 + Sync>(
    f: &F,
    rect: Rect,
    kind: SamplerKind,
    samples: u64,
    replicas: u32,
    seed: u64,
) -> SampleEstimate {
    let r_count = u64::from(replicas);
    let target = (samples / r_count).max(1);
    let (per, side) = match kind {
        SamplerKind::Stratified => {
            let side = isqrt(target).max(1);
            (side * side, side)
        }
        SamplerKind::Sobol => (sobol_count(target), 0),
        _ => (target, 0),
    };
    let (wx, wy) = (rect.x1 - rect.x0, rect.y1 - rect.y0);

    let chunk = |r: u64, c: u64, start: u64, end: u64| -> Neumaier {
        let rs = replica_seed(seed, r);
        let mut acc = Neumaier::default();
        match kind {
            SamplerKind::Random => {
                let mut rng = Xoshiro256pp::seed_from_u64(derive(rs, c));
                for _ in start..end {
                    let u = rng.next_f64();
                    let v = rng.next_f64();
                    acc.add(f(rect.x0 + u * wx, rect.y0 + v * wy));
                }
            }
            SamplerKind::Stratified => {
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
                    let k = (idx + 1).trailing_zeros() as usize;
                    if k < 64 {
                        p[0] ^= SOBOL_V[0][k];
                        p[1] ^= SOBOL_V[1][k];
                    }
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

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [SamplerKind; 5] = [
        SamplerKind::Grid,
        SamplerKind::GaussLegendre,
        SamplerKind::Random,
        SamplerKind::Stratified,
        SamplerKind::Sobol,
    ];
    const STOCHASTIC: [SamplerKind; 3] = [
        SamplerKind::Random,
        SamplerKind::Stratified,
        SamplerKind::Sobol,
    ];

    const RHO: f64 = 0.7;
    const SQUARE: Rect = Rect::new(-0.5, 0.5, -0.5, 0.5);

    fn disk(x: f64, y: f64) -> f64 {
        if x * x + y * y < RHO * RHO {
            1.0
        } else {
            0.0
        }
    }

    /// Area of the disk of radius 0.7 inside [−0.5, 0.5]² (the unit square, so also
    /// the mean): the disk minus four circular segments beyond x, y = ±a.
    fn disk_exact() -> f64 {
        let a: f64 = 0.5;
        let seg = RHO * RHO * (a / RHO).acos() - a * (RHO * RHO - a * a).sqrt();
        std::f64::consts::PI * RHO * RHO - 4.0 * seg
    }

    /// Least-squares slope of log y against log x.
    fn slope(xs: &[f64], ys: &[f64]) -> f64 {
        let lx: Vec<f64> = xs.iter().map(|x| x.ln()).collect();
        let ly: Vec<f64> = ys.iter().map(|y| y.ln()).collect();
        let n = lx.len() as f64;
        let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
        let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
        sxy / sxx
    }

    /// Smooth, not harmonic (so the midpoint rule's h² terms do not cancel).
    fn smooth(x: f64, y: f64) -> f64 {
        (0.8 * x).exp() * (1.3 * y).cos()
    }
    const SMOOTH_RECT: Rect = Rect::new(-0.3, 0.9, 0.2, 1.4);
    fn smooth_exact() -> f64 {
        let r = SMOOTH_RECT;
        let mx = ((0.8 * r.x1).exp() - (0.8 * r.x0).exp()) / (0.8 * (r.x1 - r.x0));
        let my = ((1.3 * r.y1).sin() - (1.3 * r.y0).sin()) / (1.3 * (r.y1 - r.y0));
        mx * my
    }

    #[test]
    fn disk_area_closed_form() {
        // The segments do not overlap since ρ < √0.5. Independent check: the area is
        // ∫ 2 min(½, √(ρ² − x²)) dx over [−½, ½]; the chord is clipped for
        // |x| < c = √(ρ² − ¼), and the rest is smooth, so 1-D Gauss–Legendre with
        // 40 nodes on each of the two outer pieces is exact to rounding.
        let c = (RHO * RHO - 0.25).sqrt();
        let (t, w) = gauss_legendre(40);
        let (mid, half) = (0.5 * (c + 0.5), 0.5 * (0.5 - c));
        let outer: f64 = t
            .iter()
            .zip(&w)
            .map(|(t, w)| w * half * 2.0 * (RHO * RHO - (mid + half * t).powi(2)).sqrt())
            .sum();
        let area = 2.0 * c + 2.0 * outer;
        assert!(
            (area - disk_exact()).abs() < 1e-14,
            "{area} vs {}",
            disk_exact()
        );
        // And a fine grid (error ~ n^-3/2 for an indicator) agrees to 1e-5.
        let est = estimate_mean(&disk, SQUARE, SamplerKind::Grid, 4000 * 4000, 0, 0);
        assert!(
            (est.mean - disk_exact()).abs() < 1e-5,
            "{} vs {}",
            est.mean,
            disk_exact()
        );
    }

    #[test]
    fn isqrt_and_sobol_count() {
        for n in [
            0u64,
            1,
            2,
            3,
            4,
            8,
            9,
            15,
            16,
            17,
            99,
            100,
            u64::MAX,
            (1 << 52) + 1,
        ] {
            let r = isqrt(n);
            assert!(
                r * r <= n && (r + 1).checked_mul(r + 1).is_none_or(|s| s > n),
                "{n}"
            );
        }
        assert_eq!(sobol_count(0), 1);
        assert_eq!(sobol_count(1), 1);
        assert_eq!(sobol_count(3), 2); // tie between 2 and 4 goes down
        assert_eq!(sobol_count(5), 4);
        assert_eq!(sobol_count(7), 8);
        assert_eq!(sobol_count(1000), 1024);
        assert_eq!(sobol_count(1500), 1024);
        assert_eq!(sobol_count(1600), 2048);
        assert_eq!(sobol_count(u64::MAX), MAX_SOBOL_PER_REPLICA);
    }

    #[test]
    fn gauss_legendre_nodes_and_weights() {
        let (x, w) = gauss_legendre(3);
        let r = (0.6f64).sqrt();
        for (a, b) in x.iter().zip([-r, 0.0, r]) {
            assert!((a - b).abs() < 1e-15);
        }
        for (a, b) in w.iter().zip([5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0]) {
            assert!((a - b).abs() < 1e-15);
        }
        let (x, w) = gauss_legendre(5);
        let x2 = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        let w2 = (322.0 + 13.0 * 70.0f64.sqrt()) / 900.0;
        assert!((x[3] - x2).abs() < 1e-15 && (w[3] - w2).abs() < 1e-15);
        assert!((w[2] - 128.0 / 225.0).abs() < 1e-15);
        // Large n: weights sum to 2, polynomials up to degree 2n−1 and e^x exact,
        // nodes strictly increasing (tolerance 2e-15 with compensated sums).
        for n in [1usize, 2, 7, 64, 500, 3000, 8192] {
            let (x, w) = gauss_legendre(n);
            assert!(x.windows(2).all(|p| p[0] < p[1]), "n={n}");
            let s = w.iter().fold(Neumaier::default(), |mut a, &v| {
                a.add(v);
                a
            });
            assert!((s.total() - 2.0).abs() < 2e-15, "n={n} sum={}", s.total());
            let deg = (2 * n - 1).min(40) & !1;
            let mut a = Neumaier::default();
            for (xi, wi) in x.iter().zip(&w) {
                a.add(wi * xi.powi(deg as i32));
            }
            assert!(
                (a.total() - 2.0 / (deg as f64 + 1.0)).abs() < 2e-15,
                "n={n}"
            );
            if n >= 8 {
                let mut e = Neumaier::default();
                for (xi, wi) in x.iter().zip(&w) {
                    e.add(wi * xi.exp());
                }
                let exact = 1f64.exp() - (-1f64).exp();
                assert!(
                    (e.total() - exact).abs() < 2e-15,
                    "n={n} err={}",
                    e.total() - exact
                );
            }
        }
    }

    #[test]
    fn polynomial_means() {
        // p(x, y) = 3x⁵y² − x²y³ + 2xy + 1 on [−1, 2] × [0.5, 1.5].
        let p = |x: f64, y: f64| 3.0 * x.powi(5) * y * y - x * x * y.powi(3) + 2.0 * x * y + 1.0;
        let r = Rect::new(-1.0, 2.0, 0.5, 1.5);
        let mx = |k: i32| (2f64.powi(k + 1) - (-1f64).powi(k + 1)) / (f64::from(k + 1) * 3.0);
        let my = |k: i32| (1.5f64.powi(k + 1) - 0.5f64.powi(k + 1)) / f64::from(k + 1);
        let exact = 3.0 * mx(5) * my(2) - mx(2) * my(3) + 2.0 * mx(1) * my(1) + 1.0;
        // Gauss–Legendre with 3×3 nodes is exact for degree ≤ 5 per axis.
        let gl = estimate_mean(&p, r, SamplerKind::GaussLegendre, 9, 0, 0);
        assert!(
            (gl.mean - exact).abs() < 1e-13 * exact.abs(),
            "{} vs {exact}",
            gl.mean
        );
        // Midpoint rule is exact for bilinear functions.
        let bil = |x: f64, y: f64| 2.0 * x * y - 3.0 * x + y + 0.25;
        let ex_bil = 2.0 * mx(1) * my(1) - 3.0 * mx(1) + my(1) + 0.25;
        let g = estimate_mean(&bil, r, SamplerKind::Grid, 49, 0, 0);
        assert!((g.mean - ex_bil).abs() < 1e-14, "{} vs {ex_bil}", g.mean);
        // Midpoint on the quintic: error O(h²), within its Richardson estimate.
        let g = estimate_mean(&p, r, SamplerKind::Grid, 200 * 200, 0, 0);
        assert!((g.mean - exact).abs() < g.std_error && g.std_error < 1e-3 * exact.abs());
        // Stochastic samplers: within 5 standard errors, which are small.
        for kind in STOCHASTIC {
            let e = estimate_mean(&p, r, kind, 1 << 16, 16, 3);
            assert!(
                (e.mean - exact).abs() < 5.0 * e.std_error,
                "{kind:?} {e:?} vs {exact}"
            );
            assert!(e.std_error < 0.02 * exact.abs(), "{kind:?} {e:?}");
        }
    }

    #[test]
    fn smooth_function_means() {
        let exact = smooth_exact();
        // Gauss–Legendre: exponential convergence, machine precision by n = 10.
        let mut errs = Vec::new();
        for n in 1..=10u64 {
            let e = estimate_mean(
                &smooth,
                SMOOTH_RECT,
                SamplerKind::GaussLegendre,
                n * n,
                0,
                0,
            );
            errs.push((e.mean - exact).abs());
            if n >= 2 {
                assert!((e.mean - exact).abs() <= e.std_error, "n={n}");
            }
        }
        // n = 2 → 3 → 4 → 5 each gain more than a factor 20 (n = 1 is lucky here).
        for n in 2..5 {
            assert!(errs[n] < 0.05 * errs[n - 1], "GL not exponential: {errs:?}");
        }
        assert!(errs[9] < 4e-16 * 4.0, "{errs:?}");
        // Large n still exact to rounding (checks the nodes for n = 2048).
        let e = estimate_mean(
            &smooth,
            SMOOTH_RECT,
            SamplerKind::GaussLegendre,
            2048 * 2048,
            0,
            0,
        );
        assert!((e.mean - exact).abs() < 1e-14, "{}", e.mean - exact);
        // Midpoint rule: error ∝ h² = 1/N, slope −1 ± 0.02, Richardson bound holds.
        let (mut ns, mut es) = (Vec::new(), Vec::new());
        for n in [8u64, 16, 32, 64, 128, 256] {
            let e = estimate_mean(&smooth, SMOOTH_RECT, SamplerKind::Grid, n * n, 0, 0);
            let err = (e.mean - exact).abs();
            assert!(
                err < e.std_error && e.std_error < 5.0 * err,
                "n={n} {err} {}",
                e.std_error
            );
            ns.push((n * n) as f64);
            es.push(err);
        }
        let s = slope(&ns, &es);
        assert!((s + 1.0).abs() < 0.02, "midpoint slope {s}");
        // Stochastic samplers on a smooth function: honest and accurate.
        for kind in STOCHASTIC {
            let e = estimate_mean(&smooth, SMOOTH_RECT, kind, 1 << 16, 16, 11);
            assert!((e.mean - exact).abs() < 5.0 * e.std_error, "{kind:?} {e:?}");
        }
        // Scrambled Sobol' / stratified beat plain MC by a wide margin on smooth f.
        let mc = estimate_mean(&smooth, SMOOTH_RECT, SamplerKind::Random, 1 << 16, 16, 1);
        let qmc = estimate_mean(&smooth, SMOOTH_RECT, SamplerKind::Sobol, 1 << 16, 16, 1);
        assert!(qmc.std_error < 0.01 * mc.std_error, "{qmc:?} {mc:?}");
    }

    /// Off-centre disk of radius 0.4 wholly inside the square: a long edge through
    /// the pixel, so the asymptotic rates show from small budgets on.
    fn small_disk(x: f64, y: f64) -> f64 {
        let (dx, dy) = (x - 0.1, y - 0.05);
        if dx * dx + dy * dy < 0.16 {
            1.0
        } else {
            0.0
        }
    }
    const SMALL_DISK_EXACT: f64 = std::f64::consts::PI * 0.16;

    type Integrand<'a> = &'a (dyn Fn(f64, f64) -> f64 + Sync);

    /// RMS error over `seeds` runs at each total budget; returns the log-log slope.
    fn rms_slope(
        f: Integrand,
        exact: f64,
        kind: SamplerKind,
        budgets: &[u64],
        replicas: u32,
        seeds: u64,
    ) -> f64 {
        let mut ns = Vec::new();
        let mut rms = Vec::new();
        for &b in budgets {
            let mut s2 = 0.0;
            let mut used = 0;
            for seed in 0..seeds {
                let e = estimate_mean(&f, SQUARE, kind, b, replicas, seed);
                s2 += (e.mean - exact).powi(2);
                used = e.samples;
            }
            ns.push(used as f64);
            rms.push((s2 / seeds as f64).sqrt());
        }
        let s = slope(&ns, &rms);
        let rms_s: Vec<String> = rms.iter().map(|r| format!("{r:.2e}")).collect();
        eprintln!("{kind:?}: N {ns:?} rms {rms_s:?} slope {s:.3}");
        s
    }

    /// Expected: Random −½, Stratified −¾ (discontinuity), Sobol −¾ … −1. Fitted over
    /// RMS errors of 16–32 seeds (slope noise ≈ ±0.05); tolerances below.
    #[test]
    fn disk_convergence_rates() {
        let cases: [(Integrand, f64, Vec<u64>, u64); 2] = [
            // The specified disk (ρ = 0.7, corners cut off): the error lives in four
            // corners of ~0.01 size, so the asymptotic regime starts near 2^16.
            (
                &disk,
                disk_exact(),
                (16..=22).step_by(2).map(|k| 1u64 << k).collect(),
                16,
            ),
            (
                &small_disk,
                SMALL_DISK_EXACT,
                (10..=18).step_by(2).map(|k| 1u64 << k).collect(),
                32,
            ),
        ];
        for (f, exact, budgets, seeds) in &cases {
            let s = rms_slope(*f, *exact, SamplerKind::Random, budgets, 4, *seeds);
            assert!((-0.62..=-0.38).contains(&s), "random slope {s}");
            let s = rms_slope(*f, *exact, SamplerKind::Stratified, budgets, 4, *seeds);
            assert!((-0.9..=-0.62).contains(&s), "stratified slope {s}");
            let s = rms_slope(*f, *exact, SamplerKind::Sobol, budgets, 4, *seeds);
            assert!((-1.1..=-0.62).contains(&s), "sobol slope {s}");
        }
        // Deterministic rules on a discontinuous indicator: the error is erratic
        // (roughly N^-3/4 on average for the grid); require clear convergence over
        // n = 32 … 2048.
        for (f, exact, name) in [
            (&disk as Integrand, disk_exact(), "disk 0.7"),
            (&small_disk, SMALL_DISK_EXACT, "disk 0.4"),
        ] {
            for kind in [SamplerKind::Grid, SamplerKind::GaussLegendre] {
                let (mut ns, mut es) = (Vec::new(), Vec::new());
                for k in 0..=24 {
                    let n = (32.0 * 2f64.powf(f64::from(k) / 4.0)).round() as u64;
                    let e = estimate_mean(&f, SQUARE, kind, n * n, 0, 0);
                    ns.push((n * n) as f64);
                    es.push((e.mean - exact).abs().max(1e-17));
                }
                let s = slope(&ns, &es);
                eprintln!("{kind:?} on {name}: slope {s:.3}");
                assert!(s < -0.4, "{kind:?} on {name}: slope {s}");
            }
        }
    }

    /// 100 seeded runs of 16 replicas: |error| < 3σ in ≥ 95 of 100 (Student t with
    /// 15 d.o.f. predicts 99.1; 3000-run experiments gave 99.3–99.5 %).
    #[test]
    fn std_error_is_honest() {
        let cases: [(Integrand, f64, u64); 2] = [
            (&disk, disk_exact(), 1 << 14),
            (&small_disk, SMALL_DISK_EXACT, 1 << 10),
        ];
        for (f, exact, per) in cases {
            for kind in STOCHASTIC {
                let inside = (0..100u64)
                    .filter(|&seed| {
                        let e = estimate_mean(&f, SQUARE, kind, 16 * per, 16, seed);
                        (e.mean - exact).abs() < 3.0 * e.std_error
                    })
                    .count();
                eprintln!("{kind:?}, {per} points/replica: {inside}/100 within 3σ");
                assert!(inside >= 95, "{kind:?}: only {inside}/100 within 3σ");
            }
        }
    }

    #[test]
    fn sobol_first_points_match_tables() {
        let d1 = [0.0, 0.5, 0.75, 0.25, 0.375, 0.875, 0.625, 0.125];
        let d2 = [0.0, 0.5, 0.25, 0.75, 0.375, 0.875, 0.125, 0.625];
        for i in 0..8 {
            assert_eq!(sobol_point(i as u64), [d1[i], d2[i]], "point {i}");
        }
        // Points 8..15, worked by hand from v = (.1, .11, .101, .1111)₂ for
        // dimension 2 and gray(8..15) = 12, 13, 15, 14, 10, 11, 9, 8.
        let d1 = [
            0.1875, 0.6875, 0.9375, 0.4375, 0.3125, 0.8125, 0.5625, 0.0625,
        ];
        let d2 = [
            0.3125, 0.8125, 0.0625, 0.5625, 0.1875, 0.6875, 0.4375, 0.9375,
        ];
        for i in 0..8 {
            assert_eq!(sobol_point(8 + i as u64), [d1[i], d2[i]], "point {}", 8 + i);
        }
        // m_k = 1, 3, 5, 15, 17, 51 for x + 1.
        for (k, m) in [1u64, 3, 5, 15, 17, 51].iter().enumerate() {
            assert_eq!(SOBOL_V[1][k], m << (63 - k));
        }
        // Dimension 2's generator matrix is Pascal's triangle mod 2 over all 64 bits:
        // bit (63 − j) of v_{k+1} is C(k, j) mod 2 = [j ⊆ k].
        for k in 0..64u32 {
            for j in 0..64u32 {
                let bit = (SOBOL_V[1][k as usize] >> (63 - j)) & 1;
                assert_eq!(bit == 1, j <= k && (j & k) == j, "k={k} j={j}");
            }
        }
        // Dimension 1 is the van der Corput radical inverse of gray(i), for 64-bit i.
        for i in (0..2000u64).chain([(1 << 40) + 12345, u64::MAX - 7, 0xdead_beef_cafe_f00d]) {
            let g = i ^ (i >> 1);
            assert_eq!(sobol_u64(i)[0], g.reverse_bits(), "i={i}");
        }
        // Incremental Gray-code update matches direct evaluation across 2^32.
        let start = (1u64 << 32) - 5;
        let mut p = sobol_u64(start);
        for idx in start..start + 10 {
            assert_eq!(p, sobol_u64(idx));
            let k = (idx + 1).trailing_zeros() as usize;
            p[0] ^= SOBOL_V[0][k];
            p[1] ^= SOBOL_V[1][k];
        }
    }

    /// Checks that `pts` (2^m points as 64-bit fractions) form a (0, m, 2)-net.
    fn is_net(pts: &[[u64; 2]], m: u32) -> bool {
        assert_eq!(pts.len(), 1 << m);
        (0..=m).all(|a| {
            let b = m - a;
            let mut seen = vec![false; 1 << m];
            pts.iter().all(|p| {
                let cx = if a == 0 { 0 } else { p[0] >> (64 - a) };
                let cy = if b == 0 { 0 } else { p[1] >> (64 - b) };
                let cell = ((cx << b) | cy) as usize;
                !std::mem::replace(&mut seen[cell], true)
            })
        })
    }

    fn scrambled_points(seed: u64, replica: u64, start: u64, count: u64) -> Vec<[u64; 2]> {
        let sc = sobol_scramblers(replica_seed(seed, replica));
        (start..start + count)
            .map(|i| {
                let p = sobol_u64(i);
                [sc[0].apply(p[0]), sc[1].apply(p[1])]
            })
            .collect()
    }

    #[test]
    fn scrambled_sobol_is_a_net() {
        for m in 4..=10u32 {
            let plain: Vec<[u64; 2]> = (0..1u64 << m).map(sobol_u64).collect();
            assert!(is_net(&plain, m), "unscrambled m={m}");
            for (seed, replica) in [(0u64, 0u64), (0, 1), (7, 3), (12345, 15)] {
                let pts = scrambled_points(seed, replica, 0, 1 << m);
                assert!(is_net(&pts, m), "m={m} seed={seed} replica={replica}");
                // Also as the f64 coordinates the estimator uses.
                let n = 1u64 << m;
                let mut ok = true;
                for a in 0..=m {
                    let (sa, sb) = ((1u64 << a) as f64, (1u64 << (m - a)) as f64);
                    let mut seen = vec![false; n as usize];
                    for p in &pts {
                        let cx = (u64_to_unit(p[0]) * sa) as u64;
                        let cy = (u64_to_unit(p[1]) * sb) as u64;
                        ok &= !std::mem::replace(&mut seen[((cx << (m - a)) | cy) as usize], true);
                    }
                }
                assert!(ok, "f64 m={m}");
            }
        }
        // Beyond 16 bits, and a later block of the (0, 2)-sequence.
        assert!(is_net(&scrambled_points(99, 2, 0, 1 << 18), 18));
        assert!(is_net(&scrambled_points(99, 2, 5 << 12, 1 << 12), 12));
        // Full resolution: low-order bits of the f64 coordinates are populated.
        let pts = scrambled_points(1, 0, 0, 256);
        let low = pts.iter().fold(0u64, |acc, p| {
            acc | ((p[0] >> 11) & 0xfffff) | ((p[1] >> 11) & 0xfffff)
        });
        assert_eq!(low, 0xfffff);
        // Different replicas are scrambled differently.
        assert_ne!(scrambled_points(1, 0, 0, 16), scrambled_points(1, 1, 0, 16));
    }

    #[test]
    fn samples_and_replicas_reported() {
        let f = |x: f64, y: f64| x + y;
        let e = estimate_mean(&f, SQUARE, SamplerKind::Grid, 1000, 5, 0);
        assert_eq!((e.samples, e.replicas), (31 * 31 + 16 * 16, 1));
        let e = estimate_mean(&f, SQUARE, SamplerKind::Grid, 0, 5, 0);
        assert_eq!((e.samples, e.std_error), (1, f64::INFINITY));
        let e = estimate_mean(&f, SQUARE, SamplerKind::Random, 1000, 3, 0);
        assert_eq!((e.samples, e.replicas), (999, 3));
        let e = estimate_mean(&f, SQUARE, SamplerKind::Stratified, 1000, 4, 0);
        assert_eq!((e.samples, e.replicas), (4 * 15 * 15, 4));
        let e = estimate_mean(&f, SQUARE, SamplerKind::Sobol, 1000, 4, 0);
        assert_eq!((e.samples, e.replicas), (4 * 256, 4));
        let e = estimate_mean(&f, SQUARE, SamplerKind::Sobol, 10, 1, 0);
        assert_eq!((e.samples, e.replicas), (2 * 4, 2));
        let e = estimate_mean(&f, SQUARE, SamplerKind::Random, 0, 0, 0);
        assert_eq!((e.samples, e.replicas), (2, 2));
        assert!(e.mean.is_finite() && e.std_error.is_finite());
    }

    #[test]
    fn deterministic_and_seed_dependent() {
        for kind in ALL {
            // 2^20 samples: many chunks and several parallel batches.
            let a = estimate_mean(&disk, SQUARE, kind, 1 << 20, 8, 42);
            let b = estimate_mean(&disk, SQUARE, kind, 1 << 20, 8, 42);
            assert_eq!(a.mean.to_bits(), b.mean.to_bits(), "{kind:?}");
            assert_eq!(a.std_error.to_bits(), b.std_error.to_bits(), "{kind:?}");
            let c = estimate_mean(&disk, SQUARE, kind, 1 << 20, 8, 43);
            if STOCHASTIC.contains(&kind) {
                assert_ne!(a.mean.to_bits(), c.mean.to_bits(), "{kind:?}");
            } else {
                assert_eq!(a, c);
            }
        }
    }

    #[test]
    fn independent_of_thread_count() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                ALL.iter()
                    .flat_map(|&kind| {
                        [(1u64 << 19) + 777, 3 * CHUNK + 5].map(|n| {
                            let e = estimate_mean(&smooth, SMOOTH_RECT, kind, n, 6, 9);
                            (e.mean.to_bits(), e.std_error.to_bits(), e.samples)
                        })
                    })
                    .collect::<Vec<_>>()
            })
        };
        let one = run(1);
        assert_eq!(one, run(2));
        assert_eq!(one, run(3));
    }

    #[test]
    fn compensated_summation() {
        // 1 + 2^24 × 2^-53: naive summation loses every small term.
        let mut acc = Neumaier::default();
        acc.add(1.0);
        for _ in 0..1 << 24 {
            acc.add(f64::EPSILON / 2.0);
        }
        assert_eq!(acc.total(), 1.0 + (1u64 << 24) as f64 * f64::EPSILON / 2.0);
        let mut inf = Neumaier::default();
        inf.add(f64::INFINITY);
        inf.add(1.0);
        assert_eq!(inf.total(), f64::INFINITY);
    }
}
