//! Point sets in [0,1)^d: x_i = (x_i1, …, x_id), i = 0, 1, …, each replicate an independent
//! randomisation of one construction, so that every point is uniform on [0,1)^d and
//! (1/N) Σ f(x_i) is unbiased; error bars for the randomised QMC kinds come from replicates.
//!
//! - Independent: x_ij = the j-th 53-bit draw of `Pcg32::for_sample(seed, replicate, i)`.
//! - Stratified (jittered): m_1 × … × m_d cells (m_j ≈ N^(1/d)); point i is cell i in mixed
//!   radix (axis 0 fastest), x_ij = (c_j + u_ij) / m_j.
//! - Latin hypercube: x_ij = (π_j(i) + u_ij) / n with π_j a keyed random permutation of 0..n,
//!   evaluated lazily (cycle-walking a keyed bijection on [0, 2^w), then a uniform random shift).
//! - Halton: x_ij = Σ_k σ_jk(a_k(i)) b_j^(-k-1) + b_j^(-K_j) u_ij, a_k the base-b_j digits of i
//!   (b_j the j-th prime), σ_jk a random permutation per (replicate, axis, digit), K_j the
//!   digits that fit 64 bits, u_ij random fill. First b^k points: one per b^-k interval.
//! - Sobol: v_ij = ⊕_{bits c of g} m_jc over the Gray code g = i ⊕ (i >> 1) (Joe–Kuo direction
//!   numbers), Owen-scrambled (nested uniform scrambling of the 32 bits by a hash of the
//!   reversed bits, Laine–Karras/Burley 2020, keyed per replicate and axis), the 21 bits below
//!   filled from a hash of (key, scrambled value): x_ij = (v' · 2^32 + lo) >> 11 · 2^-53.
//!   Scrambling keeps the (t,m,s)-net property of every 2^m-point block.
//! - Sobol-LMS: the same points under a linear matrix scramble and digital shift (`sobol_lms`).
//!
//! The Sobol kernel here runs 8 axes per SIMD word; for d ≤ 16 on AVX-512 CPUs `sobol_avx512`
//! packs whole blocks of points into 16-lane words instead (same bits, every lane busy).
//!
//! Everything is a pure function of (seed, replicate, index): batches may be made in any order.

use std::str::FromStr;

use super::error::{McError, McResult};
use super::joe_kuo::{DIMENSIONS, DIRECTIONS};
use super::rng::{hash_words, mix64, Pcg32};
use super::sobol_owen::{scramble_lanes, Lane, LaneKeys, LANES};

/// The largest f64 below 1 (1 − 2^-53).
const ONE_MINUS_EPS: f64 = 1.0 - f64::EPSILON / 2.0;
const TWO_M53: f64 = 1.0 / 9_007_199_254_740_992.0;
/// Most dimensions with Joe–Kuo direction numbers (our copy of the table, `joe_kuo`).
pub const MAX_SOBOL_DIM: usize = DIMENSIONS;
/// Most Halton dimensions (the primes are generated on demand).
pub const MAX_HALTON_DIM: usize = 100_000;
/// Most points of one Sobol replicate (32-bit nets).
pub const MAX_SOBOL_POINTS: u64 = 1 << 32;
/// Most points of one Latin hypercube (its strata must be exact in f64).
pub const MAX_LHS_POINTS: u64 = 1 << 48;

const TAG_STRATIFIED: u64 = 0x5354_5241_5449_4659;
const TAG_LHS_PERM: u64 = 0x4c48_5350_4552_4d31;
const TAG_LHS_JITTER: u64 = 0x4c48_534a_4954_5431;
const TAG_HALTON: u64 = 0x4841_4c54_4f4e_3031;
const TAG_SOBOL: u64 = 0x534f_424f_4c30_3031;
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// Points per chunk in the axis-by-axis loops (the chunk's rows stay in L1).
const CHUNK: usize = 256;

/// Which construction a [`PointSet`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointSetKind {
    Independent,
    Stratified,
    LatinHypercube,
    Halton,
    Sobol,
    /// Sobol under a linear matrix scramble and digital shift (see `sobol_lms`).
    SobolLms,
}

impl PointSetKind {
    pub const ALL: [PointSetKind; 6] =
        [PointSetKind::Independent, PointSetKind::Stratified, PointSetKind::LatinHypercube, PointSetKind::Halton, PointSetKind::Sobol, PointSetKind::SobolLms];

    /// Canonical name (parses back with `FromStr`).
    pub fn name(&self) -> &'static str {
        match self {
            PointSetKind::Independent => "independent",
            PointSetKind::Stratified => "stratified",
            PointSetKind::LatinHypercube => "latin-hypercube",
            PointSetKind::Halton => "halton",
            PointSetKind::Sobol => "sobol",
            PointSetKind::SobolLms => "sobol-lms",
        }
    }

    /// Whether points can be added one at a time (no fixed design size).
    pub fn is_extensible(&self) -> bool {
        matches!(self, PointSetKind::Independent | PointSetKind::Halton | PointSetKind::Sobol | PointSetKind::SobolLms)
    }

    /// Whether the points of one replicate are dependent, so error bars need independent
    /// replicates (all kinds but Independent).
    pub fn is_randomised_qmc(&self) -> bool {
        !matches!(self, PointSetKind::Independent)
    }
}

impl std::fmt::Display for PointSetKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PointSetKind {
    type Err = McError;
    fn from_str(s: &str) -> McResult<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "independent" | "mc" | "random" => Ok(PointSetKind::Independent),
            "stratified" | "jittered" => Ok(PointSetKind::Stratified),
            "lhs" | "latin-hypercube" => Ok(PointSetKind::LatinHypercube),
            "halton" => Ok(PointSetKind::Halton),
            "sobol" | "sobol-owen" => Ok(PointSetKind::Sobol),
            "sobol-lms" | "sobol_lms" => Ok(PointSetKind::SobolLms),
            _ => Err(McError::param(
                "method",
                format!(
                    "unknown point set `{s}`; expected one of independent (mc, random), \
                     stratified (jittered), lhs (latin-hypercube), halton, sobol, sobol-lms"
                ),
            )),
        }
    }
}

/// A randomised point set in [0,1)^dim; see the module header for the constructions.
#[derive(Clone, Debug)]
pub struct PointSet {
    kind: PointSetKind,
    dim: usize,
    design_size: u64,
    seed: u64,
    /// Stratified: cells per axis.
    strata: Vec<u64>,
    /// Stratified / LHS: points per replicate.
    design_len: Option<u64>,
    /// Halton: one entry per axis.
    halton: Vec<HaltonAxis>,
    /// Sobol: bit-reversed direction numbers, grouped by 8 axes: [group][bit][lane].
    sobol_dirs: Vec<[Lane; 32]>,
    /// Sobol, d ≤ 16 on x86-64: the tables of the all-lanes AVX-512 kernel.
    #[cfg(target_arch = "x86_64")]
    sobol_packed: Option<Box<super::sobol_avx512::Packed>>,
}

