//! The sensor model against its definitions and closed forms (issue #13): the electron chain,
//! the statistics of the noisy DN, exact Poisson tails, motion blur, PSF energy and the
//! point-source Gaussian PSF.
//!
//! Statistical bounds are set at about 5 standard errors (two-sided p ≈ 1e-6 per check) and
//! every case uses fixed seeds, so a run is deterministic; each comment says what size of
//! fault the check is able to catch (tried by planting that fault).

use lunacam::camera::regime::{falloff_start_distance, plateau_end_distance, SphereView};
use lunacam::camera::sensor::noise::{quantised_moments, sample_dn, DrawKey};
use lunacam::camera::sensor::psf::{
    centre_stencil, convolve_frame, gaussian_disk_fraction, gaussian_pixel_weight, Kernel,
};
use lunacam::camera::sensor::rng::{PixelStream, Purpose};
use lunacam::camera::sensor::special::{gauss_legendre, normal_pdf};
use lunacam::camera::sensor::{blur, exposure, normal, poisson, Expected, SensorPlan};
use lunacam::camera::Weighting;
use lunacam::integrate::exact::coverage;

/// χ²_k quantile by Wilson–Hilferty at standard-normal z.
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

const Z: f64 = 4.89; // two-sided p = 1e-6

fn dn_samples(sensor: &SensorPlan, signal_e: f64, dark_e: f64, n: u64) -> Vec<f64> {
    (0..n)
        .map(|seed| {
            sample_dn(
                sensor,
                signal_e,
                dark_e,
                DrawKey {
                    seed,
                    frame: 17,
                    pixel: 12_345,
                },
            )
        })
        .collect()
}

fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|&v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
    (m, v)
}

/// Mean within 5 SE of the exact quantised mean, and the sample variance inside the χ² band
/// of `model_var`.
fn check_dn(sensor: &SensorPlan, signal_e: f64, dark_e: f64, n: u64, model_var: Option<f64>) {
    let x = dn_samples(sensor, signal_e, dark_e, n);
    let (m, v) = mean_var(&x);
    let (em, ev) = quantised_moments(sensor, signal_e + dark_e);
    let se = (ev / n as f64).sqrt();
    if ev == 0.0 {
        assert!(
            x.iter().all(|&d| d == em),
            "S={signal_e}: a constant DN {em} expected"
        );
        return;
    }
    assert!(
        (m - em).abs() <= 5.0 * se,
        "S={signal_e}: mean {m} vs exact {em} ± {se}"
    );
    let k = (n - 1) as f64;
    for (name, var) in [("exact", Some(ev)), ("model", model_var)] {
        let Some(var) = var else { continue };
        let stat = k * v / var;
        let (lo, hi) = (chi2_quantile(k, -Z), chi2_quantile(k, Z));
        assert!(
            stat > lo && stat < hi,
            "S={signal_e}: variance {v} vs {name} {var}: χ² {stat} outside [{lo}, {hi}]"
        );
    }
}

#[test]
fn signal_electrons_match_the_formula_to_1e_12() {
    // S = π(D/2)²·τ·G_pix·L̄·t·QE·λ/(hc), written out here independently of the library's order.
    let s = SensorPlan::example();
    let (f, p) = (0.05f64, 10e-6f64);
    let u = 0.5 * p / f;
    let sq = (u * u + 1.0).sqrt();
    let g_pix = 4.0 * (u / sq) * (u / sq).atan(); // PHYSICS.md
    for &(l, t) in &[(100.0, 1e-3), (1e-20, 2.0), (3.3e3, 1e-6)] {
        let d = f / s.f_number;
        let want = std::f64::consts::PI
            * (d / 2.0)
            * (d / 2.0)
            * s.transmission
            * g_pix
            * l
            * t
            * s.quantum_efficiency
            * s.wavelength_m
            / (6.626_070_15e-34 * 299_792_458.0);
        let got = Expected::from_radiance(&s, f, g_pix, l, t);
        assert!(
            (got.signal_e / want - 1.0).abs() < 1e-12,
            "{} vs {want}",
            got.signal_e
        );
        assert_eq!(got.dark_e, s.dark_current_e_s * t);
    }
    assert!(
        (Weighting::Irradiance.centre_pixel_integral(u) / g_pix - 1.0).abs() < 1e-15,
        "G_pix is the irradiance pixel integral"
    );
}

