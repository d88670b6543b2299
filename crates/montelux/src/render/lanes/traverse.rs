//! Packet traversal: the rays of a packet walk the scene's one triangle BVH
//! (`Accel::sole_mesh`, 8-wide, `geometry::bvh8`) together, one ray per lane, under masks.
//!
//! A node's children are tested one at a time against all the entry's rays: per child and
//! lane the slab test of `bvh8` (the same f32 operations in the same order, so a lane meets
//! exactly the boxes its ray meets alone),
//!   t_near = max(t_z, max(t_y, max(t_x, 0))),  t_x = (near_x − o_x)·(1/d_x),
//!   t_far  = min(t'_z, min(t'_y, min(t'_x, t_max))),  t'_x = (far_x − o_x)·(1/d_x)(1 + 2γ₄),
//! near_x the box's low plane where d_x ≥ 0, else its high one; a child is entered by the
//! lanes with t_near ≤ t_far (its ray mask), children nearest first by their least t_near
//! over those lanes; a popped entry keeps only the lanes whose t_max (shrunk by the hits
//! found since) still reaches its t_near. At a leaf every triangle is tested against the
//! entry's lanes at once (packet.rs's watertight test, bit for bit the one-ray test).
//! Closest hit: each lane keeps its nearest hit (slot, barycentrics); its surface is then
//! computed on lanes (surface.rs). Occlusion: lanes leave the packet once blocked, and the
//! walk stops when none is left.
//!
//! Against one ray at a time (rays.rs) this shares every node load and the loop's
//! bookkeeping among the packet's rays, and pays for a child or a triangle test of all
//! the lanes where only some need it: it wins where a packet's rays meet mostly the
//! same nodes (small scenes), and loses on large meshes, where incoherent rays part early
//! (benches/RESULTS-lanes-spike.md). scene.rs picks which.

use std::mem::MaybeUninit;

use super::packet::{blocks, Closest, Prepared};
use super::rays::{set_corners, Rays};
use super::simd::{Bools, Floats, LANES};
use super::surface::{Corners, Hits};
use crate::geometry::accel::SoleMesh;
use crate::geometry::bvh8::{Node8, STACK};
use crate::geometry::Accel;

/// Triangles of a leaf group (`triangle4::Tri4`).
const GROUP: usize = 4;

/// A node or leaf still to visit: the lanes that meet it, and their t_near there.
#[derive(Clone, Copy)]
struct Entry {
    child: u32,
    /// 0: a node; > 0: a leaf of this many triangles from group `child`.
    count: u32,
    lanes: u32,
    t_near: Floats,
}

/// Which lanes of `r` (those of `active`) meet child `s` of `node` before `t_max`, and t_near.
#[inline(always)]
fn meets(node: &Node8, s: usize, r: &Prepared, t_max: Floats, active: Bools) -> (Bools, Floats) {
    let p = &node.planes;
    let plane = |k: usize| Floats::splat(p[k][s]);
    let axis = |a: usize| (Floats::select(r.neg[a], plane(2 * a + 1), plane(2 * a)), Floats::select(r.neg[a], plane(2 * a), plane(2 * a + 1)));
    let ((nx, fx), (ny, fy), (nz, fz)) = (axis(0), axis(1), axis(2));
    let tx = (nx - r.o.x) * r.inv.x;
    let ty = (ny - r.o.y) * r.inv.y;
    let tz = (nz - r.o.z) * r.inv.z;
    let t_near = tz.max(ty.max(tx.max(Floats::ZERO)));
    let ux = (fx - r.o.x) * r.inv_far.x;
    let uy = (fy - r.o.y) * r.inv_far.y;
    let uz = (fz - r.o.z) * r.inv_far.z;
    let t_far = uz.min(uy.min(ux.min(t_max)));
    (t_near.le(t_far) & active, t_near)
}

/// Whether slot s of a node holds a child (an unused one: interior, index 0, the root).
#[inline(always)]
fn used(node: &Node8, s: usize) -> bool {
    node.count[s] > 0 || node.child[s] > 0
}

/// What a walk does at the leaves it meets.
trait Visitor {
    /// Children nearest first (else in slot order).
    const NEAREST_FIRST: bool;
    /// Each lane's reach (its t_max so far).
    fn reach(&self) -> Floats;
    /// Test the `count` triangles from group `first` against `lanes`; the lanes still going.
    fn leaf(&mut self, first: usize, count: usize, lanes: Bools) -> Bools;
}

