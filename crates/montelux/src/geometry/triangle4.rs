//! Four triangles against one ray at once: the watertight test of `triangle.rs` (Woop,
//! Benthin & Wald 2013), lane for lane the same f32 operations in the same order, so each
//! lane's answer is bit-identical to the one-triangle test.
//!
//! Per lane: translate by −o, permute so the dominant direction axis is z, shear; edge
//! functions e₀ = x₁y₂ − y₁x₂, e₁ = x₂y₀ − y₂x₀, e₂ = x₀y₁ − y₀x₁; a hit iff they share one
//! sign, det = Σeᵢ ≠ 0, t = Σ eᵢ·Sz·zᵢ / det in (δt, t_max] (pbrt-v4's bound δt). A lane
//! whose edge function rounds to exactly 0 is handed to the one-triangle test, which
//! recomputes it in f64. Unused lanes hold NaN vertices and are masked out.

use glam::{BVec4A, Vec3, Vec4};

use super::ray::{gamma, PreparedRay};
use super::triangle::{intersect_triangle, TriangleHit};

/// Up to four triangles, by vertex and axis: `v[vertex][axis]` holds that coordinate of
/// the four triangles, one per lane.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct Tri4 {
    v: [[Vec4; 3]; 3],
}

impl Tri4 {
    /// Pack 1–4 triangles (lanes beyond `tris.len()` get NaN vertices).
    pub fn new(tris: &[[Vec3; 3]]) -> Tri4 {
        debug_assert!(!tris.is_empty() && tris.len() <= 4);
        let mut v = [[Vec4::NAN; 3]; 3];
        for (lane, tri) in tris.iter().enumerate().take(4) {
            for (vertex, p) in tri.iter().enumerate() {
                for axis in 0..3 {
                    v[vertex][axis][lane] = p[axis];
                }
            }
        }
        Tri4 { v }
    }

    /// The triangle in `lane`.
    #[inline(always)]
    pub fn triangle(&self, lane: usize) -> [Vec3; 3] {
        let v = &self.v;
        let corner = |k: usize| Vec3::new(v[k][0][lane], v[k][1][lane], v[k][2][lane]);
        [corner(0), corner(1), corner(2)]
    }
}

/// The ray's part of the test, splatted once per traversal.
pub(crate) struct Ray4 {
    o: [Vec4; 3],
    shear: [Vec4; 3],
    k: [usize; 3],
}

impl Ray4 {
    #[inline(always)]
    pub fn new(r: &PreparedRay) -> Ray4 {
        let [kx, ky, kz] = r.k;
        Ray4 {
            o: [Vec4::splat(r.o[kx]), Vec4::splat(r.o[ky]), Vec4::splat(r.o[kz])],
            shear: [Vec4::splat(r.shear.x), Vec4::splat(r.shear.y), Vec4::splat(r.shear.z)],
            k: r.k,
        }
    }
}

/// Lanes that hit, their t and barycentrics (b₁, b₂), and lanes to redo one at a time.
struct Lanes {
    hit: BVec4A,
    redo: u32,
    t: Vec4,
    b1: Vec4,
    b2: Vec4,
}

#[inline(always)]
fn lanes(r4: &Ray4, tri: &Tri4, count: usize, t_max: f32) -> Lanes {
    let [kx, ky, kz] = r4.k;
    let v = &tri.v;
    let [sx, sy, sz] = r4.shear;
    let rel = |vertex: usize| (v[vertex][kx] - r4.o[0], v[vertex][ky] - r4.o[1], v[vertex][kz] - r4.o[2]);
    let (a_x, a_y, az) = rel(0);
    let (b_x, b_y, bz) = rel(1);
    let (c_x, c_y, cz) = rel(2);
    let ax = a_x + sx * az;
    let ay = a_y + sy * az;
    let bx = b_x + sx * bz;
    let by = b_y + sy * bz;
    let cx = c_x + sx * cz;
    let cy = c_y + sy * cz;
    let e0 = bx * cy - by * cx;
    let e1 = cx * ay - cy * ax;
    let e2 = ax * by - ay * bx;
    let used = BVec4A::new(count > 0, count > 1, count > 2, count > 3);
    let zero = Vec4::ZERO;
    let redo = ((e0.cmpeq(zero) | e1.cmpeq(zero) | e2.cmpeq(zero)) & used).bitmask();
    let neg = e0.cmplt(zero) | e1.cmplt(zero) | e2.cmplt(zero);
    let pos = e0.cmpgt(zero) | e1.cmpgt(zero) | e2.cmpgt(zero);
    let inside = used & !(neg & pos);
    if !inside.any() && redo == 0 {
        // Most tests end here: the ray passes outside all four triangles.
        return Lanes { hit: inside, redo, t: zero, b1: zero, b2: zero };
    }
    let det = e0 + e1 + e2;
    let (az, bz, cz) = (az * sz, bz * sz, cz * sz);
    let t_scaled = e0 * az + e1 * bz + e2 * cz;
    let t_det = Vec4::splat(t_max) * det;
    // det < 0: t_max·det ≤ t_scaled < 0; det > 0: 0 < t_scaled ≤ t_max·det.
    let in_range = (det.cmplt(zero) & t_scaled.cmplt(zero) & t_scaled.cmpge(t_det)) | (det.cmpgt(zero) & t_scaled.cmpgt(zero) & t_scaled.cmple(t_det));
    let finite = det.abs().cmplt(Vec4::INFINITY);
    let inv_det = Vec4::ONE / det;
    let t = t_scaled * inv_det;
    // Conservative check that t > 0 (pbrt-v4 §6.8.7).
    let max_zt = az.abs().max(bz.abs()).max(cz.abs());
    let delta_z = gamma(3) * max_zt;
    let max_xt = ax.abs().max(bx.abs()).max(cx.abs());
    let max_yt = ay.abs().max(by.abs()).max(cy.abs());
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = e0.abs().max(e1.abs()).max(e2.abs());
    let delta_t = 3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    let hit = inside & in_range & finite & t.cmpgt(delta_t);
    let redo_mask = BVec4A::new(redo & 1 != 0, redo & 2 != 0, redo & 4 != 0, redo & 8 != 0);
    Lanes { hit: hit & !redo_mask, redo, t, b1: e1 * inv_det, b2: e2 * inv_det }
}