#[test]
fn dn_statistics_with_dithering_noise() {
    // σ/g = 16/2: E[DN] = bias + (S+D)/g − ½ and var = (S + D + σ_r² + g²/12)/g².
    // Catches floor → round (½ DN ≈ 9 SE; tried) and any error of the total variance beyond
    // the χ² band of ±4.9 % (a read noise 5 % off changes it by only 0.9 % here: the
    // read-dominated case below pins that).
    let s = SensorPlan::example();
    let dark = 0.01;
    let signal = 250.0;
    let model = (signal + dark + 25.0 + 4.0 / 12.0) / 4.0;
    check_dn(&s, signal, dark, 20_000, Some(model));
    let (em, _) = quantised_moments(&s, signal + dark);
    assert!((em - (100.0 + (signal + dark) / 2.0 - 0.5)).abs() < 1e-6);
}

#[test]
fn dn_statistics_read_noise_dominated() {
    // S = 10, σ_r = 5, g = 1: variance 35.09, 71 % of it read noise. Catches a read noise 5 %
    // off (variance −7 %, χ² band ±4.9 %; tried: χ² 18644 below 19036).
    let s = SensorPlan {
        gain_e_per_dn: 1.0,
        ..SensorPlan::example()
    };
    check_dn(&s, 10.0, 0.01, 20_000, Some(10.01 + 25.0 + 1.0 / 12.0));
}

#[test]
fn dn_statistics_when_quantisation_dominates() {
    // σ_r = 0.3 e⁻, g = 4 e⁻/DN, S = 0.5: σ/g ≈ 0.2, so the dithered ½-DN rule does not hold;
    // the exact expectation of the quantised value is the reference. Catches floor → round
    // (+0.36 DN = 110 SE; tried). It is blind to the read noise's size (P(R < 0) = ½ whatever
    // σ_r): the read-dominated case pins that.
    let s = SensorPlan {
        read_noise_e: 0.3,
        gain_e_per_dn: 4.0,
        ..SensorPlan::example()
    };
    check_dn(&s, 0.5, 0.0, 20_000, None);
    let (em, _) = quantised_moments(&s, 0.5);
    let naive = 100.0 + 0.5 / 4.0 - 0.5;
    assert!(
        (em - naive).abs() > 0.05,
        "the exact mean {em} differs from the ½-DN rule {naive}"
    );
}

#[test]
fn dn_statistics_near_and_at_the_clips() {
    // The full well below full scale: FW/g + bias = 2100 DN; S + D at the well: the Poisson
    // count is clipped, then read noise is added.
    let well = SensorPlan {
        full_well_e: 4000.0,
        ..SensorPlan::example()
    };
    check_dn(&well, 4000.0, 0.0, 20_000, None);
    check_dn(&well, 1e7, 0.0, 20_000, None); // far past the well: min(N, FW) = FW
                                             // ADC full scale: 4095 DN = bias + 7990 e⁻; the sensor clips at full scale before
                                             // the well. Straddling full scale, and far past it (every sample exactly 4095).
    let s = SensorPlan::example();
    check_dn(&s, 7990.0, 0.0, 20_000, None);
    let x = dn_samples(&s, 1e6, 0.0, 10_000);
    assert!(x.iter().all(|&d| d == 4095.0));
    // Bias 0 and no light: the lower clip at 0 DN takes half the read noise.
    let zero = SensorPlan {
        bias_dn: 0,
        ..SensorPlan::example()
    };
    check_dn(&zero, 0.0, 0.0, 20_000, None);
    let (em, _) = quantised_moments(&zero, 0.0);
    assert!(em > 0.5, "clipping at 0 lifts the mean above −½: {em}");
}

/// Counts of Poisson draws keyed by seed.
fn poisson_draws(lambda: f64, n: u64) -> Vec<f64> {
    (0..n)
        .map(|seed| poisson::sample(lambda, &mut PixelStream::new(seed, 3, 99, Purpose::Shot)))
        .collect()
}

