//! Counter-based random numbers: Philox4x64-10 (Salmon et al., "Parallel random numbers: as
//! easy as 1, 2, 3", SC 2011: the 4 × 64-bit Philox with the ten rounds the paper recommends
//! for it, Random123's default `philox4x64`), written out here and pinned by the three
//! Random123 known-answer vectors.
//!
//! Every draw is a pure function of (seed, frame, pixel, purpose, block): the key is the
//! 64-bit seed, the 256-bit counter is [block, purpose, pixel, frame]. Nothing depends on a
//! thread, a draw order across pixels or on how many frames ran before: a frame rendered on 1
//! or 16 threads, or after a resume, draws the same numbers. A pixel's first block
//! (`Purpose::Pixel`) holds the first two 64-bit words of both of its samplers (a PTRS
//! attempt's two uniforms, or an inversion's one; a ziggurat word and the word of a wedge or
//! a retry), so the common pixel costs one block; a sampler that needs more continues in a
//! stream of its own (`Purpose::Shot`, `Purpose::Read`), so a Poisson rejection loop that
//! takes more uniforms never shifts the read noise, and the reverse. Every word is used once.
//!
//! Why 4 × 64 and not 4 × 32 (the stream before): a block of Philox4x64 costs about what one
//! of Philox4x32 does on a 64-bit machine (per round two multiplications, 64 × 64 → 128 bits
//! instead of 32 × 32 → 64), and holds twice the bits: the four 53-bit uniforms of a pixel
//! whose PTRS draw is accepted at once and whose normal needs one word fit in one block,
//! where 4 × 32 needed two.

const M0: u64 = 0xD2E7_470E_E14C_6C93;
const M1: u64 = 0xCA5A_8263_9512_1157;
const W0: u64 = 0x9E37_79B9_7F4A_7C15;
const W1: u64 = 0xBB67_AE85_84CA_A73B;

/// One Philox4x64-10 block: 4 × 64 random bits from a 256-bit counter and a 128-bit key.
#[inline(always)]
pub fn philox4x64_10(ctr: [u64; 4], key: [u64; 2]) -> [u64; 4] {
    // the schedule of a key known here folds into the rounds' constants
    KeySchedule::new(key).block(ctr)
}

/// The ten round keys of a Philox4x64-10 key: round r's is the key plus r times the Weyl
/// constants. Kept by a caller that draws many blocks with one seed ([`KeySchedule::new`] once
/// per run): a block then takes each round's two key words from memory as operands of the
/// round's exclusive ors, where building them cost two 64-bit constants and an addition a
/// round, some 27 of the block's 135 instructions.
#[derive(Debug, Clone, Copy)]
pub struct KeySchedule([(u64, u64); 10]);

impl KeySchedule {
    /// The round keys of `key`.
    #[inline(always)]
    pub fn new(key: [u64; 2]) -> KeySchedule {
        KeySchedule(std::array::from_fn(|r| {
            let r = r as u64;
            (
                key[0].wrapping_add(r.wrapping_mul(W0)),
                key[1].wrapping_add(r.wrapping_mul(W1)),
            )
        }))
    }

    /// The seed's schedule: the key [seed, 0] of every block here.
    #[inline]
    pub fn of_seed(seed: u64) -> KeySchedule {
        KeySchedule::new([seed, 0])
    }

    /// One Philox4x64-10 block with these round keys.
    #[inline(always)]
    pub fn block(&self, ctr: [u64; 4]) -> [u64; 4] {
        // the ten rounds written out: no loop counter, no test for the first round
        let k = &self.0;
        let mut c = ctr;
        c = philox_round(c, k[0]);
        c = philox_round(c, k[1]);
        c = philox_round(c, k[2]);
        c = philox_round(c, k[3]);
        c = philox_round(c, k[4]);
        c = philox_round(c, k[5]);
        c = philox_round(c, k[6]);
        c = philox_round(c, k[7]);
        c = philox_round(c, k[8]);
        philox_round(c, k[9])
    }

    /// The first block of (this seed, frame, pixel) ([`first_block`]).
    #[inline(always)]
    pub fn first_block(&self, frame: u32, pixel: u32) -> [u64; 4] {
        self.block([0, Purpose::Pixel as u64, pixel as u64, frame as u64])
    }
}

