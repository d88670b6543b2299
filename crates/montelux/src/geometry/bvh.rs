//! Bounding volume hierarchy: binned SAH build, flattened depth-first into 32-byte nodes.
//!
//! Surface area heuristic: splitting a node N into L, R costs
//!   C(L, R) = C_trav + (S(L)·⌈n_L/B⌉ + S(R)·⌈n_R/B⌉)/S(N)   (one test of B primitives: 1),
//! against ⌈n_N/B⌉ for a leaf (B: primitives intersected together, 4 for triangles, a
//! power of two); S(·) is the surface area (the probability that a ray meeting N meets the
//! child). Centroids are binned into 16 bins per axis on all three axes in one pass (bin
//! ⌊f⌋ of f = (c − c₀)·scale, c₀ and scale from the node's centroid bounds; long ranges go
//! round four bin sets, merged after, as neighbouring primitives often share a bin and
//! would otherwise wait on each other's update); the best of the 3·15 bin boundaries wins
//! (the three axes swept at once, one per SIMD lane: 13 % fewer build instructions than
//! one axis at a time).
//! Nodes of ≥ 2·1024 primitives bin an evenly spaced sample of 1024–2047 of them (each
//! standing for n/m) and take their children's bounds from the partition instead of the
//! bins (binning every primitive at every level was a third of the build). On the
//! 2M-triangle sphere, against binning all: SAH cost +0.5 % (66.28 → 66.57); build
//! instructions, sample 4096 → 1024: −4 % (SAH 66.59 → 66.57); 256: −8 %, SAH 66.85.
//! The partition sends f < split + 1 to the left (two-sided: a primitive on the wrong side
//! is swapped with one on the wrong side of the other end).
//! A node becomes a leaf when it has ≤ 1 primitive, or ≤ `max_leaf` and the leaf is no
//! dearer than the split (without binning when it is one block: a split costs ≥ C_trav);
//! nodes that cannot be split by centroid (all centroids equal) or sit below depth 40 are
//! halved by index, which bounds the depth (< 80, the traversal stack) whatever the input.
//! Large subtrees (≥ 8192 primitives) are built on both halves at once (rayon::join),
//! each into its own node array, spliced together at the end (again two halves at once);
//! the bounds before are parallel too, and the statistics are tallied on the way (saving
//! a separate walk over the tree: ~1 % of the build's instructions). Every parallel step splits
//! at fixed points and combines exactly (min, max, integer sums, sums in a fixed tree), so
//! the tree is the same on any number of threads.
//!
//! Layout: node i's first child is i + 1, its second child's index is stored; a leaf
//! stores its first primitive and count (primitives are reordered so leaves are ranges).
//! Rays traverse the 8-wide hierarchy collapsed from this one (`bvh8.rs`).

use glam::{Mat4, Vec3, Vec3A, Vec4};
use rayon::prelude::*;

use super::bounds::Bounds3;
use super::huge_pages;

/// Axis-aligned bounds of a primitive with its id, as the builder sees it: 32 bytes (the
/// id rides in the lower corner's fourth lane), so the build moves less memory.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BuildPrim {
    lo_id: Vec4,
    hi: Vec3A,
}

const _: () = assert!(std::mem::size_of::<BuildPrim>() == 32);

impl BuildPrim {
    pub fn new(lo: Vec3A, hi: Vec3A, id: u32) -> BuildPrim {
        BuildPrim { lo_id: lo.extend(f32::from_bits(id)), hi }
    }
    #[inline(always)]
    pub fn lo(&self) -> Vec3A {
        Vec3A::from_vec4(self.lo_id)
    }
    #[inline(always)]
    pub fn hi(&self) -> Vec3A {
        self.hi
    }
    #[inline(always)]
    pub fn id(&self) -> u32 {
        self.lo_id.w.to_bits()
    }
}

/// A flattened node: 32 bytes, two to a cache line.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub(crate) struct Node {
    lo: [f32; 3],
    /// Leaf: first primitive. Interior: index of the second child.
    offset: u32,
    hi: [f32; 3],
    /// Leaf: primitive count (> 0, low 24 bits). Interior: 0 there, split axis in the top 8
    /// (kept for inspection; traversal orders by distance).
    meta: u32,
}

const _: () = assert!(std::mem::size_of::<Node>() == 32);

const BINS: usize = 16;
/// Nodes of at least twice this many primitives bin a sample of about this many.
const SAMPLE: usize = 1024;
const C_TRAV: f32 = 1.0;
const PAR_THRESHOLD: usize = 8192;
const INDEX_SPLIT_DEPTH: u32 = 40;

