//! Ray queries for a packet of paths: the closest hit (t ∈ (0, t_max), the surface data a
//! path vertex needs) and occlusion (any hit with t ∈ (0, t_max)) of every lane in a mask.
//!
//! Kept variant: the scene's single-ray kernel (`Accel::intersect_each` /
//! `occluded_each`, 8-wide BVH, four triangles a test) called for each lane, over the
//! lanes of the mask packed together, two rays interleaved (`Bvh8::traverse2`). The
//! results go straight into the packet's columns (`Batch::found`), a `Hit` at a time.
//! A lane outside the mask is not traced: its `hit` bit is 0.

use glam::Vec3;

use super::simd::{F8, LANES, M8, V3};
use crate::geometry::{Accel, Batch, Hit, Ray};

/// Eight rays o + t·d, t ∈ (0, t_max).
#[derive(Clone, Copy, Debug)]
pub struct Rays {
    pub o: V3,
    pub d: V3,
    pub t_max: F8,
}

impl Rays {
    #[inline(always)]
    fn lane(&self, i: usize) -> Ray {
        Ray { o: self.o.lane(i), d: self.d.lane(i), t_max: self.t_max.0[i] }
    }
}

/// The closest hits of a packet, by column.
#[derive(Clone, Copy, Debug)]
pub struct Hits {
    pub hit: M8,
    pub p: V3,
    pub p_error: V3,
    pub n_geo: V3,
    pub n_shading: V3,
    pub dp_du: V3,
    pub shape: [u32; LANES],
}

/// The lanes of a mask, packed: `lane[k]` for k < count.
struct Packed {
    lane: [usize; LANES],
    count: usize,
}

impl Packed {
    #[inline(always)]
    fn of(m: M8) -> Packed {
        let mut p = Packed { lane: [0; LANES], count: 0 };
        let mut bits = m.bits();
        while bits != 0 {
            p.lane[p.count] = bits.trailing_zeros() as usize;
            p.count += 1;
            bits &= bits - 1;
        }
        p
    }
}

struct Nearest<'a> {
    rays: &'a Rays,
    packed: &'a Packed,
    out: &'a mut Hits,
}

impl Batch<Hit> for Nearest<'_> {
    #[inline(always)]
    fn ray(&mut self, k: usize) -> Ray {
        self.rays.lane(self.packed.lane[k])
    }
    #[inline(always)]
    fn found(&mut self, k: usize, result: Option<Hit>) {
        let i = self.packed.lane[k];
        let Some(h) = result else { return };
        let out = &mut *self.out;
        out.hit.set(i, true);
        out.p.set_lane(i, h.p);
        out.p_error.set_lane(i, h.p_error);
        out.n_geo.set_lane(i, h.n_geo);
        out.n_shading.set_lane(i, h.n_shading);
        out.dp_du.set_lane(i, h.dp_du);
        out.shape[i] = h.shape;
    }
}

struct Blocked<'a> {
    rays: &'a Rays,
    packed: &'a Packed,
    out: &'a mut M8,
}

impl Batch<()> for Blocked<'_> {
    #[inline(always)]
    fn ray(&mut self, k: usize) -> Ray {
        self.rays.lane(self.packed.lane[k])
    }
    #[inline(always)]
    fn found(&mut self, k: usize, result: Option<()>) {
        self.out.set(self.packed.lane[k], result.is_some());
    }
}

/// The closest hit of every lane in `m`.
#[inline(always)]
pub fn closest_hits(accel: &Accel, rays: &Rays, m: M8) -> Hits {
    let mut out = Hits {
        hit: M8::NONE,
        p: V3::ZERO,
        p_error: V3::ZERO,
        n_geo: V3::splat(Vec3::Z),
        n_shading: V3::splat(Vec3::Z),
        dp_du: V3::splat(Vec3::X),
        shape: [0; LANES],
    };
    let packed = Packed::of(m);
    accel.intersect_each(packed.count, &mut Nearest { rays, packed: &packed, out: &mut out });
    out
}

/// Which lanes of `m` are blocked.
#[inline(always)]
pub fn occluded(accel: &Accel, rays: &Rays, m: M8) -> M8 {
    let mut out = M8::NONE;
    let packed = Packed::of(m);
    accel.occluded_each(packed.count, &mut Blocked { rays, packed: &packed, out: &mut out });
    out
}