/// χ² goodness of fit over bins of `width` counts (tails pooled until each bin expects ≥ 20).
fn poisson_chi2(lambda: f64, draws: &[f64], width: f64) -> (f64, f64) {
    let n = draws.len() as f64;
    let s = lambda.sqrt();
    let lo = (lambda - 12.0 * s - 12.0).max(0.0).floor();
    let hi = (lambda + 12.0 * s + 12.0).ceil();
    let nb = ((hi - lo + 1.0) / width).ceil() as usize;
    let mut p = vec![0.0; nb];
    let mut o = vec![0.0; nb];
    let mut k = lo;
    while k <= hi {
        p[((k - lo) / width) as usize] += poisson::ln_pmf(k, lambda).exp();
        k += 1.0;
    }
    for &d in draws {
        let b = (((d - lo) / width).floor().max(0.0) as usize).min(nb - 1);
        o[b] += 1.0;
    }
    // Pool from both ends until each bin expects at least 20.
    let mut bins: Vec<(f64, f64)> = Vec::new();
    let (mut ap, mut ao) = (0.0, 0.0);
    for i in 0..nb {
        ap += p[i];
        ao += o[i];
        if ap * n >= 20.0 {
            bins.push((ap, ao));
            ap = 0.0;
            ao = 0.0;
        }
    }
    if let Some(last) = bins.last_mut() {
        last.0 += ap;
        last.1 += ao;
    }
    let stat: f64 = bins
        .iter()
        .map(|&(p, o)| (o - n * p).powi(2) / (n * p))
        .sum();
    let df = (bins.len() - 1) as f64;
    (stat, chi2_quantile(df, Z))
}

/// The observed frequency of {N ≥ k} against the exact tail, within 5 binomial SE.
fn check_tail(lambda: f64, draws: &[f64], k: f64, upper: bool) {
    let n = draws.len() as f64;
    let s = lambda.sqrt();
    let lo = (lambda - 12.0 * s - 12.0).max(0.0).floor();
    let hi = (lambda + 12.0 * s + 12.0).ceil();
    let mut p = 0.0;
    let mut j = lo;
    while j <= hi {
        if (upper && j >= k) || (!upper && j <= k) {
            p += poisson::ln_pmf(j, lambda).exp();
        }
        j += 1.0;
    }
    let obs = draws
        .iter()
        .filter(|&&d| if upper { d >= k } else { d <= k })
        .count() as f64
        / n;
    let se = (p * (1.0 - p) / n).sqrt();
    assert!(
        (obs - p).abs() <= 5.0 * se,
        "λ={lambda}: P(N {} {k}) observed {obs} vs exact {p} ± {se}",
        if upper { "≥" } else { "≤" }
    );
}

#[test]
fn poisson_is_exact_at_small_counts() {
    // λ = 0.1 and 3, 10⁵ draws each: χ² over every count, and the tails. Catches the rate
    // 2 % off at λ = 3 (tried: χ² 95 against a bound of 52).
    for &lambda in &[0.1, 3.0] {
        let d = poisson_draws(lambda, 100_000);
        let (stat, crit) = poisson_chi2(lambda, &d, 1.0);
        assert!(stat < crit, "λ={lambda}: χ² {stat} ≥ {crit}");
        let (m, v) = mean_var(&d);
        let se = (lambda / d.len() as f64).sqrt();
        assert!((m - lambda).abs() < 5.0 * se, "λ={lambda}: mean {m}");
        assert!(
            (v / lambda - 1.0).abs()
                < 5.0 * (2.0 / d.len() as f64 + 1.0 / (lambda * d.len() as f64)).sqrt()
        );
    }
    let d = poisson_draws(0.1, 100_000);
    check_tail(0.1, &d, 2.0, true); // 4.7e-3
    check_tail(0.1, &d, 3.0, true); // 1.5e-4
    check_tail(0.1, &d, 0.0, false); // e^{-0.1}
    let d = poisson_draws(3.0, 100_000);
    check_tail(3.0, &d, 9.0, true); // 3.8e-3
    check_tail(3.0, &d, 0.0, false); // 5.0e-2
}

