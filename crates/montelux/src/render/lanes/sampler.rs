//! The numbers a packet's lanes draw: each lane the sequence of the scalar sampler of the
//! camera sample it runs (render/sampler.rs), requests of one or two dimensions in the
//! scalar order, so lane and scalar kernels draw the same numbers for the same sample:
//! * independent: LANES PCG32 streams side by side (rng.rs), a 2-d request two draws;
//! * sobol: LANES Owen-scrambled Sobol samplers (render/sobol_sampler.rs), one a lane, a
//!   2-d request one point of the (0, 2)-sequence, as the scalar sampler's.
//!
//! A request is drawn by the lanes of a mask only, so each lane stays on its own sequence;
//! `take` / `put` hand a lane's sampler to the scalar vertex and back.

use super::rng::PcgLanes;
use super::simd::{Bools, Floats, LANES};
use crate::render::sampler::Sampler;
use crate::render::sobol_sampler::SobolSampler;

pub trait LaneSampler: Sized {
    fn new() -> Self;
    /// Lane `lane` becomes the sampler of sample `sample` of pixel `pixel` under `seed`
    /// (`interleaved`: of a pixel whose even and odd samples are used apart, as
    /// `Sampler::with_type_interleaved`).
    fn seed_lane(&mut self, lane: usize, seed: u64, pixel: u64, sample: u64, interleaved: bool);
    /// A 2-d request of one lane.
    fn next_2d_lane(&mut self, lane: usize) -> [f32; 2];
    /// A 1-d request of the lanes of `m` (the others' values are meaningless).
    fn next_1d(&mut self, m: Bools) -> Floats;
    /// A 2-d request of the lanes of `m`.
    fn next_2d(&mut self, m: Bools) -> (Floats, Floats);
    /// Lane `lane`'s sampler, where it stands, for the scalar vertex.
    fn take(&mut self, lane: usize) -> Sampler;
    /// Lane `lane` goes on from `sampler` (what `take` gave, advanced).
    fn put(&mut self, lane: usize, sampler: Sampler);
}

impl LaneSampler for PcgLanes {
    fn new() -> Self {
        PcgLanes::default()
    }
    #[inline(always)]
    fn seed_lane(&mut self, lane: usize, seed: u64, pixel: u64, sample: u64, _interleaved: bool) {
        PcgLanes::seed_lane(self, lane, seed, pixel, sample);
    }
    #[inline(always)]
    fn next_2d_lane(&mut self, lane: usize) -> [f32; 2] {
        let x = self.next_lane(lane);
        [x, self.next_lane(lane)]
    }
    #[inline(always)]
    fn next_1d(&mut self, m: Bools) -> Floats {
        self.next_masked(m)
    }
    #[inline(always)]
    fn next_2d(&mut self, m: Bools) -> (Floats, Floats) {
        let x = self.next_masked(m);
        (x, self.next_masked(m))
    }
    #[inline(always)]
    fn take(&mut self, lane: usize) -> Sampler {
        Sampler::independent(self.lane(lane))
    }
    #[inline(always)]
    fn put(&mut self, lane: usize, sampler: Sampler) {
        if let Some(rng) = sampler.into_independent() {
            self.set_lane(lane, rng);
        }
    }
}

/// A Sobol sampler per lane.
pub struct SobolLanes {
    lanes: [SobolSampler; LANES],
}

impl LaneSampler for SobolLanes {
    fn new() -> Self {
        SobolLanes { lanes: std::array::from_fn(|_| SobolSampler::new(0, 0, 0)) }
    }
    #[inline(always)]
    fn seed_lane(&mut self, lane: usize, seed: u64, pixel: u64, sample: u64, interleaved: bool) {
        self.lanes[lane] = if interleaved { SobolSampler::new_interleaved(seed, pixel, sample) } else { SobolSampler::new(seed, pixel, sample) };
    }
    #[inline(always)]
    fn next_2d_lane(&mut self, lane: usize) -> [f32; 2] {
        self.lanes[lane].next_2d()
    }
    #[inline(always)]
    fn next_1d(&mut self, m: Bools) -> Floats {
        let mut u = Floats::ZERO;
        let mut bits = m.bits();
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            u.0[i] = self.lanes[i].next_1d();
        }
        u
    }
    #[inline(always)]
    fn next_2d(&mut self, m: Bools) -> (Floats, Floats) {
        let (mut x, mut y) = (Floats::ZERO, Floats::ZERO);
        let mut bits = m.bits();
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            [x.0[i], y.0[i]] = self.lanes[i].next_2d();
        }
        (x, y)
    }
    #[inline(always)]
    fn take(&mut self, lane: usize) -> Sampler {
        Sampler::sobol(self.lanes[lane].clone())
    }
    #[inline(always)]
    fn put(&mut self, lane: usize, sampler: Sampler) {
        if let Some(s) = sampler.into_sobol() {
            self.lanes[lane] = s;
        }
    }
}