#[derive(Clone, Debug)]
struct HaltonAxis {
    base: u64,
    /// pows[k] = b^(K−1−k) for the K digits kept.
    pows: Vec<u64>,
    /// 1 / b^K.
    scale: f64,
    /// b^K < 2^54: add random bits below the last digit.
    fill: bool,
}

impl PointSet {
    /// `design_size`: points per replicate for the fixed-size designs (Stratified,
    /// LatinHypercube); the maximum count for the extensible ones.
    pub fn new(kind: PointSetKind, dim: usize, design_size: u64, seed: u64) -> McResult<PointSet> {
        if dim == 0 {
            return Err(McError::param("dim", "must be at least 1"));
        }
        if design_size == 0 {
            return Err(McError::param("n", "design size must be at least 1"));
        }
        let mut set = PointSet {
            kind,
            dim,
            design_size,
            seed,
            strata: Vec::new(),
            design_len: None,
            halton: Vec::new(),
            sobol_dirs: Vec::new(),
            #[cfg(target_arch = "x86_64")]
            sobol_packed: None,
        };
        match kind {
            PointSetKind::Independent => {}
            PointSetKind::Stratified => {
                set.strata = strata_counts(design_size, dim);
                set.design_len = Some(set.strata.iter().product());
            }
            PointSetKind::LatinHypercube => {
                if design_size > MAX_LHS_POINTS {
                    return Err(McError::param("n", format!("a Latin hypercube has at most 2^48 points, got {design_size}")));
                }
                set.design_len = Some(design_size);
            }
            PointSetKind::Halton => {
                if dim > MAX_HALTON_DIM {
                    return Err(McError::param("dim", format!("Halton supports at most {MAX_HALTON_DIM} dimensions, got {dim}")));
                }
                set.halton = first_primes(dim).into_iter().map(HaltonAxis::new).collect();
                let cap = set.halton.iter().map(|a| a.capacity()).min().unwrap_or(u64::MAX);
                if design_size > cap {
                    return Err(McError::param("n", format!("Halton in {dim} dimensions resolves at most {cap} points, got {design_size}")));
                }
            }
            PointSetKind::Sobol | PointSetKind::SobolLms => {
                if dim > MAX_SOBOL_DIM {
                    return Err(McError::param("dim", format!("Sobol direction numbers exist for at most {MAX_SOBOL_DIM} dimensions, got {dim}")));
                }
                if design_size > MAX_SOBOL_POINTS {
                    return Err(McError::param("n", format!("a Sobol replicate has at most 2^32 points, got {design_size}")));
                }
                let table = sobol_directions();
                let groups = dim.div_ceil(LANES);
                set.sobol_dirs = (0..groups)
                    .map(|g| {
                        let mut block = [[0u32; LANES]; 32];
                        for (l, axis) in (g * LANES..((g + 1) * LANES).min(dim)).enumerate() {
                            for (c, row) in block.iter_mut().enumerate() {
                                row[l] = table[axis][c];
                            }
                        }
                        block
                    })
                    .collect();
                #[cfg(target_arch = "x86_64")]
                if kind == PointSetKind::Sobol {
                    set.sobol_packed = super::sobol_avx512::Packed::new(dim, table).map(Box::new);
                }
            }
        }
        Ok(set)
    }

