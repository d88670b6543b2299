//! An 8-wide BVH for traversal, collapsed from the binary SAH hierarchy of `bvh.rs`.
//!
//! Collapse: which binary subtrees become a wide node's (at most eight) children, and which
//! of them are leaves (a primitive range in leaf order), is the SAH-optimal plan of
//! `collapse.rs`. Nodes are written depth first, so a node's subtree follows it.
//! Large subtrees are collapsed in parallel, each into arrays of its own appended after
//! (indices shifted), which writes the same nodes as one pass.
//! Eight children per node make the tree about two thirds as deep as a 4-wide one: fewer
//! dependent node loads (cache misses) per ray, which is what incoherent rays wait on.
//!
//! Layout: 256 bytes (four cache lines), the eight child boxes stored by plane,
//! [lo_x, hi_x, lo_y, hi_y, lo_z, hi_z] × 8 lanes, so one slab test covers all eight
//! children (one AVX2 register a plane, or two SSE halves): per axis t = (plane − o)·(1/d),
//! the near plane chosen by the sign of d; t_near = max(0, t_x, t_y, t_z), t_far =
//! min(t_max, t'_x, t'_y, t'_z) with the far planes scaled by 1 + 2γ₄ (pbrt-v4's
//! conservative slab test, one rounding more), hit iff t_near ≤ t_far.
//! NaN lanes (origin on a slab plane of a zero direction component) are dropped by the
//! operand order of max/min (`max(NaN, acc) = acc`, SSE and AVX alike), leaving that slab
//! unconstrained. Unused child slots hold the empty box [+∞, −∞], which no ray meets.
//!
//! Traversal: the children a ray meets (nodes and leaves alike) are visited nearest first
//! by t_near: the nearest is taken at once, the others pushed far to near with their
//! t_near (their nodes prefetched), and a popped entry whose t_near is beyond the current
//! t_max is skipped; leaf children met have their data (`leaves`) prefetched too. Occlusion (any hit, fixed t_max) skips the sorting: the first child
//! met is taken, the rest pushed in slot order. A traversal is a `Walk` advanced a step
//! (one node or leaf) at a time; `traverse2` advances two rays' walks alternately, so the
//! processor overlaps their dependent loads and mispredicted branches (8–24 % more rays/s
//! than one after the other, measured). The lane type `L` picks the instruction set: `Lanes2x4` everywhere,
//! `Avx8` only inside functions compiled for AVX2 after runtime detection (see `accel.rs`).

use glam::Vec4;
use rayon::prelude::*;

use super::bounds::Bounds3;
use super::bvh::Bvh;
use super::collapse::Plan;
use super::huge_pages;
use super::ray::{gamma, PreparedRay};

/// Children per node.
const W: usize = 8;

/// Eight child boxes by plane, the children's indices and leaf sizes.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Node8 {
    pub(crate) planes: [[f32; W]; 6],
    /// Interior child: node index. Leaf child: first primitive (leaf order).
    pub(crate) child: [u32; W],
    /// 0: interior child (or an unused slot); > 0: leaf with this many primitives.
    pub(crate) count: [u32; W],
}

const _: () = assert!(std::mem::size_of::<Node8>() == 256);

impl Node8 {
    #[cfg(test)]
    /// Whether slot s holds a child (unused slots hold the empty box).
    pub fn child_used(&self, s: usize) -> bool {
        self.planes[0][s] <= self.planes[1][s]
    }
    #[cfg(test)]
    /// Primitives of the leaf in slot s (0: an interior child).
    pub fn leaf_count(&self, s: usize) -> u32 {
        self.count[s]
    }
    #[cfg(test)]
    /// Node index (interior) or first group / primitive (leaf) of slot s.
    pub fn child_index(&self, s: usize) -> usize {
        self.child[s] as usize
    }
    #[cfg(test)]
    /// The box of slot s.
    pub fn child_bounds(&self, s: usize) -> Bounds3 {
        let p = &self.planes;
        Bounds3 { min: glam::Vec3::new(p[0][s], p[2][s], p[4][s]), max: glam::Vec3::new(p[1][s], p[3][s], p[5][s]) }
    }
    const EMPTY: Node8 = Node8 {
        planes: [[f32::INFINITY; W], [f32::NEG_INFINITY; W], [f32::INFINITY; W], [f32::NEG_INFINITY; W], [f32::INFINITY; W], [f32::NEG_INFINITY; W]],
        child: [0; W],
        count: [0; W],
    };
}

