//! The Owen-scrambled Sobol kernel of `sequence` for AVX-512, d ≤ 16, with every lane busy.
//!
//! Blocks of B = 16 / gcd(d, 16) consecutive points (B a power of two) fill R = B·d / 16
//! words of 16 u32 lanes exactly, one lane per output coordinate (d = 6: 8 points in 3 words).
//! For i₀ a multiple of B and k < B the Gray code splits, g(i₀ + k) = g(i₀) ⊕ g(k), so
//!   v_j(i₀ + k) = v_j(g(i₀)) ⊕ T_kj,   T_kj = ⊕_{bits c of g(k)} m_jc,
//! one XOR with a fixed table per word; the next block's state is
//!   v(g(i₀ + B)) = v(g(i₀)) ⊕ m_{log₂B − 1} ⊕ m_{tz(i₀ + B)}   (g(B − 1) = B/2),
//! one XOR with a table row per word. Each lane then runs exactly the hash of
//! `sobol_owen::scramble_lanes` (same keys per axis), so the points are bit-identical.
//! The 53-bit result x = hi·2⁻³² + ⌊h / 2¹¹⌋·2⁻⁵³ is built as one exact u64,
//! (hi·2³² + (h ∧ ¬(2¹¹ − 1))) · 2⁻⁶⁴: 53 significant bits, so its conversion and the
//! power-of-two scale are exact. Pairing the 32-bit halves into u64s (unpack low / high)
//! interleaves lanes within 128-bit groups; the tables are laid out in that permuted order
//! (`slot`) so the two f64 vectors of a word come out in memory order.

use std::arch::x86_64::*;

use super::sobol_owen::{LaneKeys, LANES, OWEN_FILL_M1, OWEN_FILL_M2, OWEN_M1, OWEN_M2, OWEN_M3};

/// u32 lanes per word.
const W: usize = 16;
type Word = [u32; W];

/// Most dimensions this kernel takes (R ≤ 16 words of state).
pub(super) const MAX_DIM: usize = 16;

/// Offset, within the 16 f64 of a word, of the value lane `l` becomes after the unpacks.
const fn slot(l: usize) -> usize {
    let (group, r) = (l / 4, l % 4);
    if r < 2 {
        2 * group + r
    } else {
        8 + 2 * group + r - 2
    }
}

const fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Per-dimension tables, made once per point set: T (tab) and the state steps.
#[derive(Clone, Debug)]
pub(super) struct Packed {
    dim: usize,
    /// Points per block (B).
    block: usize,
    /// Words per block (R).
    words: usize,
    tab: Vec<Word>,
    /// step[c·R + q] = m_c ⊕ m_{log₂B − 1} (m_c alone when B = 1), lane-mapped like tab.
    step: Vec<Word>,
}

impl Packed {
    /// `dirs[j][c]`: the bit-reversed direction numbers of axis j. None above MAX_DIM, or
    /// where the CPU lacks AVX-512 (so a `Packed` exists only where the kernel runs).
    pub(super) fn new(dim: usize, dirs: &[[u32; 32]]) -> Option<Packed> {
        if dim == 0 || dim > MAX_DIM || dirs.len() < dim || !available() {
            return None;
        }
        let block = W / gcd(dim, W);
        let words = block * dim / W;
        let half = block.trailing_zeros().saturating_sub(1) as usize;
        let mut tab = vec![[0u32; W]; words];
        let mut step = vec![[0u32; W]; 32 * words];
        for q in 0..words {
            for l in 0..W {
                let flat = q * W + slot(l);
                let (k, j) = (flat / dim, flat % dim);
                let g = k ^ (k >> 1);
                tab[q][l] = (0..32).filter(|c| g >> c & 1 == 1).fold(0, |v, c| v ^ dirs[j][c]);
                for c in 0..32 {
                    let extra = if block > 1 { dirs[j][half] } else { 0 };
                    step[c * words + q][l] = dirs[j][c] ^ extra;
                }
            }
        }
        Some(Packed { dim, block, words, tab, step })
    }