    pub fn kind(&self) -> PointSetKind {
        self.kind
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The `design_size` this set was made with.
    pub fn design_size(&self) -> u64 {
        self.design_size
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Points per replicate for fixed designs (Stratified may use fewer than design_size:
    /// the product of per-axis counts); None for extensible sets.
    pub fn design_len(&self) -> Option<u64> {
        self.design_len
    }

    /// Cells per axis of a Stratified set; None for the other kinds.
    pub fn strata_per_axis(&self) -> Option<&[u64]> {
        match self.kind {
            PointSetKind::Stratified => Some(&self.strata),
            _ => None,
        }
    }

    /// Write points start..start+count of replicate `replicate` (count = out.len()/dim)
    /// row-major into out; a trailing partial row of `out` is left untouched. Each replicate
    /// is an independent randomisation of the same construction; a pure function of
    /// (seed, replicate, index), so batches can be generated in any order or in parallel
    /// with identical results.
    ///
    /// Past the design: for Stratified and LHS, index i belongs to block i / design_len,
    /// an independent fresh design (block 0 is the replicate itself); Sobol indices past
    /// 2^32 likewise start fresh scrambles; Halton indices wrap modulo b^K per axis.
    pub fn fill(&self, replicate: u64, start: u64, out: &mut [f64]) {
        let count = out.len() / self.dim;
        let out = &mut out[..count * self.dim];
        if count == 0 {
            return;
        }
        match self.kind {
            PointSetKind::Independent => self.fill_independent(replicate, start, out),
            PointSetKind::Stratified => self.fill_stratified(replicate, start, out),
            PointSetKind::LatinHypercube => self.fill_lhs(replicate, start, out),
            PointSetKind::Halton => self.fill_halton(replicate, start, out),
            PointSetKind::Sobol => self.fill_sobol(replicate, start, out),
            PointSetKind::SobolLms => super::sobol_lms::fill(sobol_directions(), self.dim, self.seed, replicate, start, out),
        }
    }

    /// Convenience: points start..start+count of a replicate in a new Vec (count × dim).
    pub fn points(&self, replicate: u64, start: u64, count: usize) -> Vec<f64> {
        let mut out = vec![0.0; count.saturating_mul(self.dim)];
        self.fill(replicate, start, &mut out);
        out
    }

    fn fill_independent(&self, replicate: u64, start: u64, out: &mut [f64]) {
        // Four points at a time: their generators are independent dependency chains, so
        // interleaving their draws lets the CPU overlap the LCG multiplies.
        const G: usize = 4;
        let d = self.dim;
        let mut blocks = out.chunks_exact_mut(G * d);
        let mut index = start;
        for block in &mut blocks {
            let mut rngs: [Pcg32; G] = std::array::from_fn(|q| Pcg32::for_sample(self.seed, replicate, index.wrapping_add(q as u64)));
            for j in 0..d {
                for (q, rng) in rngs.iter_mut().enumerate() {
                    block[q * d + j] = rng.next_f64();
                }
            }
            index = index.wrapping_add(G as u64);
        }
        for row in blocks.into_remainder().chunks_exact_mut(d) {
            let mut rng = Pcg32::for_sample(self.seed, replicate, index);
            for x in row {
                *x = rng.next_f64();
            }
            index = index.wrapping_add(1);
        }
    }

    fn fill_stratified(&self, replicate: u64, start: u64, out: &mut [f64]) {
        let m = &self.strata;
        let len = self.design_len.unwrap_or(1).max(1);
        let jitter_seed = hash_words(&[self.seed, TAG_STRATIFIED]);
        let inv: Vec<f64> = m.iter().map(|&c| 1.0 / c as f64).collect();
        let mut digits: Vec<u64> = Vec::with_capacity(m.len());
        let mut r = start % len;
        for &c in m {
            digits.push(r % c);
            r /= c;
        }
        for (p, row) in out.chunks_exact_mut(self.dim).enumerate() {
            let mut rng = Pcg32::for_sample(jitter_seed, replicate, start.wrapping_add(p as u64));
            for ((x, &c), &s) in row.iter_mut().zip(&digits).zip(&inv) {
                *x = ((c as f64 + rng.next_f64()) * s).min(ONE_MINUS_EPS);
            }
            for (c, &mj) in digits.iter_mut().zip(m) {
                *c += 1;
                if *c < mj {
                    break;
                }
                *c = 0;
            }
        }
    }

    fn fill_lhs(&self, replicate: u64, start: u64, out: &mut [f64]) {
        let n = self.design_size;
        let inv = 1.0 / n as f64;
        let jitter_seed = hash_words(&[self.seed, TAG_LHS_JITTER]);
        let mut block = start / n;
        let mut local = start % n;
        let perms_for =
            |block: u64| -> Vec<Perm> { (0..self.dim).map(|j| Perm::new(n, hash_words(&[self.seed, TAG_LHS_PERM, replicate, block, j as u64]))).collect() };
        let mut perms = perms_for(block);
        for (p, row) in out.chunks_exact_mut(self.dim).enumerate() {
            if local == n {
                local = 0;
                block = block.wrapping_add(1);
                perms = perms_for(block);
            }
            let mut rng = Pcg32::for_sample(jitter_seed, replicate, start.wrapping_add(p as u64));
            for (x, perm) in row.iter_mut().zip(&perms) {
                *x = ((perm.apply(local) as f64 + rng.next_f64()) * inv).min(ONE_MINUS_EPS);
            }
            local += 1;
        }
    }

    fn fill_halton(&self, replicate: u64, start: u64, out: &mut [f64]) {
        let d = self.dim;
        let count = out.len() / d;
        let mut states: Vec<HaltonState> = self.halton.iter().enumerate().map(|(j, ax)| HaltonState::new(ax, self.seed, replicate, j, start, count)).collect();
        let mut p0 = 0;
        while p0 < count {
            let pc = CHUNK.min(count - p0);
            let rows = &mut out[p0 * d..(p0 + pc) * d];
            let first = start.wrapping_add(p0 as u64);
            for (j, (st, ax)) in states.iter_mut().zip(&self.halton).enumerate() {
                halton_run(st, ax, rows, d, j, first);
            }
            p0 += pc;
        }
    }

    fn fill_sobol(&self, replicate: u64, start: u64, out: &mut [f64]) {
        let d = self.dim;
        let count = out.len() / d;
        let mut p0 = 0usize;
        let mut index = start;
        while p0 < count {
            let block = index >> 32;
            let local = index as u32;
            let room = (1u64 << 32) - local as u64;
            let seg = ((count - p0) as u64).min(room) as usize;
            let keys = self.sobol_keys(replicate, block);
            let rows = &mut out[p0 * d..(p0 + seg) * d];
            self.sobol_segment(rows, local, &keys);
            p0 += seg;
            index = index.wrapping_add(seg as u64);
        }
    }

    /// `rows.len() / d` points from `local` on, within one 2^32 segment.
    fn sobol_segment(&self, rows: &mut [f64], local: u32, keys: &[LaneKeys]) {
        let d = self.dim;
        #[cfg(target_arch = "x86_64")]
        if let Some(pk) = &self.sobol_packed {
            // Points up to the next multiple of the block size one at a time, then whole
            // blocks with every SIMD lane busy, then the rest one at a time.
            let b = pk.block();
            let count = rows.len() / d;
            let head = ((b - local as usize % b) % b).min(count);
            let blocks = (count - head) / b * b;
            let (head_rows, rest) = rows.split_at_mut(head * d);
            let (block_rows, tail_rows) = rest.split_at_mut(blocks * d);
            if head > 0 {
                let mut state = self.sobol_state(local);
                sobol_dispatch(head_rows, d, local, &mut state, &self.sobol_dirs, keys);
            }
            let mid = (local as u64 + head as u64) as u32;
            if blocks > 0 {
                super::sobol_avx512::fill(pk, block_rows, mid, &self.sobol_state(mid), keys);
            }
            if !tail_rows.is_empty() {
                let last = (mid as u64 + blocks as u64) as u32;
                let mut state = self.sobol_state(last);
                sobol_dispatch(tail_rows, d, last, &mut state, &self.sobol_dirs, keys);
            }
            return;
        }
        let mut state = self.sobol_state(local);
        sobol_dispatch(rows, d, local, &mut state, &self.sobol_dirs, keys);
    }

    /// Per-lane scramble keys of (replicate, block) and the Gray-code state of point
    /// `local`: the XOR of the directions over the bits of g = local ⊕ (local >> 1).
    #[cfg(test)]
    fn sobol_setup(&self, replicate: u64, block: u64, local: u32) -> (Vec<LaneKeys>, Vec<Lane>) {
        (self.sobol_keys(replicate, block), self.sobol_state(local))
    }

    /// Per-lane scramble keys of (replicate, 2^32-point block).
    fn sobol_keys(&self, replicate: u64, block: u64) -> Vec<LaneKeys> {
        (0..self.sobol_dirs.len())
            .map(|g| {
                let mut k = LaneKeys { add: [0; LANES], mul: [1; LANES], fill: [0; LANES] };
                for l in 0..LANES {
                    let axis = (g * LANES + l) as u64;
                    let h = hash_words(&[self.seed, TAG_SOBOL, replicate, block, axis]);
                    k.add[l] = h as u32;
                    k.mul[l] = (h >> 32) as u32 | 1;
                    k.fill[l] = mix64(h ^ GOLDEN) as u32;
                }
                k
            })
            .collect()
    }

    /// The Gray-code state of point `local`: the XOR of the directions over the bits of
    /// g = local ⊕ (local >> 1).
    fn sobol_state(&self, local: u32) -> Vec<Lane> {
        let gray = local ^ (local >> 1);
        self.sobol_dirs
            .iter()
            .map(|dirs| {
                let mut v = [0u32; LANES];
                for (c, row) in dirs.iter().enumerate() {
                    if gray >> c & 1 == 1 {
                        for l in 0..LANES {
                            v[l] ^= row[l];
                        }
                    }
                }
                v
            })
            .collect()
    }
}

// ---------------------------------------------------------------------------------------
// Stratified: per-axis counts.

/// m^d ≤ n, computed exactly.
fn pow_le(m: u64, d: usize, n: u64) -> bool {
    let mut acc: u128 = 1;
    for _ in 0..d {
        acc *= m as u128;
        if acc > n as u128 {
            return false;
        }
        if m == 1 {
            return true;
        }
    }
    true
}

/// Cells per axis: every axis at ⌊n^(1/d)⌋, then axes incremented round-robin while the
/// product stays ≤ n.
fn strata_counts(n: u64, d: usize) -> Vec<u64> {
    if d == 1 {
        return vec![n];
    }
    let mut m = ((n as f64).powf(1.0 / d as f64).floor() as u64).max(1);
    while m > 1 && !pow_le(m, d, n) {
        m -= 1;
    }
    while m < u64::MAX && pow_le(m + 1, d, n) {
        m += 1;
    }
    let mut counts = vec![m; d];
    let mut prod: u128 = 1;
    for _ in 0..d {
        prod *= m as u128;
        if m == 1 {
            break;
        }
    }
    let mut j = 0;
    loop {
        let c = counts[j] as u128;
        let next = prod / c * (c + 1);
        if next > n as u128 {
            break;
        }
        counts[j] += 1;
        prod = next;
        j = (j + 1) % d;
    }
    counts
}

// ---------------------------------------------------------------------------------------
// Keyed permutations of 0..n without tables.

/// A keyed bijection of 0..n: cycle-walk a keyed invertible mix on [0, 2^w) (xor, odd
/// multiplies and xorshifts, all mod 2^w) until the value falls below n, then add a uniform
/// random offset mod n so that every π(i) is exactly uniform over the keys.
#[derive(Clone, Copy, Debug)]
struct Perm {
    n: u64,
    mask: u64,
    shift: u32,
    k: [u64; 4],
    offset: u64,
}

impl Perm {
    fn new(n: u64, key: u64) -> Perm {
        let n = n.max(1);
        let w = 64 - (n - 1).leading_zeros();
        let mask = if w >= 64 { u64::MAX } else { (1u64 << w) - 1 };
        let mut rng = Pcg32::new(key, 0x7065_726d);
        // Uniform offset in 0..n (Lemire's method on 64 bits).
        let threshold = n.wrapping_neg() % n;
        let offset = loop {
            let m = rng.next_u64() as u128 * n as u128;
            if (m as u64) >= threshold {
                break (m >> 64) as u64;
            }
        };
        Perm { n, mask, shift: w.div_ceil(2).max(1), k: [rng.next_u64(), rng.next_u64() | 1, rng.next_u64(), rng.next_u64() | 1], offset }
    }

    #[inline]
    fn apply(&self, i: u64) -> u64 {
        if self.n <= 1 {
            return 0;
        }
        let (mask, s) = (self.mask, self.shift);
        let mut x = i & mask;
        loop {
            x = (x ^ self.k[0]) & mask;
            x = x.wrapping_mul(self.k[1]) & mask;
            x ^= x >> s;
            x = x.wrapping_add(self.k[2]) & mask;
            x = x.wrapping_mul(self.k[3]) & mask;
            x ^= x >> s;
            x = x.wrapping_mul(0xd6e8_feb8_6659_fd93) & mask;
            x ^= x >> s;
            if x < self.n {
                break;
            }
        }
        let y = x + self.offset;
        if y >= self.n {
            y - self.n
        } else {
            y
        }
    }
}

// ---------------------------------------------------------------------------------------
// Halton.

/// The first `d` primes (sieve of Eratosthenes up to a bound on the d-th prime).
fn first_primes(d: usize) -> Vec<u64> {
    let nf = d.max(6) as f64;
    let limit = (nf * (nf.ln() + nf.ln().ln())).ceil() as usize + 16;
    let mut composite = vec![false; limit + 1];
    let mut primes = Vec::with_capacity(d);
    for p in 2..=limit {
        if composite[p] {
            continue;
        }
        primes.push(p as u64);
        if primes.len() == d {
            break;
        }
        let mut q = p * p;
        while q <= limit {
            composite[q] = true;
            q += p;
        }
    }
    primes
}

impl HaltonAxis {
    fn new(base: u64) -> HaltonAxis {
        let mut digits = 1usize;
        let mut bk = base;
        while let Some(next) = bk.checked_mul(base) {
            bk = next;
            digits += 1;
        }
        let mut pows = vec![1u64; digits];
        for k in (0..digits.saturating_sub(1)).rev() {
            pows[k] = pows[k + 1] * base;
        }
        HaltonAxis { base, pows, scale: 1.0 / bk as f64, fill: bk < (1u64 << 54) }
    }

    /// b^K: indices this axis resolves before wrapping.
    fn capacity(&self) -> u64 {
        self.pows[0].saturating_mul(self.base)
    }
}

struct HaltonState {
    /// The low L digits are handled together as one "super-digit" in base B = b^L.
    low_digits: usize,
    low_base: u64,
    /// Current super-digit Σ_{k<L} a_k b^k.
    low: u64,
    /// Base-b digits of the current index (digit 0 first), K of them; only k ≥ L are kept
    /// up to date.
    digits: Vec<u64>,
    /// contrib[k] = σ_k(a_k) · b^(K−1−k) for k ≥ L.
    contrib: Vec<u64>,
    perms: Vec<Perm>,
    /// Σ_{k≥L} contrib[k].
    rest: u64,
    /// Σ_{k<L} σ_k(a_k) · b^(K−1−k) for every super-digit, when worth tabulating (else L = 1
    /// and σ_0 is evaluated per point).
    table: Vec<u64>,
    fill_key: u64,
}

impl HaltonState {
    fn new(ax: &HaltonAxis, seed: u64, replicate: u64, axis: usize, start: u64, count: usize) -> Self {
        let b = ax.base;
        let kd = ax.pows.len();
        let axis_key = hash_words(&[seed, TAG_HALTON, replicate, axis as u64]);
        let perms: Vec<Perm> = (0..kd).map(|k| Perm::new(b, mix64(axis_key ^ (k as u64 + 1).wrapping_mul(GOLDEN)))).collect();
        // Tabulate the low digits together while the table stays small and is used enough.
        let tabulate = (b as usize) <= count.max(64);
        let (mut low_digits, mut low_base) = (1usize, b);
        if tabulate {
            let cap = b.max((count as u64).min(4096));
            while low_digits < kd && low_base.saturating_mul(b) <= cap {
                low_digits += 1;
                low_base *= b;
            }
        }
        let mut table = Vec::new();
        if tabulate {
            table.push(0u64);
            for (perm, &pow) in perms.iter().zip(&ax.pows).take(low_digits) {
                let mut next = Vec::with_capacity(table.len() * b as usize);
                for a in 0..b {
                    let c = perm.apply(a).wrapping_mul(pow);
                    next.extend(table.iter().map(|&t| t.wrapping_add(c)));
                }
                table = next;
            }
        }
        let mut digits = Vec::with_capacity(kd);
        let mut i = start;
        for _ in 0..kd {
            digits.push(i % b);
            i /= b;
        }
        let low = digits[..low_digits].iter().rev().fold(0u64, |acc, &a| acc * b + a);
        let mut contrib = vec![0u64; kd];
        let mut rest = 0u64;
        for k in low_digits..kd {
            contrib[k] = perms[k].apply(digits[k]).wrapping_mul(ax.pows[k]);
            rest = rest.wrapping_add(contrib[k]);
        }
        HaltonState { low_digits, low_base, low, digits, contrib, perms, rest, table, fill_key: mix64(axis_key ^ GOLDEN) }
    }

    /// Advance digits L.. by one (the super-digit just wrapped); past digit K−1 the index
    /// wraps modulo b^K.
    #[inline(never)]
    fn carry(&mut self, ax: &HaltonAxis) {
        for k in self.low_digits..self.digits.len() {
            let mut a = self.digits[k] + 1;
            let wrapped = a == ax.base;
            if wrapped {
                a = 0;
            }
            self.digits[k] = a;
            let new = self.perms[k].apply(a).wrapping_mul(ax.pows[k]);
            self.rest = self.rest.wrapping_sub(self.contrib[k]).wrapping_add(new);
            self.contrib[k] = new;
            if !wrapped {
                return;
            }
        }
    }
}

/// Axis `j` of the chunk `rows` (points first, first+1, …).
fn halton_run(st: &mut HaltonState, ax: &HaltonAxis, rows: &mut [f64], d: usize, j: usize, first: u64) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512dq") {
            // SAFETY: the CPU supports the features the function is compiled for.
            return unsafe { halton_run_avx512(st, ax, rows, d, j, first) };
        }
    }
    halton_run_generic(st, ax, rows, d, j, first)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma,bmi1,bmi2")]
fn halton_run_avx512(st: &mut HaltonState, ax: &HaltonAxis, rows: &mut [f64], d: usize, j: usize, first: u64) {
    halton_run_generic(st, ax, rows, d, j, first)
}

#[inline(always)]
fn halton_run_generic(st: &mut HaltonState, ax: &HaltonAxis, rows: &mut [f64], d: usize, j: usize, first: u64) {
    let count = rows.len() / d;
    let scale = ax.scale;
    let mut p = 0usize;
    while p < count {
        let s0 = st.low;
        let run = ((st.low_base - s0) as usize).min(count - p);
        let rest = st.rest;
        if !st.table.is_empty() && !ax.fill {
            let table = &st.table[s0 as usize..s0 as usize + run];
            for (row, &c) in rows[p * d..(p + run) * d].chunks_exact_mut(d).zip(table) {
                row[j] = (rest.wrapping_add(c) as f64 * scale).min(ONE_MINUS_EPS);
            }
        } else {
            for t in 0..run {
                let s = s0 + t as u64;
                let c = match st.table.get(s as usize) {
                    Some(&c) => c,
                    None => st.perms[0].apply(s).wrapping_mul(ax.pows[0]),
                };
                let mut x = rest.wrapping_add(c) as f64;
                if ax.fill {
                    let i = first.wrapping_add((p + t) as u64);
                    x += (mix64(st.fill_key ^ i) >> 11) as f64 * TWO_M53;
                }
                rows[(p + t) * d + j] = (x * scale).min(ONE_MINUS_EPS);
            }
        }
        p += run;
        let s = s0 + run as u64;
        if s == st.low_base {
            st.low = 0;
            st.carry(ax);
        } else {
            st.low = s;
        }
    }
}

// ---------------------------------------------------------------------------------------
// Sobol.

/// Bit-reversed Joe–Kuo direction numbers, [axis][bit], for MAX_SOBOL_DIM axes.
pub(crate) fn sobol_directions() -> &'static [[u32; 32]] {
    &DIRECTIONS
}