impl Node {
    fn leaf(b: (Vec3A, Vec3A), first: u32, count: u32) -> Node {
        Node { lo: b.0.to_array(), offset: first, hi: b.1.to_array(), meta: count }
    }
    fn interior(b: (Vec3A, Vec3A), second: u32, axis: usize) -> Node {
        Node { lo: b.0.to_array(), offset: second, hi: b.1.to_array(), meta: (axis as u32) << 24 }
    }
    #[inline(always)]
    pub fn count(&self) -> u32 {
        self.meta & 0x00ff_ffff
    }
    /// Leaf: first primitive. Interior: index of the second child.
    #[inline(always)]
    pub fn offset(&self) -> u32 {
        self.offset
    }
    #[inline(always)]
    pub fn lo(&self) -> Vec3A {
        Vec3A::new(self.lo[0], self.lo[1], self.lo[2])
    }
    #[inline(always)]
    pub fn hi(&self) -> Vec3A {
        Vec3A::new(self.hi[0], self.hi[1], self.hi[2])
    }
    pub fn bounds(&self) -> Bounds3 {
        Bounds3 { min: Vec3::from_array(self.lo), max: Vec3::from_array(self.hi) }
    }
}

/// A built hierarchy: nodes, and `order[k]` = id of the k-th primitive in leaf order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh {
    pub nodes: Vec<Node>,
    pub order: Vec<u32>,
    /// `stats(|_| 1.0)`, tallied by the build (each primitive test costing 1).
    pub unit_stats: TreeStats,
}

/// Shape of a built hierarchy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TreeStats {
    pub nodes: usize,
    pub leaves: usize,
    pub max_depth: usize,
    pub primitives: usize,
    /// SAH cost Σ_interior S/S_root·C_trav + Σ_leaf S/S_root·n (primitive test = 1).
    pub sah_cost: f64,
}

/// Half the surface area (the SAH only takes ratios of areas; halving is exact).
fn half_area(lo: Vec3A, hi: Vec3A) -> f32 {
    let d = (hi - lo).max(Vec3A::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

type Box3 = (Vec3A, Vec3A);
const EMPTY: Box3 = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);

#[inline(always)]
fn centroid(p: &BuildPrim) -> Vec3A {
    (p.lo() + p.hi()) * 0.5
}

enum Decision {
    Leaf,
    Split { axis: usize, mid: usize, left: Box3, right: Box3, left_c: Box3, right_c: Box3 },
}

/// A node's binning grid: a centroid's bin coordinate is f = (c − c₀)·scale, its bin on
/// each axis ⌊f⌋ clamped to 0..nb (binning and partition both go through `coord`, so they
/// agree bit for bit).
struct Grid {
    c0: Vec3A,
    scale: Vec3A,
    /// nb − 1 in every lane.
    top: Vec3A,
}

impl Grid {
    #[inline(always)]
    fn coord(&self, p: &BuildPrim) -> Vec3A {
        (centroid(p) - self.c0) * self.scale
    }
    /// The bin on each axis. NaN coordinates land in bin 0 (max returns its second
    /// operand for NaN); the mask only tells the compiler the index is in range.
    #[inline(always)]
    fn bins(&self, p: &BuildPrim) -> [usize; 3] {
        let [x, y, z] = truncate(self.coord(p).max(Vec3A::ZERO).min(self.top));
        [x as usize & (BINS - 1), y as usize & (BINS - 1), z as usize & (BINS - 1)]
    }
}

/// ⌊f⌋ lane by lane for 0 ≤ f < 2³¹: one vector conversion (cvttps2dq) where SSE2 is
/// there, instead of three saturating scalar ones.
#[inline(always)]
fn truncate(f: Vec3A) -> [u32; 3] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_cvtsi128_si32, _mm_cvttps_epi32, _mm_shuffle_epi32};
        // SAFETY: SSE2 is part of the x86-64 baseline; these only compute on registers.
        unsafe {
            let i = _mm_cvttps_epi32(f.into());
            let lane = |v| _mm_cvtsi128_si32(v) as u32;
            [lane(i), lane(_mm_shuffle_epi32::<1>(i)), lane(_mm_shuffle_epi32::<2>(i))]
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        [f.x as u32, f.y as u32, f.z as u32]
    }
}

