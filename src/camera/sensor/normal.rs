//! Exact standard normal deviates from a counter-based stream: the ziggurat of G. Marsaglia
//! and W. W. Tsang, "The ziggurat method for generating random variables", Journal of
//! Statistical Software 5(8) (2000), with 256 layers, the layer index and the uniform taken
//! from disjoint bits of one 64-bit word (J. A. Doornik, "An improved ziggurat method to
//! generate normal random samples", 2005: the original reused the uniform's low bits as the
//! index, which correlates them), and Marsaglia's exact tail method (1964) beyond the base.
//!
//! Why hand-written: `rand_distr`'s ziggurat draws from an `Rng`, not from a stream keyed by
//! (seed, frame, pixel), and its tables are compiled-in constants of 53-bit-uniform layout;
//! here every word comes from [`PixelStream`], so the deviate stays counter-based.
//!
//! Why it is exact: the density e^{−x²/2} on x ≥ 0 is covered by 256 regions of equal area v —
//! 255 horizontal rectangles [0, xᵢ] × [f(xᵢ), f(xᵢ₊₁)] and a base strip, the rectangle
//! [0, r] × [0, f(r)] plus the tail beyond r. A region is chosen uniformly (8 random bits), a
//! point of it uniformly; a point under the curve is returned, any other is rejected and the
//! whole draw repeated. That is rejection sampling from the region under the curve, exact
//! for any layers of equal area; the tail is sampled by Marsaglia's exact method
//! (x = −ln u₁/r, accepted when −2 ln u₂ > x²) and the sign is an independent bit. The layers'
//! equal area is the only thing the table must get right: r is solved for here (bisection in
//! f64 until the top layer closes at x₂₅₆ = 0), and a unit test checks every layer's area
//! equals v to 1e-12 relative. 98.5 % of draws are one word, one multiplication and one
//! comparison; the rest evaluate one exponential (a wedge) or two logarithms (the tail).

use super::rng::{uniform, PixelStream};
use super::special::normal_sf;
use std::sync::OnceLock;

/// Number of layers (regions of equal area): the index is 8 random bits.
pub const LAYERS: usize = 256;

/// The ziggurat's layers: `x[i]` the right edge of layer i (x[0] = v/f(r) for the base strip,
/// x[1] = r, x[256] = 0) and `f[i]` = e^{−x[i]²/2}.
#[derive(Debug, Clone)]
pub struct Ziggurat {
    /// Right edges of the layers.
    pub x: [f64; LAYERS + 1],
    /// The density e^{−x²/2} at the edges (f[0] unused: 0).
    pub f: [f64; LAYERS + 1],
    /// Where the tail begins.
    pub r: f64,
    /// The common area of every layer (the base strip with its tail).
    pub v: f64,
}

/// The layers for a tail start r, and how far the top layer misses closing:
/// v/x₂₅₅ + f(x₂₅₅) − 1 (positive: r too small; ∞ when a layer already overshoots 1).
fn layers(r: f64) -> (Ziggurat, f64) {
    let fr = (-0.5 * r * r).exp();
    // ∫_r^∞ e^{−x²/2} dx = √(2π)·Q(r)
    let v = r * fr + (2.0 * std::f64::consts::PI).sqrt() * normal_sf(r);
    let mut z = Ziggurat {
        x: [0.0; LAYERS + 1],
        f: [0.0; LAYERS + 1],
        r,
        v,
    };
    z.x[0] = v / fr;
    z.x[1] = r;
    z.f[1] = fr;
    for i in 1..LAYERS - 1 {
        let next = v / z.x[i] + z.f[i];
        if next >= 1.0 {
            return (z, f64::INFINITY);
        }
        z.f[i + 1] = next;
        z.x[i + 1] = (-2.0 * next.ln()).sqrt();
    }
    z.x[LAYERS] = 0.0;
    z.f[LAYERS] = 1.0;
    let miss = v / z.x[LAYERS - 1] + z.f[LAYERS - 1] - 1.0;
    (z, miss)
}

