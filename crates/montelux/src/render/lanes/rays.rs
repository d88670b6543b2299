//! Ray queries for a packet of paths: the closest hit (t ∈ (0, t_max), the surface data a
//! path vertex needs) and occlusion (any hit with t ∈ (0, t_max)) of every lane in a mask.
//!
//! The default variant (scene.rs `RayQueries`): the scene's single-ray kernel
//! (`Accel::triangle_hits_each` / `occluded_each`, 8-wide BVH, four triangles a test)
//! called for each lane, over the lanes of the mask packed together, two rays interleaved
//! (`Bvh8::traverse2`). The results go straight into the packet's columns
//! (`Batch::found`): where the hit is and the triangle's corners, as the BVH holds them.
//! A lane outside the mask is not traced: its `hit` bit is 0. The general variant, for
//! scenes with other shapes or instances, asks `Accel::intersect_each` for whole hits.
//! Both keep each lane's hit in the scalar kernel's form too (`Found`), for the lanes whose
//! surface the scalar vertex shades.

use super::simd::{Bools, Floats, LANES, V3};
use super::surface::{Corners, Hits};
use crate::geometry::accel::TriangleHit;
use crate::geometry::{Accel, Batch, Hit, Ray, Shape};

/// A packet's rays o + t·d, t ∈ (0, t_max).
#[derive(Clone, Copy, Debug)]
pub struct Rays {
    pub o: V3,
    pub d: V3,
    pub t_max: Floats,
}

impl Rays {
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Ray {
        Ray { o: self.o.lane(i), d: self.d.lane(i), t_max: self.t_max.0[i] }
    }
}

/// The lanes of a mask, packed: `lane[k]` for k < count.
struct Packed {
    lane: [usize; LANES],
    count: usize,
}

impl Packed {
    #[inline(always)]
    fn of(m: Bools) -> Packed {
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

/// Each lane's nearest hit (or none).
struct Nearest<'a> {
    rays: &'a Rays,
    packed: &'a Packed,
    found: [Option<TriangleHit>; LANES],
}

impl Batch<Option<TriangleHit>> for Nearest<'_> {
    #[inline(always)]
    fn ray(&mut self, k: usize) -> Ray {
        self.rays.lane(self.packed.lane[k])
    }
    #[inline(always)]
    fn found(&mut self, k: usize, result: Option<Option<TriangleHit>>) {
        self.found[self.packed.lane[k]] = result.flatten();
    }
}

struct Blocked<'a> {
    rays: &'a Rays,
    packed: &'a Packed,
    out: &'a mut Bools,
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

/// Each lane's hit as the scalar kernel takes it, for the lanes that the scalar vertex
/// shades (path.rs): what the query kept of it. One lives on the stack per step, so its
/// variants' sizes differing costs nothing a box would not cost more.
#[allow(clippy::large_enum_variant)]
pub enum Found {
    /// Triangle queries: the triangle hit, whose `Hit` is made where it is asked for.
    Triangles([Option<TriangleHit>; LANES]),
    /// General queries: the whole hit.
    Hits([Option<Hit>; LANES]),
    /// The packet walk (traverse.rs), for scenes the lane form shades throughout: nothing.
    Nothing,
}

impl Found {
    /// Lane i's hit (None: a miss), as `Accel::intersect` makes it.
    #[inline(always)]
    pub fn hit(&self, accel: &Accel, i: usize) -> Option<Hit> {
        match self {
            Found::Triangles(t) => t[i].as_ref().map(|h| accel.triangle_hit_surface(h)),
            Found::Hits(h) => h[i],
            Found::Nothing => None,
        }
    }
}

/// The closest hit of every lane in `m`: where (`Accel::triangle_hits_each`), then the
/// surface there on lanes (surface.rs) from the triangle's corners. Triangle meshes only
/// (scene.rs `RayQueries::Lane`; a hit on another shape is reported as a miss).
#[inline(always)]
pub fn closest_hits(accel: &Accel, rays: &Rays, m: Bools) -> (Hits, Found) {
    let packed = Packed::of(m);
    let mut nearest = Nearest { rays, packed: &packed, found: [None; LANES] };
    accel.triangle_hits_each(packed.count, &mut nearest);
    let (mut corners, mut b1, mut b2) = (Corners::default(), Floats::ZERO, Floats::ZERO);
    for (i, h) in nearest.found.iter().enumerate() {
        let Some(h) = h else { continue };
        set_corners(&mut corners, i, accel, h.shape, h.prim, &h.corners);
        (b1.0[i], b2.0[i]) = (h.b1, h.b2);
    }
    (corners.surface(b1, b2), Found::Triangles(nearest.found))
}

/// Each lane's whole hit.
struct Whole<'a> {
    rays: &'a Rays,
    packed: &'a Packed,
    found: [Option<Hit>; LANES],
}

impl Batch<Hit> for Whole<'_> {
    #[inline(always)]
    fn ray(&mut self, k: usize) -> Ray {
        self.rays.lane(self.packed.lane[k])
    }
    #[inline(always)]
    fn found(&mut self, k: usize, result: Option<Hit>) {
        self.found[self.packed.lane[k]] = result;
    }
}

/// The closest hit of every lane in `m` on any shape, instances included
/// (`Accel::intersect_each`; scene.rs `RayQueries::General`), its surface gathered into
/// the packet's columns.
#[inline(always)]
pub fn closest_hits_general(accel: &Accel, rays: &Rays, m: Bools) -> (Hits, Found) {
    let packed = Packed::of(m);
    let mut whole = Whole { rays, packed: &packed, found: [None; LANES] };
    accel.intersect_each(packed.count, &mut whole);
    let mut hits = Hits { hit: Bools::NONE, p: V3::ZERO, p_error: V3::ZERO, n_geo: V3::ZERO, n_shading: V3::ZERO, dp_du: V3::ZERO, shape: [0; LANES] };
    for (i, h) in whole.found.iter().enumerate() {
        let Some(h) = h else { continue };
        hits.hit.set(i, true);
        hits.p.set_lane(i, h.p);
        hits.p_error.set_lane(i, h.p_error);
        hits.n_geo.set_lane(i, h.n_geo);
        hits.n_shading.set_lane(i, h.n_shading);
        hits.dp_du.set_lane(i, h.dp_du);
        hits.shape[i] = h.shape;
    }
    (hits, Found::Hits(whole.found))
}

/// Lane i hit triangle `prim` of mesh `shape`, with these vertices: its corners, with the
/// mesh's vertex normals and uvs where it has them (an analytic shape's hit: a miss).
#[inline(always)]
pub(super) fn set_corners(corners: &mut Corners, i: usize, accel: &Accel, shape: u32, prim: u32, positions: &[glam::Vec3; 3]) {
    let Some(Shape::Mesh(mesh)) = accel.shapes().get(shape as usize) else { return };
    let m = mesh.mesh();
    let idx = m.indices[prim as usize].map(|v| v as usize);
    let normals = m.normals.as_ref().map(|n| idx.map(|v| n[v]));
    let uvs = m.uvs.as_ref().map(|u| idx.map(|v| u[v]));
    corners.set_lane(i, shape, positions, normals.as_ref(), uvs.as_ref());
}

/// Which lanes of `m` are blocked.
#[inline(always)]
pub fn occluded(accel: &Accel, rays: &Rays, m: Bools) -> Bools {
    let mut out = Bools::NONE;
    let packed = Packed::of(m);
    accel.occluded_each(packed.count, &mut Blocked { rays, packed: &packed, out: &mut out });
    out
}
