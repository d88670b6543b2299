//! Owen-scrambled Sobol camera samples: every 1D/2D request of a camera sample gets its own
//! randomisation of Sobol's first two dimensions, a (0,2)-sequence ("padding", as pbrt-v4's
//! PaddedSobolSampler, Mitsuba's ldsampler and Burley 2020 do).
//!
//! Sample s of pixel p, k-th request of that sample (1D or 2D), t = s mod 2^32,
//! b = ⌊s / 2^32⌋:
//!
//! ```text
//!   κ_k = hash(seed, p, b, k)                keys of this (pixel, request): κs, κx, κy
//!   i   = N_κs(t)                            index shuffle
//!   1D: u = O_κx(C₀ i)       2D: (u, v) = (O_κx(C₀ i), O_κy(C₁ i))
//! ```
//!
//! C₀ (bit reversal: van der Corput) and C₁ (the Pascal matrix mod 2) are the generator
//! matrices of Sobol's first two dimensions, a (0,2)-sequence: the 2^m indices of an aligned
//! block (bits ≥ m fixed) give one point in every elementary interval 2^-a × 2^-(m−a). O is
//! nested uniform (Owen) scrambling by hashing (`mc::sobol_owen::owen_hash`, the scramble
//! `PointSet` uses: digit j is flipped by a hash of the digits above it). N is the same kind
//! of nested scramble applied to the index read most significant bit first (Burley's
//! shuffle): bit q of N(t) is t_q flipped by a hash of t's bits above q, so N maps every
//! aligned block of 2^m indices one to one onto an aligned block. Hence:
//!
//! - every aligned block of 2^m samples of a pixel (the first 2^m, and any later block
//!   [j·2^m, (j+1)·2^m), whatever the pass schedule) puts exactly one point in each
//!   elementary interval 2^-a × 2^-(m−a) of every 2D request and in each 2^-m interval of
//!   every 1D request;
//! - one sample's coordinates are i.i.d. uniform on [0,1): Owen scrambling sends any fixed
//!   point to a uniform one, and x, y and every request k have independent keys, so an
//!   estimate is unbiased whatever (and however many) numbers a path consumes;
//! - requests are independent of one another (without the shuffle, request k's 1D values
//!   would be one fixed nested permutation of request k′'s over the whole pixel, and a
//!   product of two requests would not converge at all).
//!
//! Subsequences: the even samples alone are not nets (they are the points of a net with
//! one digit fixed: one half of the pixel in y). A caller that splits samples by parity
//! (the adaptive renderer's image / pilot) uses `new_interleaved`: sample s is index ⌊s/2⌋
//! of one of two independent randomisations, chosen by s mod 2, so each half is a full
//! sequence of nets. Samples s ≥ 2^32 start fresh randomisations, one per 2^32 block.
//!
//! Keys: one 64-bit hash per request (shuffle and x seeds), one more for y; each Owen hash
//! takes a 32-bit seed (its multiplier from the seed, as Burley 2020). Cost per 2D request:
//! two 64-bit hashes, three Owen hashes, three bit reversals, one superset transform.
//! The request is a pure function of (key, index, request number): the lane kernel's
//! sampler (render/lanes/sampler.rs) runs the same functions on sixteen lanes.

use crate::mc::rng::{hash_words, mix64};
use crate::mc::sobol_owen::owen_hash;

const TAG: u64 = 0x534f_424f_4c50_4958; // "SOBOLPIX"
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;
const KEY_Y: u64 = 0x1319_8a2e_0370_7344;

/// Bit-reversed direction numbers of C₁ (Sobol's second dimension): v₀ = 1/2,
/// v_{c+1} = v_c ⊕ v_c/2 as 32-bit fractions, reversed (the reference `c1_reversed` is
/// checked against).
#[cfg(test)]
const fn c1_directions() -> [u32; 32] {
    let mut d = [0u32; 32];
    let mut v = 1u32 << 31;
    let mut c = 0;
    while c < 32 {
        d[c] = v.reverse_bits();
        v ^= v >> 1;
        c += 1;
    }
    d
}

/// (C₁ i) bit-reversed, from i: digit r of C₁ i (bit r of the result) is the ⊕ of the
/// index bits i_c over the c whose bits contain r's (Lucas: C(c, r) is odd iff r ⊆ c), a
/// superset transform done one bit of r at a time: five shift-mask-xor steps, no tables,
/// the same operations on one lane or sixteen.
#[inline(always)]
pub(crate) fn c1_reversed(i: u32) -> u32 {
    let mut x = i;
    x ^= (x >> 1) & 0x5555_5555;
    x ^= (x >> 2) & 0x3333_3333;
    x ^= (x >> 4) & 0x0f0f_0f0f;
    x ^= (x >> 8) & 0x00ff_00ff;
    x ^ (x >> 16)
}

