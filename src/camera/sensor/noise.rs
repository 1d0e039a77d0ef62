//! One noisy, quantised, clipped sample of a pixel, and the exact moments of that sample.
//!
//! Order of effects (SENSOR.md): N ~ Poisson(S + D) → min(N, FW) → + read noise R ~ N(0, σ_r²)
//! → DN = ⌊x/g⌋ + bias → clip to [0, 2^bits − 1].

use super::rng::{KeySchedule, PixelStream, Purpose};
use super::special::{floor, min_positive, normal_sf};
use super::SensorPlan;
use super::{normal, poisson};

/// The keys of one pixel's draws: the same (seed, frame, pixel) always gives the same DN.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DrawKey {
    /// The run's noise seed.
    pub seed: u64,
    /// Frame index.
    pub frame: u32,
    /// Pixel index in the full frame (row-major).
    pub pixel: u32,
}

/// ADC: DN = ⌊x/g⌋ + bias, clipped to [0, 2^bits − 1], for x electrons after read noise.
pub fn quantise(sensor: &SensorPlan, x_e: f64) -> f64 {
    Adc::new(sensor).quantise(x_e)
}

/// The ADC's constants as f64 (the bias and full scale converted once, not per sample).
#[derive(Debug, Clone, Copy)]
struct Adc {
    gain: f64,
    bias: f64,
    full_scale: f64,
}

impl Adc {
    fn new(sensor: &SensorPlan) -> Adc {
        Adc {
            gain: sensor.gain_e_per_dn,
            bias: sensor.bias_dn as f64,
            full_scale: sensor.full_scale_dn(),
        }
    }

    /// [`quantise`]: ⌊x/g⌋ + bias clipped to [0, full scale]. The division stays a division
    /// (x·(1/g) rounds differently for some x).
    #[inline]
    fn quantise(&self, x_e: f64) -> f64 {
        (floor(x_e / self.gain) + self.bias).clamp(0.0, self.full_scale)
    }
}

/// The noise-free DN (`noise = false`): the expected electrons, clipped at the full well,
/// quantised by the same ADC.
pub fn noiseless_dn(sensor: &SensorPlan, signal_e: f64, dark_e: f64) -> f64 {
    quantise(sensor, (signal_e + dark_e).min(sensor.full_well_e))
}

/// How many standard deviations below its mean a draw is taken never to fall when deciding
/// that a draw cannot change the DN: P(R < −20σ_r) = 2.8e-89 for the Gaussian read noise, and
/// P(N ≤ λ − 20√λ) ≤ e^{−20²/2} = 1.4e-87 for a Poisson count (the Chernoff bound of its lower
/// tail). A skipped draw differs from the value used with probability below 3e-87, some 1e-70
/// of the 2⁻⁵³ resolution of one uniform: no test, and no run, can tell.
pub const CERTAIN_SIGMAS: f64 = 20.0;

/// One sample of the pixel's DN for expected photo- and dark electrons `signal_e`, `dark_e`
/// ([`Sampler::sample_dn`] with the key's seed; a caller with many samples of one sensor and
/// seed builds the [`Sampler`] once).
pub fn sample_dn(sensor: &SensorPlan, signal_e: f64, dark_e: f64, key: DrawKey) -> f64 {
    let keyed = SensorPlan {
        seed: key.seed,
        ..*sensor
    };
    Sampler::new(&keyed).sample_dn(signal_e, dark_e, key.frame, key.pixel)
}

/// λ − k√λ: the count a Poisson draw of mean λ is taken never to fall below
/// ([`CERTAIN_SIGMAS`]).
#[inline]
fn lowest_count(lambda: f64) -> f64 {
    lambda - CERTAIN_SIGMAS * lambda.sqrt()
}

/// Whether the DN is full scale whatever the read noise for a count `n` (already clipped to
/// the full well): ⌊(n − kσ_r)/g⌋ + bias reads as full scale.
fn full_scale_at(adc: &Adc, read_noise_e: f64, n: f64) -> bool {
    adc.quantise(n - CERTAIN_SIGMAS * read_noise_e) == adc.full_scale
}

