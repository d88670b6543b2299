//! A 4-wide BVH for traversal, collapsed from the binary SAH hierarchy of `bvh.rs`.
//!
//! Collapse: a wide node takes the two children of a binary node and, while it has fewer
//! than four, replaces the interior child of largest surface area by its two children
//! (the one a ray is most likely to enter). Leaves stay the binary leaves (primitive
//! ranges in leaf order). Nodes are written depth first, so a node's subtree follows it.
//!
//! Layout: 128 bytes (two cache lines), the four child boxes stored by plane,
//! [lo_x, hi_x, lo_y, hi_y, lo_z, hi_z] × 4 lanes, so one slab test covers all four
//! children in SIMD: per axis t = (plane − o)·(1/d), the near plane chosen by the sign
//! of d; t_near = max(0, t_x, t_y, t_z), t_far = min(t_max, t'_x, t'_y, t'_z) with the far
//! planes scaled by 1 + 2γ₄ (pbrt-v4's conservative slab test, one rounding more), hit iff t_near ≤ t_far.
//! NaN lanes (origin on a slab plane of a zero direction component) are dropped by the
//! operand order of SSE max/min (`max(NaN, acc) = acc`), leaving that slab unconstrained.
//! Unused child slots hold the empty box [+∞, −∞], which no ray meets.
//!
//! Traversal: the children a ray meets (nodes and leaves alike) are visited nearest first
//! by t_near: the nearest is taken at once, the others pushed far to near with their
//! t_near, and a popped entry whose t_near is beyond the current t_max is skipped.

use glam::Vec4;

use super::bounds::Bounds3;
use super::bvh::Bvh;
use super::ray::{gamma, PreparedRay};

/// Four child boxes by plane, the children's indices and leaf sizes.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Node4 {
    planes: [Vec4; 6],
    /// Interior child: node index. Leaf child: first primitive (leaf order).
    child: [u32; 4],
    /// 0: interior child (or an unused slot); > 0: leaf with this many primitives.
    count: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<Node4>() == 128);

impl Node4 {
    const EMPTY: Node4 = Node4 {
        planes: [Vec4::INFINITY, Vec4::NEG_INFINITY, Vec4::INFINITY, Vec4::NEG_INFINITY, Vec4::INFINITY, Vec4::NEG_INFINITY],
        child: [0; 4],
        count: [0; 4],
    };
}

/// Entries of the traversal stack: the binary build bounds the depth below 80, and each
/// wide node leaves at most 3 behind.
const STACK: usize = 256;

/// The collapsed hierarchy: wide nodes, `order[k]` = id of the k-th primitive in leaf
/// order (the binary hierarchy's), and the root box.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh4 {
    pub nodes: Vec<Node4>,
    pub order: Vec<u32>,
    pub bounds: Bounds3,
}

impl Bvh4 {
    /// Collapse `bin`. With `lanes` > 1 the primitives are regrouped for SIMD tests: each
    /// leaf starts a new group of `lanes` slots (`order` padded with `u32::MAX`), and a
    /// leaf child stores its first group; slot k of group g is `order[lanes·g + k]`.
    pub fn from_binary(bin: Bvh, lanes: usize) -> Bvh4 {
        let mut c = Collapse { bin: &bin, lanes: lanes.max(1), nodes: Vec::with_capacity(bin.nodes.len() / 2 + 1), order: Vec::new() };
        if !bin.nodes.is_empty() {
            c.emit(0);
        }
        let (mut nodes, order) = (c.nodes, c.order);
        nodes.shrink_to_fit();
        let bounds = bin.bounds();
        let order = if lanes > 1 { order } else { bin.order };
        Bvh4 { nodes, order, bounds }
    }

