//! The Owen-scrambling hash of the Sobol kernels (`sequence`'s portable and AVX2 lanes,
//! `sobol_avx512`'s packed words) and of the render sampler: one definition of the bits.
//!
//! A Sobol value v (32 bits) is scrambled in bit-reversed order r = rev(v), where bit k of
//! the result of each step depends only on bits ≤ k of its input:
//!   r ← r ⊕ r·M1;  r ← r + add;  r ← r · mul (odd);  r ← r ⊕ r·M2;  r ← r ⊕ r·M3,
//! a nested uniform (Owen) permutation of v's binary digits keyed by (add, mul) per axis
//! (Laine–Karras 2011, the constants of Burley 2020). The 21 digits below the 32-bit net
//! come from a hash of (scrambled prefix, fill key): x = rev(r)·2⁻³² + ⌊h / 2¹¹⌋·2⁻⁵³.

const TWO_M32: f64 = 1.0 / 4_294_967_296.0;
const TWO_M53: f64 = 1.0 / 9_007_199_254_740_992.0;

/// Sobol axes are processed eight at a time (one SIMD register of u32).
pub(super) const LANES: usize = 8;
pub(super) type Lane = [u32; LANES];
/// The constants of the Owen-scrambling hash (`scramble_lanes`).
pub(super) const OWEN_M1: u32 = 0x3d20_adea;
pub(super) const OWEN_M2: u32 = 0x0552_6c56;
pub(super) const OWEN_M3: u32 = 0x53a2_2864;
pub(super) const OWEN_FILL_M1: u32 = 0x9e37_79b1;
pub(super) const OWEN_FILL_M2: u32 = 0x85eb_ca6b;

/// One group of eight axes' keys.
#[derive(Clone, Copy, Debug)]
pub(super) struct LaneKeys {
    pub(super) add: Lane,
    pub(super) mul: Lane,
    pub(super) fill: Lane,
}

/// Owen scrambling of 8 bit-reversed Sobol values and their conversion to f64.
/// In the reversed order bit k of each step's output depends only on bits ≤ k of its input
/// (add, odd multiply, xor with an even multiple), so each step is a nested permutation of
/// the binary digits: the structure of Laine–Karras (2011), with the constants of
/// Burley (2020) and a per-axis key in the add and the multiply.
#[inline(always)]
pub(super) fn scramble_lanes(v: &Lane, k: &LaneKeys) -> [f64; LANES] {
    let mut out = [0.0f64; LANES];
    for l in 0..LANES {
        let mut x = v[l];
        x ^= x.wrapping_mul(OWEN_M1);
        x = x.wrapping_add(k.add[l]);
        x = x.wrapping_mul(k.mul[l]);
        x ^= x.wrapping_mul(OWEN_M2);
        x ^= x.wrapping_mul(OWEN_M3);
        let hi = x.reverse_bits();
        // Digits 33..53: what a full nested scramble gives below the 32-bit net, a hash of
        // the (unique) scrambled prefix and the key.
        let mut h = (hi ^ k.fill[l]).wrapping_mul(OWEN_FILL_M1);
        h ^= h >> 16;
        h = h.wrapping_mul(OWEN_FILL_M2);
        h ^= h >> 13;
        out[l] = hi as f64 * TWO_M32 + (h >> 11) as f64 * TWO_M53;
    }
    out
}

/// The Owen-scrambling hash of [`scramble_lanes`] on one word, for callers outside the
/// lane kernels (the render sampler). `x` holds the digits of a value in [0,1) bit-reversed
/// (bit 0 the most significant digit); every output bit depends on the same input bit and
/// the ones below it only (xor with an even multiple, add, odd multiply), and flips it by
/// a function of them, so `owen_hash(x, ..).reverse_bits()` is a nested scramble of the
/// value keyed by (add, mul): Laine–Karras / Burley 2020. Exactly the 32 bits of
/// `scramble_lanes` (checked in the tests).
#[inline(always)]
pub(crate) fn owen_hash(mut x: u32, add: u32, mul: u32) -> u32 {
    x ^= x.wrapping_mul(OWEN_M1);
    x = x.wrapping_add(add);
    x = x.wrapping_mul(mul);
    x ^= x.wrapping_mul(OWEN_M2);
    x ^= x.wrapping_mul(OWEN_M3);
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;

    #[test]
    fn owen_hash_matches_the_lane_kernel() {
        let mut rng = Pcg32::new(77, 1);
        for _ in 0..1000 {
            let v: Lane = std::array::from_fn(|_| rng.next_u32());
            let k = LaneKeys { add: std::array::from_fn(|_| rng.next_u32()), mul: std::array::from_fn(|_| rng.next_u32() | 1), fill: [0; LANES] };
            let f = scramble_lanes(&v, &k);
            for l in 0..LANES {
                let hi = owen_hash(v[l], k.add[l], k.mul[l]).reverse_bits();
                assert_eq!((f[l] * 4_294_967_296.0).floor() as u32, hi);
            }
        }
    }
}
