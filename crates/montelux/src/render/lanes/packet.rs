//! The watertight ray-triangle test of `geometry::triangle` (Woop, Benthin & Wald 2013)
//! for the rays of a packet against one triangle (broadcast), one ray per lane,
//! lane for lane the same f32 operations in the same order: per lane the ray's own axis
//! permutation (kz = argmax |d|) is applied by selects, then
//!   shear:  x' = x_kx + S_x z, y' = y_ky + S_y z   (z = v_kz − o_kz)
//!   edges:  e₀ = x₁y₂ − y₁x₂, e₁ = x₂y₀ − y₂x₀, e₂ = x₀y₁ − y₀x₁, one sign, det = Σeᵢ ≠ 0
//!   t = Σ eᵢ S_z zᵢ / det ∈ (δt, t_max],   (b₁, b₂) = (e₁, e₂)/det;
//! a lane whose edge function rounds to exactly 0 takes the one-triangle test (f64 edges).
//! A triangle no lane is inside of stops after its edge functions, the common case.
//! `Closest` keeps, per lane, the nearest t (shrinking t_max) and its triangle; `blocks`
//! answers occlusion. The packet walk of the BVH (traverse.rs) calls them at its leaves.

use glam::Vec3;

use super::rays::Rays;
use super::simd::{Bools, Floats, Ints, V3};
use crate::geometry::ray::{gamma, PreparedRay};
use crate::geometry::triangle::intersect_triangle;
use crate::geometry::Ray;

/// A packet's rays prepared for the watertight test (origin and shear by lane, the
/// permutation as masks (k == 0, k == 1; else 2) of each of kx, ky, kz) and for the slab
/// test of the BVH's boxes (traverse.rs: 1/d, the far planes' 1/d·(1 + 2γ₄), d < 0 by axis).
pub(super) struct Prepared {
    pub o: V3,
    /// o in each lane's permuted axes (o_kx, o_ky, o_kz).
    o_k: [Floats; 3],
    shear: V3,
    k_is0: [Bools; 3],
    k_is1: [Bools; 3],
    pub inv: V3,
    pub inv_far: V3,
    pub neg: [Bools; 3],
    pub valid: Bools,
}

/// Component k_lane of v for each lane.
#[inline(always)]
fn pick(v: Vec3, is0: Bools, is1: Bools) -> Floats {
    Floats::select(is0, Floats::splat(v.x), Floats::select(is1, Floats::splat(v.y), Floats::splat(v.z)))
}

#[inline(always)]
fn pick_lanes(v: V3, is0: Bools, is1: Bools) -> Floats {
    Floats::select(is0, v.x, Floats::select(is1, v.y, v.z))
}

impl Prepared {
    /// The rays of `m` (`valid`: those of them that are valid rays, `Ray::is_valid`), on
    /// lanes: `PreparedRay::new`'s operations lane for lane (d + 0 turns −0 into +0;
    /// kz = argmax |d|, the first of equal ones by its tests, kx = kz + 1, ky = kx + 1 mod 3).
    #[inline(always)]
    pub fn new(rays: &Rays, m: Bools) -> Prepared {
        let (o, zero) = (rays.o, Floats::ZERO);
        let d = V3 { x: rays.d.x + zero, y: rays.d.y + zero, z: rays.d.z + zero };
        let inv = V3 { x: Floats::ONE / d.x, y: Floats::ONE / d.y, z: Floats::ONE / d.z };
        let a = d.abs();
        let z0 = a.x.gt(a.y) & a.x.gt(a.z);
        let z1 = a.y.gt(a.z).and_not(z0);
        let z2 = !(z0 | z1);
        // (kx, ky, kz) = (1, 2, 0) where kz = 0, (2, 0, 1) where 1, (0, 1, 2) where 2
        let (k_is0, k_is1) = ([z2, z1, z0], [z0, z2, z1]);
        let dz = Floats::select(z0, d.x, Floats::select(z1, d.y, d.z));
        let dx = Floats::select(z0, d.y, Floats::select(z1, d.z, d.x));
        let dy = Floats::select(z0, d.z, Floats::select(z1, d.x, d.y));
        let shear = V3 { x: -dx / dz, y: -dy / dz, z: Floats::ONE / dz };
        let neg = [inv.x.lt(zero), inv.y.lt(zero), inv.z.lt(zero)];
        let d0 = rays.d;
        let finite = o.x.is_finite() & o.y.is_finite() & o.z.is_finite() & d0.x.is_finite() & d0.y.is_finite() & d0.z.is_finite();
        let valid = m & finite & (d0.x.ne(zero) | d0.y.ne(zero) | d0.z.ne(zero)) & rays.t_max.gt(zero);
        // bvh8's Walk::new: the far planes' margin 1 + 2γ₄ covers the rounding of inv·scale
        let c = Floats::splat(1.0 + 2.0 * gamma(4));
        let inv_far = V3 { x: inv.x * c, y: inv.y * c, z: inv.z * c };
        let o_k = std::array::from_fn(|a| pick_lanes(o, k_is0[a], k_is1[a]));
        Prepared { o, o_k, shear, k_is0, k_is1, inv, inv_far, neg, valid }
    }