#[inline(always)]
fn sobol_kernel(rows: &mut [f64], d: usize, first: u32, state: &mut [Lane], dirs: &[[Lane; 32]], keys: &[LaneKeys]) {
    let mut i = first;
    for (p, row) in rows.chunks_exact_mut(d).enumerate() {
        if p > 0 {
            i = i.wrapping_add(1);
            let c = (i.trailing_zeros() & 31) as usize;
            for (v, dg) in state.iter_mut().zip(dirs) {
                let m = &dg[c];
                for l in 0..LANES {
                    v[l] ^= m[l];
                }
            }
        }
        for ((v, k), chunk) in state.iter().zip(keys).zip(row.chunks_mut(LANES)) {
            let f = scramble_lanes(v, k);
            for (o, &x) in chunk.iter_mut().zip(f.iter()) {
                *o = x;
            }
        }
    }
}

#[inline(always)]
fn sobol_kernel_narrow<const D: usize>(rows: &mut [f64], first: u32, state: &mut Lane, dirs: &[Lane; 32], keys: &LaneKeys) {
    let mut i = first;
    for (p, row) in rows.chunks_exact_mut(D).enumerate() {
        if p > 0 {
            i = i.wrapping_add(1);
            let m = &dirs[(i.trailing_zeros() & 31) as usize];
            for l in 0..LANES {
                state[l] ^= m[l];
            }
        }
        let f = scramble_lanes(state, keys);
        row.copy_from_slice(&f[..D]);
    }
}

