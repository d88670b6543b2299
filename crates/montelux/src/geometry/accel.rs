//! The scene's acceleration structure: a BVH per triangle mesh (over its non-degenerate
//! triangles, whose vertices are copied into groups of four per leaf for the SIMD test),
//! and a top-level BVH over all shapes (meshes by their root box, spheres, disks and
//! cylinders analytically); all 8-wide (`bvh8.rs`). Closest hit: ordered traversal, t_max shrinking to the
//! nearest hit so far; the Hit is built once at the end. Occlusion: stop at the first hit.
//! Both queries run compiled for AVX2 where the CPU has it (checked at run time; the same
//! f32 operations, so the same answers), else with SSE2 / portable lanes.
//!
//! Ids: Hit.shape is the index into `shapes()`, Hit.prim the triangle index in its mesh
//! (0 for analytic shapes), Hit.bary its barycentrics (b₁, b₂) (0 for analytic shapes).
//! Zero-area triangles are left out of the BVH and never hit.
//!
//! Instancing (`instance.rs`): `build_instanced` adds groups, each an `Accel` of its own
//! over its shapes in object space (built once, whatever the number of instances), and
//! instances as top-level leaves (group, to_world). A ray meeting an instance's box is
//! carried into its object space and traverses the group; the hit comes back to world
//! space. Hit.shape is then the flattened id `instance.first_id + k` (k: the shape in the
//! group), past the scene's own shapes (`shape(id)` resolves it).

use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use glam::{Vec2, Vec3, Vec3A};
use rayon::prelude::*;

use super::bounds::Bounds3;
use super::bvh::{BuildPrim, Bvh, TreeStats};
#[cfg(target_arch = "x86_64")]
use super::bvh8::{has_avx2, Avx8};
use super::bvh8::{Bvh8, Lanes2x4, Lanes8};
use super::hit::{Hit, Nearest};
use super::huge_pages;
use super::instance::Instance;
use super::ray::{PreparedRay, Ray};
use super::shape::{Mesh, Shape};
use super::tangent;
use super::transform::Transform;
#[cfg(test)]
use super::triangle::intersect_triangle;
use super::triangle::{is_degenerate, triangle_normal, triangle_surface};
use super::triangle4::{intersect4, occluded4, Ray4, Tri4};

/// Leaf sizes: a large mesh's leaf holds up to two groups of four (fewer nodes for
/// the same SAH cost per group; measured on the 1M-triangle sphere: 4–7% more rays/s than
/// one group, 16 no better than 8); the merged small meshes' up to four triangles.
const MESH_MAX_LEAF: usize = 8;
const MERGED_MAX_LEAF: usize = 4;
/// Triangles intersected together (`triangle4.rs`).
const LANES: usize = 4;
const TOP_MAX_LEAF: usize = 2;
/// Meshes of at most this many triangles share one BVH (a two-level traversal would spend
/// more on the top level than on their few triangles).
const SMALL_MESH: usize = 1024;

/// The small meshes' triangles in one BVH, each with its (shape, triangle) id.
#[derive(Clone, Debug, Default)]
struct MergedAccel {
    mesh: MeshAccel,
    /// (shape, triangle index in its mesh) per triangle slot (as `mesh.bvh.order`).
    ids: Vec<(u32, u32)>,
}

fn build_merged(shapes: &[Shape]) -> (Option<MergedAccel>, usize) {
    let mut prims = Vec::new();
    let mut all = Vec::new();
    let mut degenerate = 0;
    for (s, shape) in shapes.iter().enumerate() {
        let Shape::Mesh(m) = shape else { continue };
        if m.mesh().triangle_count() > SMALL_MESH {
            continue;
        }
        for i in 0..m.mesh().triangle_count() {
            let [a, b, c] = m.vertices(i);
            if is_degenerate(a, b, c) {
                degenerate += 1;
                continue;
            }
            let (a3, b3, c3) = (Vec3A::from(a), Vec3A::from(b), Vec3A::from(c));
            prims.push(BuildPrim::new(a3.min(b3).min(c3), a3.max(b3).max(c3), all.len() as u32));
            all.push(([a, b, c], (s as u32, i as u32)));
        }
    }
    if all.is_empty() {
        return (None, degenerate);
    }
    // SAH per triangle, not per group of four: rays start inside the few large boxes of a
    // scene like the Cornell box, where grouping four walls into one leaf (free by the
    // block count) makes most rays test it (measured: 22–40% fewer rays/s there).
    let mesh = MeshAccel::new(Bvh::build(prims, MERGED_MAX_LEAF, 1), MERGED_MAX_LEAF, 1, |k| all[k as usize].0);
    let ids = mesh.bvh.order.iter().map(|&k| all.get(k as usize).map_or((u32::MAX, u32::MAX), |a| a.1)).collect();
    (Some(MergedAccel { mesh, ids }), degenerate)
}

/// One mesh's BVH with its triangles in groups of four, each leaf starting a group (slot k
/// of group g is triangle `bvh.order[4g + k]`).
#[derive(Clone, Debug, Default)]
struct MeshAccel {
    bvh: Bvh8,
    /// Statistics of the binary hierarchy it was collapsed from.
    stats: TreeStats,
    tris: Vec<Tri4>,
}

/// A triangle hit as the lane kernel takes it (`Accel::triangle_hits_each`): the shape,
/// the triangle in its mesh, the barycentrics (b₁, b₂) and the triangle's corners.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TriangleHit {
    pub shape: u32,
    pub prim: u32,
    pub b1: f32,
    pub b2: f32,
    pub t: f32,
    pub corners: [Vec3; 3],
}

/// A scene's only triangle BVH (`Accel::sole_mesh`): its wide nodes, whose leaf children
/// name groups of `tris`, and the (shape, triangle) of each triangle slot (4·group + lane).
pub(crate) struct SoleMesh<'a> {
    pub bvh: &'a Bvh8,
    pub tris: &'a [Tri4],
    ids: SoleIds<'a>,
}

enum SoleIds<'a> {
    /// The merged small meshes: (shape, triangle) per slot.
    Merged(&'a [(u32, u32)]),
    /// Shape 0's own BVH: the triangle per slot.
    Mesh(&'a [u32]),
}

impl SoleMesh<'_> {
    /// (shape, triangle in its mesh) of triangle slot `slot`.
    #[inline(always)]
    pub fn id(&self, slot: usize) -> (u32, u32) {
        match self.ids {
            SoleIds::Merged(ids) => ids[slot],
            SoleIds::Mesh(order) => (0, order[slot]),
        }
    }
    /// The vertices of triangle slot `slot`.
    #[inline(always)]
    pub fn triangle(&self, slot: usize) -> [Vec3; 3] {
        self.tris[slot / LANES].triangle(slot % LANES)
    }
}

