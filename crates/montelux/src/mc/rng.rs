//! PCG32 (O'Neill 2014): a 64-bit LCG state s ← a·s + c advanced per draw, output by the
//! XSH-RR permutation of the old state. Period 2⁶⁴ per stream; 2⁶³ streams (c odd).
//!
//! Determinism: `Pcg32::for_sample(seed, item, sample)` derives a generator from a hash of
//! the triple only, so a sample's random numbers never depend on which thread drew them.

const MULTIPLIER: u64 = 6364136223846793005;

/// A PCG32 generator (XSH-RR 64/32).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pcg32 {
    state: u64,
    increment: u64,
}

/// SplitMix64 finaliser: a bijective 64-bit mixer (Steele, Lea, Flood 2014).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
    z ^ (z >> 31)
}

/// Hash of a sequence of words, order-sensitive.
#[inline]
pub fn hash_words(words: &[u64]) -> u64 {
    let mut h = 0x6a09e667f3bcc909u64;
    for &w in words {
        h = mix64(h ^ mix64(w.wrapping_add(0x9e3779b97f4a7c15)));
    }
    h
}

impl Pcg32 {
    /// The generator in the state (state, increment) that `parts` gave.
    #[inline]
    pub(crate) fn from_parts(state: u64, increment: u64) -> Self {
        Pcg32 { state, increment }
    }

    /// (state, increment): where the generator is, for a structure-of-arrays copy.
    #[inline]
    pub(crate) fn parts(&self) -> (u64, u64) {
        (self.state, self.increment)
    }

    /// A generator for `seed` on stream `stream` (any u64; streams are independent sequences).
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut rng = Pcg32 { state: 0, increment: (stream << 1) | 1 };
        rng.step();
        rng.state = rng.state.wrapping_add(seed);
        rng.step();
        rng
    }

    /// The generator of sample `sample` of item `item` (a pixel, a replicate, a point) under
    /// `seed`: a pure function of the triple.
    pub fn for_sample(seed: u64, item: u64, sample: u64) -> Self {
        let key = hash_words(&[seed, item, sample]);
        Pcg32::new(key, mix64(key ^ 0xda942042e4dd58b5))
    }

    #[inline]
    fn step(&mut self) {
        self.state = self.state.wrapping_mul(MULTIPLIER).wrapping_add(self.increment);
    }

    /// Next uniformly distributed 32-bit word.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.step();
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Next uniformly distributed 64-bit word (two draws).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let hi = self.next_u32() as u64;
        (hi << 32) | self.next_u32() as u64
    }

    /// Uniform in [0, 1) with all 53 bits of mantissa random.
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [0, 1) in single precision (24 random bits).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }

    /// Uniform integer in [0, bound) without modulo bias (Lemire's method); `bound` > 0.
    #[inline]
    pub fn next_below(&mut self, bound: u32) -> u32 {
        debug_assert!(bound > 0);
        let threshold = bound.wrapping_neg() % bound;
        loop {
            let m = self.next_u32() as u64 * bound as u64;
            if (m as u32) >= threshold {
                return (m >> 32) as u32;
            }
        }
    }

    /// Jump the generator ahead by `delta` draws in O(log delta) (Brown 1994).
    pub fn advance(&mut self, mut delta: u64) {
        let (mut acc_mult, mut acc_plus) = (1u64, 0u64);
        let (mut cur_mult, mut cur_plus) = (MULTIPLIER, self.increment);
        while delta > 0 {
            if delta & 1 == 1 {
                acc_mult = acc_mult.wrapping_mul(cur_mult);
                acc_plus = acc_plus.wrapping_mul(cur_mult).wrapping_add(cur_plus);
            }
            cur_plus = cur_mult.wrapping_add(1).wrapping_mul(cur_plus);
            cur_mult = cur_mult.wrapping_mul(cur_mult);
            delta >>= 1;
        }
        self.state = acc_mult.wrapping_mul(self.state).wrapping_add(acc_plus);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_reference_pcg32_output() {
        // pcg32 demo (pcg32-global-demo): seed 42, stream 54.
        let mut rng = Pcg32::new(42, 54);
        let expected = [0xa15c02b7u32, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e];
        for e in expected {
            assert_eq!(rng.next_u32(), e);
        }
    }

    #[test]
    fn advance_equals_stepping() {
        let mut a = Pcg32::new(7, 3);
        let mut b = a.clone();
        for _ in 0..1000 {
            a.next_u32();
        }
        b.advance(1000);
        assert_eq!(a, b);
    }

    #[test]
    fn for_sample_is_a_pure_function_and_distinct() {
        assert_eq!(Pcg32::for_sample(1, 2, 3), Pcg32::for_sample(1, 2, 3));
        assert_ne!(Pcg32::for_sample(1, 2, 3).next_u32(), Pcg32::for_sample(1, 3, 2).next_u32());
    }

    #[test]
    fn uniform_mean_and_variance() {
        let mut rng = Pcg32::new(1, 1);
        let n = 1_000_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let x = rng.next_f64();
            assert!((0.0..1.0).contains(&x));
            s += x;
            s2 += x * x;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // stderr of the mean is sqrt(1/12/n) ≈ 2.9e-4
        assert!((mean - 0.5).abs() < 4.0 * (1.0 / 12.0 / n as f64).sqrt());
        assert!((var - 1.0 / 12.0).abs() < 1e-3);
    }

    #[test]
    fn next_below_is_in_range() {
        let mut rng = Pcg32::new(5, 0);
        let mut counts = [0u32; 3];
        for _ in 0..30_000 {
            counts[rng.next_below(3) as usize] += 1;
        }
        assert!(counts.iter().all(|&c| (9_500..10_500).contains(&c)));
    }
}