/// Eight f32 lanes: the operations of the slab test.
pub(crate) trait Lanes8: Copy {
    fn splat(x: f32) -> Self;
    fn load(a: &[f32; W]) -> Self;
    fn sub(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    /// Lane-wise max; where `self` is NaN the result is `b`.
    fn max(self, b: Self) -> Self;
    /// Lane-wise min; where `self` is NaN the result is `b`.
    fn min(self, b: Self) -> Self;
    /// Bit i set iff lane i of self ≤ b (false for NaN).
    fn le_mask(self, b: Self) -> u32;
    fn to_array(self) -> [f32; W];
}

/// Portable lanes: two 4-lane glam vectors (SSE2 on x86-64).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lanes2x4(Vec4, Vec4);

impl Lanes8 for Lanes2x4 {
    #[inline(always)]
    fn splat(x: f32) -> Self {
        Lanes2x4(Vec4::splat(x), Vec4::splat(x))
    }
    #[inline(always)]
    fn load(a: &[f32; W]) -> Self {
        Lanes2x4(Vec4::new(a[0], a[1], a[2], a[3]), Vec4::new(a[4], a[5], a[6], a[7]))
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        Lanes2x4(self.0 - b.0, self.1 - b.1)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        Lanes2x4(self.0 * b.0, self.1 * b.1)
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        Lanes2x4(self.0.max(b.0), self.1.max(b.1))
    }
    #[inline(always)]
    fn min(self, b: Self) -> Self {
        Lanes2x4(self.0.min(b.0), self.1.min(b.1))
    }
    #[inline(always)]
    fn le_mask(self, b: Self) -> u32 {
        self.0.cmple(b.0).bitmask() | self.1.cmple(b.1).bitmask() << 4
    }
    #[inline(always)]
    fn to_array(self) -> [f32; W] {
        let (a, b) = (self.0.to_array(), self.1.to_array());
        [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::Avx8;

#[cfg(target_arch = "x86_64")]
mod avx {
    use std::arch::x86_64::*;

    use super::{Lanes8, W};

    /// One AVX register. Only to be used inside functions compiled with
    /// `#[target_feature(enable = "avx2")]`, called after `has_avx2()` said yes: the
    /// methods are inlined there (and only there are the intrinsics valid).
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct Avx8(__m256);

    // SAFETY (all methods): AVX is available wherever an Avx8 is used (see the type).
    impl Lanes8 for Avx8 {
        #[inline(always)]
        fn splat(x: f32) -> Self {
            Avx8(unsafe { _mm256_set1_ps(x) })
        }
        #[inline(always)]
        fn load(a: &[f32; W]) -> Self {
            Avx8(unsafe { _mm256_loadu_ps(a.as_ptr()) })
        }
        #[inline(always)]
        fn sub(self, b: Self) -> Self {
            Avx8(unsafe { _mm256_sub_ps(self.0, b.0) })
        }
        #[inline(always)]
        fn mul(self, b: Self) -> Self {
            Avx8(unsafe { _mm256_mul_ps(self.0, b.0) })
        }
        #[inline(always)]
        fn max(self, b: Self) -> Self {
            // vmaxps returns the second operand where either is NaN.
            Avx8(unsafe { _mm256_max_ps(self.0, b.0) })
        }
        #[inline(always)]
        fn min(self, b: Self) -> Self {
            Avx8(unsafe { _mm256_min_ps(self.0, b.0) })
        }
        #[inline(always)]
        fn le_mask(self, b: Self) -> u32 {
            unsafe { _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, b.0)) as u32 }
        }
        #[inline(always)]
        fn to_array(self) -> [f32; W] {
            let mut a = [0.0; W];
            unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) };
            a
        }
    }
}

/// Whether this CPU runs the AVX2 traversal: checked once, then cached. Setting the
/// environment variable MONTELUX_NO_AVX2 (to anything) forces the portable lanes, to
/// compare the two.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn has_avx2() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    // 0: not checked yet, 1: no, 2: yes.
    static STATE: AtomicU8 = AtomicU8::new(0);
    match STATE.load(Ordering::Relaxed) {
        0 => {
            let yes = detect_avx2() && std::env::var_os("MONTELUX_NO_AVX2").is_none();
            STATE.store(1 + yes as u8, Ordering::Relaxed);
            yes
        }
        s => s == 2,
    }
}