/// r by bisection until the top layer's area is v: the end whose top layer closes nearer
/// to v (both are within an ulp of r).
#[cfg(test)]
fn solve_r() -> f64 {
    let (mut lo, mut hi) = (3.0f64, 4.0f64); // miss > 0 at 3, < 0 at 4
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if layers(mid).1 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    if layers(lo).1.abs() <= layers(hi).1.abs() {
        lo
    } else {
        hi
    }
}

/// The bits of [`solve_r`]'s r (3.6541528853610088), kept: the bisection's 53 steps each
/// build all 256 layers (about 1.2 M instructions, once per run with noise: a tenth of what
/// the sensor added to the shipped 400-frame config), the table from r only once. A unit
/// test solves for r again and compares the bits, so the layers, and every draw, are the
/// ones the bisection gives.
const R_BITS: u64 = 0x400d_3bb4_8209_ad33;

/// The table, built once from r (`R_BITS`).
pub fn ziggurat() -> &'static Ziggurat {
    static TABLE: OnceLock<Ziggurat> = OnceLock::new();
    TABLE.get_or_init(|| layers(f64::from_bits(R_BITS)).0)
}

impl PixelStream {
    /// A standard normal deviate by the ziggurat ([`standard`]: exact, usually one 64-bit
    /// word). Kept here beside the sampler, so that the stream (`rng`) does not import it.
    #[inline]
    pub fn normal(&mut self) -> f64 {
        standard(self)
    }
}

/// One standard normal deviate from `rng` (usually one 64-bit word).
#[inline]
pub fn standard(rng: &mut PixelStream) -> f64 {
    let z = ziggurat();
    loop {
        let (i, x, negative) = match rectangle(z, rng.next_u64()) {
            Ok(x) => return x,
            Err(outside) => outside,
        };
        let accepted = if i == 0 {
            Some(tail(z.r, rng))
        } else {
            // the wedge: y uniform over the layer's height, kept if under the curve
            let y = z.f[i] + rng.uniform() * (z.f[i + 1] - z.f[i]);
            (y < (-0.5 * x * x).exp()).then_some(x)
        };
        if let Some(x) = accepted {
            return if negative { -x } else { x };
        }
    }
}

/// [`standard`] from a stream primed with the two words `first` ([`PixelStream::primed`]), bit
/// for bit: a draw whose first word's point falls inside its layer's rectangle (98.5 %) is
/// that word's arithmetic alone; any other is [`standard`] on the primed stream `primed`
/// makes (which repeats the first word's test, for 1.5 % of draws), so the stream is built
/// only for the draws that read a second word.
#[inline]
pub fn standard_primed(first: [u64; 2], primed: impl FnOnce() -> PixelStream) -> f64 {
    match rectangle(ziggurat(), first[0]) {
        Ok(x) => x,
        Err(_) => standard(&mut primed()),
    }
}

/// The first step of a draw from the word `bits`: its layer i (bits 0–7), its sign (bit 8)
/// and x = u·xᵢ for the uniform u of bits 11–63 (disjoint from the index and the sign).
/// Ok(±x) when x < xᵢ₊₁, inside the layer's rectangle where every point is under the curve;
/// else Err((i, x, negative)) for the tail's or the wedge's test.
#[inline]
fn rectangle(z: &Ziggurat, bits: u64) -> Result<f64, (usize, f64, bool)> {
    let i = (bits & 0xff) as usize;
    let negative = bits & 0x100 != 0;
    let x = uniform(bits) * z.x[i];
    if x < z.x[i + 1] {
        Ok(if negative { -x } else { x })
    } else {
        Err((i, x, negative))
    }
}