    /// Points per block: `fill` takes whole blocks starting at a multiple of this index.
    pub(super) fn block(&self) -> usize {
        self.block
    }
}

/// Whether this CPU runs the kernel.
fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512bw") && std::arch::is_x86_feature_detected!("avx512dq")
}

fn has_gfni() -> bool {
    std::arch::is_x86_feature_detected!("gfni")
}

/// Points first.. of one 2^32 segment, whole blocks (rows.len() a multiple of B·d,
/// `first` a multiple of B); `state[j / 8][j % 8]` = v_j(g(first)); `keys` as in
/// `sequence`.
pub(super) fn fill(pk: &Packed, rows: &mut [f64], first: u32, state: &[[u32; LANES]], keys: &[LaneKeys]) {
    fill_with(pk, rows, first, state, keys, true)
}

/// `fill`, with the GFNI bit reversal only if `gfni` (and the CPU has it).
pub(super) fn fill_with(pk: &Packed, rows: &mut [f64], first: u32, state: &[[u32; LANES]], keys: &[LaneKeys], gfni: bool) {
    let gfni = gfni && has_gfni();
    let (d, r) = (pk.dim, pk.words);
    debug_assert!(rows.len().is_multiple_of(pk.block * d) && (first as usize).is_multiple_of(pk.block));
    let lane_of = |q: usize, l: usize| (q * W + slot(l)) % d;
    let word = |f: &dyn Fn(usize) -> u32, q: usize| -> Word { std::array::from_fn(|l| f(lane_of(q, l))) };
    let mut st = [[0u32; W]; MAX_DIM];
    let mut wk = [[[0u32; W]; 3]; MAX_DIM];
    for q in 0..r {
        st[q] = word(&|j| state[j / LANES][j % LANES], q);
        wk[q] = [word(&|j| keys[j / LANES].add[j % LANES], q), word(&|j| keys[j / LANES].mul[j % LANES], q), word(&|j| keys[j / LANES].fill[j % LANES], q)];
    }
    macro_rules! by_dim {
        ($($n:literal)*) => {
            match (d, gfni) {
                // SAFETY: a `Packed` exists only on CPUs with AVX-512 (`Packed::new`); gfni
                // was checked just now.
                $(($n, true) => unsafe { run_gfni::<$n>(pk, rows, first, &mut st, &wk) },
                  ($n, false) => unsafe { run_plain::<$n>(pk, rows, first, &mut st, &wk) },)*
                _ => unreachable!("Packed::new caps the dimension"),
            }
        };
    }
    by_dim!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16);
}

#[target_feature(enable = "avx512f,avx512bw,avx512dq,gfni")]
fn run_gfni<const D: usize>(pk: &Packed, rows: &mut [f64], first: u32, st: &mut [Word; MAX_DIM], wk: &[[Word; 3]; MAX_DIM]) {
    run::<D, true>(pk, rows, first, st, wk)
}

#[target_feature(enable = "avx512f,avx512bw,avx512dq")]
fn run_plain<const D: usize>(pk: &Packed, rows: &mut [f64], first: u32, st: &mut [Word; MAX_DIM], wk: &[[Word; 3]; MAX_DIM]) {
    run::<D, false>(pk, rows, first, st, wk)
}

#[inline(always)]
fn load(w: &Word) -> __m512i {
    // SAFETY: a Word is 64 readable bytes; the load is unaligned.
    unsafe { _mm512_loadu_si512(w.as_ptr().cast()) }
}