#[cfg(target_arch = "x86_64")]
fn detect_avx2() -> bool {
    std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") && std::is_x86_feature_detected!("bmi1")
}

/// Entries of the traversal stack: the binary build bounds the depth below 80, and each
/// wide node leaves at most 7 behind.
pub(crate) const STACK: usize = 576;

/// The collapsed hierarchy: wide nodes, `order[k]` = id of the k-th primitive in leaf
/// order (the binary hierarchy's), and the root box.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh8 {
    pub nodes: Vec<Node8>,
    pub order: Vec<u32>,
    pub bounds: Bounds3,
}

impl Bvh8 {
    /// Collapse `bin`. With `lanes` > 1 the primitives are regrouped for SIMD tests: each
    /// leaf starts a new group of `lanes` slots (`order` padded with `u32::MAX`), and a
    /// leaf child stores its first group; slot k of group g is `order[lanes·g + k]`.
    /// Leaves hold at most `max_leaf` primitives, tested `block` at a time (the binary
    /// build's parameters).
    pub fn from_binary(bin: &Bvh, lanes: usize, max_leaf: usize, block: usize) -> Bvh8 {
        Self::collapse(bin, lanes, max_leaf, block, PAR_COLLAPSE)
    }

    fn collapse(bin: &Bvh, lanes: usize, max_leaf: usize, block: usize, par_len: usize) -> Bvh8 {
        let plan = Plan::new(bin, max_leaf, block);
        let mut c = Collapse::with_room(bin, &plan, lanes.max(1), par_len, bin.nodes.len(), bin.order.len());
        if !bin.nodes.is_empty() {
            c.emit(0, bin.nodes.len());
        }
        let (mut nodes, order) = (c.nodes, c.order);
        nodes.shrink_to_fit();
        let bounds = bin.bounds();
        let order = if lanes > 1 { order } else { bin.order.clone() };
        Bvh8 { nodes, order, bounds }
    }

    /// Memory held: nodes and the leaf order.
    pub fn bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node8>() + self.order.len() * 4
    }

    /// Visit the leaves the ray reaches, near first (`NEAREST_FIRST`; else in slot order,
    /// for any-hit queries), pruned by `t_max` (which `leaf` may shrink).
    /// `leaf(first, count, t_max)` returns true to stop. Returns whether stopped.
    #[inline(always)]
    pub fn traverse<L: Lanes8, const NEAREST_FIRST: bool, T, F: FnMut(usize, usize, &mut f32) -> bool>(
        &self,
        r: &PreparedRay,
        t_max: &mut f32,
        leaves: &[T],
        mut leaf: F,
    ) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut w = Walk::<L>::new(r);
        loop {
            match w.step::<NEAREST_FIRST, _, _>(&self.nodes, t_max, leaves, &mut leaf) {
                Step::Going => {}
                Step::Done => return false,
                Step::Stopped => return true,
            }
        }
    }

    /// `traverse` (nearest first, never stopped) of two rays at once, their steps
    /// interleaved so that the processor overlaps the two chains of dependent node loads
    /// and branches. `leaf(ray, first, count, t_max)`, ray 0 or 1.
    #[inline(always)]
    pub fn traverse2<L: Lanes8, T, F: FnMut(usize, usize, usize, &mut f32)>(&self, r: [&PreparedRay; 2], t_max: [&mut f32; 2], leaves: &[T], mut leaf: F) {
        if self.nodes.is_empty() {
            return;
        }
        let [t0, t1] = t_max;
        let (mut a, mut b) = (Walk::<L>::new(r[0]), Walk::<L>::new(r[1]));
        macro_rules! step {
            ($w:expr, $t:expr, $k:expr) => {
                $w.step::<true, _, _>(&self.nodes, $t, leaves, &mut |first, count, t: &mut f32| {
                    leaf($k, first, count, t);
                    false
                })
            };
        }
        loop {
            let (sa, sb) = (step!(a, t0, 0), step!(b, t1, 1));
            match (sa, sb) {
                (Step::Going, Step::Going) => {}
                (Step::Going, _) => {
                    while step!(a, t0, 0) == Step::Going {}
                    return;
                }
                (_, Step::Going) => {
                    while step!(b, t1, 1) == Step::Going {}
                    return;
                }
                _ => return,
            }
        }
    }
}

