//! Sobol points under a linear matrix scramble and a digital shift (Matoušek 1998; "LMS+DS"
//! in qmcpy, scipy's default scramble), carried to 53 bits:
//!   y = L·v ⊕ e  over GF(2),   x = ⌊y / 2¹¹⌋ · 2⁻⁵³,
//! with v the 32 digits of the Sobol point (Joe–Kuo directions, Gray-code order), L a random
//! 64×32 lower-triangular matrix with unit diagonal (output digit k depends on input digits
//! ≤ k, so every 2^m block stays a (t,m,s)-net) and e a random 64-digit shift (so every point
//! is uniform on [0,1): the estimator is unbiased). L is linear, so L·(⊕_c V_c) = ⊕_c L·V_c:
//! the scrambled direction numbers are computed once per (replicate, axis) and each
//! coordinate then costs one XOR. Digits below 32 are linear in the upper ones, not random
//! as in Owen's nested scramble: on smooth low-dimensional integrands this places points
//! like a shifted lattice and the error falls faster; Owen's scramble has the stronger
//! worst-case guarantees.

use super::rng::Pcg32;

const TAG_LMS: u64 = 0x534f_424c_4d53_3031;
const TWO_M53: f64 = 1.0 / 9_007_199_254_740_992.0;

/// L·v for one axis: rows[k] is the mask of input digits feeding output digit k (MSB first).
fn scramble_matrix(rng: &mut Pcg32) -> [u32; 64] {
    let mut rows = [0u32; 64];
    for (k, row) in rows.iter_mut().enumerate() {
        let r = rng.next_u32();
        *row = if k < 32 {
            // digits 0..=k of v (v's MSB is digit 0), digit k itself always on
            let keep = if k == 31 { u32::MAX } else { !(u32::MAX >> (k + 1)) };
            (r & keep) | (1u32 << (31 - k))
        } else {
            r
        };
    }
    rows
}

/// The 64-digit image of a 32-digit direction number.
fn times(rows: &[u32; 64], v: u32) -> u64 {
    let mut y = 0u64;
    for (k, row) in rows.iter().enumerate() {
        y |= (((row & v).count_ones() & 1) as u64) << (63 - k);
    }
    y
}

/// Scrambled directions (32 per axis) and shifts of one (replicate, block).
fn setup(dirs: &[[u32; 32]], dim: usize, seed: u64, replicate: u64, block: u64) -> (Vec<[u64; 32]>, Vec<u64>) {
    let mut scrambled = Vec::with_capacity(dim);
    let mut shifts = Vec::with_capacity(dim);
    for (axis, d) in dirs.iter().take(dim).enumerate() {
        let mut rng = Pcg32::for_sample(seed ^ TAG_LMS, replicate, block.wrapping_mul(1 << 20).wrapping_add(axis as u64));
        let rows = scramble_matrix(&mut rng);
        let mut c = [0u64; 32];
        for (ci, &v) in c.iter_mut().zip(d.iter()) {
            *ci = times(&rows, v.reverse_bits());
        }
        scrambled.push(c);
        shifts.push(rng.next_u64());
    }
    (scrambled, shifts)
}

/// Points start..start+count (count = out.len()/dim) of replicate `replicate`, row-major.
/// `dirs` holds the bit-reversed direction numbers per axis (as the Owen kernel keeps them).
/// Indices past 2³² start a fresh scramble, as for the Owen-scrambled kind.
pub(crate) fn fill(dirs: &[[u32; 32]], dim: usize, seed: u64, replicate: u64, start: u64, out: &mut [f64]) {
    let count = out.len() / dim;
    let mut p = 0usize;
    let mut index = start;
    while p < count {
        let block = index >> 32;
        let local = index as u32;
        let seg = ((count - p) as u64).min((1u64 << 32) - local as u64) as usize;
        let (c, mut state) = setup(dirs, dim, seed, replicate, block);
        let gray = local ^ (local >> 1);
        for (j, s) in state.iter_mut().enumerate() {
            for (bit, cj) in c[j].iter().enumerate() {
                if gray >> bit & 1 == 1 {
                    *s ^= cj;
                }
            }
        }
        let rows = &mut out[p * dim..(p + seg) * dim];
        let mut i = local;
        for (n, row) in rows.chunks_exact_mut(dim).enumerate() {
            if n > 0 {
                // gray(i) ⊕ gray(i − 1) = 2^tz(i)
                let bit = i.trailing_zeros() as usize;
                for (s, cj) in state.iter_mut().zip(&c) {
                    *s ^= cj[bit];
                }
            }
            for (x, s) in row.iter_mut().zip(&state) {
                // < 2^53, so the signed conversion (one instruction without AVX-512) is exact
                *x = ((s >> 11) as i64) as f64 * TWO_M53;
            }
            i = i.wrapping_add(1);
        }
        p += seg;
        index = index.wrapping_add(seg as u64);
    }
}