/// Choose how to treat `prims` (bounds `b`, centroid bounds `cb`) and partition them.
#[inline(never)]
fn decide(prims: &mut [BuildPrim], b: Box3, cb: Box3, depth: u32, ctx: &Ctx) -> Decision {
    let (n, max_leaf) = (prims.len(), ctx.max_leaf);
    let blocks = |count: u32| ((count + ctx.block - 1) >> ctx.block_shift) as f32;
    // A split costs at least C_trav, so a leaf of one block is never dearer than a split.
    if n <= 1 || (n <= max_leaf && blocks(n as u32) <= C_TRAV) {
        return Decision::Leaf;
    }
    let extent = cb.1 - cb.0;
    if depth >= INDEX_SPLIT_DEPTH || !(extent.max_element() > 0.0) {
        return if n <= max_leaf { Decision::Leaf } else { index_split(prims, b) };
    }
    // Bin on all three axes (fewer bins for small nodes: a bin per primitive suffices).
    let nb = n.clamp(4, BINS);
    let scale = Vec3A::select(extent.cmpgt(Vec3A::ZERO), Vec3A::splat(nb as f32 * (1.0 - 1e-6)) / extent, Vec3A::ZERO);
    let grid = Grid { c0: cb.0, scale, top: Vec3A::splat((nb - 1) as f32) };
    let mut bins = Bins::EMPTY;
    // Large nodes bin an evenly spaced sample (each bin's count then stands for `weight`
    // primitives); their children's bounds come from the partition, which sees them all.
    let stride = n / SAMPLE;
    let sampled = stride > 1;
    let (binned, weight) = if sampled {
        let sample: Vec<BuildPrim> = prims.iter().step_by(stride).copied().collect();
        bin_prims(&sample, &grid, &mut bins);
        (sample.len(), n as f32 / sample.len() as f32)
    } else {
        bin_prims(prims, &grid, &mut bins);
        (n, 1.0)
    };
    let total = half_area(b.0, b.1).max(f32::MIN_POSITIVE);
    let per_block = weight / ctx.block as f32;
    let Some((raw, axis, split)) = sweep(&bins, nb, binned as f32, per_block) else {
        return if n <= max_leaf { Decision::Leaf } else { index_split(prims, b) };
    };
    if n <= max_leaf && (binned as f32 * per_block).ceil() <= C_TRAV + raw / total {
        return Decision::Leaf;
    }
    // Partition (two-sided): bins 0..=split, i.e. f < split + 1, to the left (NaN too, as
    // in `Grid::bins`); the children's centroid bounds on the way.
    let limit = (split + 1) as f32;
    let (mid, left, right, left_c, right_c) = match (sampled, axis) {
        (true, 0) => partition::<true>(prims, |p| !(grid.coord(p).x >= limit)),
        (true, 1) => partition::<true>(prims, |p| !(grid.coord(p).y >= limit)),
        (true, _) => partition::<true>(prims, |p| !(grid.coord(p).z >= limit)),
        // The axis is fixed per loop: an indexed lane would be a branch per primitive.
        (false, 0) => partition::<false>(prims, |p| !(grid.coord(p).x >= limit)),
        (false, 1) => partition::<false>(prims, |p| !(grid.coord(p).y >= limit)),
        (false, _) => partition::<false>(prims, |p| !(grid.coord(p).z >= limit)),
    };
    if sampled {
        return Decision::Split { axis, mid, left, right, left_c, right_c };
    }
    // The children's bounds: the union of their bins.
    let (mut left, mut right) = (EMPTY, EMPTY);
    for k in 0..nb {
        let side = if k <= split { &mut left } else { &mut right };
        *side = (side.0.min(bins.lo[axis][k]), side.1.max(bins.hi[axis][k]));
    }
    Decision::Split { axis, mid, left, right, left_c, right_c }
}

/// The cheapest bin boundary: (S(L)·⌈n_L/B⌉ + S(R)·⌈n_R/B⌉ unnormalised, axis, last bin
/// of the left side), or None when no boundary has primitives on both sides. The three
/// axes are swept at once, one per lane (a bin's three boxes transposed so that their
/// half areas come out together); `per_block` = primitives each binned one stands for ÷
/// B, so ⌈count·per_block⌉ is the blocks of a side. Ties go to the lower axis, then bin.
#[inline(always)]
fn sweep(bins: &Bins, nb: usize, binned: f32, per_block: f32) -> Option<(f32, usize, usize)> {
    let areas = |lo: [Vec3A; 3], hi: [Vec3A; 3]| {
        let d = |a: usize| (hi[a] - lo[a]).max(Vec3A::ZERO).extend(0.0);
        let m = Mat4::from_cols(d(0), d(1), d(2), Vec4::ZERO).transpose();
        let (dx, dy, dz) = (m.x_axis, m.y_axis, m.z_axis);
        dx * dy + dy * dz + dz * dx
    };
    let blocks = |count: Vec4| (count * per_block).ceil();
    let mut right_cost = [Vec4::ZERO; BINS];
    let (mut lo, mut hi, mut cnt) = ([Vec3A::INFINITY; 3], [Vec3A::NEG_INFINITY; 3], Vec4::ZERO);
    for i in (1..nb).rev() {
        for a in 0..3 {
            lo[a] = lo[a].min(bins.lo[a][i]);
            hi[a] = hi[a].max(bins.hi[a][i]);
        }
        cnt += bins.count[i];
        right_cost[i] = areas(lo, hi) * blocks(cnt);
    }
    let (mut lo, mut hi, mut cnt) = ([Vec3A::INFINITY; 3], [Vec3A::NEG_INFINITY; 3], Vec4::ZERO);
    let (mut best, mut best_bin) = (Vec4::INFINITY, Vec4::ZERO);
    for i in 0..nb - 1 {
        for a in 0..3 {
            lo[a] = lo[a].min(bins.lo[a][i]);
            hi[a] = hi[a].max(bins.hi[a][i]);
        }
        cnt += bins.count[i];
        let cost = areas(lo, hi) * blocks(cnt) + right_cost[i + 1];
        // Both sides non-empty (the fourth lane's count is always 0).
        let valid = cnt.cmpgt(Vec4::ZERO) & cnt.cmplt(Vec4::splat(binned));
        let better = valid & cost.cmplt(best);
        best = Vec4::select(better, cost, best);
        best_bin = Vec4::select(better, Vec4::splat(i as f32), best_bin);
    }
    let (cost, bin) = (best.to_array(), best_bin.to_array());
    let axis = (0..3).fold(0, |a, k| if cost[k] < cost[a] { k } else { a });
    cost[axis].is_finite().then(|| (cost[axis], axis, bin[axis] as usize))
}

