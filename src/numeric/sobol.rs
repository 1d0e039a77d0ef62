//! 2-D Sobol' points in Gray-code order and their nested uniform (Owen) scramble in hash
//! form (see [`crate::integrate::sampling`] for the construction and its properties).

use super::rng::{derive, mix64, u64_to_unit};

/// Direction numbers of dimension 1 (identity) and 2 (x + 1, m₁ = 1) as 64-bit
/// fractions: `SOBOL_V[d][k]` is v_{k+1}.
pub const SOBOL_V: [[u64; 64]; 2] = {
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
pub fn owen_rev32(mut x: u32, seed: u32) -> u32 {
    x ^= x.wrapping_mul(0x3d20_adea);
    x = x.wrapping_add(seed);
    x = x.wrapping_mul((seed >> 16) | 1);
    x ^= x.wrapping_mul(0x0552_6c56);
    x ^= x.wrapping_mul(0x53a2_2864);
    x
}

#[inline]
pub fn nested_scramble32(x: u32, seed: u32) -> u32 {
    owen_rev32(x.reverse_bits(), seed).reverse_bits()
}

/// Nested uniform scramble of a 64-bit fraction for one dimension of one replica.
#[derive(Debug, Clone, Copy)]
pub struct Owen64 {
    hi_seed: u32,
    lo_key: u64,
}

impl Owen64 {
    pub fn new(key: u64) -> Self {
        Self {
            hi_seed: (derive(key, 0) >> 32) as u32,
            lo_key: derive(key, 1),
        }
    }

    #[inline]
    pub fn apply(&self, x: u64) -> u64 {
        let hi = (x >> 32) as u32;
        let lo = x as u32;
        let hi_s = nested_scramble32(hi, self.hi_seed);
        let lo_seed = (mix64(self.lo_key ^ u64::from(hi)) >> 32) as u32;
        let lo_s = nested_scramble32(lo, lo_seed);
        (u64::from(hi_s) << 32) | u64::from(lo_s)
    }
}

/// The two scramblers of replica seed `rs`.
pub fn sobol_scramblers(rs: u64) -> [Owen64; 2] {
    [Owen64::new(derive(rs, 0)), Owen64::new(derive(rs, 1))]
}

/// Advance `p`, the point number `idx` in Gray-code order, to point number `idx + 1`.
#[inline]
pub fn gray_step(p: &mut [u64; 2], idx: u64) {
    let k = (idx + 1).trailing_zeros() as usize;
    if k < 64 {
        p[0] ^= SOBOL_V[0][k];
        p[1] ^= SOBOL_V[1][k];
    }
}
