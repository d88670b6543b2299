//! The lane types of the lane kernel: `Floats` (LANES f32), `Ints` (LANES i32), `Bools`
//! (LANES lane masks, all bits set = true) and `V3` (a 3-vector of `Floats`, one vector per
//! lane, stored by component: structure of arrays). Every operation is the scalar one
//! applied lane by lane,
//!   (a ⊙ b)ᵢ = aᵢ ⊙ bᵢ,   select(m, a, b)ᵢ = mᵢ ? aᵢ : bᵢ,
//! written as a loop over a `[_; LANES]` that LLVM turns into vector instructions for the
//! caller's target features (`#[target_feature]`, see mod.rs): one zmm instruction under
//! AVX-512, two ymm ones under AVX2 (`vaddps`, `vcmpps`, `vblendvps`, `vsqrtps`, …), four
//! SSE2 / NEON ones on the portable path. Everything is `#[inline(always)]` so that it is
//! compiled inside the caller's target features: a call across a function compiled
//! without them would pass the lanes through memory.
//!
//! Comparisons follow IEEE: with a NaN operand every comparison but `ne` is false, so
//! `!(x > 0)` style guards keep refusing NaN as the scalar code does.

use glam::Vec3;
use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

/// Paths per packet: one AVX-512 register of f32, two AVX2 ones (mod.rs).
pub const LANES: usize = 16;

#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Floats(pub [f32; LANES]);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(64))]
pub struct Ints(pub [i32; LANES]);

/// Lane masks: −1 (all bits) for true, 0 for false.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(64))]
pub struct Bools(pub [i32; LANES]);

macro_rules! lanewise {
    ($a:expr, $i:ident => $e:expr) => {{
        let _ = &$a;
        let mut out = [Default::default(); LANES];
        for $i in 0..LANES {
            out[$i] = $e;
        }
        out
    }};
}

impl Floats {
    pub const ZERO: Floats = Floats([0.0; LANES]);
    pub const ONE: Floats = Floats([1.0; LANES]);