#[cfg(test)]
mod tests {
    use crate::mc::estimate::Estimate;
    use crate::mc::sequence::{PointSet, PointSetKind};

    fn points(n: u64, dim: usize, seed: u64, replicate: u64, start: u64) -> Vec<f64> {
        PointSet::new(PointSetKind::SobolLms, dim, 1 << 32, seed).unwrap().points(replicate, start, n as usize)
    }

    #[test]
    fn every_block_is_a_net_in_each_axis_and_in_the_first_two() {
        let m = 10;
        let n = 1u64 << m;
        for rep in 0..3 {
            let p = points(n, 4, 7, rep, 0);
            assert!(p.iter().all(|&x| (0.0..1.0).contains(&x)));
            for j in 0..4 {
                let mut seen = vec![false; n as usize];
                for i in 0..n as usize {
                    let c = (p[i * 4 + j] * n as f64) as usize;
                    assert!(!seen[c], "axis {j}: two points in interval {c}");
                    seen[c] = true;
                }
            }
            // (0, m, 2)-net in axes 0 and 1: every elementary box of volume 2^-m holds one point
            for a in 0..=m {
                let (nx, ny) = (1usize << a, 1usize << (m - a));
                let mut seen = vec![false; n as usize];
                for i in 0..n as usize {
                    let c = (p[i * 4] * nx as f64) as usize * ny + (p[i * 4 + 1] * ny as f64) as usize;
                    assert!(!seen[c], "split {a}: box {c} twice");
                    seen[c] = true;
                }
            }
        }
    }

    #[test]
    fn pure_function_of_the_index_with_full_precision() {
        let whole = points(1000, 3, 1, 2, 500);
        let mut halves = points(400, 3, 1, 2, 500);
        halves.extend(points(600, 3, 1, 2, 900));
        assert_eq!(whole, halves);
        assert_ne!(points(10, 3, 1, 3, 0), points(10, 3, 1, 2, 0));
        assert!(whole.iter().any(|&x| (x * 2f64.powi(40)).fract() != 0.0), "values look like 32-bit numbers");
    }

    #[test]
    fn unbiased_and_its_error_bar_is_honest() {
        // ∫ exp(x) over [0,1]: mean over 400 scrambles of 64-point means.
        let truth = std::f64::consts::E - 1.0;
        let mut e = Estimate::new();
        for rep in 0..400 {
            let p = points(64, 1, 3, rep, 0);
            e.add(p.iter().map(|x| x.exp()).sum::<f64>() / 64.0);
        }
        assert!((e.mean() - truth).abs() < 4.0 * e.std_error(), "{} vs {truth}", e.mean());
    }

    #[test]
    fn smooth_1d_error_falls_faster_than_under_owen_scrambling() {
        // The variance of a 2^14-point estimate of ∫ exp over replicates, both scrambles.
        let spread = |kind| {
            let set = PointSet::new(kind, 1, 1 << 32, 5).unwrap();
            let mut e = Estimate::new();
            for rep in 0..32 {
                let p = set.points(rep, 0, 1 << 14);
                e.add(p.iter().map(|x| x.exp()).sum::<f64>() / (1 << 14) as f64);
            }
            e.std_dev()
        };
        let (lms, owen) = (spread(PointSetKind::SobolLms), spread(PointSetKind::Sobol));
        assert!(lms < owen, "LMS {lms} vs Owen {owen}");
    }
}