    /// The lane's `PreparedRay` (for the one-triangle fallback).
    fn lane(&self, rays: &Rays, i: usize) -> PreparedRay {
        PreparedRay::new(&Ray { o: rays.o.lane(i), d: rays.d.lane(i), t_max: rays.t_max.0[i] })
    }
}

/// v − o in each lane's permuted axes (x_kx, y_ky, z_kz).
#[inline(always)]
fn relative(r: &Prepared, v: Vec3) -> (Floats, Floats, Floats) {
    let o = &r.o_k;
    (pick(v, r.k_is0[0], r.k_is1[0]) - o[0], pick(v, r.k_is0[1], r.k_is1[1]) - o[1], pick(v, r.k_is0[2], r.k_is1[2]) - o[2])
}

/// What the test of one triangle against the packet found.
pub(super) struct Lanes {
    pub hit: Bools,
    /// Lanes to redo with the one-triangle test.
    pub redo: Bools,
    t: Floats,
    b1: Floats,
    b2: Floats,
}

/// Each lane's nearest hit so far: t (the lane's t_max), the triangle's id (−1: none) and
/// barycentrics.
pub(super) struct Closest {
    pub t_max: Floats,
    pub best: Ints,
    pub b1: Floats,
    pub b2: Floats,
}

impl Closest {
    #[inline(always)]
    pub fn new(t_max: Floats) -> Closest {
        Closest { t_max, best: Ints::splat(-1), b1: Floats::ZERO, b2: Floats::ZERO }
    }

    /// Test triangle `tri` (id `id`) against the rays of `m`, keeping each lane's nearest.
    #[inline(always)]
    pub fn triangle(&mut self, r: &Prepared, rays: &Rays, tri: &[Vec3; 3], id: i32, m: Bools) {
        let l = test(r, tri, self.t_max, m);
        if l.hit.any() {
            self.t_max = Floats::select(l.hit, l.t, self.t_max);
            self.best = Ints::select(l.hit, Ints::splat(id), self.best);
            self.b1 = Floats::select(l.hit, l.b1, self.b1);
            self.b2 = Floats::select(l.hit, l.b2, self.b2);
        }
        let mut redo = l.redo.bits();
        while redo != 0 {
            let i = redo.trailing_zeros() as usize;
            redo &= redo - 1;
            if let Some(h) = intersect_triangle(&r.lane(rays, i), tri[0], tri[1], tri[2], self.t_max.0[i]) {
                (self.t_max.0[i], self.best.0[i], self.b1.0[i], self.b2.0[i]) = (h.t, id, h.b1, h.b2);
            }
        }
    }
}

/// The lanes of `open` that triangle `tri` blocks (t ∈ (0, t_max)).
#[inline(always)]
pub(super) fn blocks(r: &Prepared, rays: &Rays, tri: &[Vec3; 3], open: Bools) -> Bools {
    let l = test(r, tri, rays.t_max, open);
    let mut blocked = l.hit;
    let mut redo = l.redo.bits();
    while redo != 0 {
        let i = redo.trailing_zeros() as usize;
        redo &= redo - 1;
        if intersect_triangle(&r.lane(rays, i), tri[0], tri[1], tri[2], rays.t_max.0[i]).is_some() {
            blocked.set(i, true);
        }
    }
    blocked
}