/// A scrambled 32-bit fraction to f32 in [0, 1) (its top 24 bits).
#[inline(always)]
pub(crate) fn to_unit(v: u32) -> f32 {
    (v >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// Nested scramble of bit-reversed digits keyed by one 32-bit seed, multiplier from the
/// seed's high half as in Burley 2020.
#[inline(always)]
fn owen(x: u32, seed: u32) -> u32 {
    owen_hash(x, seed, (seed >> 16) | 1)
}

/// Request `request` of the sample (key, rev_index): its key bits h and its shuffled
/// index N(t), where N(t) reversed is the Owen hash of t reversed (seed: the low half of h).
#[inline(always)]
fn request_index(key: u64, rev_index: u32, request: u32) -> (u64, u32) {
    let h = mix64(key.wrapping_add((request as u64 + 1).wrapping_mul(GOLDEN)));
    (h, owen(rev_index, h as u32).reverse_bits())
}

/// Request `request` as a 1D point: O_κx(C₀ i) as a 32-bit fraction (C₀ i reversed is i).
#[inline(always)]
pub(crate) fn request_1d(key: u64, rev_index: u32, request: u32) -> u32 {
    let (h, i) = request_index(key, rev_index, request);
    owen(i, (h >> 32) as u32).reverse_bits()
}

/// Request `request` as a 2D point: (O_κx(C₀ i), O_κy(C₁ i)) as 32-bit fractions.
#[inline(always)]
pub(crate) fn request_2d(key: u64, rev_index: u32, request: u32) -> [u32; 2] {
    let (h, i) = request_index(key, rev_index, request);
    let x = owen(i, (h >> 32) as u32).reverse_bits();
    let y = owen(c1_reversed(i), mix64(h ^ KEY_Y) as u32).reverse_bits();
    [x, y]
}

/// The numbers of one camera sample; see the module header.
#[derive(Clone, Debug)]
pub struct SobolSampler {
    /// hash(seed, pixel, 2^32-block of the sample index).
    key: u64,
    /// The sample index mod 2^32, bit-reversed.
    rev_index: u32,
    /// Requests made so far.
    request: u32,
}

impl SobolSampler {
    #[inline]
    pub fn new(seed: u64, pixel: u64, sample: u64) -> SobolSampler {
        SobolSampler { key: hash_words(&[seed, TAG, pixel, sample >> 32]), rev_index: (sample as u32).reverse_bits(), request: 0 }
    }

    /// Sample s of a pixel whose samples alternate between two uses by parity: index ⌊s/2⌋
    /// of the randomisation of stream s mod 2 (see the module header).
    #[inline]
    pub fn new_interleaved(seed: u64, pixel: u64, sample: u64) -> SobolSampler {
        let (stream, s) = (1 + (sample & 1), sample >> 1);
        SobolSampler { key: hash_words(&[seed, TAG, pixel, s >> 32, stream]), rev_index: (s as u32).reverse_bits(), request: 0 }
    }

    /// (key, rev_index, request): where the sampler stands, for the lane kernel.
    #[inline(always)]
    pub(crate) fn parts(&self) -> (u64, u32, u32) {
        (self.key, self.rev_index, self.request)
    }

    /// The sampler that `parts` gave.
    #[inline(always)]
    pub(crate) fn from_parts(key: u64, rev_index: u32, request: u32) -> SobolSampler {
        SobolSampler { key, rev_index, request }
    }

    /// Uniform in [0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        to_unit(self.next_1d_bits())
    }

    /// Uniform in [0, 1)².
    #[inline]
    pub fn next_2d(&mut self) -> [f32; 2] {
        let [x, y] = self.next_2d_bits();
        [to_unit(x), to_unit(y)]
    }

    #[inline(always)]
    fn next_1d_bits(&mut self) -> u32 {
        let x = request_1d(self.key, self.rev_index, self.request);
        self.request = self.request.wrapping_add(1);
        x
    }

    #[inline(always)]
    fn next_2d_bits(&mut self) -> [u32; 2] {
        let xy = request_2d(self.key, self.rev_index, self.request);
        self.request = self.request.wrapping_add(1);
        xy
    }
}

#[cfg(test)]
#[path = "sobol_sampler_tests.rs"]
mod tests;
