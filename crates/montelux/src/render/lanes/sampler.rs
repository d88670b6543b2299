//! The numbers a packet's lanes draw: each lane the sequence of the scalar sampler of the
//! camera sample it runs (render/sampler.rs), requests of one or two dimensions in the
//! scalar order, so lane and scalar kernels draw the same numbers for the same sample:
//! * independent: LANES PCG32 streams side by side (rng.rs), a 2-d request two draws;
//! * sobol: LANES Owen-scrambled Sobol samplers (render/sobol_sampler.rs) side by side, a
//!   2-d request one point of the (0, 2)-sequence: each lane's (key, index, request number)
//!   in arrays, and every request the scalar sampler's own pure function of those, run
//!   on all lanes at once (hashes, multiplies, shifts and bit reversals, no tables, so
//!   it vectorises); the lanes outside the mask compute too, and keep their request number.
//!
//! A request is drawn by the lanes of a mask only, so each lane stays on its own sequence;
//! `take` / `put` hand a lane's sampler to the scalar vertex and back.

use super::rng::PcgLanes;
use super::simd::{Bools, Floats, LANES};
use crate::render::sampler::Sampler;
use crate::render::sobol_sampler::{request_1d, request_2d, to_unit, SobolSampler};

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

/// LANES Sobol samplers, structure of arrays (`SobolSampler::parts` of each lane).
pub struct SobolLanes {
    key: [u64; LANES],
    rev_index: [u32; LANES],
    request: [u32; LANES],
}

impl SobolLanes {
    /// The lanes of `m` go on to their next request (a mask lane is 0 or −1).
    #[inline(always)]
    fn advance(&mut self, m: Bools) {
        for (r, b) in self.request.iter_mut().zip(m.0) {
            *r = r.wrapping_sub(b as u32);
        }
    }
}

impl LaneSampler for SobolLanes {
    fn new() -> Self {
        SobolLanes { key: [0; LANES], rev_index: [0; LANES], request: [0; LANES] }
    }
    #[inline(always)]
    fn seed_lane(&mut self, lane: usize, seed: u64, pixel: u64, sample: u64, interleaved: bool) {
        let s = if interleaved { SobolSampler::new_interleaved(seed, pixel, sample) } else { SobolSampler::new(seed, pixel, sample) };
        (self.key[lane], self.rev_index[lane], self.request[lane]) = s.parts();
    }
    #[inline(always)]
    fn next_2d_lane(&mut self, lane: usize) -> [f32; 2] {
        let [x, y] = request_2d(self.key[lane], self.rev_index[lane], self.request[lane]);
        self.request[lane] = self.request[lane].wrapping_add(1);
        [to_unit(x), to_unit(y)]
    }
    #[inline(always)]
    fn next_1d(&mut self, m: Bools) -> Floats {
        let mut u = Floats::ZERO;
        for l in 0..LANES {
            u.0[l] = to_unit(request_1d(self.key[l], self.rev_index[l], self.request[l]));
        }
        self.advance(m);
        u
    }
    #[inline(always)]
    fn next_2d(&mut self, m: Bools) -> (Floats, Floats) {
        let (mut x, mut y) = (Floats::ZERO, Floats::ZERO);
        for l in 0..LANES {
            let [a, b] = request_2d(self.key[l], self.rev_index[l], self.request[l]);
            (x.0[l], y.0[l]) = (to_unit(a), to_unit(b));
        }
        self.advance(m);
        (x, y)
    }
    #[inline(always)]
    fn take(&mut self, lane: usize) -> Sampler {
        Sampler::sobol(SobolSampler::from_parts(self.key[lane], self.rev_index[lane], self.request[lane]))
    }
    #[inline(always)]
    fn put(&mut self, lane: usize, sampler: Sampler) {
        if let Some(s) = sampler.into_sobol() {
            (self.key[lane], self.rev_index[lane], self.request[lane]) = s.parts();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every lane draws its own scalar sampler's numbers, request for request, under masks
    /// that skip lanes, through a hand-over to the scalar vertex and back.
    #[test]
    fn render_lanes_sobol_lanes_draw_the_scalar_samplers_numbers() {
        let mut lanes = SobolLanes::new();
        let mut scalar: Vec<SobolSampler> = Vec::new();
        for lane in 0..LANES {
            let (seed, pixel, sample, interleaved) = (3 + lane as u64 % 2, 1000 * lane as u64 + 7, 13 * lane as u64 + ((lane as u64 % 2) << 33), lane % 3 == 0);
            lanes.seed_lane(lane, seed, pixel, sample, interleaved);
            scalar.push(if interleaved { SobolSampler::new_interleaved(seed, pixel, sample) } else { SobolSampler::new(seed, pixel, sample) });
        }
        for round in 0..300 {
            let m = if round % 4 == 0 { Bools::ALL } else { Bools(std::array::from_fn(|i| -(((round + i) % 3 != 0) as i32))) };
            if round % 2 == 0 {
                let (x, y) = lanes.next_2d(m);
                for (lane, s) in scalar.iter_mut().enumerate().filter(|(l, _)| m.at(*l)) {
                    assert_eq!([x.0[lane], y.0[lane]], s.next_2d(), "round {round} lane {lane}");
                }
            } else {
                let u = lanes.next_1d(m);
                for (lane, s) in scalar.iter_mut().enumerate().filter(|(l, _)| m.at(*l)) {
                    assert_eq!(u.0[lane], s.next_1d(), "round {round} lane {lane}");
                }
            }
        }
        assert_eq!(lanes.next_2d_lane(5), scalar[5].next_2d());
        let mut handed = lanes.take(3);
        assert_eq!(handed.next_1d(), scalar[3].next_1d());
        lanes.put(3, handed);
        assert_eq!(lanes.next_2d(Bools::ALL).0 .0[3], scalar[3].next_2d()[0]);
    }
}