#[inline(always)]
fn run<const D: usize, const GFNI: bool>(pk: &Packed, rows: &mut [f64], first: u32, st: &mut [Word; MAX_DIM], wk: &[[Word; 3]; MAX_DIM]) {
    let b = W / gcd(D, W);
    let r = b * D / W;
    // SAFETY (all intrinsics below): the caller's target features include avx512f/bw/dq
    // (and gfni when GFNI); loads and stores go through Words and chunks of `rows` of the
    // exact length written.
    unsafe {
        let mut state = [_mm512_setzero_si512(); MAX_DIM];
        for q in 0..r {
            state[q] = load(&st[q]);
        }
        let mut i = first;
        for blk in rows.chunks_exact_mut(b * D) {
            for q in 0..r {
                let v = _mm512_xor_si512(state[q], load(&pk.tab[q]));
                let [add, mul, fill] = &wk[q];
                let (lo, hi) = scramble::<GFNI>(v, load(add), load(mul), load(fill));
                let out = blk.as_mut_ptr().add(q * W);
                _mm512_storeu_pd(out, lo);
                _mm512_storeu_pd(out.add(8), hi);
            }
            i = i.wrapping_add(b as u32);
            let c = (i.trailing_zeros() & 31) as usize;
            let step = &pk.step[c * r..c * r + r];
            for q in 0..r {
                state[q] = _mm512_xor_si512(state[q], load(&step[q]));
            }
        }
        for q in 0..r {
            _mm512_storeu_si512(st[q].as_mut_ptr().cast(), state[q]);
        }
    }
}

/// `sobol_owen::scramble_lanes` on 16 lanes, returned as the two f64 halves in slot order.
#[inline(always)]
unsafe fn scramble<const GFNI: bool>(v: __m512i, add: __m512i, mul: __m512i, fill: __m512i) -> (__m512d, __m512d) {
    let c = |k: u32| _mm512_set1_epi32(k as i32);
    let mut x = v;
    x = _mm512_xor_si512(x, _mm512_mullo_epi32(x, c(OWEN_M1)));
    x = _mm512_add_epi32(x, add);
    x = _mm512_mullo_epi32(x, mul);
    x = _mm512_xor_si512(x, _mm512_mullo_epi32(x, c(OWEN_M2)));
    x = _mm512_xor_si512(x, _mm512_mullo_epi32(x, c(OWEN_M3)));
    // Bit reversal: bytes within each u32, then bits within each byte.
    #[rustfmt::skip]
    let bswap = _mm512_set_epi8(
        12, 13, 14, 15, 8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3,
        12, 13, 14, 15, 8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3,
        12, 13, 14, 15, 8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3,
        12, 13, 14, 15, 8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3);
    x = _mm512_shuffle_epi8(x, bswap);
    let hi = if GFNI {
        // The 8×8 bit matrix that reverses the bits of a byte.
        _mm512_gf2p8affine_epi64_epi8::<0>(x, _mm512_set1_epi64(0x8040_2010_0804_0201u64 as i64))
    } else {
        let nib = _mm512_set1_epi8(0x0f);
        let rev = _mm512_broadcast_i32x4(_mm_setr_epi8(0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15));
        let low = _mm512_shuffle_epi8(_mm512_slli_epi16::<4>(rev), _mm512_and_si512(x, nib));
        let high = _mm512_shuffle_epi8(rev, _mm512_and_si512(_mm512_srli_epi16::<4>(x), nib));
        _mm512_or_si512(low, high)
    };
    let mut h = _mm512_mullo_epi32(_mm512_xor_si512(hi, fill), c(OWEN_FILL_M1));
    h = _mm512_xor_si512(h, _mm512_srli_epi32::<16>(h));
    h = _mm512_mullo_epi32(h, c(OWEN_FILL_M2));
    h = _mm512_xor_si512(h, _mm512_srli_epi32::<13>(h));
    let low21 = _mm512_and_si512(h, c(!0x7ff));
    let scale = _mm512_set1_pd(1.0 / 18_446_744_073_709_551_616.0);
    let a = _mm512_cvtepu64_pd(_mm512_unpacklo_epi32(low21, hi));
    let b = _mm512_cvtepu64_pd(_mm512_unpackhi_epi32(low21, hi));
    (_mm512_mul_pd(a, scale), _mm512_mul_pd(b, scale))
}