    /// Memory held: nodes and the leaf order.
    pub fn bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node4>() + self.order.len() * 4
    }

    /// Visit the leaves the ray reaches, near first, pruned by `t_max` (which `leaf` may
    /// shrink). `leaf(first, count, t_max)` returns true to stop. Returns whether stopped.
    #[inline(always)]
    pub fn traverse<F: FnMut(usize, usize, &mut f32) -> bool>(&self, r: &PreparedRay, t_max: &mut f32, mut leaf: F) -> bool {
        let nodes = &self.nodes[..];
        if nodes.is_empty() {
            return false;
        }
        let o = [Vec4::splat(r.o.x), Vec4::splat(r.o.y), Vec4::splat(r.o.z)];
        let inv = [Vec4::splat(r.inv.x), Vec4::splat(r.inv.y), Vec4::splat(r.inv.z)];
        // The far planes' margin: 1 + 2γ₄ covers the rounding of inv·scale as well.
        let inv_far = inv.map(|v| v * (1.0 + 2.0 * gamma(4)));
        let near = [r.neg[0] as usize, 2 + r.neg[1] as usize, 4 + r.neg[2] as usize];
        let far = [1 - r.neg[0] as usize, 3 - r.neg[1] as usize, 5 - r.neg[2] as usize];
        // Uninitialised: zeroing 3 KiB per call costs more than a small mesh's traversal.
        let mut stack = [std::mem::MaybeUninit::<Entry>::uninit(); STACK];
        let mut sp = 0usize;
        let mut cur = Entry { child: 0, count: 0, t: 0.0 };
        loop {
            if cur.count > 0 {
                if leaf(cur.child as usize, cur.count as usize, t_max) {
                    return true;
                }
            } else {
                let n = &nodes[cur.child as usize];
                let p = &n.planes;
                let tx = (p[near[0]] - o[0]) * inv[0];
                let ty = (p[near[1]] - o[1]) * inv[1];
                let tz = (p[near[2]] - o[2]) * inv[2];
                let t_near = tz.max(ty.max(tx.max(Vec4::ZERO)));
                let fx = (p[far[0]] - o[0]) * inv_far[0];
                let fy = (p[far[1]] - o[1]) * inv_far[1];
                let fz = (p[far[2]] - o[2]) * inv_far[2];
                let t_far = fz.min(fy.min(fx.min(Vec4::splat(*t_max))));
                let mut mask = t_near.cmple(t_far).bitmask();
                if mask != 0 {
                    let tn = t_near.to_array();
                    let entry = |slot: usize| Entry { child: n.child[slot], count: n.count[slot], t: tn[slot] };
                    let first = entry(mask.trailing_zeros() as usize);
                    mask &= mask - 1;
                    if mask == 0 {
                        cur = first;
                        continue;
                    }
                    // Several children: push all but the nearest, far ones deepest
                    // (insertion sort of at most four, nearest last).
                    let base = sp;
                    let mut push = |e: Entry, sp: &mut usize| {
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
                    // SAFETY: just written.
                    cur = unsafe { stack[sp].assume_init() };
                    continue;
                }
            }
            loop {
                if sp == 0 {
                    return false;
                }
                sp -= 1;
                // SAFETY: entries below sp were all written by the pushes above.
                let e = unsafe { stack[sp].assume_init() };
                if e.t <= *t_max {
                    cur = e;
                    break;
                }
            }
        }
    }
}

/// A child to visit: node index (count 0) or leaf range, and where the ray enters it.
#[derive(Clone, Copy, Debug)]
struct Entry {
    child: u32,
    count: u32,
    t: f32,
}

/// The state of a collapse: the wide nodes written so far and (in groups) the order.
struct Collapse<'a> {
    bin: &'a Bvh,
    lanes: usize,
    nodes: Vec<Node4>,
    order: Vec<u32>,
}

impl Collapse<'_> {
    /// Write the wide node for binary node `b` (and its subtree); returns its index.
    fn emit(&mut self, b: usize) -> u32 {
        let idx = self.nodes.len();
        self.nodes.push(Node4::EMPTY);
        let nodes = &self.bin.nodes;
        let mut kids = [0usize; 4];
        let mut k = if nodes[b].count() > 0 {
            kids[0] = b;
            1
        } else {
            kids[0] = b + 1;
            kids[1] = nodes[b].offset() as usize;
            2
        };
        while k < 4 {
            let widest = (0..k)
                .filter(|&j| nodes[kids[j]].count() == 0)
                .max_by(|&x, &y| nodes[kids[x]].bounds().surface_area().total_cmp(&nodes[kids[y]].bounds().surface_area()));
            let Some(j) = widest else { break };
            let c = kids[j];
            kids[j] = c + 1;
            kids[k] = nodes[c].offset() as usize;
            k += 1;
        }
        let mut node = Node4::EMPTY;
        for (slot, &c) in kids[..k].iter().enumerate() {
            let (lo, hi) = (nodes[c].lo(), nodes[c].hi());
            for axis in 0..3 {
                node.planes[2 * axis][slot] = lo[axis];
                node.planes[2 * axis + 1][slot] = hi[axis];
            }
            let count = nodes[c].count();
            if count == 0 {
                node.child[slot] = self.emit(c);
                continue;
            }
            node.count[slot] = count;
            let first = nodes[c].offset();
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
}