/// One Philox4x64 round with the round's key.
#[inline(always)]
fn philox_round(ctr: [u64; 4], (k0, k1): (u64, u64)) -> [u64; 4] {
    let p0 = (M0 as u128) * (ctr[0] as u128);
    let p1 = (M1 as u128) * (ctr[2] as u128);
    let (hi0, lo0) = ((p0 >> 64) as u64, p0 as u64);
    let (hi1, lo1) = ((p1 >> 64) as u64, p1 as u64);
    [hi1 ^ ctr[1] ^ k0, lo1, hi0 ^ ctr[3] ^ k1, lo0]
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
pub fn first_block(seed: u64, frame: u32, pixel: u32) -> [u64; 4] {
    KeySchedule::of_seed(seed).first_block(frame, pixel)
}

/// The random stream of one (seed, frame, pixel, purpose): 64-bit words, and uniforms on the
/// open interval (0, 1) with 53 random bits (one word each).
#[derive(Debug, Clone)]
pub struct PixelStream {
    seed: u64,
    frame: u32,
    pixel: u32,
    purpose: u32,
    block: u64,
    buf: [u64; 4],
    pos: usize,
}

impl PixelStream {
    /// The stream of (seed, frame, pixel, purpose), at its first draw.
    pub fn new(seed: u64, frame: u32, pixel: u32, purpose: Purpose) -> Self {
        PixelStream {
            seed,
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
    pub fn primed(seed: u64, frame: u32, pixel: u32, purpose: Purpose, first: [u64; 2]) -> Self {
        PixelStream {
            buf: [0, 0, first[0], first[1]],
            pos: 2,
            ..PixelStream::new(seed, frame, pixel, purpose)
        }
    }

    /// The next 64 random bits (one Philox4x64 output word).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        if self.pos == 4 {
            self.refill();
        }
        let v = self.buf[self.pos];
        self.pos += 1;
        v
    }

    /// The stream's next block (2⁶⁴ blocks: no stream here comes near wrapping).
    #[cold]
    #[inline(never)]
    fn refill(&mut self) {
        self.buf = philox4x64_10(
            [
                self.block,
                self.purpose as u64,
                self.pixel as u64,
                self.frame as u64,
            ],
            [self.seed, 0],
        );
        self.block = self.block.wrapping_add(1);
        self.pos = 0;
    }

    /// A uniform on (0, 1) from the next word ([`uniform`]).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        uniform(self.next_u64())
    }
}

/// The uniform on (0, 1) of one random word: (k + ½)·2⁻⁵³ for k its top 53 bits, so never 0
/// and never 1 (ln u and ln(1 − u) are finite). A function of the word, so that a sampler
/// handed the words of a pixel's [`first_block`] makes the uniforms a stream would.
#[inline]
pub fn uniform(word: u64) -> f64 {
    ((word >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn philox_reproduces_the_random123_known_answers() {
        // Random123 tests/kat_vectors, `philox4x64 10`: counter (4 words), key (2 words) →
        // output (4 words).
        let kat = [
            (
                [0u64; 4],
                [0u64; 2],
                [
                    0x16554d9eca36314c,
                    0xdb20fe9d672d0fdc,
                    0xd7e772cee186176b,
                    0x7e68b68aec7ba23b,
                ],
            ),
            (
                [u64::MAX; 4],
                [u64::MAX; 2],
                [
                    0x87b092c3013fe90b,
                    0x438c3c67be8d0224,
                    0x9cc7d7c69cd777b6,
                    0xa09caebf594f0ba0,
                ],
            ),
            (
                [
                    0x243f6a8885a308d3,
                    0x13198a2e03707344,
                    0xa4093822299f31d0,
                    0x082efa98ec4e6c89,
                ],
                [0x452821e638d01377, 0xbe5466cf34e90c6c],
                [
                    0xa528f45403e61d95,
                    0x38c72dbd566e9788,
                    0xa5a1610e72fd18b5,
                    0x57bd43b5e52b7fe6,
                ],
            ),
        ];
        for (ctr, key, want) in kat {
            assert_eq!(philox4x64_10(ctr, key), want);
            // the same block from a schedule kept in memory (as a run's sampler keeps it)
            let kept = std::hint::black_box(KeySchedule::new(key));
            assert_eq!(kept.block(ctr), want);
        }
    }

    #[test]
    fn a_kept_schedule_gives_the_first_blocks_of_its_seed() {
        // 30 000 (seed, frame, pixel): the first block from a seed's kept schedule is Philox of
        // counter [0, Pixel, pixel, frame] and key [seed, 0]. Caught: the first block's counter
        // with another purpose (tried: fails here); round keys built with the Weyl constants
        // swapped fail the known answers instead (tried: both paths there fail).
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for i in 0..30_000u64 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let seed = if i % 3 == 0 { i } else { x };
            let (frame, pixel) = ((x >> 7) as u32, (x >> 39) as u32 ^ i as u32);
            let kept = std::hint::black_box(KeySchedule::of_seed(seed));
            let want = philox4x64_10([0, 2, u64::from(pixel), u64::from(frame)], [seed, 0]);
            assert_eq!(kept.first_block(frame, pixel), want, "seed {seed}");
            assert_eq!(first_block(seed, frame, pixel), want);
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
        assert_eq!(b, philox4x64_10([0, 2, 11, 3], [7, 0]));
        let mut primed = PixelStream::primed(7, 3, 11, Purpose::Read, [b[2], b[3]]);
        assert_eq!(primed.next_u64(), b[2]);
        assert_eq!(primed.next_u64(), b[3]);
        let mut plain = PixelStream::new(7, 3, 11, Purpose::Read);
        assert_eq!(primed.next_u64(), plain.next_u64());
        assert_eq!(primed.next_u64(), plain.next_u64());
        assert_eq!(primed.next_u64(), plain.next_u64());
    }
}