/// The least f64 n (in the order of the f64s, −∞ to +∞) at which [`full_scale_at`] holds, NaN
/// when none does. The test is monotone in n: n − kσ_r, the division by g > 0, ⌊·⌋ and the
/// clip each keep the order, and a clipped DN equals full scale exactly when the unclipped
/// one reaches it; so it holds exactly for n ≥ the value returned, and a bisection over the
/// f64s' bit patterns in their order (64 steps) finds the edge.
fn least_full_scale_count(adc: &Adc, read_noise_e: f64) -> f64 {
    // the keys as i128: those of −∞ and +∞ are 2⁶⁴ − 2⁵³ apart
    let holds = |key: i128| full_scale_at(adc, read_noise_e, from_order_key(key as i64));
    let (mut lo, mut hi) = (
        order_key(f64::NEG_INFINITY) as i128,
        order_key(f64::INFINITY) as i128,
    );
    if !holds(hi) {
        return f64::NAN;
    }
    if holds(lo) {
        return f64::NEG_INFINITY;
    }
    // holds(lo) is false and holds(hi) true throughout
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if holds(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    from_order_key(hi as i64)
}

/// The f64's bit pattern as an integer in the f64s' order (−0 just below +0; NaNs outside
/// [−∞, +∞]).
fn order_key(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    if b < 0 {
        b ^ i64::MAX
    } else {
        b
    }
}

/// The inverse of [`order_key`].
fn from_order_key(k: i64) -> f64 {
    f64::from_bits(if k < 0 { k ^ i64::MAX } else { k } as u64)
}

/// A sensor's draws (with its seed), with their constants computed once: the ADC's, the
/// seed's Philox key schedule ([`KeySchedule`]), and the least clipped count whose DN is full
/// scale for certain, so that deciding that a draw cannot change the DN is one comparison
/// where it was a division, a floor and the ADC's clip per sample.
#[derive(Debug, Clone, Copy)]
pub struct Sampler {
    seed: u64,
    keys: KeySchedule,
    adc: Adc,
    full_well_e: f64,
    read_noise_e: f64,
    /// [`least_full_scale_count`]: min(λ − k√λ, FW) ≥ this (never when NaN) ⟺ the DN is full
    /// scale whatever the draws.
    full_scale_from: f64,
}

impl Sampler {
    /// The draws of `sensor`, keyed by its seed.
    pub fn new(sensor: &SensorPlan) -> Sampler {
        let adc = Adc::new(sensor);
        Sampler {
            seed: sensor.seed,
            keys: KeySchedule::of_seed(sensor.seed),
            adc,
            full_well_e: sensor.full_well_e,
            read_noise_e: sensor.read_noise_e,
            full_scale_from: least_full_scale_count(&adc, sensor.read_noise_e),
        }
    }

    /// One sample of the DN of `pixel` in `frame` for expected photo- and dark electrons
    /// `signal_e`, `dark_e`.
    ///
    /// The draws are keyed by (seed, frame, pixel): the pixel's first Philox4x64 block
    /// ([`super::rng::first_block`]) holds the first two words of the Poisson draw (words 0–1: an
    /// inversion's uniform, or a PTRS attempt's two) and of the read noise (words 2–3: the
    /// ziggurat's word and a wedge's or a retry's), so a pixel whose draws are accepted at once
    /// (an inversion below λ = 10, a PTRS draw on its first attempt, and 98.5 % of normals)
    /// costs one block. With N ≥ λ − kσ and R ≥ −kσ_r certain ([`CERTAIN_SIGMAS`]): when even
    /// ⌊(min(λ − k√λ, FW) − kσ_r)/g⌋ + bias reads as full scale, the DN is full scale whatever
    /// the draws, and none is made (a saturated plateau costs no random numbers); when
    /// λ − k√λ ≥ FW, N is clipped to FW for certain and only the read noise is drawn.
    pub fn sample_dn(&self, signal_e: f64, dark_e: f64, frame: u32, pixel: u32) -> f64 {
        self.draw_or_certain(signal_e, dark_e, frame, pixel).0
    }

    /// [`Sampler::sample_dn`], and whether its DN needed no draw (full scale for certain,
    /// decided here once).
    #[inline]
    pub fn draw_or_certain(
        &self,
        signal_e: f64,
        dark_e: f64,
        frame: u32,
        pixel: u32,
    ) -> (f64, bool) {
        let lambda = signal_e + dark_e;
        let (full_scale, well) = self.certain(lambda);
        if full_scale {
            return (self.adc.full_scale, true);
        }
        (self.drawn(lambda, well, frame, pixel), false)
    }

    /// What is certain for a Poisson mean `lambda` ([`CERTAIN_SIGMAS`]): (the DN is full scale
    /// whatever the draws, N ≥ FW). The first is [`full_scale_at`] of min(λ − k√λ, FW), told
    /// by the comparison with its precomputed edge.
    #[inline]
    fn certain(&self, lambda: f64) -> (bool, bool) {
        let lowest_n = lowest_count(lambda);
        let fw = self.full_well_e;
        (
            min_positive(lowest_n, fw) >= self.full_scale_from,
            lowest_n >= fw,
        )
    }

    /// The drawn DN for a Poisson mean `lambda` that is not full scale for certain (`well`: N
    /// is clipped to the full well for certain). The samplers take their first words from the
    /// first block directly ([`poisson::sample_primed`], [`normal::standard_primed`]): the
    /// draws of streams primed with them, bit for bit, with a stream built only for a draw that
    /// reads further.
    #[inline(never)]
    fn drawn(&self, lambda: f64, well: bool, frame: u32, pixel: u32) -> f64 {
        let fw = self.full_well_e;
        let seed = self.seed;
        let first = self.keys.first_block(frame, pixel);
        let electrons = if well {
            fw
        } else {
            let rest = || PixelStream::new(seed, frame, pixel, Purpose::Shot);
            min_positive(
                poisson::sample_primed(lambda, [first[0], first[1]], rest),
                fw,
            )
        };
        let read = if self.read_noise_e > 0.0 {
            let words = [first[2], first[3]];
            let primed = || PixelStream::primed(seed, frame, pixel, Purpose::Read, words);
            self.read_noise_e * normal::standard_primed(words, primed)
        } else {
            0.0
        };
        self.adc.quantise(electrons + read)
    }
}

/// The exact mean and variance of [`sample_dn`] (in DN and DN²) for Poisson mean
/// `lambda` = S + D: the Poisson sum over ±(12σ + 12) around λ (tails < 1e-30), and for each
/// count n, E[DN | n] = Σ_{j=1}^{M} P(⌊(n' + R)/g⌋ + bias ≥ j) with n' = min(n, FW), each term a
/// normal tail Q(((j − bias)·g − n')/σ_r); E[DN² | n] = Σ (2j − 1)·P(DN ≥ j).
pub fn quantised_moments(sensor: &SensorPlan, lambda: f64) -> (f64, f64) {
    let s = lambda.sqrt();
    let (lo, hi) = if lambda > 0.0 {
        (
            (lambda - 12.0 * s - 12.0).max(0.0).floor(),
            (lambda + 12.0 * s + 12.0).ceil(),
        )
    } else {
        (0.0, 0.0)
    };
    // Counts at or above the full well all read x = FW: their mass is summed once.
    let fw = sensor.full_well_e;
    let below_end = hi.min(fw.ceil() - 1.0);
    let mut m1 = 0.0;
    let mut m2 = 0.0;
    let mut mass_below = 0.0;
    let mut n = lo;
    while n <= below_end {
        let p = if lambda > 0.0 {
            poisson::ln_pmf(n, lambda).exp()
        } else {
            1.0
        };
        let (a, b) = conditional_moments(sensor, n);
        m1 += p * a;
        m2 += p * b;
        mass_below += p;
        n += 1.0;
    }
    if hi >= fw.ceil() {
        let p_well = (1.0 - mass_below).max(0.0);
        let (a, b) = conditional_moments(sensor, fw);
        m1 += p_well * a;
        m2 += p_well * b;
    }
    (m1, m2 - m1 * m1)
}

/// E[DN | x electrons] and E[DN² | x] over the read noise.
fn conditional_moments(sensor: &SensorPlan, x: f64) -> (f64, f64) {
    let g = sensor.gain_e_per_dn;
    let bias = sensor.bias_dn as f64;
    let m = sensor.full_scale_dn();
    let sr = sensor.read_noise_e;
    if sr == 0.0 {
        let d = quantise(sensor, x);
        return (d, d * d);
    }
    // P(DN ≥ j) = P(x + R ≥ (j − bias)·g) for 1 ≤ j ≤ M; 1 below j_lo, 0 above j_hi.
    let j_lo = (((x - 40.0 * sr) / g).floor() + bias).max(1.0);
    let j_hi = (((x + 40.0 * sr) / g).ceil() + bias + 1.0).min(m);
    let mut e1 = 0.0;
    let mut e2 = 0.0;
    // j in [1, j_lo): probability 1 (only when j_lo > 1).
    let full = (j_lo - 1.0).max(0.0).min(m);
    e1 += full;
    e2 += full * full; // Σ_{j=1}^{k} (2j − 1) = k²
    let mut j = j_lo.max(1.0);
    while j <= j_hi {
        let p = normal_sf(((j - bias) * g - x) / sr);
        e1 += p;
        e2 += (2.0 * j - 1.0) * p;
        j += 1.0;
    }
    (e1, e2)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::camera::sensor::{rng, SensorPlan};

    /// What is certain for `lambda`, as it was computed before [`Sampler`] (b9cdb2f): the
    /// ADC's test itself, applied to min(λ − k√λ, FW) − kσ_r.
    fn reference_certain(sensor: &SensorPlan, lambda: f64) -> (bool, bool) {
        let lowest_n = lambda - CERTAIN_SIGMAS * lambda.sqrt();
        let fw = sensor.full_well_e;
        let full_scale = quantise(
            sensor,
            lowest_n.min(fw) - CERTAIN_SIGMAS * sensor.read_noise_e,
        ) == sensor.full_scale_dn();
        (full_scale, lowest_n >= fw)
    }

    /// [`sample_dn`] as it was computed before [`Sampler`] (b9cdb2f): [`reference_certain`],
    /// then the samplers on streams primed with the first block's words (the samplers
    /// themselves pinned to their own references in `poisson` and `normal`).
    fn reference_sample_dn(sensor: &SensorPlan, signal_e: f64, dark_e: f64, key: DrawKey) -> f64 {
        let lambda = signal_e + dark_e;
        let (full_scale, well) = reference_certain(sensor, lambda);
        if full_scale {
            return sensor.full_scale_dn();
        }
        let fw = sensor.full_well_e;
        let first = rng::first_block(key.seed, key.frame, key.pixel);
        let electrons = if well {
            fw
        } else {
            let words = [first[0], first[1]];
            let mut shot =
                PixelStream::primed(key.seed, key.frame, key.pixel, Purpose::Shot, words);
            poisson::sample(lambda, &mut shot).min(fw)
        };
        let read = if sensor.read_noise_e > 0.0 {
            let words = [first[2], first[3]];
            let mut r = PixelStream::primed(key.seed, key.frame, key.pixel, Purpose::Read, words);
            sensor.read_noise_e * normal::standard(&mut r)
        } else {
            0.0
        };
        quantise(sensor, electrons + read)
    }

    /// Sensors whose edges differ: the lander camera, the example, no read noise, an ADC
    /// that clips after the well, odd gains, 8, 16 and 1 bits, a bias at full scale.
    fn sensors() -> Vec<SensorPlan> {
        let e = SensorPlan::example();
        let lander = SensorPlan {
            full_well_e: 13500.0,
            read_noise_e: 13.0,
            gain_e_per_dn: 3.3,
            ..e
        };
        vec![
            lander,
            e,
            SensorPlan {
                read_noise_e: 0.0,
                ..lander
            },
            SensorPlan {
                full_well_e: 4000.0,
                ..e
            },
            SensorPlan {
                gain_e_per_dn: 0.37,
                adc_bits: 16,
                full_well_e: 30000.0,
                ..e
            },
            SensorPlan {
                gain_e_per_dn: 7.3,
                adc_bits: 8,
                bias_dn: 3,
                read_noise_e: 2.5,
                ..e
            },
            SensorPlan {
                adc_bits: 1,
                bias_dn: 0,
                full_well_e: 3.0,
                ..e
            },
            SensorPlan {
                adc_bits: 8,
                bias_dn: 255,
                ..e
            },
        ]
    }

    #[test]
    fn the_precomputed_edge_is_the_adcs_own_test() {
        // At the edge, at every f64 within 64 of it either side, over counts ±1e-3 to ±1e10
        // and at ±∞: `n ≥ full_scale_from` is `full_scale_at(n)`; and `certain` is the
        // reference's at 1–2 million λ from 0 to 3·FW (steps of 1e-5 relative) and within 64
        // f64s of each well. Caught: the edge one f64 higher (tried: fails), and `certain`
        // comparing λ − k√λ with the edge without its clip at the well (tried: fails).
        for sensor in sensors() {
            let sampler = Sampler::new(&sensor);
            let (adc, sr) = (sampler.adc, sensor.read_noise_e);
            let t = sampler.full_scale_from;
            assert!(t.is_finite(), "{sensor:?}: edge {t}");
            let fast = |n: f64| n >= t;
            let mut counts = vec![f64::NEG_INFINITY, f64::INFINITY, -0.0, 0.0];
            for d in -64i64..=64 {
                counts.push(from_order_key(order_key(t) + d));
                counts.push(from_order_key(order_key(sensor.full_well_e) + d));
            }
            let mut n = 1e-3;
            while n < 1e10 {
                counts.extend([n, -n]);
                n *= 1.001;
            }
            for &n in &counts {
                assert_eq!(fast(n), full_scale_at(&adc, sr, n), "{sensor:?}: n = {n:e}");
            }
            let mut lambdas = vec![0.0];
            let mut lambda = 1e-3;
            while lambda < 3.0 * sensor.full_well_e {
                lambdas.push(lambda);
                lambda *= 1.00001;
            }
            for d in -64i64..=64 {
                lambdas.push(from_order_key(order_key(sensor.full_well_e) + d));
            }
            for &lambda in &lambdas {
                assert_eq!(
                    sampler.certain(lambda),
                    reference_certain(&sensor, lambda),
                    "{sensor:?}: λ = {lambda:e}"
                );
            }
        }
    }

    #[test]
    fn a_sampler_draws_the_reference_dn_bit_for_bit() {
        // 200 000 samples per sensor: λ from 0.03 to 1e5 (log-spaced) and within a few √λ of
        // the well and of the saturated plateau's edge, 400 keys each. Caught: the Poisson draw's
        // further uniforms taken from the read noise's stream (tried: fails).
        for sensor in sensors() {
            let fw = sensor.full_well_e;
            let mut lambdas: Vec<f64> = (0..300)
                .map(|i| 0.03 * 10f64.powf(i as f64 * 6.5 / 300.0))
                .collect();
            for i in -50..50 {
                let step = i as f64 * 0.5 * fw.sqrt();
                lambdas.push((fw + step).max(0.0));
                lambdas.push((fw + CERTAIN_SIGMAS * fw.sqrt() + step).max(0.0));
            }
            // one sampler per seed, drawing many frames and pixels (as in a run)
            let seeds: Vec<u64> = (0..8).map(|i| i * 31 + 5).collect();
            let samplers: Vec<Sampler> = seeds
                .iter()
                .map(|&seed| Sampler::new(&SensorPlan { seed, ..sensor }))
                .collect();
            for (li, &lambda) in lambdas.iter().enumerate() {
                for k in 0..400u32 {
                    let s = k as usize % seeds.len();
                    let key = DrawKey {
                        seed: seeds[s],
                        frame: li as u32,
                        pixel: k.wrapping_mul(2_654_435_761),
                    };
                    let (signal, dark) = (0.9 * lambda, 0.1 * lambda);
                    let want = reference_sample_dn(&sensor, signal, dark, key);
                    let got = samplers[s].sample_dn(signal, dark, key.frame, key.pixel);
                    assert_eq!(
                        got.to_bits(),
                        want.to_bits(),
                        "{sensor:?}: λ = {lambda}, {key:?}"
                    );
                    if k % 16 == 0 {
                        let once = sample_dn(&sensor, signal, dark, key);
                        assert_eq!(once.to_bits(), want.to_bits(), "λ = {lambda}, {key:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn quantised_mean_is_half_a_dn_below_the_linear_mean_when_noise_dithers() {
        // σ/g = 2.5 ≫ 1: E[DN] = bias + (S + D)/g − ½ to ~1e-6.
        let s = super::super::SensorPlan::example();
        let (m, v) = quantised_moments(&s, 1000.0);
        assert!((m - (100.0 + 500.0 - 0.5)).abs() < 1e-6, "{m}");
        let var = (1000.0 + 25.0 + 4.0 / 12.0) / 4.0;
        assert!((v / var - 1.0).abs() < 1e-6, "{v} vs {var}");
    }

    /// P(N < n0) for N ~ Poisson(λ), summed exactly from the pmf (n0 ≤ λ).
    fn poisson_below(lambda: f64, n0: f64) -> f64 {
        let s = lambda.sqrt();
        let mut k = (lambda - 100.0 * s).max(0.0).floor();
        let mut p = 0.0;
        while k < n0 {
            p += poisson::ln_pmf(k, lambda).exp();
            k += 1.0;
        }
        p
    }

    /// P(DN < full scale) exactly: Σ_n P(N = n)·P(min(n, FW) + R < x_fs) over n below the
    /// well, plus P(N ≥ FW)·P(FW + R < x_fs), x_fs = (full scale − bias)·g.
    fn p_below_full_scale(sensor: &SensorPlan, lambda: f64) -> f64 {
        let x_fs = (sensor.full_scale_dn() - sensor.bias_dn as f64) * sensor.gain_e_per_dn;
        let fw = sensor.full_well_e;
        let below = |x: f64| normal_sf((x - x_fs) / sensor.read_noise_e);
        let s = lambda.sqrt();
        let mut k = (lambda - 100.0 * s).max(0.0).floor();
        let (mut p, mut mass) = (0.0, 0.0);
        while k < fw {
            let pk = poisson::ln_pmf(k, lambda).exp();
            p += pk * below(k);
            mass += pk;
            k += 1.0;
        }
        p + (1.0 - mass).max(0.0) * below(fw)
    }

    #[test]
    fn a_draw_is_skipped_only_where_it_could_not_change_the_dn() {
        // Over the lander camera's sensor and the example one, λ from 0 to 3·FW: wherever the
        // DN is taken to be full scale without a draw, the exact P(DN < full scale) is below
        // 1e-80, and wherever N ≥ FW is taken as certain, P(N < FW) is below 1e-80; the
        // lander camera's saturated plateau (λ = 17 670 e⁻) skips its draws. Catches the
        // bound at 15σ instead of 20 (tried: skipped at λ = 15 244 where P(DN < fs) = 5.7e-65)
        // and any looser one; no statistical test could (2 % of the skips at 2σ: tried, the
        // DN tests pass).
        let lander = SensorPlan {
            full_well_e: 13500.0,
            read_noise_e: 13.0,
            gain_e_per_dn: 3.3,
            ..SensorPlan::example()
        };
        for sensor in [lander, SensorPlan::example()] {
            let sampler = Sampler::new(&sensor);
            let mut lambda = 1.0;
            let (mut skipped, mut well) = (0, 0);
            while lambda < 3.0 * sensor.full_well_e {
                let (full_scale, at_well) = sampler.certain(lambda);
                if full_scale {
                    let p = p_below_full_scale(&sensor, lambda);
                    assert!(p < 1e-80, "λ = {lambda}: skipped, but P(DN < fs) = {p:e}");
                    skipped += 1;
                }
                if at_well {
                    let p = poisson_below(lambda, sensor.full_well_e);
                    assert!(
                        p < 1e-80,
                        "λ = {lambda}: N ≥ FW taken, but P(N < FW) = {p:e}"
                    );
                    well += 1;
                }
                lambda *= 1.01;
            }
            assert!(
                skipped > 10 && well > 10,
                "{skipped} skipped, {well} at the well"
            );
        }
        assert!(Sampler::new(&lander).certain(17670.283530319506).0);
    }

    #[test]
    fn same_key_same_dn_other_pixel_other_dn() {
        let s = super::super::SensorPlan::example();
        let k = DrawKey {
            seed: 5,
            frame: 2,
            pixel: 40,
        };
        let a = sample_dn(&s, 3000.0, 0.01, k);
        assert_eq!(a, sample_dn(&s, 3000.0, 0.01, k));
        let differ = (0..20).any(|p| sample_dn(&s, 3000.0, 0.01, DrawKey { pixel: p, ..k }) != a);
        assert!(differ);
    }
}