    #[inline(always)]
    pub fn splat(x: f32) -> Floats {
        Floats([x; LANES])
    }
    #[inline(always)]
    pub fn sqrt(self) -> Floats {
        Floats(lanewise!(self, i => self.0[i].sqrt()))
    }
    #[inline(always)]
    pub fn abs(self) -> Floats {
        Floats(lanewise!(self, i => self.0[i].abs()))
    }
    /// aᵢ < bᵢ ? aᵢ : bᵢ (`vminps`: b where either is NaN).
    #[inline(always)]
    pub fn min(self, b: Floats) -> Floats {
        Floats(lanewise!(self, i => if self.0[i] < b.0[i] { self.0[i] } else { b.0[i] }))
    }
    /// aᵢ > bᵢ ? aᵢ : bᵢ (`vmaxps`).
    #[inline(always)]
    pub fn max(self, b: Floats) -> Floats {
        Floats(lanewise!(self, i => if self.0[i] > b.0[i] { self.0[i] } else { b.0[i] }))
    }
    #[inline(always)]
    pub fn lt(self, b: Floats) -> Bools {
        Bools(lanewise!(self, i => -((self.0[i] < b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn le(self, b: Floats) -> Bools {
        Bools(lanewise!(self, i => -((self.0[i] <= b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn gt(self, b: Floats) -> Bools {
        Bools(lanewise!(self, i => -((self.0[i] > b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn ge(self, b: Floats) -> Bools {
        Bools(lanewise!(self, i => -((self.0[i] >= b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn eq(self, b: Floats) -> Bools {
        Bools(lanewise!(self, i => -((self.0[i] == b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn ne(self, b: Floats) -> Bools {
        Bools(lanewise!(self, i => -((self.0[i] != b.0[i]) as i32)))
    }
    /// Finite (not ±∞, not NaN).
    #[inline(always)]
    pub fn is_finite(self) -> Bools {
        self.abs().lt(Floats::splat(f32::INFINITY))
    }
    #[inline(always)]
    pub fn to_bits(self) -> Ints {
        Ints(lanewise!(self, i => self.0[i].to_bits() as i32))
    }
    #[inline(always)]
    pub fn from_bits(b: Ints) -> Floats {
        Floats(lanewise!(b, i => f32::from_bits(b.0[i] as u32)))
    }
    /// mᵢ ? aᵢ : bᵢ.
    #[inline(always)]
    pub fn select(m: Bools, a: Floats, b: Floats) -> Floats {
        Floats(lanewise!(m, i => if m.0[i] < 0 { a.0[i] } else { b.0[i] }))
    }
    /// The least lane of those in `m` (+∞ where `m` is empty).
    #[inline(always)]
    pub fn min_over(self, m: Bools) -> f32 {
        let v = Floats::select(m, self, Floats::splat(f32::INFINITY));
        let mut least = v.0[0];
        for i in 1..LANES {
            least = if v.0[i] < least { v.0[i] } else { least };
        }
        least
    }
    /// 1.0 with the sign of each lane (±0 gives ±1), as `1.0f32.copysign(x)`.
    #[inline(always)]
    pub fn sign_of(self) -> Floats {
        Floats(lanewise!(self, i => 1.0f32.copysign(self.0[i])))
    }
}

impl Ints {
    #[inline(always)]
    pub fn splat(x: i32) -> Ints {
        Ints([x; LANES])
    }
    #[inline(always)]
    pub fn lt(self, b: Ints) -> Bools {
        Bools(lanewise!(self, i => -((self.0[i] < b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn ge(self, b: Ints) -> Bools {
        Bools(lanewise!(self, i => -((self.0[i] >= b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn select(m: Bools, a: Ints, b: Ints) -> Ints {
        Ints(lanewise!(m, i => if m.0[i] < 0 { a.0[i] } else { b.0[i] }))
    }
}

impl Bools {
    pub const NONE: Bools = Bools([0; LANES]);
    pub const ALL: Bools = Bools([-1; LANES]);

    #[inline(always)]
    pub fn splat(b: bool) -> Bools {
        Bools([-(b as i32); LANES])
    }
    /// Lane i is set.
    #[inline(always)]
    pub fn at(self, i: usize) -> bool {
        self.0[i] < 0
    }
    #[inline(always)]
    pub fn set(&mut self, i: usize, b: bool) {
        self.0[i] = -(b as i32);
    }
    /// Bit i set iff lane i is (`vmovmskps`).
    #[inline(always)]
    pub fn bits(self) -> u32 {
        #[cfg(target_arch = "x86_64")]
        if cfg!(target_feature = "avx") || crate::geometry::bvh8::has_avx2() {
            // SAFETY: AVX is there (compiled in, or detected at run time: then this is
            // inlined into the AVX2 copy of the kernel, mod.rs).
            return unsafe { avx_bits(&self) };
        }
        let mut b = 0u32;
        for i in 0..LANES {
            b |= ((self.0[i] < 0) as u32) << i;
        }
        b
    }
    /// The mask with lane i set iff bit i of `bits` is.
    #[inline(always)]
    pub fn from_bits(bits: u32) -> Bools {
        Bools(lanewise!(bits, i => -(((bits >> i) & 1) as i32)))
    }
    #[inline(always)]
    pub fn any(self) -> bool {
        self.bits() != 0
    }
    #[inline(always)]
    pub fn count(self) -> u32 {
        self.bits().count_ones()
    }
    #[inline(always)]
    pub fn and_not(self, b: Bools) -> Bools {
        self & !b
    }
}

/// The sign bits of the i32 lanes (`vmovmskps`, eight at a time).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn avx_bits(m: &Bools) -> u32 {
    use std::arch::x86_64::{_mm256_castsi256_ps, _mm256_loadu_si256, _mm256_movemask_ps};
    let mut b = 0u32;
    for (k, half) in m.0.chunks_exact(8).enumerate() {
        b |= (_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_loadu_si256(half.as_ptr().cast()))) as u32) << (8 * k);
    }
    b
}

macro_rules! binary {
    ($t:ident, $trait:ident, $f:ident, $op:tt) => {
        impl $trait for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, b: $t) -> $t {
                $t(lanewise!(self, i => self.0[i] $op b.0[i]))
            }
        }
    };
}
binary!(Floats, Add, add, +);
binary!(Floats, Sub, sub, -);
binary!(Floats, Mul, mul, *);
binary!(Floats, Div, div, /);
binary!(Bools, BitAnd, bitand, &);
binary!(Bools, BitOr, bitor, |);
binary!(Bools, BitXor, bitxor, ^);

impl Add for Ints {
    type Output = Ints;
    /// Wrapping, lane by lane.
    #[inline(always)]
    fn add(self, b: Ints) -> Ints {
        Ints(lanewise!(self, i => self.0[i].wrapping_add(b.0[i])))
    }
}

impl Mul<f32> for Floats {
    type Output = Floats;
    #[inline(always)]
    fn mul(self, b: f32) -> Floats {
        self * Floats::splat(b)
    }
}
impl Add<f32> for Floats {
    type Output = Floats;
    #[inline(always)]
    fn add(self, b: f32) -> Floats {
        self + Floats::splat(b)
    }
}
impl Sub<f32> for Floats {
    type Output = Floats;
    #[inline(always)]
    fn sub(self, b: f32) -> Floats {
        self - Floats::splat(b)
    }
}
impl Neg for Floats {
    type Output = Floats;
    #[inline(always)]
    fn neg(self) -> Floats {
        Floats(lanewise!(self, i => -self.0[i]))
    }
}
impl Not for Bools {
    type Output = Bools;
    #[inline(always)]
    fn not(self) -> Bools {
        Bools(lanewise!(self, i => !self.0[i]))
    }
}

/// LANES 3-vectors by component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3 {
    pub x: Floats,
    pub y: Floats,
    pub z: Floats,
}

impl V3 {
    pub const ZERO: V3 = V3 { x: Floats::ZERO, y: Floats::ZERO, z: Floats::ZERO };

    #[inline(always)]
    pub fn splat(v: Vec3) -> V3 {
        V3 { x: Floats::splat(v.x), y: Floats::splat(v.y), z: Floats::splat(v.z) }
    }
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Vec3 {
        Vec3::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, v: Vec3) {
        (self.x.0[i], self.y.0[i], self.z.0[i]) = (v.x, v.y, v.z);
    }
    #[inline(always)]
    pub fn dot(self, b: V3) -> Floats {
        self.x * b.x + self.y * b.y + self.z * b.z
    }
    #[inline(always)]
    pub fn cross(self, b: V3) -> V3 {
        V3 { x: self.y * b.z - self.z * b.y, y: self.z * b.x - self.x * b.z, z: self.x * b.y - self.y * b.x }
    }
    #[inline(always)]
    pub fn length_squared(self) -> Floats {
        self.dot(self)
    }
    #[inline(always)]
    pub fn scale(self, s: Floats) -> V3 {
        V3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    #[inline(always)]
    /// Component by component (a colour times a colour).
    pub fn mul_each(self, b: V3) -> V3 {
        V3 { x: self.x * b.x, y: self.y * b.y, z: self.z * b.z }
    }
    #[inline(always)]
    pub fn abs(self) -> V3 {
        V3 { x: self.x.abs(), y: self.y.abs(), z: self.z.abs() }
    }
    #[inline(always)]
    pub fn max_element(self) -> Floats {
        self.x.max(self.y).max(self.z)
    }
    /// v/|v| (glam's `normalize`: no guard).
    #[inline(always)]
    pub fn normalize(self) -> V3 {
        self.scale(Floats::ONE / self.length_squared().sqrt())
    }
    /// glam's `normalize_or_zero`: v/|v| where 1/|v| is finite and positive, else 0.
    #[inline(always)]
    pub fn normalize_or_zero(self) -> V3 {
        let rcp = Floats::ONE / self.length_squared().sqrt();
        let ok = rcp.is_finite() & rcp.gt(Floats::ZERO);
        V3::select(ok, self.scale(rcp), V3::ZERO)
    }
    #[inline(always)]
    pub fn select(m: Bools, a: V3, b: V3) -> V3 {
        V3 { x: Floats::select(m, a.x, b.x), y: Floats::select(m, a.y, b.y), z: Floats::select(m, a.z, b.z) }
    }
    /// Any component ≠ 0 (a colour that is not black).
    #[inline(always)]
    pub fn any_nonzero(self) -> Bools {
        self.x.ne(Floats::ZERO) | self.y.ne(Floats::ZERO) | self.z.ne(Floats::ZERO)
    }
}

impl From<[Floats; 3]> for V3 {
    #[inline(always)]
    fn from([x, y, z]: [Floats; 3]) -> V3 {
        V3 { x, y, z }
    }
}

impl Add for V3 {
    type Output = V3;
    #[inline(always)]
    fn add(self, b: V3) -> V3 {
        V3 { x: self.x + b.x, y: self.y + b.y, z: self.z + b.z }
    }
}
impl Sub for V3 {
    type Output = V3;
    #[inline(always)]
    fn sub(self, b: V3) -> V3 {
        V3 { x: self.x - b.x, y: self.y - b.y, z: self.z - b.z }
    }
}
impl Neg for V3 {
    type Output = V3;
    #[inline(always)]
    fn neg(self) -> V3 {
        V3 { x: -self.x, y: -self.y, z: -self.z }
    }
}

impl crate::mc::lane::Lane for Floats {
    type Mask = Bools;
    #[inline(always)]
    fn splat(v: f32) -> Floats {
        Floats::splat(v)
    }
    #[inline(always)]
    fn abs(self) -> Floats {
        Floats::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Floats {
        Floats::sqrt(self)
    }
    #[inline(always)]
    fn max(self, b: Floats) -> Floats {
        Floats::max(self, b)
    }
    #[inline(always)]
    fn gt(self, b: Floats) -> Bools {
        Floats::gt(self, b)
    }
    #[inline(always)]
    fn eq(self, b: Floats) -> Bools {
        Floats::eq(self, b)
    }
    #[inline(always)]
    fn is_finite(self) -> Bools {
        Floats::is_finite(self)
    }
    #[inline(always)]
    fn select(m: Bools, a: Floats, b: Floats) -> Floats {
        Floats::select(m, a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Routines written once over `mc::lane::Lane` give, on the lanes, each lane's f32
    /// result bit for bit (the cosine warp with its centre and diagonals, the MIS weights
    /// with zero, infinite and NaN densities).
    #[test]
    fn render_lanes_math_written_once_agrees_lane_for_lane() {
        use crate::render::strategy::{mis_ratio, power_heuristic};
        use crate::scene::bsdf::cosine::cosine_hemisphere_of;
        let mut rng = crate::mc::rng::Pcg32::new(4, 1);
        let special = [0.0, 0.5, 0.25, 0.75, 1.0 - f32::EPSILON, f32::INFINITY, f32::NAN, 1e-30];
        let against = [0.5, 0.5, 0.75, 0.25, 0.0, 0.0, 1.0, 0.0];
        for round in 0..2000 {
            let (a, b) = if round == 0 {
                (Floats(std::array::from_fn(|i| special[i % 8])), Floats(std::array::from_fn(|i| against[(i + i / 8) % 8])))
            } else {
                (Floats(std::array::from_fn(|_| rng.next_f32())), Floats(std::array::from_fn(|_| rng.next_f32())))
            };
            let w = cosine_hemisphere_of(a, b);
            let (p, m) = (power_heuristic(a, b), mis_ratio(a, b));
            for i in 0..LANES {
                if a.0[i] <= 1.0 && b.0[i] <= 1.0 {
                    let s = cosine_hemisphere_of(a.0[i], b.0[i]);
                    assert_eq!([w[0].0[i], w[1].0[i], w[2].0[i]].map(f32::to_bits), s.map(f32::to_bits), "cosine at ({}, {})", a.0[i], b.0[i]);
                }
                assert_eq!(p.0[i].to_bits(), power_heuristic(a.0[i], b.0[i]).to_bits(), "power at ({}, {})", a.0[i], b.0[i]);
                assert_eq!(m.0[i].to_bits(), mis_ratio(a.0[i], b.0[i]).to_bits(), "balance at ({}, {})", a.0[i], b.0[i]);
            }
        }
    }

    #[test]
    fn render_lanes_simd_ops_are_the_scalar_ops_lane_by_lane() {
        let values = [1.0, -2.0, 0.0, -0.0, f32::NAN, f32::INFINITY, 3.5, 1e-30];
        let a = Floats(std::array::from_fn(|i| values[i % 8]));
        let b = Floats::splat(0.5);
        for i in 0..LANES {
            let (x, y) = (a.0[i], b.0[i]);
            assert_eq!((a + b).0[i].to_bits(), (x + y).to_bits());
            assert_eq!(a.gt(b).at(i), x > y);
            assert_eq!(a.le(b).at(i), x <= y);
            assert_eq!(Floats::select(a.lt(b), a, b).0[i].to_bits(), if x < y { x } else { y }.to_bits());
            assert_eq!(a.sign_of().0[i], 1.0f32.copysign(x));
        }
        let finite = (0..LANES).filter(|i| values[i % 8].is_finite()).fold(0u32, |b, i| b | 1 << i);
        assert_eq!(a.is_finite().bits(), finite);
        assert_eq!(Bools::from_bits(finite).bits(), finite);
        let v = V3 { x: a, y: b, z: Floats::ONE };
        for i in 0..LANES {
            let s = v.lane(i);
            let n = v.normalize_or_zero().lane(i);
            let r = s.normalize_or_zero();
            assert!(n == r || (n.is_nan() && r.is_nan()), "{s}: {n} vs {r}");
        }
    }
}
