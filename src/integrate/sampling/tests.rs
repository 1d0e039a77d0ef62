//! The estimators against closed forms: rates, error bars, determinism, Sobol' tables.

use super::replicas::{replica_seed, sobol_count};
use super::rules::isqrt;
use super::*;
use crate::numeric::gauss_legendre::gauss_legendre;
use crate::numeric::rng::u64_to_unit;
use crate::numeric::sobol::{sobol_point, sobol_scramblers, sobol_u64, SOBOL_V};

const ALL: [Sampler; 5] = Sampler::ALL;
const STOCHASTIC: [Sampler; 3] = [Sampler::Random, Sampler::Stratified, Sampler::Sobol];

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
    let est = estimate_mean(&disk, SQUARE, Sampler::Grid, 4000 * 4000, 0, 0);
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
    let gl = estimate_mean(&p, r, Sampler::GaussLegendre, 9, 0, 0);
    assert!(
        (gl.mean - exact).abs() < 1e-13 * exact.abs(),
        "{} vs {exact}",
        gl.mean
    );
    // Midpoint rule is exact for bilinear functions.
    let bil = |x: f64, y: f64| 2.0 * x * y - 3.0 * x + y + 0.25;
    let ex_bil = 2.0 * mx(1) * my(1) - 3.0 * mx(1) + my(1) + 0.25;
    let g = estimate_mean(&bil, r, Sampler::Grid, 49, 0, 0);
    assert!((g.mean - ex_bil).abs() < 1e-14, "{} vs {ex_bil}", g.mean);
    // Midpoint on the quintic: error O(h²), within its Richardson estimate.
    let g = estimate_mean(&p, r, Sampler::Grid, 200 * 200, 0, 0);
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
        let e = estimate_mean(&smooth, SMOOTH_RECT, Sampler::GaussLegendre, n * n, 0, 0);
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
        Sampler::GaussLegendre,
        2048 * 2048,
        0,
        0,
    );
    assert!((e.mean - exact).abs() < 1e-14, "{}", e.mean - exact);
    // Midpoint rule: error ∝ h² = 1/N, slope −1 ± 0.02, Richardson bound holds.
    let (mut ns, mut es) = (Vec::new(), Vec::new());
    for n in [8u64, 16, 32, 64, 128, 256] {
        let e = estimate_mean(&smooth, SMOOTH_RECT, Sampler::Grid, n * n, 0, 0);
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
    let mc = estimate_mean(&smooth, SMOOTH_RECT, Sampler::Random, 1 << 16, 16, 1);
    let qmc = estimate_mean(&smooth, SMOOTH_RECT, Sampler::Sobol, 1 << 16, 16, 1);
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
    kind: Sampler,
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
        let s = rms_slope(*f, *exact, Sampler::Random, budgets, 4, *seeds);
        assert!((-0.62..=-0.38).contains(&s), "random slope {s}");
        let s = rms_slope(*f, *exact, Sampler::Stratified, budgets, 4, *seeds);
        assert!((-0.9..=-0.62).contains(&s), "stratified slope {s}");
        let s = rms_slope(*f, *exact, Sampler::Sobol, budgets, 4, *seeds);
        assert!((-1.1..=-0.62).contains(&s), "sobol slope {s}");
    }
    // Deterministic rules on a discontinuous indicator: the error is erratic
    // (roughly N^-3/4 on average for the grid); require clear convergence over
    // n = 32 … 2048.
    for (f, exact, name) in [
        (&disk as Integrand, disk_exact(), "disk 0.7"),
        (&small_disk, SMALL_DISK_EXACT, "disk 0.4"),
    ] {
        for kind in [Sampler::Grid, Sampler::GaussLegendre] {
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
    let e = estimate_mean(&f, SQUARE, Sampler::Grid, 1000, 5, 0);
    assert_eq!((e.samples, e.replicas), (31 * 31 + 16 * 16, 1));
    let e = estimate_mean(&f, SQUARE, Sampler::Grid, 0, 5, 0);
    assert_eq!((e.samples, e.std_error), (1, f64::INFINITY));
    let e = estimate_mean(&f, SQUARE, Sampler::Random, 1000, 3, 0);
    assert_eq!((e.samples, e.replicas), (999, 3));
    let e = estimate_mean(&f, SQUARE, Sampler::Stratified, 1000, 4, 0);
    assert_eq!((e.samples, e.replicas), (4 * 15 * 15, 4));
    let e = estimate_mean(&f, SQUARE, Sampler::Sobol, 1000, 4, 0);
    assert_eq!((e.samples, e.replicas), (4 * 256, 4));
    let e = estimate_mean(&f, SQUARE, Sampler::Sobol, 10, 1, 0);
    assert_eq!((e.samples, e.replicas), (2 * 4, 2));
    let e = estimate_mean(&f, SQUARE, Sampler::Random, 0, 0, 0);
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