/// Marsaglia's tail beyond r: r + a with a = −ln u₁/r, accepted when −2 ln u₂ > a² (the
/// density e^{−ra}·e^{−a²/2} ∝ e^{−(r+a)²/2}: the normal conditioned on exceeding r).
#[cold]
pub fn tail(r: f64, rng: &mut PixelStream) -> f64 {
    loop {
        let a = -rng.uniform().ln() / r;
        let b = -rng.uniform().ln();
        if 2.0 * b > a * a {
            return r + a;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::sensor::rng::{first_block, Purpose};

    /// The ziggurat loop as it was written before [`rectangle`] and [`standard_primed`]
    /// (b9cdb2f), kept as the reference they must reproduce draw for draw.
    fn reference(rng: &mut PixelStream) -> f64 {
        let z = ziggurat();
        loop {
            let bits = rng.next_u64();
            let i = (bits & 0xff) as usize;
            let negative = bits & 0x100 != 0;
            let u = ((bits >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0);
            let x = u * z.x[i];
            let accepted = if x < z.x[i + 1] {
                Some(x)
            } else if i == 0 {
                Some(tail(z.r, rng))
            } else {
                let y = z.f[i] + rng.uniform() * (z.f[i + 1] - z.f[i]);
                (y < (-0.5 * x * x).exp()).then_some(x)
            };
            if let Some(x) = accepted {
                return if negative { -x } else { x };
            }
        }
    }

    #[test]
    fn standard_and_standard_primed_are_the_reference_draws_bit_for_bit() {
        // 200 000 keys: `standard` on a primed stream gives the reference's deviate and leaves
        // the stream where the reference does; `standard_primed` gives it from the two words,
        // building the stream only for a draw outside the first rectangle (~1.5 %, wedges and
        // tails among them). Caught: `standard_primed` dropping the sign of the rectangle's x,
        // and testing the first rectangle on the second word (tried: both fail here).
        let (mut built, mut tails) = (0, 0);
        for key in 0..200_000u32 {
            let (seed, frame, pixel) = (u64::from(key % 1000) + 3, key / 1000, key % 7919);
            let b = first_block(seed, frame, pixel);
            let primed = || PixelStream::primed(seed, frame, pixel, Purpose::Read, [b[2], b[3]]);
            let mut want_rng = primed();
            let want = reference(&mut want_rng);
            let mut got_rng = primed();
            let got = standard(&mut got_rng);
            assert_eq!(got.to_bits(), want.to_bits(), "standard, key {key}");
            assert_eq!(got_rng.next_u64(), want_rng.next_u64(), "key {key}");
            let called = std::cell::Cell::new(false);
            let fast = standard_primed([b[2], b[3]], || {
                called.set(true);
                primed()
            });
            assert_eq!(fast.to_bits(), want.to_bits(), "primed, key {key}");
            assert_eq!(called.get(), rectangle(ziggurat(), b[2]).is_err());
            built += called.get() as u32;
            tails += (want.abs() > ziggurat().r) as u32;
        }
        assert!(
            built > 2000 && tails > 10,
            "{built} streams built, {tails} tails"
        );
    }

    #[test]
    fn the_kept_r_is_the_bisections() {
        let r = solve_r();
        assert_eq!(r.to_bits(), R_BITS, "r = {r} = {:#x}", r.to_bits());
    }

    #[test]
    fn every_layer_has_the_same_area() {
        let z = ziggurat();
        // Marsaglia & Tsang's r for 256 layers, 3.6541528853610088
        assert!((z.r - 3.654_152_885_361_009).abs() < 1e-12, "r = {}", z.r);
        let base = z.r * z.f[1] + (2.0 * std::f64::consts::PI).sqrt() * normal_sf(z.r);
        assert!((base / z.v - 1.0).abs() < 1e-15);
        assert!((z.x[0] * z.f[1] / z.v - 1.0).abs() < 1e-15);
        for i in 1..LAYERS {
            let area = z.x[i] * (z.f[i + 1] - z.f[i]);
            assert!(
                (area / z.v - 1.0).abs() < 1e-12,
                "layer {i}: {area} vs {}",
                z.v
            );
            assert!(z.x[i + 1] < z.x[i]);
        }
        // 256 layers of area v cover ∫₀^∞ e^{−x²/2} = √(π/2) with 0.67 % to spare (Marsaglia
        // & Tsang's v = 0.00492867323399)
        assert!(
            (z.v / 0.004_928_673_233_99 - 1.0).abs() < 1e-11,
            "v = {}",
            z.v
        );
        let accept = (0.5 * std::f64::consts::PI).sqrt() / (LAYERS as f64 * z.v);
        assert!((accept - 0.993_321_755).abs() < 1e-8, "{accept}");
    }
}