/// Statistics of the built structure (top level and all mesh levels together).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhStats {
    pub shapes: usize,
    /// Triangles in the BVHs plus analytic shapes (zero-area triangles excluded).
    pub primitives: usize,
    pub degenerate_triangles: usize,
    /// Nodes and leaves of the binary hierarchies built.
    pub nodes: usize,
    pub leaves: usize,
    /// Nodes of the 8-wide hierarchies traversed (collapsed from the binary ones).
    pub wide_nodes: usize,
    /// Depth of the top level plus the deepest mesh level below it.
    pub max_depth: usize,
    /// Expected cost of a ray meeting the root, in primitive tests (C_trav = 1).
    pub sah_cost: f64,
    pub build_seconds: f64,
    /// Bytes of the hierarchies and their triangle copies (a group's once, however often
    /// it is instanced, plus the instance records).
    pub bytes: usize,
    /// Instances in the top level, and the groups they use (counted once each in the
    /// other fields).
    pub instances: usize,
    pub groups: usize,
}

impl fmt::Display for BvhStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "BVH: {} shapes, {} primitives ({} degenerate triangles skipped), {} nodes, {} leaves \
             (collapsed into {} 8-wide nodes), max depth {}, SAH cost {:.2}, {:.1} MiB, built in {:.3} s",
            self.shapes,
            self.primitives,
            self.degenerate_triangles,
            self.nodes,
            self.leaves,
            self.wide_nodes,
            self.max_depth,
            self.sah_cost,
            self.bytes as f64 / (1024.0 * 1024.0),
            self.build_seconds
        )?;
        if self.instances > 0 {
            write!(f, ", {} instances of {} shape groups", self.instances, self.groups)?;
        }
        Ok(())
    }
}

/// What traversal remembers of the nearest hit so far. A mesh BVH's hit keeps its triangle
/// slot (`slot`, in the BVH's grouped order; `shape` = `shapes.len()` for the merged BVH)
/// and is resolved to (shape, prim) only once, at the end, where the vertices are read
/// back from the Tri4 block the test just loaded instead of through the index buffer.
#[derive(Clone, Copy, Debug)]
struct Record {
    t: f32,
    shape: u32,
    /// Final when `slot` is `NO_SLOT`.
    prim: u32,
    slot: u32,
    b1: f32,
    b2: f32,
    /// The instance the hit is in (`shape`, `prim`, `slot` are then its group's), or `NO_INST`.
    inst: u32,
}

const NO_SLOT: u32 = u32::MAX;
const NO_INST: u32 = u32::MAX;

/// The two ends of a batch query (`Accel::nearest_each`, `intersect_each`): where ray i
/// comes from and where its result (`Nearest` or `Hit`; None: a miss) goes.
pub trait Batch<O> {
    fn ray(&mut self, i: usize) -> Ray;
    fn found(&mut self, i: usize, result: Option<O>);
}

#[derive(Clone, Debug)]
pub struct Accel {
    shapes: Vec<Shape>,
    /// Per shape: its own BVH for large meshes (None for small meshes and analytic shapes).
    meshes: Vec<Option<MeshAccel>>,
    /// The small meshes together; in the top level as the id `shapes.len()`.
    merged: Option<MergedAccel>,
    /// Shape groups, each over its shapes in its object space (no instances inside).
    groups: Vec<Accel>,
    /// Instance j is the top-level id `shapes.len() + 1 + j`.
    instances: Vec<Instance>,
    top: Bvh8,
    stats: BvhStats,
}

fn build_mesh(m: &Mesh) -> (MeshAccel, usize) {
    let mesh = m.mesh();
    // Indexed, so collected in place; the (rare) zero-area triangles are marked with the
    // id u32::MAX and dropped after.
    let degenerate = AtomicUsize::new(0);
    let mut prims: Vec<BuildPrim> = huge_pages::vec_with_capacity(mesh.indices.len());
    (0..mesh.indices.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| {
            let [a, b, c] = m.vertices(i);
            if is_degenerate(a, b, c) {
                degenerate.fetch_add(1, Ordering::Relaxed);
                return BuildPrim::new(Vec3A::ZERO, Vec3A::ZERO, u32::MAX);
            }
            let (a, b, c) = (Vec3A::from(a), Vec3A::from(b), Vec3A::from(c));
            BuildPrim::new(a.min(b).min(c), a.max(b).max(c), i as u32)
        })
        .collect_into_vec(&mut prims);
    let degenerate = degenerate.into_inner();
    if degenerate > 0 {
        prims.retain(|p| p.id() != u32::MAX);
    }
    (MeshAccel::new(Bvh::build(prims, MESH_MAX_LEAF, LANES), MESH_MAX_LEAF, LANES, |id| m.vertices(id as usize)), degenerate)
}

impl MeshAccel {
    /// Collapse `bvh` and pack the triangles (`triangle(id)`: the vertices of primitive id).
    fn new(bvh: Bvh, max_leaf: usize, block: usize, triangle: impl Fn(u32) -> [Vec3; 3] + Sync) -> MeshAccel {
        let (stats, bvh) = (bvh.unit_stats, Bvh8::from_binary(&bvh, LANES, max_leaf, block));
        let mut tris = huge_pages::vec_with_capacity(bvh.order.len() / LANES);
        bvh.order
            .par_chunks(LANES)
            .with_min_len(1024)
            .map(|group| {
                let mut t = [[Vec3::ZERO; 3]; LANES];
                let n = group.iter().take_while(|&&id| id != u32::MAX).count();
                for (slot, &id) in t.iter_mut().zip(&group[..n]) {
                    *slot = triangle(id);
                }
                Tri4::new(&t[..n])
            })
            .collect_into_vec(&mut tris);
        MeshAccel { bvh, stats, tris }
    }

    /// The groups of a leaf: (group, triangles in it) for `count` triangles from `first`.
    #[inline(always)]
    fn groups(first: usize, count: usize) -> impl Iterator<Item = (usize, usize)> {
        (0..count.div_ceil(LANES)).map(move |j| (first + j, (count - j * LANES).min(LANES)))
    }

    #[inline(always)]
    fn intersect<L: Lanes8>(&self, r: &PreparedRay, t_max: &mut f32) -> Option<(usize, f32, f32)> {
        let mut best = None;
        let r4 = Ray4::new(r);
        self.bvh.traverse::<L, true, _, _>(r, t_max, &self.tris, |first, count, t_max| {
            for (g, n) in Self::groups(first, count) {
                if let Some((lane, h)) = intersect4(r, &r4, &self.tris[g], n, *t_max) {
                    *t_max = h.t;
                    best = Some((g * LANES + lane, h.b1, h.b2));
                }
            }
            false
        });
        best
    }