/// Partition `prims` (two-sided): those that go left first, a primitive on the wrong side
/// swapped with one on the wrong side of the other end. Returns the split point, the
/// sides' bounds (with `BOUNDS`; else empty) and their centroid bounds.
#[inline(always)]
fn partition<const BOUNDS: bool>(prims: &mut [BuildPrim], goes_left: impl Fn(&BuildPrim) -> bool) -> (usize, Box3, Box3, Box3, Box3) {
    let (mut left, mut right, mut left_c, mut right_c) = (EMPTY, EMPTY, EMPTY, EMPTY);
    let add = |b: &mut Box3, c: &mut Box3, p: &BuildPrim| {
        let m = centroid(p);
        *c = (c.0.min(m), c.1.max(m));
        if BOUNDS {
            *b = (b.0.min(p.lo()), b.1.max(p.hi()));
        }
    };
    let (mut i, mut j) = (0usize, prims.len());
    loop {
        while i < j && goes_left(&prims[i]) {
            add(&mut left, &mut left_c, &prims[i]);
            i += 1;
        }
        while i < j && !goes_left(&prims[j - 1]) {
            add(&mut right, &mut right_c, &prims[j - 1]);
            j -= 1;
        }
        if i == j {
            break;
        }
        // prims[i] goes right, prims[j − 1] left: swap them into place.
        prims.swap(i, j - 1);
        add(&mut left, &mut left_c, &prims[i]);
        add(&mut right, &mut right_c, &prims[j - 1]);
        i += 1;
        j -= 1;
    }
    (i, left, right, left_c, right_c)
}

/// Per axis and bin: the bounds and count of the primitives whose centroid falls in it.
#[derive(Clone, Copy)]
struct Bins {
    lo: [[Vec3A; BINS]; 3],
    hi: [[Vec3A; BINS]; 3],
    /// count[bin]: one lane per axis (x, y, z; w stays 0). Exact: fewer than 2²⁴ are binned.
    count: [Vec4; BINS],
}

impl Bins {
    const EMPTY: Bins = Bins { lo: [[Vec3A::INFINITY; BINS]; 3], hi: [[Vec3A::NEG_INFINITY; BINS]; 3], count: [Vec4::ZERO; BINS] };

    #[inline(always)]
    fn add(&mut self, p: &BuildPrim, grid: &Grid) {
        let (lo, hi) = (p.lo(), p.hi());
        let [x, y, z] = grid.bins(p);
        for (axis, i) in [x, y, z].into_iter().enumerate() {
            self.lo[axis][i] = self.lo[axis][i].min(lo);
            self.hi[axis][i] = self.hi[axis][i].max(hi);
        }
        self.count[x].x += 1.0;
        self.count[y].y += 1.0;
        self.count[z].z += 1.0;
    }

    fn merge(&mut self, o: &Bins) {
        for axis in 0..3 {
            for i in 0..BINS {
                self.lo[axis][i] = self.lo[axis][i].min(o.lo[axis][i]);
                self.hi[axis][i] = self.hi[axis][i].max(o.hi[axis][i]);
            }
        }
        for i in 0..BINS {
            self.count[i] += o.count[i];
        }
    }
}

