//! LANES (16) PCG32 generators side by side (structure of arrays), lane i the generator of
//! the camera sample that lane runs, seeded exactly as the scalar sampler's
//! (`mc::rng::Pcg32::for_sample`): key = hash(seed, pixel, sample), stream = mix64(key ⊕ c),
//!   inc = 2·stream + 1,  s ← 0;  s ← a·s + inc;  s ← s + key;  s ← a·s + inc,
//! then per draw s ← a·s + inc, output XSH-RR(old s), u = (out >> 8)·2⁻²⁴. So a lane's path
//! draws the same numbers, in the same order, as the scalar renderer's path of the same
//! sample (tested below); `next_masked` advances only the lanes that draw (Russian
//! roulette draws at some depths only), which keeps each lane on its own sequence.
//! The 64-bit multiply of the lanes compiles to AVX2's 32×32→64 multiplies (three a lane).

use super::simd::{Bools, Floats, LANES};
use crate::mc::rng::{hash_words, mix64, Pcg32};

const MULTIPLIER: u64 = 6364136223846793005;

#[derive(Clone, Copy, Debug, Default)]
pub struct PcgLanes {
    state: [u64; LANES],
    increment: [u64; LANES],
}

impl PcgLanes {
    /// Lane `lane` becomes the generator of `Pcg32::for_sample(seed, pixel, sample)`.
    #[inline]
    pub fn seed_lane(&mut self, lane: usize, seed: u64, pixel: u64, sample: u64) {
        let key = hash_words(&[seed, pixel, sample]);
        let increment = (mix64(key ^ 0xda942042e4dd58b5) << 1) | 1;
        let state = increment.wrapping_add(key).wrapping_mul(MULTIPLIER).wrapping_add(increment);
        self.state[lane] = state;
        self.increment[lane] = increment;
    }

    /// Lane `lane`'s generator, where it stands.
    #[inline(always)]
    pub fn lane(&self, lane: usize) -> Pcg32 {
        Pcg32::from_parts(self.state[lane], self.increment[lane])
    }

    /// Lane `lane` continues from `rng`.
    #[inline(always)]
    pub fn set_lane(&mut self, lane: usize, rng: Pcg32) {
        (self.state[lane], self.increment[lane]) = rng.parts();
    }

    /// The next uniform in [0, 1) of one lane.
    #[inline(always)]
    pub fn next_lane(&mut self, lane: usize) -> f32 {
        let old = self.state[lane];
        self.state[lane] = old.wrapping_mul(MULTIPLIER).wrapping_add(self.increment[lane]);
        to_unit(old)
    }

    /// The next uniform of the lanes in `m` (the others keep their state; their value is
    /// meaningless).
    #[inline(always)]
    pub fn next_masked(&mut self, m: Bools) -> Floats {
        let mut u = [0.0f32; LANES];
        for i in 0..LANES {
            let old = self.state[i];
            let new = old.wrapping_mul(MULTIPLIER).wrapping_add(self.increment[i]);
            self.state[i] = if m.0[i] < 0 { new } else { old };
            u[i] = to_unit(old);
        }
        Floats(u)
    }
}

/// XSH-RR output of the old state, as a uniform f32 with 24 random bits.
#[inline(always)]
fn to_unit(old: u64) -> f32 {
    let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
    let rot = (old >> 59) as u32;
    (xorshifted.rotate_right(rot) >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn render_lanes_rng_draws_the_scalar_samplers_numbers() {
        let mut lanes = PcgLanes::default();
        let mut scalar: Vec<Pcg32> = Vec::new();
        for lane in 0..LANES {
            let (seed, pixel, sample) = (3 + lane as u64 % 2, 1000 * lane as u64 + 7, 13 * lane as u64);
            lanes.seed_lane(lane, seed, pixel, sample);
            scalar.push(Pcg32::for_sample(seed, pixel, sample));
        }
        for round in 0..200 {
            let m = Bools(std::array::from_fn(|i| -(((round + i) % 3 != 0) as i32)));
            let u = if round % 2 == 0 { lanes.next_masked(Bools::ALL) } else { lanes.next_masked(m) };
            for (lane, rng) in scalar.iter_mut().enumerate() {
                if round % 2 == 0 || m.at(lane) {
                    assert_eq!(u.0[lane], rng.next_f32(), "round {round} lane {lane}");
                }
            }
        }
        assert_eq!(lanes.next_lane(5), scalar[5].next_f32());
        // a lane handed to a scalar generator and back goes on where it stood
        let mut handed = lanes.lane(3);
        assert_eq!(handed.next_f32(), scalar[3].next_f32());
        lanes.set_lane(3, handed);
        assert_eq!(lanes.next_masked(Bools::ALL).0[3], scalar[3].next_f32());
    }
}