#[inline(always)]
pub(super) fn test(r: &Prepared, tri: &[Vec3; 3], t_max: Floats, m: Bools) -> Lanes {
    let (a_x, a_y, az) = relative(r, tri[0]);
    let (b_x, b_y, bz) = relative(r, tri[1]);
    let (c_x, c_y, cz) = relative(r, tri[2]);
    let (sx, sy, sz) = (r.shear.x, r.shear.y, r.shear.z);
    let ax = a_x + sx * az;
    let ay = a_y + sy * az;
    let bx = b_x + sx * bz;
    let by = b_y + sy * bz;
    let cx = c_x + sx * cz;
    let cy = c_y + sy * cz;
    let e0 = bx * cy - by * cx;
    let e1 = cx * ay - cy * ax;
    let e2 = ax * by - ay * bx;
    let zero = Floats::ZERO;
    let redo = (e0.eq(zero) | e1.eq(zero) | e2.eq(zero)) & m;
    let neg = e0.lt(zero) | e1.lt(zero) | e2.lt(zero);
    let pos = e0.gt(zero) | e1.gt(zero) | e2.gt(zero);
    let inside = m.and_not(neg & pos);
    if !inside.any() && !redo.any() {
        return Lanes { hit: Bools::NONE, redo, t: zero, b1: zero, b2: zero };
    }
    let det = e0 + e1 + e2;
    let (az, bz, cz) = (az * sz, bz * sz, cz * sz);
    let t_scaled = e0 * az + e1 * bz + e2 * cz;
    let t_det = t_max * det;
    let in_range = (det.lt(zero) & t_scaled.lt(zero) & t_scaled.ge(t_det)) | (det.gt(zero) & t_scaled.gt(zero) & t_scaled.le(t_det));
    let finite = det.abs().lt(Floats::splat(f32::INFINITY));
    let inv_det = Floats::ONE / det;
    let t = t_scaled * inv_det;
    let max_zt = az.abs().max(bz.abs()).max(cz.abs());
    let delta_z = max_zt * gamma(3);
    let max_xt = ax.abs().max(bx.abs()).max(cx.abs());
    let max_yt = ay.abs().max(by.abs()).max(cy.abs());
    let delta_x = (max_xt + max_zt) * gamma(5);
    let delta_y = (max_yt + max_zt) * gamma(5);
    let delta_e = (max_xt * max_yt * gamma(2) + delta_y * max_xt + delta_x * max_yt) * 2.0;
    let max_e = e0.abs().max(e1.abs()).max(e2.abs());
    let delta_t = (max_e * max_zt * gamma(3) + delta_e * max_zt + delta_z * max_e) * 3.0 * inv_det.abs();
    let hit = (inside & in_range & finite & t.gt(delta_t)).and_not(redo);
    Lanes { hit, redo, t, b1: e1 * inv_det, b2: e2 * inv_det }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;
    use crate::render::lanes::simd::LANES;

    /// `Prepared::new` on lanes is `PreparedRay::new` and `Ray::is_valid` lane for lane, bit
    /// for bit: random directions, and ones with ±0, equal or infinite components, zero
    /// and NaN directions, and t_max ≤ 0.
    #[test]
    fn render_lanes_prepared_rays_are_the_one_ray_preparation() {
        let mut rng = Pcg32::new(3, 8);
        let special = [0.0, -0.0, 1.0, -1.0, 0.5, -2.0, f32::INFINITY, f32::NAN];
        let mut checked = 0;
        for round in 0..3000 {
            let mut rays = Rays { o: V3::ZERO, d: V3::ZERO, t_max: Floats::ZERO };
            for i in 0..LANES {
                let mut u = || if round % 3 == 0 { special[(rng.next_u32() % 8) as usize] } else { rng.next_f32() * 4.0 - 2.0 };
                let d = Vec3::new(u(), u(), u());
                let o = Vec3::new(rng.next_f32(), rng.next_f32(), if i == 3 && round % 5 == 0 { f32::NAN } else { 1.0 });
                rays.o.set_lane(i, o);
                rays.d.set_lane(i, d);
                rays.t_max.0[i] = if i == 5 { 0.0 } else { 1.0 + rng.next_f32() };
            }
            let m = Bools::from_bits(rng.next_u32() | 1);
            let p = Prepared::new(&rays, m);
            for i in 0..LANES {
                let ray = rays.lane(i);
                assert_eq!(p.valid.at(i), m.at(i) && ray.is_valid(), "{ray:?}");
                if !p.valid.at(i) {
                    continue;
                }
                let r = PreparedRay::new(&ray);
                for a in 0..3 {
                    assert_eq!((p.k_is0[a].at(i), p.k_is1[a].at(i)), (r.k[a] == 0, r.k[a] == 1), "{ray:?}: axis {a}");
                    assert_eq!(p.neg[a].at(i), r.neg[a], "{ray:?}");
                }
                assert_eq!(p.shear.lane(i).to_array().map(f32::to_bits), r.shear.to_array().map(f32::to_bits), "{ray:?}");
                assert_eq!(p.inv.lane(i).to_array().map(f32::to_bits), r.inv.to_array().map(f32::to_bits), "{ray:?}");
                checked += 1;
            }
        }
        assert!(checked > 15_000, "{checked}");
    }
}