    /// `intersect` of two rays at once (`Bvh8::traverse2`).
    #[inline(always)]
    fn intersect2<L: Lanes8>(&self, r: [&PreparedRay; 2], t_max: [&mut f32; 2]) -> [Option<(usize, f32, f32)>; 2] {
        let mut best = [None, None];
        let r4 = [Ray4::new(r[0]), Ray4::new(r[1])];
        self.bvh.traverse2::<L, _, _>(r, t_max, &self.tris, |k, first, count, t_max| {
            for (g, n) in Self::groups(first, count) {
                if let Some((lane, h)) = intersect4(r[k], &r4[k], &self.tris[g], n, *t_max) {
                    *t_max = h.t;
                    best[k] = Some((g * LANES + lane, h.b1, h.b2));
                }
            }
        });
        best
    }

    #[inline(always)]
    fn occluded<L: Lanes8>(&self, r: &PreparedRay, t_max: f32) -> bool {
        let mut t = t_max;
        let r4 = Ray4::new(r);
        self.bvh.traverse::<L, false, _, _>(r, &mut t, &self.tris, |first, count, t_max| {
            Self::groups(first, count).any(|(g, n)| occluded4(r, &r4, &self.tris[g], n, *t_max))
        })
    }
}

/// The lanes a traversal runs on, and how a mesh's traversal is entered with them: the
/// AVX2 one through a function compiled for AVX2 (a closure, such as the top level's leaf
/// visitor, is compiled on its own without it, so its Avx8 operations would not inline).
trait Isa: Lanes8 {
    fn mesh_intersect(m: &MeshAccel, r: &PreparedRay, t_max: &mut f32) -> Option<(usize, f32, f32)>;
    fn mesh_intersect2(m: &MeshAccel, r: [&PreparedRay; 2], t_max: [&mut f32; 2]) -> [Option<(usize, f32, f32)>; 2];
    fn mesh_occluded(m: &MeshAccel, r: &PreparedRay, t_max: f32) -> bool;
    /// A group's nearest hit / occlusion for a ray in its object space.
    fn group_nearest(g: &Accel, r: &Ray) -> Option<Record>;
    fn group_occluded(g: &Accel, r: &Ray) -> bool;
}

impl Isa for Lanes2x4 {
    #[inline(always)]
    fn mesh_intersect(m: &MeshAccel, r: &PreparedRay, t_max: &mut f32) -> Option<(usize, f32, f32)> {
        m.intersect::<Self>(r, t_max)
    }
    #[inline(always)]
    fn mesh_intersect2(m: &MeshAccel, r: [&PreparedRay; 2], t_max: [&mut f32; 2]) -> [Option<(usize, f32, f32)>; 2] {
        m.intersect2::<Self>(r, t_max)
    }
    #[inline(always)]
    fn mesh_occluded(m: &MeshAccel, r: &PreparedRay, t_max: f32) -> bool {
        m.occluded::<Self>(r, t_max)
    }
    #[inline(always)]
    fn group_nearest(g: &Accel, r: &Ray) -> Option<Record> {
        g.nearest_record_with::<Self>(r)
    }
    #[inline(always)]
    fn group_occluded(g: &Accel, r: &Ray) -> bool {
        g.occluded_with::<Self>(r)
    }
}

