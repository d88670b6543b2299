//! Which binary nodes become the 8-wide nodes and leaves: the SAH-optimal collapse of
//! Ylitie, Karras & Laine (2017), by dynamic programming over the binary tree.
//!
//! For a binary node n with surface area A(n), subtree primitive count P(n) and children
//! l, r, C(n, i) is the least SAH cost (in units of the root's area) of representing n's
//! subtree by at most i sub-roots, each a leaf or a wide node:
//!   C(n, 1) = min(C_leaf(n), C_node(n)),
//!   C(n, i) = min(C(n, i − 1), D(n, i))                       for i = 2..8,
//!   D(n, i) = min_{k = 1..i−1} C(l, k) + C(r, i − k)           (split the slots),
//!   C_node(n) = A(n)·c_node + D(n, 8)                          (a wide node of ≤ 8 children),
//!   C_leaf(n) = A(n)·c_prim·⌈P(n)/block⌉ if P(n) ≤ max_leaf, else ∞,
//! and a binary leaf has C(n, i) = C_leaf(n). Binary nodes are stored depth first, so
//! children follow their parents and one backward pass computes every C. Unlike the
//! greedy collapse (open the largest child until eight), this fills nodes where it pays
//! and merges small sibling leaves into one leaf (their primitives are contiguous in
//! leaf order), so traversal visits fewer, fuller nodes.

use rayon::prelude::*;

use super::bvh::Bvh;
use super::huge_pages;

/// Children per wide node.
pub(crate) const W: usize = 8;

/// Cost of one wide node's box test, and of one primitive test (a group of `block`).
const C_NODE: f32 = 1.0;
const C_PRIM: f32 = 1.0;

const LEAF: u8 = 0xFF;
const NODE: u8 = 0xFE;
const FEWER: u8 = 0xFD;

/// Subtrees of at least this many binary nodes are planned in parallel with their sibling.
const PAR_PLAN: usize = 1 << 14;

/// The programme's values and decisions for one binary node.
#[derive(Clone, Copy, Debug)]
struct Entry {
    /// cost[i − 1] = C(n, i).
    cost: [f32; W],
    /// choice[i − 1] for C(n, i): LEAF / NODE (i = 1), FEWER (C(n, i − 1) is as good),
    /// or k: k slots to the first child and i − k to the second.
    choice: [u8; W],
    /// The split of D(n, 8), for the wide node made of n.
    node_split: u8,
    /// First primitive (leaf order) and count of the subtree.
    first: u32,
    count: u32,
}

/// The decisions of the dynamic programme, per binary node.
pub(crate) struct Plan {
    entries: Vec<Entry>,
    /// C_node(root): the SAH cost of the wide tree (the root is a wide node whatever it
    /// holds; 0 for a leaf root). Read by the tests.
    #[cfg_attr(not(test), allow(dead_code))]
    pub cost: f32,
}

/// What the programme needs to know of the tree.
struct Ctx<'a> {
    bin: &'a Bvh,
    root_area: f32,
    max_leaf: usize,
    block: u32,
}