#[inline(always)]
fn sobol_any(rows: &mut [f64], d: usize, first: u32, state: &mut [Lane], dirs: &[[Lane; 32]], keys: &[LaneKeys]) {
    macro_rules! narrow {
        ($($n:literal)*) => {
            match d {
                $($n => return sobol_kernel_narrow::<$n>(rows, first, &mut state[0], &dirs[0], &keys[0]),)*
                _ => {}
            }
        };
    }
    narrow!(1 2 3 4 5 6 7 8);
    sobol_kernel(rows, d, first, state, dirs, keys)
}

fn sobol_dispatch(rows: &mut [f64], d: usize, first: u32, state: &mut [Lane], dirs: &[[Lane; 32]], keys: &[LaneKeys]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512vl") && std::arch::is_x86_feature_detected!("avx512dq")
        {
            // SAFETY: the CPU supports the features the function is compiled for.
            return unsafe { sobol_avx512(rows, d, first, state, dirs, keys) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: as above.
            return unsafe { sobol_avx2(rows, d, first, state, dirs, keys) };
        }
    }
    sobol_any(rows, d, first, state, dirs, keys)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,bmi1,bmi2")]
fn sobol_avx512(rows: &mut [f64], d: usize, first: u32, state: &mut [Lane], dirs: &[[Lane; 32]], keys: &[LaneKeys]) {
    sobol_any(rows, d, first, state, dirs, keys)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2")]
fn sobol_avx2(rows: &mut [f64], d: usize, first: u32, state: &mut [Lane], dirs: &[[Lane; 32]], keys: &[LaneKeys]) {
    sobol_any(rows, d, first, state, dirs, keys)
}

/// The portable Sobol kernel alone (no SIMD dispatch), for tests that all paths agree.
#[cfg(test)]
fn fill_sobol_portable(set: &PointSet, replicate: u64, start: u64, out: &mut [f64]) {
    let d = set.dim;
    let count = out.len() / d;
    let (keys, mut state) = set.sobol_setup(replicate, start >> 32, start as u32);
    sobol_kernel(&mut out[..count * d], d, start as u32, &mut state, &set.sobol_dirs, &keys);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(kind: PointSetKind, dim: usize, n: u64, seed: u64) -> PointSet {
        PointSet::new(kind, dim, n, seed).unwrap()
    }

    fn param_name<T: std::fmt::Debug>(r: McResult<T>) -> String {
        match r {
            Err(McError::InvalidParameter { name, .. }) => name,
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    }

    /// Interval index of x in a grid of `cells`, with a check that x is well inside it.
    fn cell(x: f64, cells: u64) -> usize {
        let c = (x * cells as f64).floor();
        assert!(c >= 0.0 && c < cells as f64, "{x} outside [0,1)");
        c as usize
    }

    #[test]
    fn names_parse_and_flags() {
        for (s, k) in [
            ("independent", PointSetKind::Independent),
            ("mc", PointSetKind::Independent),
            ("random", PointSetKind::Independent),
            ("stratified", PointSetKind::Stratified),
            ("jittered", PointSetKind::Stratified),
            ("lhs", PointSetKind::LatinHypercube),
            ("latin-hypercube", PointSetKind::LatinHypercube),
            ("halton", PointSetKind::Halton),
            ("Sobol", PointSetKind::Sobol),
        ] {
            assert_eq!(s.parse::<PointSetKind>().unwrap(), k);
        }
        for k in PointSetKind::ALL {
            assert_eq!(k.name().parse::<PointSetKind>().unwrap(), k);
            assert_eq!(k.is_randomised_qmc(), k != PointSetKind::Independent);
        }
        assert!(PointSetKind::Sobol.is_extensible() && PointSetKind::Halton.is_extensible());
        assert!(PointSetKind::Independent.is_extensible());
        assert!(!PointSetKind::Stratified.is_extensible() && !PointSetKind::LatinHypercube.is_extensible());
        assert_eq!(param_name("qmc".parse::<PointSetKind>()), "method");
    }

    #[test]
    fn bad_input_is_an_error() {
        for k in PointSetKind::ALL {
            assert_eq!(param_name(PointSet::new(k, 0, 16, 1)), "dim");
            assert_eq!(param_name(PointSet::new(k, 3, 0, 1)), "n");
        }
        assert_eq!(param_name(PointSet::new(PointSetKind::Sobol, 1001, 16, 1)), "dim");
        assert!(PointSet::new(PointSetKind::Sobol, 1000, 16, 1).is_ok());
        assert_eq!(param_name(PointSet::new(PointSetKind::Sobol, 2, (1 << 32) + 1, 1)), "n");
        assert!(PointSet::new(PointSetKind::Sobol, 2, 1 << 32, 1).is_ok());
        assert_eq!(param_name(PointSet::new(PointSetKind::LatinHypercube, 2, u64::MAX, 1)), "n");
        assert_eq!(param_name(PointSet::new(PointSetKind::Halton, 2, u64::MAX, 1)), "n");
        assert_eq!(param_name(PointSet::new(PointSetKind::Halton, MAX_HALTON_DIM + 1, 16, 1)), "dim");
        // A ragged output buffer is not a panic: the partial row is left alone.
        let s = set(PointSetKind::Sobol, 3, 16, 1);
        let mut out = vec![7.0; 8];
        s.fill(0, 0, &mut out);
        assert_eq!(&out[6..], &[7.0, 7.0]);
        s.fill(0, 0, &mut []);
    }

    #[test]
    fn in_unit_cube_deterministic_and_batch_independent() {
        for k in PointSetKind::ALL {
            for dim in [1usize, 3, 6, 9, 17] {
                let s = set(k, dim, 1000, 42);
                let all = s.points(3, 0, 1000);
                assert!(all.iter().all(|&x| (0.0..1.0).contains(&x)), "{k} d={dim}");
                assert_eq!(all, set(k, dim, 1000, 42).points(3, 0, 1000), "{k}: same args, same bits");
                // Any split into batches gives the same bits.
                let mut parts = s.points(3, 0, 377);
                parts.extend(s.points(3, 377, 1));
                parts.extend(s.points(3, 378, 622));
                assert_eq!(all, parts, "{k} d={dim}: batches");
                // Other replicates and seeds differ.
                assert_ne!(all, s.points(4, 0, 1000), "{k}: replicates");
                assert_ne!(all, set(k, dim, 1000, 43).points(3, 0, 1000), "{k}: seeds");
            }
        }
    }

    #[test]
    fn independent_matches_pcg_streams() {
        let s = set(PointSetKind::Independent, 4, 10, 9);
        let pts = s.points(2, 5, 3);
        for p in 0..3 {
            let mut rng = Pcg32::for_sample(9, 2, 5 + p as u64);
            for j in 0..4 {
                assert_eq!(pts[p * 4 + j], rng.next_f64());
            }
        }
    }

    #[test]
    fn stratified_counts_and_one_point_per_cell() {
        assert_eq!(strata_counts(100, 2), vec![10, 10]);
        assert_eq!(strata_counts(1000, 3), vec![10, 10, 10]);
        assert_eq!(strata_counts(7, 2), vec![3, 2]);
        assert_eq!(strata_counts(1 << 20, 6), vec![10; 6]);
        assert_eq!(strata_counts(1_250_000, 6), vec![11, 11, 10, 10, 10, 10]);
        assert_eq!(strata_counts(999, 3), vec![10, 10, 9]);
        assert_eq!(strata_counts(5, 1), vec![5]);
        assert_eq!(strata_counts(3, 10), vec![2, 1, 1, 1, 1, 1, 1, 1, 1, 1]);
        assert_eq!(strata_counts(u64::MAX, 1), vec![u64::MAX]);
        assert_eq!(strata_counts(u64::MAX, 2), vec![1 << 32, (1 << 32) - 1]);
        let mut c = vec![2u64; 64];
        c[63] = 1;
        assert_eq!(strata_counts(u64::MAX, 64), c);
        for (n, dim) in [(1000u64, 3usize), (4096, 6), (97, 2), (50, 1)] {
            let s = set(PointSetKind::Stratified, dim, n, 5);
            let m = s.strata_per_axis().unwrap().to_vec();
            let len = s.design_len().unwrap();
            assert_eq!(len, m.iter().product::<u64>());
            assert!(len <= n);
            for rep in 0..3 {
                let pts = s.points(rep, 0, len as usize);
                let mut seen = vec![0u32; len as usize];
                for row in pts.chunks_exact(dim) {
                    let mut id = 0usize;
                    for j in (0..dim).rev() {
                        id = id * m[j] as usize + cell(row[j], m[j]);
                    }
                    seen[id] += 1;
                }
                assert!(seen.iter().all(|&c| c == 1), "n={n} d={dim}");
            }
        }
        assert_eq!(set(PointSetKind::Halton, 2, 8, 1).strata_per_axis(), None);
        assert_eq!(set(PointSetKind::Halton, 2, 8, 1).design_len(), None);
    }

    #[test]
    fn lhs_one_point_per_slab() {
        for (n, dim) in [(1000u64, 5usize), (1, 3), (2, 2), (3, 4), (4097, 2)] {
            let s = set(PointSetKind::LatinHypercube, dim, n, 11);
            assert_eq!(s.design_len(), Some(n));
            for rep in 0..2 {
                // Also the second block (points n..2n) is a Latin hypercube of its own.
                for block in 0..2 {
                    let pts = s.points(rep, block * n, n as usize);
                    for j in 0..dim {
                        let mut seen = vec![false; n as usize];
                        for row in pts.chunks_exact(dim) {
                            let c = cell(row[j], n);
                            assert!(!seen[c], "n={n} axis {j}: slab {c} twice");
                            seen[c] = true;
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn permutations_are_bijections_with_uniform_marginals() {
        for n in [1u64, 2, 3, 5, 16, 17, 1000, 4099] {
            let p = Perm::new(n, 12345);
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let y = p.apply(i);
                assert!(y < n && !seen[y as usize]);
                seen[y as usize] = true;
            }
        }
        // π(0) over many keys is uniform on 0..5.
        let mut counts = [0u32; 5];
        for key in 0..50_000u64 {
            counts[Perm::new(5, mix64(key)).apply(0) as usize] += 1;
        }
        assert!(counts.iter().all(|&c| (9_600..10_400).contains(&c)), "{counts:?}");
    }

    #[test]
    fn sobol_one_dimensional_nets() {
        let m = 12u32;
        let n = 1usize << m;
        let dim = 20;
        let s = set(PointSetKind::Sobol, dim, n as u64, 7);
        for rep in 0..3 {
            let pts = s.points(rep, 0, n);
            for j in 0..dim {
                let mut seen = vec![false; n];
                for row in pts.chunks_exact(dim) {
                    let c = cell(row[j], n as u64);
                    assert!(!seen[c], "rep {rep} axis {j}");
                    seen[c] = true;
                }
            }
            // Every aligned block of 2^k points is a (0,k,1)-net too (k = 4).
            for b in 0..(n / 16) {
                let mut seen = [false; 16];
                for row in pts[b * 16 * dim..(b + 1) * 16 * dim].chunks_exact(dim) {
                    let c = cell(row[5], 16);
                    assert!(!seen[c]);
                    seen[c] = true;
                }
            }
        }
    }

    #[test]
    fn sobol_two_dimensional_net() {
        let m = 10u32;
        let n = 1usize << m;
        let s = set(PointSetKind::Sobol, 4, n as u64, 99);
        for rep in 0..4 {
            let pts = s.points(rep, 0, n);
            for a in 0..=m {
                let (ca, cb) = (1u64 << a, 1u64 << (m - a));
                let mut seen = vec![false; n];
                for row in pts.chunks_exact(4) {
                    let id = cell(row[0], ca) * cb as usize + cell(row[1], cb);
                    assert!(!seen[id], "rep {rep} split {a}+{}", m - a);
                    seen[id] = true;
                }
            }
        }
    }

    #[test]
    fn sobol_unscrambled_core_matches_reference_directions() {
        // Undo nothing: check the Gray-code state against a direct XOR over the bits of i
        // (the classic, non-Gray enumeration gives the same set of 2^m points).
        let dirs = sobol_directions();
        assert_eq!(dirs.len(), MAX_SOBOL_DIM);
        assert_eq!(dirs[0][0], 1);
        assert_eq!(dirs[0][31], 1 << 31);
        let s = set(PointSetKind::Sobol, 10, 1 << 20, 0);
        for start in [0u32, 1, 5, 1023, 77777] {
            let (_, state) = s.sobol_setup(0, 0, start);
            let g = start ^ (start >> 1);
            for j in 0..10 {
                let mut v = 0u32;
                for (c, &m) in dirs[j].iter().enumerate() {
                    if g >> c & 1 == 1 {
                        v ^= m;
                    }
                }
                assert_eq!(state[j / LANES][j % LANES], v);
            }
        }
    }

    #[test]
    fn sobol_simd_and_portable_paths_agree() {
        for dim in [1usize, 6, 8, 11, 24] {
            let s = set(PointSetKind::Sobol, dim, 1 << 16, 3);
            let fast = s.points(1, 100, 3000);
            let mut slow = vec![0.0; fast.len()];
            fill_sobol_portable(&s, 1, 100, &mut slow);
            assert_eq!(fast, slow, "d={dim}");
        }
        // Every dimension of the all-lanes kernel (d ≤ 16) and one past it, with starts and
        // counts that leave a partial block at either end (or no whole block at all), and
        // runs that cross a 2^32 boundary.
        for dim in 1usize..=17 {
            let s = set(PointSetKind::Sobol, dim, 1 << 32, 5);
            for (start, count) in [(0u64, 1000usize), (7, 1), (3, 29), (13, 517), ((1 << 32) - 21, 50), (5 << 32, 64)] {
                let fast = s.points(2, start, count);
                let mut slow = vec![0.0; fast.len()];
                for (p, row) in slow.chunks_exact_mut(dim).enumerate() {
                    fill_sobol_portable(&s, 2, start + p as u64, row);
                }
                assert_eq!(fast, slow, "d={dim} start={start} count={count}");
            }
        }
    }

    /// The AVX-512 kernel's two bit reversals (GFNI and nibble table) give the same bits.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sobol_avx512_with_and_without_gfni_agree() {
        for dim in [1usize, 3, 6, 8, 13, 16] {
            let s = set(PointSetKind::Sobol, dim, 1 << 20, 11);
            let Some(pk) = &s.sobol_packed else { return };
            let n = 64 * pk.block();
            let keys = s.sobol_keys(1, 0);
            let first = 8 * pk.block() as u32;
            let (mut a, mut b) = (vec![0.0; n * dim], vec![0.0; n * dim]);
            super::super::sobol_avx512::fill_with(pk, &mut a, first, &s.sobol_state(first), &keys, true);
            super::super::sobol_avx512::fill_with(pk, &mut b, first, &s.sobol_state(first), &keys, false);
            assert_eq!(a, b, "d={dim}");
            assert_eq!(a, s.points(1, first as u64, n), "d={dim}");
        }
    }

    #[test]
    fn sobol_past_two_to_the_32_starts_a_fresh_scramble() {
        let s = set(PointSetKind::Sobol, 2, 1 << 32, 1);
        let across = s.points(0, (1 << 32) - 2, 4);
        assert!(across.iter().all(|&x| (0.0..1.0).contains(&x)));
        assert_eq!(&across[..4], &s.points(0, (1 << 32) - 2, 2)[..]);
        assert_eq!(&across[4..], &s.points(0, 1 << 32, 2)[..]);
        assert_ne!(s.points(0, 1 << 32, 2), s.points(0, 0, 2));
    }

    #[test]
    fn halton_stratifies_in_every_base() {
        let dim = 8; // bases 2 3 5 7 11 13 17 19
        let s = set(PointSetKind::Halton, dim, 1 << 20, 4);
        let bases = first_primes(dim);
        assert_eq!(bases, vec![2, 3, 5, 7, 11, 13, 17, 19]);
        for rep in 0..2 {
            for (j, &b) in bases.iter().enumerate() {
                for k in 1..=3u32 {
                    let n = b.pow(k);
                    if n > 20_000 {
                        continue;
                    }
                    // Starting at 0 and at the aligned block 5·b^k.
                    for first in [0u64, 5 * n] {
                        let pts = s.points(rep, first, n as usize);
                        let mut seen = vec![false; n as usize];
                        for row in pts.chunks_exact(dim) {
                            let c = cell(row[j], n);
                            assert!(!seen[c], "base {b}, b^{k}");
                            seen[c] = true;
                        }
                    }
                }
            }
        }
        // High dimensions: the 1000th prime is 7919.
        assert_eq!(first_primes(1000)[999], 7919);
        let s = set(PointSetKind::Halton, 1000, 1 << 20, 4);
        let n = 7919usize;
        let pts = s.points(0, 0, n);
        let mut seen = vec![false; n];
        for row in pts.chunks_exact(1000) {
            let c = cell(row[999], n as u64);
            assert!(!seen[c]);
            seen[c] = true;
        }
        // The table path (a big batch) and the on-the-fly path (single points) agree.
        let one_by_one: Vec<f64> = (0..50).flat_map(|i| s.points(0, i, 1)).collect();
        assert_eq!(one_by_one, pts[..50 * 1000].to_vec());
    }

    #[test]
    fn full_precision_low_bits() {
        for k in PointSetKind::ALL {
            for dim in [2usize, 1000] {
                if dim == 1000 && k == PointSetKind::Stratified {
                    continue;
                }
                let s = set(k, dim, 1 << 10, 8);
                let pts = s.points(0, 0, 64);
                for j in [0usize, 1, dim - 1] {
                    let fine = pts.chunks_exact(dim).filter(|r| (r[j] * 2f64.powi(40)).fract() != 0.0).count();
                    assert!(fine > 48, "{k} axis {j}: only {fine}/64 values with bits below 2^-40");
                }
            }
        }
    }

    #[test]
    fn qmc_integrates_smooth_6d_product() {
        let f = |x: &[f64]| -> f64 { x.iter().map(|&t| 1.0 + 0.5 * (2.0 * std::f64::consts::PI * t).cos()).product() };
        let n = 1usize << 14;
        for (k, tol) in [(PointSetKind::Sobol, 1e-3), (PointSetKind::Halton, 2e-3), (PointSetKind::Stratified, 5e-3)] {
            let s = set(k, 6, n as u64, 2024);
            let len = s.design_len().unwrap_or(n as u64) as usize;
            for rep in 0..3 {
                let pts = s.points(rep, 0, len);
                let mean = pts.chunks_exact(6).map(f).sum::<f64>() / len as f64;
                assert!((mean - 1.0).abs() < tol, "{k} rep {rep}: {mean}");
            }
        }
        // Mean over replicates of a simple integrand is unbiased (checked against MC noise).
        let s = set(PointSetKind::Sobol, 3, 16, 1);
        let reps = 4000;
        let mut acc = 0.0;
        for r in 0..reps {
            acc += s.points(r, 0, 1)[2];
        }
        let mean = acc / reps as f64;
        assert!((mean - 0.5).abs() < 4.0 * (1.0f64 / 12.0 / reps as f64).sqrt(), "{mean}");
    }

    /// FNV-1a over 64-bit words.
    fn fnv(words: impl Iterator<Item = u64>) -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        for w in words {
            for b in w.to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
            }
        }
        h
    }

    /// The direction table and the points made from it are bit-identical to those of the
    /// `sobol` crate (1.0.2, `JoeKuoD6::standard()`) that supplied the table before it
    /// became our own data: checksums captured with that crate.
    #[test]
    fn sobol_points_are_those_of_the_former_sobol_crate() {
        let dirs = sobol_directions();
        let table = fnv(dirs.iter().flat_map(|row| row.iter().map(|&v| v as u64)));
        let mut got = vec![("table".to_string(), table)];
        for (kind, dim, reps, count) in [
            (PointSetKind::Sobol, 1000usize, 1u64, 4096usize),
            (PointSetKind::Sobol, 16, 2, 4096),
            (PointSetKind::Sobol, 37, 2, 4096),
            (PointSetKind::SobolLms, 1000, 1, 2048),
            (PointSetKind::SobolLms, 21, 2, 4096),
        ] {
            let s = set(kind, dim, 1 << 20, 2024);
            let h = fnv((0..reps).flat_map(|r| s.points(r, 3, count)).map(f64::to_bits));
            got.push((format!("{} d={dim}", kind.name()), h));
        }
        let want: [(&str, u64); 6] = [
            ("table", 0xfdf8_2727_ff3a_e8b9),
            ("sobol d=1000", 0xbe6c_43bd_efd6_a16f),
            ("sobol d=16", 0x6cb8_a895_cf39_a0d0),
            ("sobol d=37", 0x8c1d_4538_6ca0_e4b7),
            ("sobol-lms d=1000", 0x4d94_2572_2b2e_7073),
            ("sobol-lms d=21", 0x409e_aca4_4554_8c30),
        ];
        for ((name, h), (wname, w)) in got.iter().zip(want) {
            assert_eq!((name.as_str(), *h), (wname, w));
        }
    }
}