#[test]
fn poisson_is_exact_at_ten_thousand_electrons() {
    // λ = 1e4 by PTRS, 4·10⁶ draws: χ² over bins of 50 counts (σ/2), the tails at ±3σ and ±4σ,
    // and the skewness. A rounded normal approximation N(λ, λ) lacks Poisson's skewness
    // 1/√λ = 0.01: the skewness check separates the two by 8 SE (bound at 4 SE) and χ² rises by
    // ~n·γ²/6 ≈ 67 over a band of ~25 (both tried: the approximation fails both). The tails
    // catch a variance 3 % off.
    let lambda = 1e4;
    let d = poisson_draws(lambda, 4_000_000);
    let (stat, crit) = poisson_chi2(lambda, &d, 50.0);
    assert!(stat < crit, "χ² {stat} ≥ {crit}");
    check_tail(lambda, &d, lambda + 300.0, true);
    check_tail(lambda, &d, lambda - 300.0, false);
    check_tail(lambda, &d, lambda + 400.0, true);
    check_tail(lambda, &d, lambda - 400.0, false);
    // Sample skewness about the sample mean: SE √(6/n) for a near-normal law.
    let n = d.len() as f64;
    let (m, v) = mean_var(&d);
    let m3 = d.iter().map(|&x| (x - m).powi(3)).sum::<f64>() / n;
    let skew = m3 / v.powf(1.5);
    let se = (6.0 / n).sqrt();
    assert!(
        (skew - 0.01).abs() < 4.0 * se,
        "skewness {skew} vs 0.01 ± {se}"
    );
}

#[test]
fn poisson_switch_between_inversion_and_ptrs_is_seamless() {
    // Either side of λ = 10, where the method changes.
    for &lambda in &[9.999, 10.0, 25.0] {
        let d = poisson_draws(lambda, 100_000);
        let (stat, crit) = poisson_chi2(lambda, &d, 1.0);
        assert!(stat < crit, "λ={lambda}: χ² {stat} ≥ {crit}");
    }
}

/// χ² of `draws` against the probabilities of the bins between `edges` (with a bin below the
/// first edge and one above the last), pooled until each bin expects ≥ 20; (statistic, bound).
fn binned_chi2(draws: &[f64], edges: &[f64], cdf: impl Fn(f64) -> f64) -> (f64, f64) {
    let n = draws.len() as f64;
    let nb = edges.len() + 1;
    let mut o = vec![0.0; nb];
    for &x in draws {
        o[edges.partition_point(|&e| e <= x)] += 1.0;
    }
    let mut p = vec![cdf(edges[0])];
    p.extend(edges.windows(2).map(|w| cdf(w[1]) - cdf(w[0])));
    p.push(1.0 - cdf(edges[edges.len() - 1]));
    let mut bins: Vec<(f64, f64)> = Vec::new();
    let (mut ap, mut ao) = (0.0, 0.0);
    for i in 0..nb {
        ap += p[i];
        ao += o[i];
        if ap * n >= 20.0 {
            bins.push((ap, ao));
            (ap, ao) = (0.0, 0.0);
        }
    }
    let last = bins.last_mut().unwrap();
    last.0 += ap;
    last.1 += ao;
    let stat = bins
        .iter()
        .map(|&(p, o)| (o - n * p).powi(2) / (n * p))
        .sum();
    (stat, chi2_quantile((bins.len() - 1) as f64, Z))
}

#[test]
fn the_read_noise_normal_is_exact() {
    // 4·10⁶ ziggurat deviates keyed by seed: a χ² over 200 bins of 0.05 on [−5, 5] (plus the
    // tails), the mean, the variance (χ² band) and the frequency beyond the ziggurat's tail
    // start r = 3.654. Catches σ 2 % off (tried: χ² 3397 over a bound of 275; the variance
    // band alone: +4 % against ±0.35 %) and every wedge accepted without its test (tried:
    // χ² 659).
    use lunacam::camera::sensor::special::normal_cdf;
    let n = 4_000_000u64;
    let d: Vec<f64> = (0..n)
        .map(|seed| PixelStream::new(seed, 5, 77, Purpose::Read).normal())
        .collect();
    let edges: Vec<f64> = (0..=200).map(|i| -5.0 + 0.05 * i as f64).collect();
    let (chi2, crit) = binned_chi2(&d, &edges, normal_cdf);
    assert!(chi2 < crit, "χ² {chi2} ≥ {crit}");
    let (m, v) = mean_var(&d);
    let nf = n as f64;
    assert!(m.abs() < 5.0 / nf.sqrt(), "mean {m}");
    let k = nf - 1.0;
    let stat = k * v;
    let (lo, hi) = (chi2_quantile(k, -Z), chi2_quantile(k, Z));
    assert!(
        stat > lo && stat < hi,
        "variance {v}: χ² {stat} outside [{lo}, {hi}]"
    );
    let r = normal::ziggurat().r;
    let p = 2.0 * normal_cdf(-r);
    let obs = d.iter().filter(|x| x.abs() > r).count() as f64 / nf;
    let se = (p * (1.0 - p) / nf).sqrt();
    assert!(
        (obs - p).abs() <= 5.0 * se,
        "P(|Z| > r) observed {obs} vs exact {p} ± {se}"
    );
}

