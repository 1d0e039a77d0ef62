//! Counter-based random numbers: Philox4x32-10 (Salmon et al., "Parallel random numbers: as
//! easy as 1, 2, 3", SC 2011), written out here and pinned by the three Random123
//! known-answer vectors.
//!
//! Every draw is a pure function of (seed, frame, pixel, purpose, block): the key is the
//! 64-bit seed, the 128-bit counter is [block, purpose, pixel, frame]. Nothing depends on a
//! thread, a draw order across pixels or on how many frames ran before: a frame rendered on 1
//! or 16 threads, or after a resume, draws the same numbers. A pixel's first block
//! (`Purpose::Pixel`) holds the first draw of both of its samplers, two words each, so the
//! common pixel costs one block; a sampler that needs more continues in a stream of its own
//! (`Purpose::Shot`, `Purpose::Read`), so a Poisson rejection loop that takes more uniforms
//! never shifts the read noise, and the reverse. Every word is used once.

const M0: u32 = 0xD251_1F53;
const M1: u32 = 0xCD9E_8D57;
const W0: u32 = 0x9E37_79B9;
const W1: u32 = 0xBB67_AE85;

/// One Philox4x32-10 block: 4 × 32 random bits from a 128-bit counter and a 64-bit key.
pub fn philox4x32_10(mut ctr: [u32; 4], key: [u32; 2]) -> [u32; 4] {
    let (mut k0, mut k1) = (key[0], key[1]);
    for round in 0..10 {
        if round > 0 {
            k0 = k0.wrapping_add(W0);
            k1 = k1.wrapping_add(W1);
        }
        let p0 = (M0 as u64) * (ctr[0] as u64);
        let p1 = (M1 as u64) * (ctr[2] as u64);
        let (hi0, lo0) = ((p0 >> 32) as u32, p0 as u32);
        let (hi1, lo1) = ((p1 >> 32) as u32, p1 as u32);
        ctr = [hi1 ^ ctr[1] ^ k0, lo1, hi0 ^ ctr[3] ^ k1, lo0];
    }
    ctr
}

/// What a stream's draws are for; each purpose has its own counter space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Purpose {
    /// Shot-noise (Poisson) draws.
    Shot = 0,
    /// Read-noise (Gaussian) draws.
    Read = 1,
    /// A pixel's first block: words 0–1 begin the shot-noise draws, words 2–3 the read
    /// noise's ([`first_block`]).
    Pixel = 2,
}

/// The first block of (seed, frame, pixel): counter [0, `Pixel`, pixel, frame].
#[inline]
pub fn first_block(seed: u64, frame: u32, pixel: u32) -> [u32; 4] {
    philox4x32_10(
        [0, Purpose::Pixel as u32, pixel, frame],
        [seed as u32, (seed >> 32) as u32],
    )
}

/// The random stream of one (seed, frame, pixel, purpose): uniforms on the open interval
/// (0, 1) with 53 random bits.
#[derive(Debug, Clone)]
pub struct PixelStream {
    key: [u32; 2],
    frame: u32,
    pixel: u32,
    purpose: u32,
    block: u32,
    buf: [u32; 4],
    pos: usize,
}

impl PixelStream {
    /// The stream of (seed, frame, pixel, purpose), at its first draw.
    pub fn new(seed: u64, frame: u32, pixel: u32, purpose: Purpose) -> Self {
        PixelStream {
            key: [seed as u32, (seed >> 32) as u32],
            frame,
            pixel,
            purpose: purpose as u32,
            block: 0,
            buf: [0; 4],
            pos: 4,
        }
    }

    /// The stream of (seed, frame, pixel, purpose) that first hands out the two words
    /// `first` (taken from the pixel's [`first_block`]), then the blocks of its own purpose
    /// from block 0.
    #[inline]
    pub fn primed(seed: u64, frame: u32, pixel: u32, purpose: Purpose, first: [u32; 2]) -> Self {
        PixelStream {
            buf: [0, 0, first[0], first[1]],
            pos: 2,
            ..PixelStream::new(seed, frame, pixel, purpose)
        }
    }

    #[inline]
    fn next_u32(&mut self) -> u32 {
        if self.pos == 4 {
            self.buf = philox4x32_10([self.block, self.purpose, self.pixel, self.frame], self.key);
            // 2^32 blocks × 2 uniforms per block: no stream here comes near wrapping.
            self.block = self.block.wrapping_add(1);
            self.pos = 0;
        }
        let v = self.buf[self.pos];
        self.pos += 1;
        v
    }

    /// The next 64 random bits (two 32-bit Philox outputs, low word first).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let lo = self.next_u32() as u64;
        let hi = self.next_u32() as u64;
        (hi << 32) | lo
    }

    /// A uniform on (0, 1): (k + ½)·2⁻⁵³ for k the top 53 bits, so never 0 and never 1 (ln u
    /// and ln(1 − u) are finite).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn philox_reproduces_the_random123_known_answers() {
        // Random123 tests/kat_vectors: counter (4 words), key (2 words) → output (4 words).
        let kat = [
            (
                [0u32; 4],
                [0u32; 2],
                [0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8],
            ),
            (
                [u32::MAX; 4],
                [u32::MAX; 2],
                [0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd],
            ),
            (
                [0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344],
                [0xa4093822, 0x299f31d0],
                [0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1],
            ),
        ];
        for (ctr, key, want) in kat {
            assert_eq!(philox4x32_10(ctr, key), want);
        }
    }

    #[test]
    fn streams_depend_only_on_their_key_and_counter() {
        let a: Vec<u64> = {
            let mut s = PixelStream::new(7, 3, 11, Purpose::Shot);
            (0..9).map(|_| s.next_u64()).collect()
        };
        let b: Vec<u64> = {
            let mut s = PixelStream::new(7, 3, 11, Purpose::Shot);
            (0..9).map(|_| s.next_u64()).collect()
        };
        assert_eq!(a, b);
        let mut other = PixelStream::new(7, 3, 11, Purpose::Read);
        assert_ne!(a[0], other.next_u64());
        let mut other = PixelStream::new(7, 4, 11, Purpose::Shot);
        assert_ne!(a[0], other.next_u64());
        let mut other = PixelStream::new(8, 3, 11, Purpose::Shot);
        assert_ne!(a[0], other.next_u64());
    }

    #[test]
    fn a_primed_stream_hands_out_its_two_words_then_its_own_blocks() {
        let b = first_block(7, 3, 11);
        assert_eq!(b, philox4x32_10([0, 2, 11, 3], [7, 0]));
        let mut primed = PixelStream::primed(7, 3, 11, Purpose::Read, [b[2], b[3]]);
        assert_eq!(primed.next_u64(), ((b[3] as u64) << 32) | b[2] as u64);
        let mut plain = PixelStream::new(7, 3, 11, Purpose::Read);
        assert_eq!(primed.next_u64(), plain.next_u64());
        assert_eq!(primed.next_u64(), plain.next_u64());
        assert_eq!(primed.next_u64(), plain.next_u64());
    }
}