/// Ranges at least this long are binned into four bin sets, primitive k into set k mod 4,
/// and merged: neighbouring primitives often share bins, and one set would chain each
/// update to the previous one (store → load → min → store). Measured on the 1M-triangle
/// sphere (1 thread): two sets 0.54 → 0.40 s (with the cheaper bin index), four 8% less.
const SETS_MIN: usize = 64;

/// Add `prims` to `out`, binned by centroid on all three axes. Bins are filled in place:
/// returned by value they would be copied (1.8 KiB) per node. (No node bins more than
/// 2·SAMPLE − 1 primitives, so one thread bins each.)
#[inline(never)]
fn bin_prims(prims: &[BuildPrim], grid: &Grid, out: &mut Bins) {
    if prims.len() < SETS_MIN {
        for p in prims {
            out.add(p, grid);
        }
        return;
    }
    let (mut b, mut c, mut d) = (Bins::EMPTY, Bins::EMPTY, Bins::EMPTY);
    let quads = prims.chunks_exact(4);
    for p in quads.remainder() {
        out.add(p, grid);
    }
    for q in quads {
        out.add(&q[0], grid);
        b.add(&q[1], grid);
        c.add(&q[2], grid);
        d.add(&q[3], grid);
    }
    out.merge(&b);
    out.merge(&c);
    out.merge(&d);
}

fn bounds_of(prims: &[BuildPrim]) -> Box3 {
    prims.iter().fold(EMPTY, |b, p| (b.0.min(p.lo()), b.1.max(p.hi())))
}
fn centroid_bounds(prims: &[BuildPrim]) -> Box3 {
    prims.iter().fold(EMPTY, |b, p| {
        let c = centroid(p);
        (b.0.min(c), b.1.max(c))
    })
}

fn index_split(prims: &mut [BuildPrim], b: Box3) -> Decision {
    let mid = prims.len() / 2;
    let axis = ((b.1 - b.0).max(Vec3A::ZERO)).to_array().iter().enumerate().fold(0, |best, (i, &v)| if v > (b.1 - b.0)[best] { i } else { best });
    let (l, r) = prims.split_at(mid);
    Decision::Split { axis, mid, left: bounds_of(l), right: bounds_of(r), left_c: centroid_bounds(l), right_c: centroid_bounds(r) }
}

struct Ctx {
    /// Half the root's surface area (SAH costs are relative to it).
    root_area: f64,
    max_leaf: usize,
    /// Primitives tested together (SIMD; a power of two, 2^block_shift): a leaf of n costs
    /// ⌈n/block⌉ tests.
    block: u32,
    block_shift: u32,
}

/// The tree's statistics as the build goes (a primitive test costing 1), summed depth
/// first within a serial subtree and left before right across parallel ones: the same
/// sums on any number of threads.
#[derive(Clone, Copy, Default)]
struct Tally {
    nodes: usize,
    leaves: usize,
    max_depth: usize,
    sah: f64,
}

impl Tally {
    /// Node of bounds `b` at `depth` (the root's is 0): a leaf of `count` primitives, or
    /// interior (`count` 0).
    #[inline(always)]
    fn add(&mut self, ctx: &Ctx, b: Box3, depth: u32, count: usize) {
        self.nodes += 1;
        self.leaves += (count > 0) as usize;
        self.max_depth = self.max_depth.max(depth as usize + 1);
        let cost = if count > 0 { count as f64 } else { C_TRAV as f64 };
        self.sah += half_area(b.0, b.1) as f64 / ctx.root_area * cost;
    }

    fn merge(&mut self, o: &Tally) {
        self.nodes += o.nodes;
        self.leaves += o.leaves;
        self.max_depth = self.max_depth.max(o.max_depth);
        self.sah += o.sah;
    }
}

#[allow(clippy::too_many_arguments)]
fn build_serial(ctx: &Ctx, prims: &mut [BuildPrim], offset: usize, b: Box3, cb: Box3, depth: u32, nodes: &mut Vec<Node>, tally: &mut Tally) {
    let idx = nodes.len();
    nodes.push(Node::default());
    match decide(prims, b, cb, depth, ctx) {
        Decision::Leaf => {
            nodes[idx] = Node::leaf(b, offset as u32, prims.len() as u32);
            tally.add(ctx, b, depth, prims.len());
        }
        Decision::Split { axis, mid, left, right, left_c, right_c } => {
            tally.add(ctx, b, depth, 0);
            let (l, r) = prims.split_at_mut(mid);
            build_serial(ctx, l, offset, left, left_c, depth + 1, nodes, tally);
            let second = nodes.len() as u32;
            build_serial(ctx, r, offset + mid, right, right_c, depth + 1, nodes, tally);
            nodes[idx] = Node::interior(b, second, axis);
        }
    }
}