/// The nearest hit among the first `count` lanes with t ∈ (0, t_max]: (lane, hit).
#[inline(always)]
pub(crate) fn intersect4(r: &PreparedRay, r4: &Ray4, tri: &Tri4, count: usize, t_max: f32) -> Option<(usize, TriangleHit)> {
    let l = lanes(r4, tri, count, t_max);
    let mut best: Option<(usize, TriangleHit)> = None;
    let mut mask = l.hit.bitmask();
    if mask != 0 {
        let (t, b1, b2) = (l.t.to_array(), l.b1.to_array(), l.b2.to_array());
        let mut t_best = f32::INFINITY;
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if t[lane] < t_best {
                t_best = t[lane];
                best = Some((lane, TriangleHit { t: t[lane], b1: b1[lane], b2: b2[lane] }));
            }
        }
    }
    let mut redo = l.redo;
    while redo != 0 {
        let lane = redo.trailing_zeros() as usize;
        redo &= redo - 1;
        let [p0, p1, p2] = tri.triangle(lane);
        let limit = best.map_or(t_max, |b| b.1.t);
        if let Some(h) = intersect_triangle(r, p0, p1, p2, limit) {
            best = Some((lane, h));
        }
    }
    best
}

/// Whether any of the first `count` lanes is hit with t ∈ (0, t_max].
#[inline(always)]
pub(crate) fn occluded4(r: &PreparedRay, r4: &Ray4, tri: &Tri4, count: usize, t_max: f32) -> bool {
    let l = lanes(r4, tri, count, t_max);
    if l.hit.any() {
        return true;
    }
    let mut redo = l.redo;
    while redo != 0 {
        let lane = redo.trailing_zeros() as usize;
        redo &= redo - 1;
        let [p0, p1, p2] = tri.triangle(lane);
        if intersect_triangle(r, p0, p1, p2, t_max).is_some() {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::ray::Ray;
    use crate::mc::rng::Pcg32;

    /// Every lane agrees bit for bit with the one-triangle test, on random and
    /// edge-grazing rays (whose zero edge functions take the f64 path).
    #[test]
    fn geometry_triangle4_matches_one_at_a_time() {
        let mut rng = Pcg32::new(7, 3);
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
        let (mut hits, mut checked) = (0, 0);
        for round in 0..20_000 {
            let count = 1 + round % 4;
            let tris: Vec<[Vec3; 3]> = (0..count).map(|_| [v(), v(), v()]).collect();
            let packed = Tri4::new(&tris);
            // Rays through a vertex or an edge midpoint now and then.
            let o = v() * 3.0;
            let target = match round % 5 {
                0 => tris[0][1],
                1 => (tris[0][0] + tris[0][2]) * 0.5,
                _ => v() * 0.5,
            };
            let ray = Ray::new(o, target - o);
            let r = PreparedRay::new(&ray);
            let r4 = Ray4::new(&r);
            let t_max = if round % 3 == 0 { 0.7 } else { f32::INFINITY };
            let mut expect: Option<(usize, TriangleHit)> = None;
            for (lane, t) in tris.iter().enumerate() {
                let limit = expect.map_or(t_max, |e| e.1.t);
                if let Some(h) = intersect_triangle(&r, t[0], t[1], t[2], limit) {
                    if expect.is_none_or(|e| h.t < e.1.t) {
                        expect = Some((lane, h));
                    }
                }
            }
            let got = intersect4(&r, &r4, &packed, count, t_max);
            assert_eq!(got.map(|g| g.1.t), expect.map(|e| e.1.t), "round {round}");
            if let (Some(g), Some(e)) = (got, expect) {
                if g.0 == e.0 {
                    assert_eq!(g.1, e.1);
                }
                hits += 1;
            }
            assert_eq!(occluded4(&r, &r4, &packed, count, t_max), expect.is_some());
            checked += 1;
        }
        assert!(hits > 2000 && checked == 20_000, "{hits} hits");
    }

    #[test]
    fn geometry_triangle4_ignores_unused_lanes_and_degenerate_triangles() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let line = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        let packed = Tri4::new(&[line, tri]);
        let ray = Ray::new(Vec3::new(0.25, 0.25, 2.0), -Vec3::Z);
        let r = PreparedRay::new(&ray);
        let r4 = Ray4::new(&r);
        let (lane, h) = intersect4(&r, &r4, &packed, 2, f32::INFINITY).unwrap();
        assert_eq!((lane, h.t), (1, 2.0));
        assert!(intersect4(&r, &r4, &packed, 1, f32::INFINITY).is_none());
        assert!(intersect4(&r, &r4, &packed, 2, 1.5).is_none());
        assert_eq!(packed.triangle(1), tri);
    }
}