impl Ctx<'_> {
    fn area(&self, i: usize) -> f32 {
        self.bin.nodes[i].bounds().surface_area() / self.root_area
    }

    /// Fill `e` (the entries of the subtree of binary node `base`, in order), large
    /// subtrees' two halves at once.
    fn fill(&self, e: &mut [Entry], base: usize) {
        let node = &self.bin.nodes[base];
        if node.count() > 0 || e.len() < PAR_PLAN {
            for i in (0..e.len()).rev() {
                let (head, tail) = e.split_at_mut(i + 1);
                self.entry(base + i, &mut head[i], tail, base + i + 1);
            }
            return;
        }
        let r = node.offset() as usize;
        let (head, rest) = e.split_at_mut(1);
        let (left, right) = rest.split_at_mut(r - base - 1);
        rayon::join(|| self.fill(left, base + 1), || self.fill(right, r));
        self.entry(base, &mut head[0], rest, base + 1);
    }

    /// The entry of binary node i, from its children's (in `after`, which starts with
    /// node `start`).
    #[inline]
    fn entry(&self, i: usize, out: &mut Entry, after: &[Entry], start: usize) {
        let node = &self.bin.nodes[i];
        let area = self.area(i);
        let groups = |p: u32| p.div_ceil(self.block) as f32;
        if node.count() > 0 {
            // A binary leaf stays a leaf, whatever its size.
            let c = area * C_PRIM * groups(node.count());
            let mut choice = [FEWER; W];
            choice[0] = LEAF;
            *out = Entry { cost: [c; W], choice, node_split: 0, first: node.offset(), count: node.count() };
            return;
        }
        let (l, r) = (&after[i + 1 - start], &after[node.offset() as usize - start]);
        let count = l.count + r.count;
        // D(n, j) for j = 2..8, with the split that attains it (the first of equals;
        // selects, not branches: which split wins is unpredictable).
        let mut d = [(f32::INFINITY, 0u8); W + 1];
        for (j, dj) in d.iter_mut().enumerate().skip(2) {
            let (mut best, mut arg) = (f32::INFINITY, 0u8);
            for k in 1..j {
                let c = l.cost[k - 1] + r.cost[j - k - 1];
                let better = c < best;
                best = if better { c } else { best };
                arg = if better { k as u8 } else { arg };
            }
            *dj = (best, arg);
        }
        let as_node = area * C_NODE + d[W].0;
        let as_leaf = if count as usize <= self.max_leaf { area * C_PRIM * groups(count) } else { f32::INFINITY };
        let mut e = Entry { cost: [0.0; W], choice: [FEWER; W], node_split: d[W].1, first: l.first, count };
        (e.cost[0], e.choice[0]) = if as_leaf <= as_node { (as_leaf, LEAF) } else { (as_node, NODE) };
        for (j, &(cost, split)) in d.iter().enumerate().skip(2) {
            (e.cost[j - 1], e.choice[j - 1]) = if cost < e.cost[j - 2] { (cost, split) } else { (e.cost[j - 2], FEWER) };
        }
        *out = e;
    }
}

impl Plan {
    /// Plan the collapse of `bin`: leaves of at most `max_leaf` primitives, tested
    /// `block` at a time.
    pub fn new(bin: &Bvh, max_leaf: usize, block: usize) -> Plan {
        let n = bin.nodes.len();
        let root_area = bin.nodes.first().map_or(1.0, |r| r.bounds().surface_area()).max(f32::MIN_POSITIVE);
        let ctx = Ctx { bin, root_area, max_leaf, block: block.max(1) as u32 };
        let empty = Entry { cost: [0.0; W], choice: [FEWER; W], node_split: 0, first: 0, count: 0 };
        let mut entries = huge_pages::vec_with_capacity(n);
        // Initialised in parallel (the first touch of fresh pages is most of the cost).
        rayon::iter::repeat_n(empty, n).collect_into_vec(&mut entries);
        if n > 0 {
            ctx.fill(&mut entries, 0);
        }
        let cost = match bin.nodes.first() {
            Some(root) if root.count() == 0 => {
                let (l, r) = (&entries[1], &entries[root.offset() as usize]);
                let k = entries[0].node_split as usize;
                ctx.area(0) * C_NODE + l.cost[k - 1] + r.cost[W - k - 1]
            }
            _ => 0.0,
        };
        Plan { entries, cost }
    }

    /// Whether sub-root `m` is a leaf (else a wide node).
    pub fn is_leaf(&self, m: usize) -> bool {
        self.entries[m].choice[0] == LEAF
    }

    /// The primitives (first in leaf order, count) of binary subtree `m`.
    pub fn range(&self, m: usize) -> (u32, u32) {
        (self.entries[m].first, self.entries[m].count)
    }

    /// The sub-roots that are the children of the wide node made of binary node `b`
    /// (interior, or a leaf: then itself), whose subtree has `len` binary nodes, into `out`
    /// as (binary node, subtree length); returns how many.
    pub fn children(&self, bin: &Bvh, b: usize, len: usize, out: &mut [(usize, usize); W]) -> usize {
        let mut k = 0;
        if bin.nodes[b].count() > 0 {
            out[0] = (b, len);
            return 1;
        }
        let split = self.entries[b].node_split as usize;
        let ((l, l_len), (r, r_len)) = halves(bin, b, len);
        self.slots(bin, l, l_len, split, out, &mut k);
        self.slots(bin, r, r_len, W - split, out, &mut k);
        k
    }

    fn slots(&self, bin: &Bvh, m: usize, len: usize, j: usize, out: &mut [(usize, usize); W], k: &mut usize) {
        match self.entries[m].choice[j - 1] {
            _ if j == 1 => {
                out[*k] = (m, len);
                *k += 1;
            }
            FEWER => self.slots(bin, m, len, j - 1, out, k),
            split => {
                let split = split as usize;
                let ((l, l_len), (r, r_len)) = halves(bin, m, len);
                self.slots(bin, l, l_len, split, out, k);
                self.slots(bin, r, r_len, j - split, out, k);
            }
        }
    }
}