/// A subtree of the parallel build: a depth-first chunk with chunk-local child indices,
/// or a split whose halves were built concurrently (`nodes`: its node count).
enum Sub {
    Chunk(Vec<Node>),
    Split { b: Box3, axis: usize, nodes: usize, children: Box<(Sub, Sub)> },
}

impl Sub {
    fn nodes(&self) -> usize {
        match self {
            Sub::Chunk(nodes) => nodes.len(),
            Sub::Split { nodes, .. } => *nodes,
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn build_parallel(ctx: &Ctx, prims: &mut [BuildPrim], offset: usize, b: Box3, cb: Box3, depth: u32, tally: &mut Tally) -> Sub {
    if prims.len() < PAR_THRESHOLD {
        let mut nodes = Vec::with_capacity(prims.len() / 2 + 1);
        build_serial(ctx, prims, offset, b, cb, depth, &mut nodes, tally);
        return Sub::Chunk(nodes);
    }
    match decide(prims, b, cb, depth, ctx) {
        Decision::Leaf => {
            tally.add(ctx, b, depth, prims.len());
            Sub::Chunk(vec![Node::leaf(b, offset as u32, prims.len() as u32)])
        }
        Decision::Split { axis, mid, left, right, left_c, right_c } => {
            tally.add(ctx, b, depth, 0);
            let (l, r) = prims.split_at_mut(mid);
            let (mut lt, mut rt) = (Tally::default(), Tally::default());
            let children = rayon::join(
                || build_parallel(ctx, l, offset, left, left_c, depth + 1, &mut lt),
                || build_parallel(ctx, r, offset + mid, right, right_c, depth + 1, &mut rt),
            );
            tally.merge(&lt);
            tally.merge(&rt);
            let nodes = 1 + children.0.nodes() + children.1.nodes();
            Sub::Split { b, axis, nodes, children: Box::new(children) }
        }
    }
}

/// Write `sub` depth first into `out` (exactly its nodes), whose first node has index
/// `base`; the two halves of a split are written at once.
fn flatten(sub: Sub, out: &mut [Node], base: u32) {
    match sub {
        Sub::Chunk(nodes) => {
            for (o, mut n) in out.iter_mut().zip(nodes) {
                if n.count() == 0 {
                    n.offset += base;
                }
                *o = n;
            }
        }
        Sub::Split { b, axis, children, .. } => {
            let (l, r) = *children;
            let (first, rest) = out.split_first_mut().expect("a split has nodes");
            let (lo, ro) = rest.split_at_mut(l.nodes());
            let second = base + 1 + lo.len() as u32;
            *first = Node::interior(b, second, axis);
            rayon::join(|| flatten(l, lo, base + 1), || flatten(r, ro, second));
        }
    }
}

/// Bounds and centroid bounds of `prims` in one pass (in parallel: min and max give the
/// same result in any order).
fn both_bounds(prims: &[BuildPrim]) -> (Box3, Box3) {
    let union = |a: (Box3, Box3), b: (Box3, Box3)| ((a.0 .0.min(b.0 .0), a.0 .1.max(b.0 .1)), (a.1 .0.min(b.1 .0), a.1 .1.max(b.1 .1)));
    prims
        .par_chunks(1 << 14)
        .map(|chunk| {
            chunk.iter().fold((EMPTY, EMPTY), |(b, c), p| {
                let m = centroid(p);
                ((b.0.min(p.lo()), b.1.max(p.hi())), (c.0.min(m), c.1.max(m)))
            })
        })
        .reduce(|| (EMPTY, EMPTY), union)
}

impl Bvh {
    /// Build over `prims` (consumed: reordered into leaf order). Leaves hold ≤ `max_leaf`
    /// primitives; primitives are tested `block` at a time (a leaf of n costs ⌈n/block⌉;
    /// rounded up to a power of two).
    pub fn build(mut prims: Vec<BuildPrim>, max_leaf: usize, block: usize) -> Bvh {
        if prims.is_empty() {
            return Bvh::default();
        }
        // The leaf count field has 24 bits.
        let block = (block.clamp(1, 128) as u32).next_power_of_two();
        let (b, cb) = both_bounds(&prims);
        let root_area = (half_area(b.0, b.1) as f64).max(f64::MIN_POSITIVE);
        let ctx = Ctx { root_area, max_leaf: max_leaf.clamp(1, 255), block, block_shift: block.trailing_zeros() };
        let mut tally = Tally::default();
        let sub = build_parallel(&ctx, &mut prims, 0, b, cb, 0, &mut tally);
        let mut nodes = huge_pages::vec_with_capacity(sub.nodes());
        // Initialised in parallel: the first touch of fresh pages (zeroing them) is a
        // large part of this cost.
        rayon::iter::repeat_n(Node::default(), sub.nodes()).collect_into_vec(&mut nodes);
        let mut order = huge_pages::vec_with_capacity(prims.len());
        rayon::join(|| flatten(sub, &mut nodes, 0), || prims.par_iter().with_min_len(1 << 14).map(|p| p.id()).collect_into_vec(&mut order));
        let unit_stats = TreeStats { nodes: tally.nodes, leaves: tally.leaves, max_depth: tally.max_depth, primitives: order.len(), sah_cost: tally.sah };
        Bvh { nodes, order, unit_stats }
    }

    pub fn bounds(&self) -> Bounds3 {
        self.nodes.first().map(|n| n.bounds()).unwrap_or(Bounds3::EMPTY)
    }

    /// Tree statistics; `leaf_cost(k)` is the cost of testing the k-th primitive in leaf
    /// order (1 for a triangle; a nested BVH's own cost for a shape in the top level).
    pub fn stats(&self, leaf_cost: impl Fn(usize) -> f64 + Sync) -> TreeStats {
        let mut s = TreeStats { primitives: self.order.len(), ..Default::default() };
        let Some(root) = self.nodes.first() else { return s };
        let root_area = (root.bounds().surface_area() as f64).max(f64::MIN_POSITIVE);
        let part = self.stats_of(0, self.nodes.len(), 1, root_area, &leaf_cost);
        (s.nodes, s.leaves, s.max_depth, s.sah_cost) = (part.nodes, part.leaves, part.max_depth, part.sah_cost);
        s
    }

    /// Statistics of the subtree of node `i` (nodes i..end, at `depth`); large subtrees
    /// have their two halves counted at once (a fixed order of sums, so the same result
    /// on any number of threads).
    fn stats_of(&self, i: usize, end: usize, depth: usize, root_area: f64, leaf_cost: &(impl Fn(usize) -> f64 + Sync)) -> TreeStats {
        let n = &self.nodes[i];
        if n.count() == 0 && end - i >= PAR_THRESHOLD {
            let rel = n.bounds().surface_area() as f64 / root_area;
            let second = n.offset as usize;
            let (l, r) =
                rayon::join(|| self.stats_of(i + 1, second, depth + 1, root_area, leaf_cost), || self.stats_of(second, end, depth + 1, root_area, leaf_cost));
            return TreeStats {
                nodes: 1 + l.nodes + r.nodes,
                leaves: l.leaves + r.leaves,
                max_depth: l.max_depth.max(r.max_depth),
                primitives: 0,
                sah_cost: rel * C_TRAV as f64 + l.sah_cost + r.sah_cost,
            };
        }
        let mut s = TreeStats::default();
        let mut stack = vec![(i, depth)];
        while let Some((i, depth)) = stack.pop() {
            let n = &self.nodes[i];
            s.nodes += 1;
            s.max_depth = s.max_depth.max(depth);
            let rel = n.bounds().surface_area() as f64 / root_area;
            if n.count() > 0 {
                s.leaves += 1;
                let first = n.offset as usize;
                let cost: f64 = (first..first + n.count() as usize).map(leaf_cost).sum();
                s.sah_cost += rel * cost;
            } else {
                s.sah_cost += rel * C_TRAV as f64;
                stack.push((i + 1, depth + 1));
                stack.push((n.offset as usize, depth + 1));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;

    /// Boxes of random size around random points, some clustered (equal centroids).
    fn prims(n: usize) -> Vec<BuildPrim> {
        let mut rng = Pcg32::new(7, 1);
        let mut r3 = || Vec3A::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        (0..n)
            .map(|i| {
                let c = if i % 97 == 0 { Vec3A::splat(0.5) } else { r3() * 10.0 };
                let h = r3() * 0.2;
                BuildPrim::new(c - h, c + h, i as u32)
            })
            .collect()
    }

    fn fingerprint(bvh: &Bvh) -> (Vec<[u32; 8]>, Vec<u32>, u64) {
        let nodes = bvh
            .nodes
            .iter()
            .map(|n| [n.lo[0].to_bits(), n.lo[1].to_bits(), n.lo[2].to_bits(), n.offset, n.hi[0].to_bits(), n.hi[1].to_bits(), n.hi[2].to_bits(), n.meta])
            .collect();
        (nodes, bvh.order.clone(), bvh.unit_stats.sah_cost.to_bits())
    }

    /// The three-lane sweep finds the boundary a plain per-axis search finds (same cost to
    /// the bit, ties to the lower axis, then bin), empty bins and flat axes included.
    #[test]
    fn geometry_bvh_sweep_matches_one_axis_at_a_time() {
        let mut rng = Pcg32::new(11, 5);
        for round in 0..2000 {
            let nb = [4, 5, 9, 16][round % 4];
            let mut bins = Bins::EMPTY;
            for axis in 0..3 {
                for i in 0..nb {
                    // Some bins empty; on a flat axis (every 7th round, axis 2) all in bin 0.
                    let flat = round % 7 == 0 && axis == 2;
                    let k = if flat { (i == 0) as u32 * 9 } else { rng.next_u32() % 4 };
                    if k == 0 {
                        continue;
                    }
                    let c = Vec3A::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 4.0;
                    let h = Vec3A::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
                    bins.lo[axis][i] = c - h;
                    bins.hi[axis][i] = c + h;
                    bins.count[i][axis] = k as f32;
                }
            }
            // Every axis bins the same primitives: top each up to the largest total.
            let total = |bins: &Bins, a: usize| (0..nb).map(|i| bins.count[i][a]).sum::<f32>();
            let binned = (0..3).map(|a| total(&bins, a)).fold(1.0, f32::max);
            for axis in 0..3 {
                let missing = binned - total(&bins, axis);
                if missing > 0.0 {
                    bins.count[nb - 1][axis] += missing;
                    bins.lo[axis][nb - 1] = bins.lo[axis][nb - 1].min(Vec3A::ZERO);
                    bins.hi[axis][nb - 1] = bins.hi[axis][nb - 1].max(Vec3A::ONE);
                }
            }
            let per_block = if round % 2 == 0 { 0.25 } else { 0.37 };
            let mut best: Option<(f32, usize, usize)> = None;
            for axis in 0..3 {
                for split in 0..nb - 1 {
                    let side = |range: std::ops::Range<usize>| {
                        let (mut b, mut n) = (EMPTY, 0.0f32);
                        for i in range {
                            b = (b.0.min(bins.lo[axis][i]), b.1.max(bins.hi[axis][i]));
                            n += bins.count[i][axis];
                        }
                        (half_area(b.0, b.1), n)
                    };
                    let ((al, nl), (ar, nr)) = (side(0..split + 1), side(split + 1..nb));
                    if nl == 0.0 || nr == 0.0 {
                        continue;
                    }
                    let cost = al * (nl * per_block).ceil() + ar * (nr * per_block).ceil();
                    if best.is_none_or(|b| cost < b.0) {
                        best = Some((cost, axis, split));
                    }
                }
            }
            assert_eq!(sweep(&bins, nb, binned, per_block), best, "round {round}");
        }
    }

    /// The parallel build (subtrees, flattening, the tally) gives the same tree on any number of
    /// threads.
    #[test]
    fn geometry_bvh_build_is_deterministic_across_thread_counts() {
        let input = prims(150_000);
        let build = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| fingerprint(&Bvh::build(input.clone(), 8, 4)))
        };
        let one = build(1);
        assert_eq!(one, build(2));
        assert_eq!(one, build(3));
    }

    /// Every primitive appears once in leaf order; leaves hold ≤ max_leaf; boxes nest.
    #[test]
    fn geometry_bvh_build_is_a_valid_tree() {
        // Large enough that the top levels bin samples (see SAMPLE).
        let input = prims(40_000);
        let bvh = Bvh::build(input.clone(), 8, 4);
        let mut seen = bvh.order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..input.len() as u32).collect::<Vec<_>>());
        let mut stack = vec![0usize];
        let mut covered = 0;
        while let Some(i) = stack.pop() {
            let n = &bvh.nodes[i];
            if n.count() > 0 {
                assert!(n.count() <= 8);
                let mut union = EMPTY;
                for k in n.offset()..n.offset() + n.count() {
                    let p = &input[bvh.order[k as usize] as usize];
                    union = (union.0.min(p.lo()), union.1.max(p.hi()));
                }
                // Every box is exactly the union of what it holds.
                assert_eq!((n.lo(), n.hi()), union, "leaf {i}");
                covered += n.count();
            } else {
                let (a, b) = (&bvh.nodes[i + 1], &bvh.nodes[n.offset() as usize]);
                assert_eq!((n.lo(), n.hi()), (a.lo().min(b.lo()), a.hi().max(b.hi())), "node {i}");
                stack.extend([i + 1, n.offset() as usize]);
            }
        }
        assert_eq!(covered as usize, input.len());
        // The build's own tally is the statistics pass's answer.
        let (tally, pass) = (bvh.unit_stats, bvh.stats(|_| 1.0));
        assert_eq!((tally.nodes, tally.leaves, tally.max_depth, tally.primitives), (pass.nodes, pass.leaves, pass.max_depth, pass.primitives));
        assert!((tally.sah_cost - pass.sah_cost).abs() <= 1e-6 * pass.sah_cost, "{} vs {}", tally.sah_cost, pass.sah_cost);
    }
}