/// Walk `mesh` with the lanes of `m`, until no lane is going.
#[inline(always)]
fn walk<V: Visitor>(mesh: &SoleMesh, r: &Prepared, m: Bools, v: &mut V) {
    let nodes = &mesh.bvh.nodes;
    if nodes.is_empty() || !m.any() {
        return;
    }
    let mut going = m;
    let mut stack = [MaybeUninit::<Entry>::uninit(); STACK];
    let mut sp = 0usize;
    let mut cur = Entry { child: 0, count: 0, lanes: m.bits(), t_near: Floats::ZERO };
    loop {
        let active = Bools::from_bits(cur.lanes) & going;
        if cur.count > 0 {
            going = going.and_not(active) | v.leaf(cur.child as usize, cur.count as usize, active);
            if !going.any() {
                return;
            }
        } else {
            let node = &nodes[cur.child as usize];
            let reach = v.reach();
            let mut kids = [Entry { child: 0, count: 0, lanes: 0, t_near: Floats::ZERO }; 8];
            let mut keys = [0f32; 8];
            let mut n = 0;
            for s in 0..8 {
                if !used(node, s) {
                    continue;
                }
                let (hit, t_near) = meets(node, s, r, reach, active);
                let lanes = hit.bits();
                if lanes == 0 {
                    continue;
                }
                let e = Entry { child: node.child[s], count: node.count[s], lanes, t_near };
                if V::NEAREST_FIRST {
                    // insertion by least t_near, far ones first (popped last)
                    let key = t_near.min_over(hit);
                    let mut j = n;
                    while j > 0 && keys[j - 1] < key {
                        kids[j] = kids[j - 1];
                        keys[j] = keys[j - 1];
                        j -= 1;
                    }
                    kids[j] = e;
                    keys[j] = key;
                } else {
                    kids[n] = e;
                }
                n += 1;
            }
            if n > 0 {
                // the build bounds the depth, so the stack (as the one-ray walk's) holds them
                for kid in &kids[..n - 1] {
                    stack[sp] = MaybeUninit::new(*kid);
                    sp += 1;
                }
                cur = kids[n - 1];
                continue;
            }
        }
        loop {
            if sp == 0 {
                return;
            }
            sp -= 1;
            // SAFETY: entries below sp were all written above.
            let e = unsafe { stack[sp].assume_init() };
            let lanes = (Bools::from_bits(e.lanes) & going & e.t_near.le(v.reach())).bits();
            if lanes != 0 {
                cur = Entry { lanes, ..e };
                break;
            }
        }
    }
}

struct Nearest<'a> {
    mesh: &'a SoleMesh<'a>,
    r: &'a Prepared,
    rays: &'a Rays,
    closest: Closest,
}

impl Visitor for Nearest<'_> {
    const NEAREST_FIRST: bool = true;
    #[inline(always)]
    fn reach(&self) -> Floats {
        self.closest.t_max
    }
    #[inline(always)]
    fn leaf(&mut self, first: usize, count: usize, lanes: Bools) -> Bools {
        for k in 0..count {
            let slot = first * GROUP + k;
            self.closest.triangle(self.r, self.rays, &self.mesh.triangle(slot), slot as i32, lanes);
        }
        lanes
    }
}

struct AnyHit<'a> {
    mesh: &'a SoleMesh<'a>,
    r: &'a Prepared,
    rays: &'a Rays,
    blocked: Bools,
}

impl Visitor for AnyHit<'_> {
    const NEAREST_FIRST: bool = false;
    #[inline(always)]
    fn reach(&self) -> Floats {
        self.rays.t_max
    }
    #[inline(always)]
    fn leaf(&mut self, first: usize, count: usize, lanes: Bools) -> Bools {
        let mut open = lanes;
        for k in 0..count {
            open = open.and_not(blocks(self.r, self.rays, &self.mesh.triangle(first * GROUP + k), open));
            if !open.any() {
                break;
            }
        }
        self.blocked = self.blocked | lanes.and_not(open);
        open
    }
}

/// The closest hit of every lane of `m` in `mesh`, and the surface there.
#[inline(always)]
pub fn closest_hits(accel: &Accel, mesh: &SoleMesh, rays: &Rays, m: Bools) -> Hits {
    let r = Prepared::new(rays, m);
    let mut v = Nearest { mesh, r: &r, rays, closest: Closest::new(rays.t_max) };
    walk(mesh, &r, m & r.valid, &mut v);
    let c = v.closest;
    let mut corners = Corners::default();
    for i in 0..LANES {
        let Ok(slot) = usize::try_from(c.best.0[i]) else { continue };
        let (shape, prim) = mesh.id(slot);
        set_corners(&mut corners, i, accel, shape, prim, &mesh.triangle(slot));
    }
    corners.surface(c.b1, c.b2)
}