#[test]
fn the_normal_tail_beyond_the_ziggurat_is_exact() {
    // The tail sampler alone (2.6e-4 of all draws: too few in any sample of the whole normal
    // to see its shape), 10⁶ draws against the normal conditioned on X > r: χ² over bins of
    // 0.02. Catches r + Exp(rate r) without Marsaglia's acceptance (tried: χ² 3.2e4 over a
    // bound of 180; the whole-normal test above does not see it).
    use lunacam::camera::sensor::special::normal_sf;
    let r = normal::ziggurat().r;
    let mut rng = PixelStream::new(11, 0, 0, Purpose::Read);
    let d: Vec<f64> = (0..1_000_000).map(|_| normal::tail(r, &mut rng)).collect();
    assert!(d.iter().all(|&x| x > r));
    let edges: Vec<f64> = (1..=150).map(|i| r + 0.02 * i as f64).collect();
    let (chi2, crit) = binned_chi2(&d, &edges, |x| 1.0 - normal_sf(x) / normal_sf(r));
    assert!(chi2 < crit, "χ² {chi2} ≥ {crit}");
}

/// The centre pixel of a uniform Moon (irradiance weighting) at distance d: L₀·coverage.
fn uniform_value(l0: f64, r: f64, u: f64, d: f64) -> f64 {
    l0 * coverage(Weighting::Irradiance, u, &SphereView::new(r, d))
}

#[test]
fn motion_blur_matches_the_closed_forms() {
    // Catches a window shifted by 1 % of the exposure (tried: 1.6e-6 off at d = 1.1·d_fall;
    // the closest case, 3·d_fall with vT/d = 1e-13, moves by ~1e-15 and would not see it).
    let (l0, r, u) = (100.0, 1737.4e3, 1e-4);
    let d_fall = falloff_start_distance(r, u);
    let d_plat = plateau_end_distance(r, u);
    // Falloff, uniform linear motion: L̄·d²/((d − vT/2)(d + vT/2)), to 1e-12.
    for &(d, v, t) in &[
        (3.0 * d_fall, 2400.0, 1e-3),
        (1.1 * d_fall, 3e5, 10.0),
        (100.0 * d_fall, 1e6, 60.0),
    ] {
        let m = blur::mean_over(
            |s| uniform_value(l0, r, u, d + v * s),
            -0.5 * t,
            0.5 * t,
            &[],
            1e-14,
        );
        let closed = uniform_value(l0, r, u, d) * blur::inverse_square_blur_factor(d, v, t);
        assert!(
            (m.value / closed - 1.0).abs() < 1e-12,
            "d={d}: {} vs {closed}",
            m.value
        );
        assert!(m.error <= 1e-13 * closed);
    }
    // Plateau: exactly L₀.
    let m = blur::mean_over(
        |s| uniform_value(l0, r, u, 0.5 * d_plat + 100.0 * s),
        -0.5,
        0.5,
        &[],
        1e-14,
    );
    assert!((m.value / l0 - 1.0).abs() < 1e-15, "{}", m.value);
}