#[cfg(target_arch = "x86_64")]
impl Isa for Avx8 {
    #[inline(always)]
    fn mesh_intersect(m: &MeshAccel, r: &PreparedRay, t_max: &mut f32) -> Option<(usize, f32, f32)> {
        // SAFETY: Avx8 is only used once the CPU is known to have AVX2.
        unsafe { mesh_intersect_avx2(m, r, t_max) }
    }
    #[inline(always)]
    fn mesh_intersect2(m: &MeshAccel, r: [&PreparedRay; 2], t_max: [&mut f32; 2]) -> [Option<(usize, f32, f32)>; 2] {
        // SAFETY: as above.
        unsafe { mesh_intersect2_avx2(m, r, t_max) }
    }
    #[inline(always)]
    fn mesh_occluded(m: &MeshAccel, r: &PreparedRay, t_max: f32) -> bool {
        // SAFETY: as above.
        unsafe { mesh_occluded_avx2(m, r, t_max) }
    }
    #[inline(always)]
    fn group_nearest(g: &Accel, r: &Ray) -> Option<Record> {
        // SAFETY: as above.
        unsafe { g.nearest_record_avx2(r) }
    }
    #[inline(always)]
    fn group_occluded(g: &Accel, r: &Ray) -> bool {
        // SAFETY: as above.
        unsafe { g.occluded_avx2(r) }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1")]
unsafe fn mesh_intersect_avx2(m: &MeshAccel, r: &PreparedRay, t_max: &mut f32) -> Option<(usize, f32, f32)> {
    m.intersect::<Avx8>(r, t_max)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1")]
unsafe fn mesh_intersect2_avx2(m: &MeshAccel, r: [&PreparedRay; 2], t_max: [&mut f32; 2]) -> [Option<(usize, f32, f32)>; 2] {
    m.intersect2::<Avx8>(r, t_max)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1")]
unsafe fn mesh_occluded_avx2(m: &MeshAccel, r: &PreparedRay, t_max: f32) -> bool {
    m.occluded::<Avx8>(r, t_max)
}

impl Accel {
    /// Build the two-level structure (meshes in parallel, large meshes' subtrees too).
    pub fn build(shapes: Vec<Shape>) -> Accel {
        Self::build_instanced(shapes, Vec::new(), Vec::new())
    }

    /// Build with shape groups (`groups[g]`: the group's shapes in its object space, each
    /// group built once) and instances (group index, to_world) as top-level leaves.
    /// Instances of a group index out of range are left out (the caller checks).
    pub fn build_instanced(shapes: Vec<Shape>, groups: Vec<Vec<Shape>>, instances: Vec<(u32, Transform)>) -> Accel {
        let start = Instant::now();
        let groups: Vec<Accel> = groups.into_par_iter().map(Accel::build).collect();
        let mut next_id = shapes.len() as u64;
        let instances: Vec<Instance> = instances
            .into_iter()
            .filter(|(g, _)| (*g as usize) < groups.len())
            .map(|(group, to_world)| {
                let first_id = next_id.min(u32::MAX as u64) as u32;
                next_id += groups[group as usize].shapes.len() as u64;
                Instance { group, to_world, first_id }
            })
            .collect();
        let mut accel = Self::build_top(shapes, groups, instances, start);
        if next_id > u32::MAX as u64 {
            // (ids would wrap; the scene reader bounds instance counts far below this)
            accel.instances.clear();
        }
        accel
    }

    fn build_top(shapes: Vec<Shape>, groups: Vec<Accel>, instances: Vec<Instance>, start: Instant) -> Accel {
        let built: Vec<Option<(MeshAccel, usize)>> = shapes
            .par_iter()
            .map(|s| match s {
                Shape::Mesh(m) if m.mesh().triangle_count() > SMALL_MESH => Some(build_mesh(m)),
                _ => None,
            })
            .collect();
        let (merged, mut degenerate) = build_merged(&shapes);
        let meshes: Vec<Option<MeshAccel>> = built
            .into_iter()
            .map(|b| {
                b.map(|(m, d)| {
                    degenerate += d;
                    m
                })
            })
            .collect();
        let mut top_prims: Vec<BuildPrim> = shapes
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                let b = match (&meshes[i], s) {
                    (Some(m), _) => m.bvh.bounds,
                    (None, Shape::Mesh(_)) => return None, // in the merged BVH
                    (None, s) => s.bounds(),
                };
                (!b.is_empty() && b.min.is_finite() && b.max.is_finite()).then(|| BuildPrim::new(b.min.into(), b.max.into(), i as u32))
            })
            .collect();
        if let Some(m) = &merged {
            let b = m.mesh.bvh.bounds;
            if !b.is_empty() {
                top_prims.push(BuildPrim::new(b.min.into(), b.max.into(), shapes.len() as u32));
            }
        }
        for (j, inst) in instances.iter().enumerate() {
            let b = inst.bounds_to_world(groups[inst.group as usize].bounds());
            if !b.is_empty() && b.min.is_finite() && b.max.is_finite() {
                top_prims.push(BuildPrim::new(b.min.into(), b.max.into(), (shapes.len() + 1 + j) as u32));
            }
        }
        let top = Bvh::build(top_prims, TOP_MAX_LEAF, 1);
        let build_seconds = start.elapsed().as_secs_f64();

        // Statistics: a mesh in a top-level leaf costs its own SAH cost (relative to its root,
        // taken as the leaf's box).
        let mesh_stats: Vec<Option<TreeStats>> = meshes.iter().map(|m| m.as_ref().map(|m| m.stats)).collect();
        let merged_stats = merged.as_ref().map(|m| m.mesh.stats);
        let top_stats = top.stats(|k| {
            let s = top.order[k] as usize;
            if s == shapes.len() {
                return merged_stats.as_ref().map_or(1.0, |st| st.sah_cost);
            }
            if s > shapes.len() {
                return groups[instances[s - shapes.len() - 1].group as usize].stats.sah_cost;
            }
            match (&meshes[s], &mesh_stats[s]) {
                (Some(_), Some(st)) => st.sah_cost,
                _ => 1.0,
            }
        });
        let mut stats = BvhStats {
            shapes: shapes.len(),
            degenerate_triangles: degenerate,
            nodes: top_stats.nodes,
            leaves: top_stats.leaves,
            sah_cost: top_stats.sah_cost,
            build_seconds,
            ..Default::default()
        };
        let mut deepest_mesh = 0;
        for (i, s) in shapes.iter().enumerate() {
            match (&meshes[i], &mesh_stats[i], s) {
                (Some(m), Some(st), _) => {
                    stats.primitives += st.primitives;
                    stats.nodes += st.nodes;
                    stats.leaves += st.leaves;
                    deepest_mesh = deepest_mesh.max(st.max_depth);
                    stats.bytes += m.bvh.bytes() + std::mem::size_of_val(&m.tris[..]);
                    stats.wide_nodes += m.bvh.nodes.len();
                }
                (_, _, Shape::Mesh(_)) => {}
                _ => stats.primitives += s.primitive_count(),
            }
        }
        if let (Some(m), Some(st)) = (&merged, &merged_stats) {
            stats.primitives += st.primitives;
            stats.nodes += st.nodes;
            stats.leaves += st.leaves;
            deepest_mesh = deepest_mesh.max(st.max_depth);
            stats.bytes += m.mesh.bvh.bytes() + std::mem::size_of_val(&m.mesh.tris[..]) + m.ids.len() * 8;
            stats.wide_nodes += m.mesh.bvh.nodes.len();
        }
        for g in &groups {
            let st = &g.stats;
            stats.primitives += st.primitives;
            stats.degenerate_triangles += st.degenerate_triangles;
            stats.nodes += st.nodes;
            stats.leaves += st.leaves;
            stats.wide_nodes += st.wide_nodes;
            stats.bytes += st.bytes;
            deepest_mesh = deepest_mesh.max(st.max_depth);
        }
        stats.instances = instances.len();
        stats.groups = groups.len();
        stats.bytes += std::mem::size_of_val(&instances[..]);
        stats.max_depth = top_stats.max_depth + deepest_mesh;
        let top = Bvh8::from_binary(&top, 1, TOP_MAX_LEAF, 1);
        stats.bytes += top.bytes();
        stats.wide_nodes += top.nodes.len();
        stats.build_seconds = start.elapsed().as_secs_f64();
        Accel { shapes, meshes, merged, groups, instances, top, stats }
    }

    /// The scene's one triangle BVH, where every shape is a triangle mesh in it (the merged
    /// small meshes, or a single large mesh) and there are no instances: what a packet of
    /// rays can walk as a whole (render/lanes/traverse.rs). None otherwise.
    pub(crate) fn sole_mesh(&self) -> Option<SoleMesh<'_>> {
        if !self.instances.is_empty() || self.shapes.is_empty() || self.shapes.iter().any(|s| !matches!(s, Shape::Mesh(_))) {
            return None;
        }
        match (&self.merged, self.meshes.as_slice()) {
            (Some(m), meshes) if meshes.iter().all(Option::is_none) => Some(SoleMesh { bvh: &m.mesh.bvh, tris: &m.mesh.tris, ids: SoleIds::Merged(&m.ids) }),
            (None, [Some(m)]) => Some(SoleMesh { bvh: &m.bvh, tris: &m.tris, ids: SoleIds::Mesh(&m.bvh.order) }),
            _ => None,
        }
    }

    /// The instances (in the order given to `build_instanced`).
    pub fn instances(&self) -> &[Instance] {
        &self.instances
    }

    /// Shape groups' shapes (`group(g).shapes()`), in their object space.
    pub fn group(&self, g: usize) -> &Accel {
        &self.groups[g]
    }

    /// Number of flattened shape ids: the scene's own shapes, then every instance's.
    pub fn shape_count(&self) -> usize {
        match self.instances.last() {
            Some(i) => i.first_id as usize + self.groups[i.group as usize].shapes.len(),
            None => self.shapes.len(),
        }
    }

    /// The instance holding flattened shape id `id` with the shape's index in its group
    /// (None: one of the scene's own shapes, or past the end).
    pub fn instance_of(&self, id: u32) -> Option<(usize, usize)> {
        if (id as usize) < self.shapes.len() {
            return None;
        }
        let j = self.instances.partition_point(|i| i.first_id <= id).checked_sub(1)?;
        let i = &self.instances[j];
        let k = (id - i.first_id) as usize;
        (k < self.groups[i.group as usize].shapes.len()).then_some((j, k))
    }

    /// The shape of flattened id `id` (an instanced one in its group's object space).
    pub fn shape(&self, id: u32) -> Option<&Shape> {
        match self.instance_of(id) {
            Some((j, k)) => self.groups[self.instances[j].group as usize].shapes.get(k),
            None => self.shapes.get(id as usize),
        }
    }

    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }
    pub fn stats(&self) -> BvhStats {
        self.stats
    }
    pub fn bounds(&self) -> Bounds3 {
        self.top.bounds
    }