/// Which lanes of `m` are blocked in `mesh` (any hit with t ∈ (0, t_max)).
#[inline(always)]
pub fn occluded(mesh: &SoleMesh, rays: &Rays, m: Bools) -> Bools {
    let r = Prepared::new(rays, m);
    let mut v = AnyHit { mesh, r: &r, rays, blocked: Bools::NONE };
    walk(mesh, &r, m & r.valid, &mut v);
    v.blocked
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::geometry::{Shape, TriangleMesh};
    use crate::mc::rng::Pcg32;
    use crate::render::lanes::rays;
    use crate::render::lanes::simd::V3;

    fn soup(n: usize, rng: &mut Pcg32, with_normals: bool) -> TriangleMesh {
        let mut m = TriangleMesh::default();
        let mut r3 = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        for i in 0..n {
            let c = r3() * 10.0;
            let s = 0.1 + r3().x * 1.5;
            for _ in 0..3 {
                m.positions.push(c + (r3() - 0.5) * s);
            }
            let b = 3 * i as u32;
            m.indices.push([b, b + 1, b + 2]);
        }
        if with_normals {
            m.normals = Some(m.positions.iter().map(|p| (*p - Vec3::splat(5.0)).normalize()).collect());
        }
        m
    }

    /// Packets of random rays through the scene, some with a finite t_max, some lanes off;
    /// and shared edges hit exactly (rays aimed at vertices and edge midpoints).
    fn packets(accel: &Accel, count: usize, seed: u64) -> Vec<(Rays, Bools)> {
        let mut rng = Pcg32::new(seed, 5);
        let tris: Vec<[Vec3; 3]> = accel
            .shapes()
            .iter()
            .flat_map(|s| if let Shape::Mesh(m) = s { (0..m.mesh().triangle_count()).map(|i| m.vertices(i)).collect() } else { Vec::new() })
            .collect();
        (0..count)
            .map(|k| {
                let mut rays = Rays { o: V3::ZERO, d: V3::ZERO, t_max: Floats::ZERO };
                let mut m = Bools::NONE;
                for i in 0..LANES {
                    let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 14.0 - 2.0;
                    let t = &tris[(rng.next_u32() as usize) % tris.len()];
                    let target = match (k + i) % 4 {
                        0 => t[1],
                        1 => (t[0] + t[2]) * 0.5,
                        _ => (t[0] + t[1] + t[2]) / 3.0 + (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5),
                    };
                    rays.o.set_lane(i, o);
                    rays.d.set_lane(i, target - o);
                    rays.t_max.0[i] = if (k + i) % 3 == 0 { 0.5 + rng.next_f32() } else { f32::INFINITY };
                    m.set(i, (k + 2 * i) % 7 != 0);
                }
                (rays, m)
            })
            .collect()
    }

    /// The packet walk finds what the one-ray kernel finds, lane for lane: the same lanes hit
    /// (the same triangle, or one at the same point where two share an edge) and blocked.
    #[test]
    fn render_lanes_packet_walk_matches_the_one_ray_kernel() {
        let mut rng = Pcg32::new(17, 1);
        let one_large = Accel::build(vec![Shape::mesh(soup(5_000, &mut rng, true)).unwrap()]);
        let small_ones = Accel::build((0..6).map(|k| Shape::mesh(soup(40 + 30 * k, &mut rng, k % 2 == 0)).unwrap()).collect());
        let mut checked = (0, 0);
        for (name, accel) in [("one large mesh", &one_large), ("merged small meshes", &small_ones)] {
            let mesh = accel.sole_mesh().expect("a scene of meshes in one BVH");
            for (rays, m) in packets(accel, 3_000, 3) {
                let (a, b) = (closest_hits(accel, &mesh, &rays, m), rays::closest_hits(accel, &rays, m).0);
                assert_eq!(a.hit, b.hit, "{name}: hit lanes differ");
                for i in (0..LANES).filter(|&i| a.hit.at(i)) {
                    let (pa, pb) = (a.p.lane(i), b.p.lane(i));
                    assert!(
                        a.shape[i] == b.shape[i] && pa == pb || (pa - pb).length() < 1e-4 * (1.0 + pb.length()),
                        "{name}: lane {i} hit {pa} on {} vs {pb} on {}",
                        a.shape[i],
                        b.shape[i]
                    );
                    assert!(a.n_geo.lane(i) == b.n_geo.lane(i) || a.shape[i] != b.shape[i] || pa != pb, "{name}: same hit, other normal");
                    checked.0 += 1;
                }
                let shadow = Rays { t_max: Floats::select(rays.t_max.is_finite(), rays.t_max, Floats::splat(8.0)), ..rays };
                assert_eq!(occluded(&mesh, &shadow, m), rays::occluded(accel, &shadow, m), "{name}: blocked lanes differ");
                checked.1 += m.count();
            }
        }
        assert!(checked.0 > 10_000 && checked.1 > 30_000, "{checked:?}");
    }
}