#[test]
fn motion_blur_across_the_transition_needs_its_splits() {
    // An exposure that spans plateau → transition → falloff. Reference: 4000 panels of
    // 20-point Gauss–Legendre split at the crossings (converged to ~1e-14). The split adaptive
    // rule reaches 1e-12 with half the evaluations of the unsplit one.
    let (l0, r, u) = (100.0, 1737.4e3, 1e-4);
    let (d_plat, d_fall) = (plateau_end_distance(r, u), falloff_start_distance(r, u));
    // The crossings sit at non-dyadic fractions of the window (bisection must not land on
    // them by luck): the window spans d_plat − 0.37Δ … d_fall + 0.61Δ, Δ = d_fall − d_plat.
    let delta = d_fall - d_plat;
    let v = 1e6;
    let t = 1.98 * delta / v;
    let dist = |s: f64| d_plat - 0.37 * delta + v * (s + 0.5 * t);
    let splits = blur::crossing_times(dist, -0.5 * t, 0.5 * t, &[d_plat, d_fall]);
    assert_eq!(splits.len(), 2);
    for (s, db) in splits.iter().zip([d_plat, d_fall]) {
        assert!((dist(*s) / db - 1.0).abs() < 1e-15);
    }
    let f = |s: f64| uniform_value(l0, r, u, dist(s));
    let (gx, gw) = gauss_legendre(20);
    let mut cuts = vec![-0.5 * t];
    cuts.extend(&splits);
    cuts.push(0.5 * t);
    let mut reference = 0.0;
    for w in cuts.windows(2) {
        let panels = 4000;
        for p in 0..panels {
            let a = w[0] + (w[1] - w[0]) * p as f64 / panels as f64;
            let b = w[0] + (w[1] - w[0]) * (p + 1) as f64 / panels as f64;
            for (x, wt) in gx.iter().zip(&gw) {
                reference += wt * 0.5 * (b - a) * f(0.5 * (a + b) + 0.5 * (b - a) * x);
            }
        }
    }
    reference /= t;
    let split = blur::mean_over(f, -0.5 * t, 0.5 * t, &splits, 1e-13);
    let unsplit = blur::mean_over(f, -0.5 * t, 0.5 * t, &[], 1e-13);
    assert!(
        (split.value / reference - 1.0).abs() < 1e-12,
        "{} vs {reference}",
        split.value
    );
    assert!((unsplit.value / reference - 1.0).abs() < 1e-10);
    // Measured: 1020 evaluations split, 2080 unsplit at 1e-13. The transition's value has
    // (ρ − u)^{3/2}-type endpoints, so even split pieces are refined towards the crossings.
    assert!(
        split.evaluations * 3 < unsplit.evaluations * 2,
        "{} vs {}",
        split.evaluations,
        unsplit.evaluations
    );
}

/// A deterministic, uneven test frame.
fn frame(w: usize, h: usize, border: usize) -> Vec<f64> {
    (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            if i < border || j < border || i + border >= w || j + border >= h {
                0.0
            } else {
                1.0 + ((i * 7 + j * 13) % 17) as f64 + 1e3 * ((i + j) % 2) as f64
            }
        })
        .collect()
}

#[test]
fn psf_convolution_conserves_energy_to_1e_12() {
    // Catches a kernel 1e-11 off its normalisation (the sum check, and the interior frame) and
    // a convolution that drops the last column (the interior frame: Σ out short by 4e-5; the
    // edge identity alone cannot see it, since its bookkeeping drops the same light). Tried.
    let kernels = [
        Kernel::gaussian(0.7, 1e-15),
        Kernel::gaussian(2.5, 1e-15),
        Kernel::airy(8.0, 550e-9, 10e-6, 1e-3, 3),
    ];
    for k in &kernels {
        let s: f64 = k.weights.iter().sum();
        assert!((s - 1.0).abs() < 1e-14);
        // Light reaching the edges: Σ out + off-sensor = Σ in.
        let (w, h) = (2 * k.radius + 21, 2 * k.radius + 11);
        let input = frame(w, h, 0);
        let total: f64 = input.iter().sum();
        let c = convolve_frame(w, h, &input, k);
        let out: f64 = c.values.iter().sum();
        assert!(((out + c.off_sensor) / total - 1.0).abs() < 1e-12);
        assert!(c.off_sensor > 0.0);
        // Nothing within the kernel's reach of the edge: Σ out = Σ in, nothing lost.
        let input = frame(w, h, k.radius);
        let total: f64 = input.iter().sum();
        let c = convolve_frame(w, h, &input, k);
        let out: f64 = c.values.iter().sum();
        assert!(
            (out / total - 1.0).abs() < 1e-12,
            "r={}: {out} vs {total}",
            k.radius
        );
        assert!(c.off_sensor.abs() < 1e-12 * total);
        // The centre stencil is the convolution's centre pixel.
        let (ci, cj) = (w / 2, h / 2);
        let st = centre_stencil(k, |m, n| {
            let (i, j) = (ci as i64 + m, cj as i64 - n);
            input[(j as usize) * w + i as usize]
        });
        // Row index grows downward, n upward; the kernel is symmetric so the sign is moot.
        assert!((st / c.values[cj * w + ci] - 1.0).abs() < 1e-14);
    }
}

