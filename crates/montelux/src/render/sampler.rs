//! The random numbers of one camera sample: a pure function of (seed, pixel, sample index),
//! drawn dimension after dimension from a counter-seeded PCG32 (`mc::rng::Pcg32::for_sample`),
//! so an image never depends on the thread count or the order tiles ran in.

use glam::Vec2;

use crate::mc::rng::Pcg32;

pub struct Sampler {
    rng: Pcg32,
}

impl Sampler {
    #[inline]
    pub fn new(seed: u64, pixel: u64, sample: u64) -> Sampler {
        Sampler { rng: Pcg32::for_sample(seed, pixel, sample) }
    }
    /// Uniform in [0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        self.rng.next_f32()
    }
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let x = self.rng.next_f32();
        Vec2::new(x, self.rng.next_f32())
    }
}
