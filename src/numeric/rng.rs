//! SplitMix64 and xoshiro256++: self-contained, reproducible random streams (no
//! random-number crate).

/// The SplitMix64 increment (2⁶⁴/φ).
pub const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64 output function (Stafford's Mix13): a bijection of u64.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The (i+1)-th SplitMix64 output from state `seed`: independent-looking seeds for
/// i = 0, 1, 2, …
#[inline]
pub fn derive(seed: u64, i: u64) -> u64 {
    mix64(seed.wrapping_add(GOLDEN.wrapping_mul(i.wrapping_add(1))))
}

/// xoshiro256++ (Blackman & Vigna), seeded with SplitMix64 like `rand_xoshiro`'s
/// `Xoshiro256PlusPlus::seed_from_u64`.
pub struct Xoshiro256pp {
    s: [u64; 4],
}

impl Xoshiro256pp {
    pub fn seed_from_u64(mut state: u64) -> Self {
        let mut s = [0u64; 4];
        for v in &mut s {
            state = state.wrapping_add(GOLDEN);
            *v = mix64(state);
        }
        Self { s }
    }

    #[inline]
    pub fn next_u64(&mut self) -> u64 {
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
    pub fn next_f64(&mut self) -> f64 {
        u64_to_unit(self.next_u64())
    }
}

/// Top 53 bits of a 64-bit fraction as an f64 in [0, 1).
#[inline]
pub fn u64_to_unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// SplitMix64 of one state: the first output from state `z` (a seed per index).
#[inline]
pub fn splitmix64(z: u64) -> u64 {
    derive(z, 0)
}