    /// The nearest hit with t ∈ (0, ray.t_max), if any. Invalid rays (NaN, zero direction)
    /// hit nothing.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        self.nearest_record(ray).map(|rec| self.make_hit(ray, rec))
    }

    /// The nearest hit as `intersect` finds it, without the shading data (position,
    /// shading normal, uv, tangents) that a `Hit` adds: what a visibility or distance query
    /// needs, and cheaper.
    pub fn nearest(&self, ray: &Ray) -> Option<Nearest> {
        self.nearest_record(ray).map(|rec| self.make_nearest(ray, rec))
    }

    /// `intersect` of two rays, traced together: where the scene's top level is a single
    /// mesh BVH their traversals are interleaved (`Bvh8::traverse2`), which hides part of
    /// each one's load and branch latency; else one after the other.
    pub fn intersect2(&self, rays: [&Ray; 2]) -> [Option<Hit>; 2] {
        let [a, b] = self.nearest_record2(rays);
        [a.map(|rec| self.make_hit(rays[0], rec)), b.map(|rec| self.make_hit(rays[1], rec))]
    }

    /// `nearest` of two rays, traced together (as `intersect2`).
    pub fn nearest2(&self, rays: [&Ray; 2]) -> [Option<Nearest>; 2] {
        let [a, b] = self.nearest_record2(rays);
        [a.map(|rec| self.make_nearest(rays[0], rec)), b.map(|rec| self.make_nearest(rays[1], rec))]
    }

    /// `nearest` of the rays `batch.ray(0), …, batch.ray(n − 1)`, each handed to
    /// `batch.found(i, result)` in order: the batch form of `nearest2`, for array queries.
    /// The loop, `batch`'s methods included (mark them `#[inline(always)]`), is compiled
    /// for the CPU's vector unit in one piece, so rays and results pass from the caller's
    /// rows to its columns in registers (through calls they went through memory, written
    /// field by field and read back as vectors: a store-forwarding stall per ray that cost
    /// about as much as tracing a ray that misses the scene). Returns whether every ray
    /// was valid (`Ray::is_valid`; an invalid one hits nothing).
    pub fn nearest_each<B: Batch<Nearest>>(&self, n: usize, batch: &mut B) -> bool {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has AVX2 (and FMA, BMI1).
            return unsafe { self.each_avx2(n, batch, Self::make_nearest) };
        }
        self.each_with::<Lanes2x4, _, _, _>(n, batch, Self::make_nearest)
    }

    /// `nearest_each` for the scenes of triangle meshes the lane kernel renders: where each
    /// ray's nearest hit is, with the triangle's corners as the BVH holds them
    /// (`TriangleHit`), and no more (no normal, nothing read through the index buffer); a
    /// hit on any other shape is `Some(None)`.
    pub(crate) fn triangle_hits_each<B: Batch<Option<TriangleHit>>>(&self, n: usize, batch: &mut B) -> bool {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has AVX2 (and FMA, BMI1).
            return unsafe { self.each_avx2(n, batch, Self::make_triangle_hit) };
        }
        self.each_with::<Lanes2x4, _, _, _>(n, batch, Self::make_triangle_hit)
    }

    #[inline(always)]
    fn make_triangle_hit(&self, _ray: &Ray, rec: Record) -> Option<TriangleHit> {
        if rec.inst != NO_INST {
            return None;
        }
        let (shape, prim, tri) = self.resolve(&rec);
        let corners = match (tri, &self.shapes[shape as usize]) {
            (Some(c), _) => c,
            (None, Shape::Mesh(m)) => m.vertices(prim as usize),
            _ => return None,
        };
        Some(TriangleHit { shape, prim, b1: rec.b1, b2: rec.b2, t: rec.t, corners })
    }

    /// The `Hit` that `intersect` makes of the same hit (`make_hit_here`'s triangle case).
    pub(crate) fn triangle_hit_surface(&self, h: &TriangleHit) -> Hit {
        let Shape::Mesh(m) = &self.shapes[h.shape as usize] else { unreachable!("a TriangleHit is on a mesh") };
        let mesh = m.mesh();
        let idx = mesh.indices[h.prim as usize].map(|i| i as usize);
        let s = triangle_surface(h.corners, mesh.normals.as_ref().map(|n| idx.map(|i| n[i])), mesh.uvs.as_ref().map(|u| idx.map(|i| u[i])), h.b1, h.b2);
        Hit {
            t: h.t,
            p: s.p,
            p_error: s.p_error,
            n_geo: s.n_geo,
            n_shading: s.n_shading,
            uv: s.uv,
            dp_du: s.dp_du,
            dp_dv: s.dp_dv,
            bary: Vec2::new(h.b1, h.b2),
            shape: h.shape,
            prim: h.prim,
        }
    }

    /// `intersect` of `batch`'s rays, as `nearest_each`.
    pub fn intersect_each<B: Batch<Hit>>(&self, n: usize, batch: &mut B) -> bool {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has AVX2 (and FMA, BMI1).
            return unsafe { self.each_avx2(n, batch, Self::make_hit) };
        }
        self.each_with::<Lanes2x4, _, _, _>(n, batch, Self::make_hit)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,bmi1")]
    unsafe fn each_avx2<O, B: Batch<O>, M: Fn(&Self, &Ray, Record) -> O>(&self, n: usize, batch: &mut B, make: M) -> bool {
        self.each_with::<Avx8, _, _, _>(n, batch, make)
    }

    /// The loop of `nearest_each` / `intersect_each`: rays two at a time, `make` turning
    /// each record into the result.
    #[inline(always)]
    fn each_with<L: Isa, O, B: Batch<O>, M: Fn(&Self, &Ray, Record) -> O>(&self, n: usize, batch: &mut B, make: M) -> bool {
        let mut valid = true;
        let mut i = 0;
        while i + 1 < n {
            let (a, b) = (batch.ray(i), batch.ray(i + 1));
            valid &= a.is_valid() & b.is_valid();
            let [x, y] = self.nearest_record2_with::<L>([&a, &b]);
            batch.found(i, x.map(|rec| make(self, &a, rec)));
            batch.found(i + 1, y.map(|rec| make(self, &b, rec)));
            i += 2;
        }
        if i < n {
            let a = batch.ray(i);
            valid &= a.is_valid();
            batch.found(i, self.nearest_record_with::<L>(&a).map(|rec| make(self, &a, rec)));
        }
        valid
    }

    fn nearest_record2(&self, rays: [&Ray; 2]) -> [Option<Record>; 2] {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has AVX2 (and FMA, BMI1).
            return unsafe { self.nearest_record2_avx2(rays) };
        }
        self.nearest_record2_with::<Lanes2x4>(rays)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,bmi1")]
    unsafe fn nearest_record2_avx2(&self, rays: [&Ray; 2]) -> [Option<Record>; 2] {
        self.nearest_record2_with::<Avx8>(rays)
    }

    #[inline(always)]
    fn nearest_record2_with<L: Isa>(&self, rays: [&Ray; 2]) -> [Option<Record>; 2] {
        let one = |r: &Ray| self.nearest_record_with::<L>(r);
        let [s] = self.top.order[..] else { return [one(rays[0]), one(rays[1])] };
        let s = s as usize;
        let mesh = match s.cmp(&self.shapes.len()) {
            std::cmp::Ordering::Less => self.meshes[s].as_ref(),
            std::cmp::Ordering::Equal => self.merged.as_ref().map(|m| &m.mesh),
            std::cmp::Ordering::Greater => None, // an instance
        };
        let (Some(mesh), true) = (mesh, rays[0].is_valid() && rays[1].is_valid()) else { return [one(rays[0]), one(rays[1])] };
        let (r0, r1) = (PreparedRay::new(rays[0]), PreparedRay::new(rays[1]));
        let (mut t0, mut t1) = (rays[0].t_max, rays[1].t_max);
        let found = L::mesh_intersect2(mesh, [&r0, &r1], [&mut t0, &mut t1]);
        let rec = |f: Option<(usize, f32, f32)>, t| f.map(|(k, b1, b2)| Record { t, shape: s as u32, prim: 0, slot: k as u32, b1, b2, inst: NO_INST });
        [rec(found[0], t0), rec(found[1], t1)]
    }

    fn nearest_record(&self, ray: &Ray) -> Option<Record> {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has AVX2 (and FMA, BMI1).
            return unsafe { self.nearest_record_avx2(ray) };
        }
        self.nearest_record_with::<Lanes2x4>(ray)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,bmi1")]
    unsafe fn nearest_record_avx2(&self, ray: &Ray) -> Option<Record> {
        self.nearest_record_with::<Avx8>(ray)
    }

    #[inline(always)]
    fn nearest_record_with<L: Isa>(&self, ray: &Ray) -> Option<Record> {
        if !ray.is_valid() {
            return None;
        }
        let r = PreparedRay::new(ray);
        let mut t_max = ray.t_max;
        let mut rec: Option<Record> = None;
        if let [s] = self.top.order[..] {
            // One entry at the top (one large mesh, or only small ones): its own root node
            // culls as well as the top level's would.
            self.intersect_shape::<L>(s as usize, ray, &r, &mut t_max, &mut rec);
        } else {
            self.top.traverse::<L, true, (), _>(&r, &mut t_max, &[], |first, count, t_max| {
                for &s in &self.top.order[first..first + count] {
                    self.intersect_shape::<L>(s as usize, ray, &r, t_max, &mut rec);
                }
                false
            });
        }
        rec
    }

    /// Whether anything is hit with t ∈ (0, ray.t_max).
    pub fn occluded(&self, ray: &Ray) -> bool {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has AVX2 (and FMA, BMI1).
            return unsafe { self.occluded_avx2(ray) };
        }
        self.occluded_with::<Lanes2x4>(ray)
    }

    /// `occluded` of `batch`'s rays (as `nearest_each`): `batch.found(i, Some(()))` when
    /// ray i is blocked, `None` when not. Returns whether every ray was valid.
    pub fn occluded_each<B: Batch<()>>(&self, n: usize, batch: &mut B) -> bool {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has AVX2 (and FMA, BMI1).
            return unsafe { self.occluded_each_avx2(n, batch) };
        }
        self.occluded_each_with::<Lanes2x4, _>(n, batch)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,bmi1")]
    unsafe fn occluded_each_avx2<B: Batch<()>>(&self, n: usize, batch: &mut B) -> bool {
        self.occluded_each_with::<Avx8, _>(n, batch)
    }

    #[inline(always)]
    fn occluded_each_with<L: Isa, B: Batch<()>>(&self, n: usize, batch: &mut B) -> bool {
        let mut valid = true;
        for i in 0..n {
            let r = batch.ray(i);
            valid &= r.is_valid();
            batch.found(i, self.occluded_with::<L>(&r).then_some(()));
        }
        valid
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,bmi1")]
    unsafe fn occluded_avx2(&self, ray: &Ray) -> bool {
        self.occluded_with::<Avx8>(ray)
    }

    #[inline(always)]
    fn occluded_with<L: Isa>(&self, ray: &Ray) -> bool {
        if !ray.is_valid() {
            return false;
        }
        let r = PreparedRay::new(ray);
        let mut t_max = ray.t_max;
        if let [s] = self.top.order[..] {
            return self.occluded_shape::<L>(s as usize, ray, &r, t_max);
        }
        self.top.traverse::<L, false, (), _>(&r, &mut t_max, &[], |first, count, t_max| {
            self.top.order[first..first + count].iter().any(|&s| self.occluded_shape::<L>(s as usize, ray, &r, *t_max))
        })
    }

    /// The nearest hit on top-level entry `s` (a shape, or `shapes.len()`: the merged
    /// small meshes) below `t_max`, into `rec` (shrinking `t_max`).
    #[inline(always)]
    fn intersect_shape<L: Isa>(&self, s: usize, ray: &Ray, r: &PreparedRay, t_max: &mut f32, rec: &mut Option<Record>) {
        if s >= self.shapes.len() {
            if s > self.shapes.len() {
                return self.intersect_instance::<L>(s - self.shapes.len() - 1, ray, t_max, rec);
            }
            if let Some(m) = &self.merged {
                if let Some((k, b1, b2)) = L::mesh_intersect(&m.mesh, r, t_max) {
                    *rec = Some(Record { t: *t_max, shape: s as u32, prim: 0, slot: k as u32, b1, b2, inst: NO_INST });
                }
            }
            return;
        }
        match &self.shapes[s] {
            Shape::Mesh(_) => {
                if let Some(m) = &self.meshes[s] {
                    if let Some((k, b1, b2)) = L::mesh_intersect(m, r, t_max) {
                        *rec = Some(Record { t: *t_max, shape: s as u32, prim: 0, slot: k as u32, b1, b2, inst: NO_INST });
                    }
                }
            }
            Shape::SdfGrid(g) => {
                if let Some((t, id)) = g.intersect::<L>(ray, *t_max) {
                    *t_max = t;
                    *rec = Some(Record { t, shape: s as u32, prim: id, slot: NO_SLOT, b1: 0.0, b2: 0.0, inst: NO_INST });
                }
            }
            Shape::Ellipsoids(e) => {
                if let Some((t, prim, b1, b2)) = e.intersect::<L>(ray, r, *t_max) {
                    *t_max = t;
                    *rec = Some(Record { t, shape: s as u32, prim, slot: NO_SLOT, b1, b2, inst: NO_INST });
                }
            }
            Shape::LinearCurve(c) => {
                if let Some((t, k)) = c.intersect(ray, *t_max) {
                    *t_max = t;
                    *rec = Some(Record { t, shape: s as u32, prim: k, slot: NO_SLOT, b1: 0.0, b2: 0.0, inst: NO_INST });
                }
            }
            Shape::BSplineCurve(c) => {
                // b1: the segment-local u (refined again in `surface`)
                if let Some((t, k, u)) = c.intersect(ray, *t_max) {
                    *t_max = t;
                    *rec = Some(Record { t, shape: s as u32, prim: k, slot: NO_SLOT, b1: u, b2: 0.0, inst: NO_INST });
                }
            }
            shape => {
                if let Some(t) = analytic_intersect(shape, ray, *t_max) {
                    *t_max = t;
                    *rec = Some(Record { t, shape: s as u32, prim: 0, slot: NO_SLOT, b1: 0.0, b2: 0.0, inst: NO_INST });
                }
            }
        }
    }

    /// The nearest hit in instance `j` below `t_max`, into `rec` (shrinking `t_max`).
    #[inline(never)]
    fn intersect_instance<L: Isa>(&self, j: usize, ray: &Ray, t_max: &mut f32, rec: &mut Option<Record>) {
        let inst = &self.instances[j];
        let r = inst.object_ray(ray, *t_max);
        if let Some(found) = L::group_nearest(&self.groups[inst.group as usize], &r) {
            if found.t < *t_max {
                *t_max = found.t;
                *rec = Some(Record { inst: j as u32, ..found });
            }
        }
    }

    /// Whether top-level entry `s` is hit below `t_max`.
    #[inline(always)]
    fn occluded_shape<L: Isa>(&self, s: usize, ray: &Ray, r: &PreparedRay, t_max: f32) -> bool {
        if s >= self.shapes.len() {
            if s > self.shapes.len() {
                let inst = &self.instances[s - self.shapes.len() - 1];
                return L::group_occluded(&self.groups[inst.group as usize], &inst.object_ray(ray, t_max));
            }
            return self.merged.as_ref().is_some_and(|m| L::mesh_occluded(&m.mesh, r, t_max));
        }
        match &self.shapes[s] {
            Shape::Mesh(_) => self.meshes[s].as_ref().is_some_and(|m| L::mesh_occluded(m, r, t_max)),
            Shape::SdfGrid(g) => g.occluded::<L>(ray, t_max),
            Shape::Ellipsoids(e) => e.occluded::<L>(ray, r, t_max),
            shape => analytic_intersect(shape, ray, t_max).is_some(),
        }
    }

    /// (shape, prim) of a record, and the triangle's vertices where a mesh BVH found it.
    fn resolve(&self, rec: &Record) -> (u32, u32, Option<[Vec3; 3]>) {
        if rec.slot == NO_SLOT {
            return (rec.shape, rec.prim, None);
        }
        let k = rec.slot as usize;
        let (mesh, shape, prim) = if rec.shape as usize == self.shapes.len() {
            let Some(m) = &self.merged else { unreachable!("a merged-BVH hit without a merged BVH") };
            let (s, p) = m.ids[k];
            (&m.mesh, s, p)
        } else {
            let Some(m) = &self.meshes[rec.shape as usize] else { unreachable!("a mesh-BVH hit without a mesh BVH") };
            (m, rec.shape, m.bvh.order[k])
        };
        (shape, prim, Some(mesh.tris[k / LANES].triangle(k % LANES)))
    }

    #[inline(always)]
    fn make_nearest(&self, ray: &Ray, rec: Record) -> Nearest {
        if rec.inst != NO_INST {
            return self.instance_nearest(ray, rec);
        }
        self.make_nearest_here(ray, rec)
    }

    /// `make_nearest` / `make_hit` of a hit in an instance: the group's, moved to world
    /// space (apart, so that the non-instanced paths stay free of recursion and inline).
    #[inline(never)]
    fn instance_nearest(&self, ray: &Ray, rec: Record) -> Nearest {
        let inst = &self.instances[rec.inst as usize];
        let n = self.groups[inst.group as usize].make_nearest_here(&inst.object_ray(ray, ray.t_max), Record { inst: NO_INST, ..rec });
        inst.nearest_to_world(n)
    }
    #[inline(never)]
    fn instance_hit(&self, ray: &Ray, rec: Record) -> Hit {
        let inst = &self.instances[rec.inst as usize];
        let h = self.groups[inst.group as usize].make_hit_here(&inst.object_ray(ray, ray.t_max), Record { inst: NO_INST, ..rec });
        inst.hit_to_world(h)
    }

    #[inline(always)]
    fn make_nearest_here(&self, ray: &Ray, rec: Record) -> Nearest {
        let (shape, prim, tri) = self.resolve(&rec);
        let bary = Vec2::new(rec.b1, rec.b2);
        let n_geo = match (&self.shapes[shape as usize], tri) {
            (_, Some([a, b, c])) => triangle_normal(a, b, c),
            (Shape::Mesh(m), None) => {
                let [a, b, c] = m.vertices(prim as usize);
                triangle_normal(a, b, c)
            }
            _ => return self.make_hit_here(ray, rec).nearest(),
        };
        Nearest { t: rec.t, shape, prim, bary, n_geo }
    }

    fn make_hit(&self, ray: &Ray, rec: Record) -> Hit {
        if rec.inst != NO_INST {
            return self.instance_hit(ray, rec);
        }
        self.make_hit_here(ray, rec)
    }

    /// The Hit of a record of this structure's own shapes (not an instance's).
    fn make_hit_here(&self, ray: &Ray, rec: Record) -> Hit {
        let (shape, prim, tri) = self.resolve(&rec);
        let rec = Record { shape, prim, slot: NO_SLOT, ..rec };
        let (p, p_error, n_geo, n_shading, uv, (dp_du, dp_dv)) = match &self.shapes[rec.shape as usize] {
            Shape::Mesh(m) => {
                let mesh = m.mesh();
                let idx = || mesh.indices[rec.prim as usize].map(|i| i as usize);
                let s = triangle_surface(
                    tri.unwrap_or_else(|| idx().map(|i| mesh.positions[i])),
                    mesh.normals.as_ref().map(|n| idx().map(|i| n[i])),
                    mesh.uvs.as_ref().map(|u| idx().map(|i| u[i])),
                    rec.b1,
                    rec.b2,
                );
                (s.p, s.p_error, s.n_geo, s.n_shading, s.uv, (s.dp_du, s.dp_dv))
            }
            Shape::Sphere(s) => {
                let (p, e, n, uv) = s.surface(ray.o, ray.d, rec.t);
                (p, e, n, n, uv, tangent::sphere_dp_duv(s, p))
            }
            Shape::Disk(d) => {
                let (p, e, n, uv) = d.surface(ray.o, ray.d, rec.t);
                (p, e, n, n, uv, tangent::disk_dp_duv(d, p))
            }
            Shape::Cylinder(c) => {
                let (p, e, n, uv) = c.surface(ray.o, ray.d, rec.t);
                (p, e, n, n, uv, tangent::cylinder_dp_duv(c, p))
            }
            Shape::SdfGrid(g) => {
                let (p, e, n, ns) = g.surface(ray.o, ray.d, rec.t);
                (p, e, n, ns, Vec2::ZERO, (Vec3::ZERO, Vec3::ZERO))
            }
            Shape::Ellipsoids(el) => {
                let (p, e, n, ns, uv, du, dv) = el.surface(ray.o, ray.d, rec.t, rec.prim, rec.b1, rec.b2);
                (p, e, n, ns, uv, (du, dv))
            }
            Shape::LinearCurve(c) => {
                // Mitsuba 3.9.1 reports no dp/du, dp/dv on curves: the shading frame is coordinate_system(n)
                let (p, e, n, uv) = c.surface(ray.o, ray.d, rec.t, rec.prim);
                (p, e, n, n, uv, (Vec3::ZERO, Vec3::ZERO))
            }
            Shape::BSplineCurve(c) => {
                let (p, e, n, uv, du, dv) = c.surface(ray.o, ray.d, rec.t, rec.prim, rec.b1);
                (p, e, n, n, uv, (du, dv))
            }
        };
        let bary = Vec2::new(rec.b1, rec.b2);
        let prim = match &self.shapes[rec.shape as usize] {
            Shape::Ellipsoids(el) => el.ellipsoid_of(rec.prim),
            _ => rec.prim,
        };
        Hit { t: rec.t, p, p_error, n_geo, n_shading, uv, dp_du, dp_dv, bary, shape: rec.shape, prim }
    }

    /// `intersect` and `occluded` on the portable lanes, whatever the CPU (for tests).
    #[cfg(test)]
    pub(crate) fn intersect_portable(&self, ray: &Ray) -> Option<Hit> {
        self.nearest_record_with::<Lanes2x4>(ray).map(|rec| self.make_hit(ray, rec))
    }
    #[cfg(test)]
    pub(crate) fn occluded_portable(&self, ray: &Ray) -> bool {
        self.occluded_with::<Lanes2x4>(ray)
    }

    /// Reference answer by testing every primitive (for tests and debugging).
    #[cfg(test)]
    pub(crate) fn intersect_brute(&self, ray: &Ray) -> Option<Hit> {
        if !ray.is_valid() {
            return None;
        }
        let r = PreparedRay::new(ray);
        let mut t_max = ray.t_max;
        let mut rec = None;
        for (s, shape) in self.shapes.iter().enumerate() {
            match shape {
                Shape::Mesh(m) => {
                    for prim in 0..m.mesh().indices.len() {
                        let [a, b, c] = m.vertices(prim);
                        if is_degenerate(a, b, c) {
                            continue;
                        }
                        if let Some(h) = intersect_triangle(&r, a, b, c, t_max) {
                            t_max = h.t;
                            rec = Some(Record { t: h.t, shape: s as u32, prim: prim as u32, slot: NO_SLOT, b1: h.b1, b2: h.b2, inst: NO_INST });
                        }
                    }
                }
                Shape::LinearCurve(c) => {
                    for k in 0..c.segment_count() {
                        if let Some(t) = c.intersect_segment(k, ray, t_max) {
                            t_max = t;
                            rec = Some(Record { t, shape: s as u32, prim: k as u32, slot: NO_SLOT, b1: 0.0, b2: 0.0, inst: NO_INST });
                        }
                    }
                }
                Shape::BSplineCurve(c) => {
                    for k in 0..c.segment_count() {
                        if let Some((t, u)) = c.intersect_segment(k, ray, t_max) {
                            t_max = t;
                            rec = Some(Record { t, shape: s as u32, prim: k as u32, slot: NO_SLOT, b1: u, b2: 0.0, inst: NO_INST });
                        }
                    }
                }
                _ => {
                    if let Some(t) = analytic_intersect(shape, ray, t_max) {
                        t_max = t;
                        rec = Some(Record { t, shape: s as u32, prim: 0, slot: NO_SLOT, b1: 0.0, b2: 0.0, inst: NO_INST });
                    }
                }
            }
        }
        let mut best = rec.map(|rec| self.make_hit(ray, rec));
        for inst in &self.instances {
            let t_max = best.map_or(ray.t_max, |h| h.t);
            if let Some(h) = self.groups[inst.group as usize].intersect_brute(&inst.object_ray(ray, t_max)) {
                if h.t < t_max {
                    best = Some(inst.hit_to_world(h));
                }
            }
        }
        best
    }

    /// t of the given primitive alone along the ray (for tie checks in tests).
    #[cfg(test)]
    pub(crate) fn intersect_one(&self, ray: &Ray, shape: u32, prim: u32) -> Option<f32> {
        if let Some((j, k)) = self.instance_of(shape) {
            let inst = &self.instances[j];
            return self.groups[inst.group as usize].intersect_one(&inst.object_ray(ray, ray.t_max), k as u32, prim);
        }
        let r = PreparedRay::new(ray);
        match self.shapes.get(shape as usize)? {
            Shape::Mesh(m) => {
                let [a, b, c] = m.vertices(prim as usize);
                if is_degenerate(a, b, c) {
                    return None;
                }
                intersect_triangle(&r, a, b, c, ray.t_max).map(|h| h.t)
            }
            Shape::LinearCurve(c) => c.intersect_segment(prim as usize, ray, ray.t_max),
            Shape::BSplineCurve(c) => c.intersect_segment(prim as usize, ray, ray.t_max).map(|h| h.0),
            s => analytic_intersect(s, ray, ray.t_max),
        }
    }
}

#[inline]
fn analytic_intersect(shape: &Shape, ray: &Ray, t_max: f32) -> Option<f32> {
    match shape {
        Shape::Sphere(s) => s.intersect(ray.o, ray.d, t_max),
        Shape::Disk(d) => d.intersect(ray.o, ray.d, t_max),
        Shape::Cylinder(c) => c.intersect(ray.o, ray.d, t_max),
        Shape::SdfGrid(g) => g.intersect::<Lanes2x4>(ray, t_max).map(|h| h.0),
        Shape::Ellipsoids(e) => e.intersect::<Lanes2x4>(ray, &PreparedRay::new(ray), t_max).map(|h| h.0),
        Shape::LinearCurve(c) => c.intersect(ray, t_max).map(|h| h.0),
        Shape::BSplineCurve(c) => c.intersect(ray, t_max).map(|h| h.0),
        Shape::Mesh(_) => None,
    }
}

#[cfg(test)]
#[path = "accel_tests.rs"]
mod tests;