#[test]
fn gaussian_pixel_weight_is_the_box_integral_of_the_psf() {
    // w(x₀, y₀) against a brute tensor Gauss–Legendre of the Gaussian over the pixel box.
    // Catches an erf good to 1.5e-7 (Abramowitz–Stegun 7.1.26; tried: 7e-8 off at σ = 0.3).
    let (gx, gw) = gauss_legendre(40);
    for &sigma in &[0.3, 0.7, 2.0] {
        for &(x0, y0) in &[(0.0, 0.0), (0.3, -0.1), (0.5, 0.5), (1.7, 0.2)] {
            // ∫_{-½}^{½} g_σ(x − x₀) dx, split at x₀ if inside, 8 panels each side.
            let one = |c: f64| {
                let mut s = 0.0;
                let panels = 16;
                for p in 0..panels {
                    let a = -0.5 + p as f64 / panels as f64;
                    let b = a + 1.0 / panels as f64;
                    for (x, w) in gx.iter().zip(&gw) {
                        let t = 0.5 * (a + b) + 0.5 * (b - a) * x;
                        s += w * 0.5 * (b - a) * normal_pdf((t - c) / sigma) / sigma;
                    }
                }
                s
            };
            let brute = one(x0) * one(y0);
            let w = gaussian_pixel_weight(x0, y0, sigma);
            assert!(
                (w - brute).abs() < 1e-13,
                "σ={sigma} ({x0},{y0}): {w} vs {brute}"
            );
        }
    }
}

#[test]
fn point_like_moon_with_a_gaussian_psf_matches_the_erf_closed_form() {
    // Falloff, uniform Moon on the axis: the centre pixel collects Φ·⟨w⟩_disk (the exact form
    // ∫ L w dA); as the disk shrinks this is Φ·w(0, 0) = Φ·erf(1/(2√2σ))². The Moon at
    // 1e6 falloff distances has ρ = 5e-7 px.
    let (r, f, p) = (1737.4e3, 0.05, 10e-6);
    let u = 0.5 * p / f;
    let sigma = 0.7;
    let d = 1e6 * falloff_start_distance(r, u);
    let rho_px = SphereView::new(r, d).tan_alpha * f / p;
    for &(x0, y0) in &[(0.0, 0.0), (0.2, 0.1)] {
        let exact = gaussian_disk_fraction(x0, y0, rho_px, sigma);
        let closed = gaussian_pixel_weight(x0, y0, sigma);
        assert!((exact / closed - 1.0).abs() < 1e-10, "{exact} vs {closed}");
    }
    let e = lunacam::camera::sensor::special::erf(0.5 / (sigma * std::f64::consts::SQRT_2));
    assert!((gaussian_pixel_weight(0.0, 0.0, sigma) / (e * e) - 1.0).abs() < 1e-15);
    // A Moon of ρ = 0.3 px is not point-like: the disk average differs at 1e-2.
    let big = gaussian_disk_fraction(0.0, 0.0, 0.3, sigma);
    assert!((big / gaussian_pixel_weight(0.0, 0.0, sigma) - 1.0).abs() > 1e-3);
}

#[test]
fn snr_and_saturation_distances_for_the_uniform_falloff() {
    // S ∝ 1/d²: the closed form d_k = d_ref·√(S_ref/S_k) against root-finding on S(d).
    let s = SensorPlan::example();
    let t = 1e-3;
    let (r, f, pitch) = (1737.4e3, 0.05, 10e-6);
    let u = 0.5 * pitch / f;
    let g_pix = Weighting::Irradiance.centre_pixel_integral(u);
    let k = s.electrons_per_s_per_radiance(f, g_pix);
    let l0 = 1e4;
    let signal = |d: f64| k * uniform_value(l0, r, u, d) * t;
    let d_fall = falloff_start_distance(r, u);
    let d_ref = 2.0 * d_fall;
    let closed = exposure::limits_inverse_square(&s, t, d_ref, signal(d_ref), d_fall);
    let found = exposure::limits_by_root_finding(
        &s,
        |d| (signal(d), s.dark_current_e_s * t),
        d_fall,
        1e6 * d_fall,
    );
    for (a, b) in [
        (closed.snr10_distance_m, found.snr10_distance_m),
        (closed.snr1_distance_m, found.snr1_distance_m),
    ] {
        let (a, b) = (a.unwrap(), b.unwrap());
        assert!((a / b - 1.0).abs() < 1e-11, "{a} vs {b}");
        assert!(a > d_fall);
    }
    let d1 = found.snr1_distance_m.unwrap();
    let e = Expected::new(&s, signal(d1), t);
    assert!((e.snr - 1.0).abs() < 1e-10);
}