/// What a step of a walk left to do.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Step {
    Going,
    /// No entries left.
    Done,
    /// The leaf visitor asked to stop.
    Stopped,
}

/// One ray's traversal: its slab-test constants, the stack, the entry visited next.
struct Walk<L: Lanes8> {
    o: [L; 3],
    inv: [L; 3],
    inv_far: [L; 3],
    near: [usize; 3],
    far: [usize; 3],
    stack: [std::mem::MaybeUninit<Entry>; STACK],
    sp: usize,
    cur: Entry,
}

impl<L: Lanes8> Walk<L> {
    #[inline(always)]
    fn new(r: &PreparedRay) -> Self {
        // The far planes' margin: 1 + 2γ₄ covers the rounding of inv·scale as well.
        let c = 1.0 + 2.0 * gamma(4);
        Walk {
            o: [L::splat(r.o.x), L::splat(r.o.y), L::splat(r.o.z)],
            inv: [L::splat(r.inv.x), L::splat(r.inv.y), L::splat(r.inv.z)],
            inv_far: [L::splat(r.inv.x * c), L::splat(r.inv.y * c), L::splat(r.inv.z * c)],
            near: [r.neg[0] as usize, 2 + r.neg[1] as usize, 4 + r.neg[2] as usize],
            far: [1 - r.neg[0] as usize, 3 - r.neg[1] as usize, 5 - r.neg[2] as usize],
            // Uninitialised: zeroing 7 KiB per call costs more than a small mesh's traversal.
            stack: [std::mem::MaybeUninit::<Entry>::uninit(); STACK],
            sp: 0,
            cur: Entry { child: 0, count: 0, t: 0.0 },
        }
    }

    /// Visit the current entry (a leaf: call `leaf`; a node: test its children, push the
    /// ones met), then choose the next.
    #[inline(always)]
    fn step<const NEAREST_FIRST: bool, T, F: FnMut(usize, usize, &mut f32) -> bool>(
        &mut self,
        nodes: &[Node8],
        t_max: &mut f32,
        leaves: &[T],
        leaf: &mut F,
    ) -> Step {
        let cur = self.cur;
        if cur.count > 0 {
            if leaf(cur.child as usize, cur.count as usize, t_max) {
                return Step::Stopped;
            }
        } else {
            let n = &nodes[cur.child as usize];
            let p = &n.planes;
            let (o, inv, inv_far, near, far) = (&self.o, &self.inv, &self.inv_far, &self.near, &self.far);
            let tx = L::load(&p[near[0]]).sub(o[0]).mul(inv[0]);
            let ty = L::load(&p[near[1]]).sub(o[1]).mul(inv[1]);
            let tz = L::load(&p[near[2]]).sub(o[2]).mul(inv[2]);
            let t_near = tz.max(ty.max(tx.max(L::splat(0.0))));
            let fx = L::load(&p[far[0]]).sub(o[0]).mul(inv_far[0]);
            let fy = L::load(&p[far[1]]).sub(o[1]).mul(inv_far[1]);
            let fz = L::load(&p[far[2]]).sub(o[2]).mul(inv_far[2]);
            let t_far = fz.min(fy.min(fx.min(L::splat(*t_max))));
            let mut mask = t_near.le_mask(t_far);
            if mask != 0 {
                let tn = t_near.to_array();
                let entry = |slot: usize| Entry { child: n.child[slot], count: n.count[slot], t: tn[slot] };
                let first = entry(mask.trailing_zeros() as usize);
                mask &= mask - 1;
                if mask == 0 {
                    if first.count > 0 {
                        prefetch_leaf(leaves, first.child);
                    }
                    self.cur = first;
                    return Step::Going;
                }
                let stack = &mut self.stack;
                if !NEAREST_FIRST {
                    // Any hit: the first now, the others pushed as they come.
                    while mask != 0 {
                        let e = entry(mask.trailing_zeros() as usize);
                        if e.count == 0 {
                            prefetch(&nodes[e.child as usize]);
                        } else {
                            prefetch_leaf(leaves, e.child);
                        }
                        stack[self.sp] = std::mem::MaybeUninit::new(e);
                        self.sp += 1;
                        mask &= mask - 1;
                    }
                    self.cur = first;
                    return Step::Going;
                }
                // Several children: push all, far ones deepest (insertion sort of at
                // most eight), then pop the nearest. Nodes pushed are prefetched.
                let base = self.sp;
                let mut sp = self.sp;
                let mut push = |e: Entry, sp: &mut usize| {
                    if e.count == 0 {
                        prefetch(&nodes[e.child as usize]);
                    } else {
                        prefetch_leaf(leaves, e.child);
                    }
                    let mut j = *sp;
                    // SAFETY: entries base..sp were written just above.
                    while j > base && unsafe { stack[j - 1].assume_init() }.t < e.t {
                        stack[j] = stack[j - 1];
                        j -= 1;
                    }
                    // The build bounds the depth, so sp stays below STACK.
                    stack[j] = std::mem::MaybeUninit::new(e);
                    *sp += 1;
                };
                push(first, &mut sp);
                while mask != 0 {
                    push(entry(mask.trailing_zeros() as usize), &mut sp);
                    mask &= mask - 1;
                }
                sp -= 1;
                self.sp = sp;
                // SAFETY: just written.
                self.cur = unsafe { stack[sp].assume_init() };
                return Step::Going;
            }
        }
        loop {
            if self.sp == 0 {
                return Step::Done;
            }
            self.sp -= 1;
            // SAFETY: entries below sp were all written by the pushes above.
            let e = unsafe { self.stack[self.sp].assume_init() };
            if e.t <= *t_max {
                self.cur = e;
                return Step::Going;
            }
        }
    }
}