/// The children of interior binary node c (subtree c..c + len, depth first: its first
/// child's subtree, then its second's), each with its subtree length.
fn halves(bin: &Bvh, c: usize, len: usize) -> ((usize, usize), (usize, usize)) {
    let second = bin.nodes[c].offset() as usize;
    ((c + 1, second - c - 1), (second, len - (second - c)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::bvh::BuildPrim;
    use crate::geometry::bvh8::Bvh8;
    use crate::mc::rng::Pcg32;
    use glam::Vec3A;

    fn random_bvh(n: usize, seed: u64, max_leaf: usize, block: usize) -> Bvh {
        let mut rng = Pcg32::new(seed, 3);
        let prims = (0..n as u32)
            .map(|i| {
                let c = Vec3A::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0;
                let e = Vec3A::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 0.3;
                BuildPrim::new(c, c + e, i)
            })
            .collect();
        Bvh::build(prims, max_leaf, block)
    }

    /// The greedy collapse (open the child of largest area until eight): a feasible
    /// solution of the programme, so never cheaper than the plan.
    fn greedy_cost(bin: &Bvh, b: usize, block: usize, root_area: f32) -> f32 {
        let nodes = &bin.nodes;
        let mut kids = vec![b + 1, nodes[b].offset() as usize];
        while kids.len() < W {
            let Some(j) = (0..kids.len())
                .filter(|&j| nodes[kids[j]].count() == 0)
                .max_by(|&x, &y| nodes[kids[x]].bounds().surface_area().total_cmp(&nodes[kids[y]].bounds().surface_area()))
            else {
                break;
            };
            let c = kids[j];
            kids[j] = c + 1;
            kids.push(nodes[c].offset() as usize);
        }
        let mut cost = nodes[b].bounds().surface_area() / root_area * C_NODE;
        for c in kids {
            cost += if nodes[c].count() > 0 {
                nodes[c].bounds().surface_area() / root_area * C_PRIM * nodes[c].count().div_ceil(block as u32) as f32
            } else {
                greedy_cost(bin, c, block, root_area)
            };
        }
        cost
    }

    #[test]
    fn geometry_collapse_is_a_valid_tree_at_least_as_cheap_as_greedy() {
        for (n, max_leaf, block, seed) in [(5000, 8, 4, 1), (3000, 4, 1, 2), (800, 2, 1, 3), (9, 8, 4, 4)] {
            let bin = random_bvh(n, seed, max_leaf, block);
            let plan = Plan::new(&bin, max_leaf, block);
            let root_area = bin.nodes[0].bounds().surface_area();
            let greedy = greedy_cost(&bin, 0, block, root_area);
            assert!(plan.cost <= greedy * (1.0 + 1e-5), "n {n}: plan {} greedy {greedy}", plan.cost);
            // The wide tree: every primitive in exactly one leaf, nodes of ≤ 8 children,
            // leaves of ≤ max_leaf, and the SAH cost the plan promised.
            let lanes = block;
            let wide = Bvh8::from_binary(&bin, lanes, max_leaf, block);
            let mut seen = vec![0u32; n];
            let mut cost = 0.0f32;
            let mut stack = vec![0usize];
            while let Some(i) = stack.pop() {
                let node = &wide.nodes[i];
                let mut node_box = crate::geometry::bounds::Bounds3::EMPTY;
                for s in 0..W {
                    if !node.child_used(s) {
                        continue;
                    }
                    let b = node.child_bounds(s);
                    node_box = node_box.union(&b);
                    let count = node.leaf_count(s) as usize;
                    if count == 0 {
                        stack.push(node.child_index(s));
                        continue;
                    }
                    assert!(count <= max_leaf.max(1));
                    cost += b.surface_area() / root_area * C_PRIM * count.div_ceil(block) as f32;
                    let first = node.child_index(s) * lanes;
                    for &id in &wide.order[first..first + count] {
                        seen[id as usize] += 1;
                    }
                }
                cost += node_box.surface_area() / root_area * C_NODE;
            }
            assert!(seen.iter().all(|&k| k == 1), "n {n}: a primitive is missing or repeated");
            assert!((cost - plan.cost).abs() <= 1e-3 * plan.cost, "n {n}: tree cost {cost}, plan {}", plan.cost);
        }
    }
}