/// Start loading a node that is likely visited later (its four cache lines).
#[inline(always)]
fn prefetch(n: &Node8) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let p = (n as *const Node8).cast::<i8>();
        // SAFETY: prefetching is a hint; all addresses lie inside the node.
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(p);
            _mm_prefetch::<_MM_HINT_T0>(p.add(64));
            _mm_prefetch::<_MM_HINT_T0>(p.add(128));
            _mm_prefetch::<_MM_HINT_T0>(p.add(192));
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = n;
}

/// Start loading the data of leaf child `child` (`leaves[child]`, if there is one: the
/// first triangle group of a mesh's leaf), which is likely tested soon.
#[inline(always)]
fn prefetch_leaf<T>(leaves: &[T], child: u32) {
    #[cfg(target_arch = "x86_64")]
    if let (Some(data), true) = (leaves.get(child as usize), std::mem::size_of::<T>() > 0) {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let (p, size) = ((data as *const T).cast::<i8>(), std::mem::size_of::<T>());
        // SAFETY: prefetching is a hint; all addresses lie inside `data`.
        unsafe {
            let mut off = 0;
            while off < size {
                _mm_prefetch::<_MM_HINT_T0>(p.add(off));
                off += 64;
            }
            _mm_prefetch::<_MM_HINT_T0>(p.add(size - 1));
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (leaves, child);
}

/// A child to visit: node index (count 0) or leaf range, and where the ray enters it.
#[derive(Clone, Copy, Debug)]
struct Entry {
    child: u32,
    count: u32,
    t: f32,
}

/// Subtrees of at least this many binary nodes are collapsed on their own (in parallel
/// with their siblings) and spliced in.
const PAR_COLLAPSE: usize = 1 << 15;

/// The state of a collapse: the wide nodes written so far and (in groups) the order.
/// Indices are local to these arrays; `splice` appends a separately collapsed subtree.
struct Collapse<'a> {
    bin: &'a Bvh,
    plan: &'a Plan,
    lanes: usize,
    /// `PAR_COLLAPSE` (usize::MAX: all in one, for tests).
    par_len: usize,
    nodes: Vec<Node8>,
    order: Vec<u32>,
}

impl<'a> Collapse<'a> {
    /// A collapse with room for a subtree of `len` binary nodes and `prims` primitives: about
    /// len/4 wide nodes and, grouped, the primitives and the padding of at most (len + 1)/2
    /// leaves.
    fn with_room(bin: &'a Bvh, plan: &'a Plan, lanes: usize, par_len: usize, len: usize, prims: usize) -> Collapse<'a> {
        let order = if lanes > 1 { prims + (lanes - 1) * len.div_ceil(2) } else { 0 };
        Collapse { bin, plan, lanes, par_len, nodes: huge_pages::vec_with_capacity(len / 4 + 1), order: huge_pages::vec_with_capacity(order) }
    }

    /// Write the wide node for binary node `b`, whose subtree has `len` binary nodes (and
    /// its subtree); returns its index.
    fn emit(&mut self, b: usize, len: usize) -> u32 {
        let idx = self.nodes.len();
        self.nodes.push(Node8::EMPTY);
        let nodes = &self.bin.nodes;
        // Children (binary node, subtree length), as planned.
        let mut kids = [(0usize, 0usize); W];
        let k = self.plan.children(self.bin, b, len, &mut kids);
        // Large interior children: collapsed at once, each on its own.
        let (bin, plan, lanes, par_len) = (self.bin, self.plan, self.lanes, self.par_len);
        let mut large: Vec<(usize, Collapse)> = Vec::new();
        if len >= par_len {
            large = kids[..k]
                .iter()
                .enumerate()
                .filter(|&(_, &(c, len))| !plan.is_leaf(c) && len >= par_len)
                .map(|(slot, &(c, len))| (slot, Collapse::with_room(bin, plan, lanes, par_len, len, plan.range(c).1 as usize)))
                .collect();
            large.par_iter_mut().for_each(|(slot, sub)| {
                sub.emit(kids[*slot].0, kids[*slot].1);
            });
        }
        let mut large = large.into_iter().peekable();
        let mut node = Node8::EMPTY;
        for (slot, &(c, len)) in kids[..k].iter().enumerate() {
            let (lo, hi) = (nodes[c].lo(), nodes[c].hi());
            for axis in 0..3 {
                node.planes[2 * axis][slot] = lo[axis];
                node.planes[2 * axis + 1][slot] = hi[axis];
            }
            if !self.plan.is_leaf(c) {
                node.child[slot] = match large.next_if(|(s, _)| *s == slot) {
                    Some((_, sub)) => self.splice(sub),
                    None => self.emit(c, len),
                };
                continue;
            }
            let (first, count) = self.plan.range(c);
            node.count[slot] = count;
            node.child[slot] = if self.lanes > 1 {
                let group = (self.order.len() / self.lanes) as u32;
                self.order.extend_from_slice(&self.bin.order[first as usize..(first + count) as usize]);
                let padded = self.order.len().next_multiple_of(self.lanes);
                self.order.resize(padded, u32::MAX);
                group
            } else {
                first
            };
        }
        self.nodes[idx] = node;
        idx as u32
    }

    /// Append a subtree collapsed on its own, shifting its node indices (interior children:
    /// count 0 and a nonzero local index, as its root is nobody's child there) and groups;
    /// the result is what `emit` would have written. Returns the index of its root.
    fn splice(&mut self, sub: Collapse) -> u32 {
        let base = self.nodes.len() as u32;
        let group_base = (self.order.len() / self.lanes) as u32;
        let grouped = self.lanes > 1;
        self.nodes.extend(sub.nodes.into_iter().map(|mut n| {
            for (child, &count) in n.child.iter_mut().zip(&n.count) {
                if count == 0 && *child != 0 {
                    *child += base;
                } else if count > 0 && grouped {
                    *child += group_base;
                }
            }
            n
        }));
        self.order.extend_from_slice(&sub.order);
        base
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::bvh::BuildPrim;
    use glam::Vec3A;

    /// Collapsing large subtrees on their own and splicing them in writes the same
    /// hierarchy as one depth-first pass.
    #[test]
    fn geometry_bvh8_parallel_collapse_matches_serial() {
        let prims: Vec<BuildPrim> = (0..60_000u32)
            .map(|i| {
                let c = Vec3A::new((i % 37) as f32, (i % 101) as f32 * 0.3, (i as f32).sqrt());
                BuildPrim::new(c, c + Vec3A::splat(0.5 + (i % 7) as f32 * 0.1), i)
            })
            .collect();
        let bin = Bvh::build(prims, 8, 4);
        for lanes in [1, 4] {
            let (a, b) = (Bvh8::collapse(&bin, lanes, 8, 4, 64), Bvh8::collapse(&bin, lanes, 8, 4, usize::MAX));
            assert_eq!(a.order, b.order);
            assert_eq!(a.nodes.len(), b.nodes.len());
            for (x, y) in a.nodes.iter().zip(&b.nodes) {
                assert_eq!((x.child, x.count), (y.child, y.count));
                assert_eq!(x.planes.map(|p| p.map(f32::to_bits)), y.planes.map(|p| p.map(f32::to_bits)));
            }
        }
    }
}
