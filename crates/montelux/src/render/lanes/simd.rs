//! The lane types of the lane kernel: `F8` (eight f32), `I8` (eight i32), `M8` (eight lane
//! masks, all bits set = true) and `V3` (a 3-vector of `F8`, one vector per lane, stored by
//! component: structure of arrays). Every operation is the scalar one applied lane by lane,
//!   (a ⊙ b)ᵢ = aᵢ ⊙ bᵢ,   select(m, a, b)ᵢ = mᵢ ? aᵢ : bᵢ,
//! written as a loop over a `[_; 8]` that LLVM turns into one vector instruction once the
//! caller is compiled for AVX2 (`#[target_feature]`, see mod.rs): `vaddps`, `vcmpps`,
//! `vblendvps`, `vsqrtps`, …; compiled without it (the portable path, aarch64) the same
//! loops become two SSE2 / NEON halves or scalar code. Everything is `#[inline(always)]` so
//! that it is compiled inside the caller's target features: a call across a function
//! compiled without them would pass the lanes through memory.
//!
//! Comparisons follow IEEE: with a NaN operand every comparison but `ne` is false, so
//! `!(x > 0)` style guards keep refusing NaN as the scalar code does.

use glam::Vec3;
use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

/// Paths per packet (one AVX2 register of f32).
pub const LANES: usize = 8;

#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct F8(pub [f32; LANES]);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(32))]
pub struct I8(pub [i32; LANES]);

/// Lane masks: −1 (all bits) for true, 0 for false.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(32))]
pub struct M8(pub [i32; LANES]);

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

impl F8 {
    pub const ZERO: F8 = F8([0.0; LANES]);
    pub const ONE: F8 = F8([1.0; LANES]);

    #[inline(always)]
    pub fn splat(x: f32) -> F8 {
        F8([x; LANES])
    }
    #[inline(always)]
    pub fn sqrt(self) -> F8 {
        F8(lanewise!(self, i => self.0[i].sqrt()))
    }
    #[inline(always)]
    pub fn abs(self) -> F8 {
        F8(lanewise!(self, i => self.0[i].abs()))
    }
    /// aᵢ < bᵢ ? aᵢ : bᵢ (`vminps`: b where either is NaN).
    #[inline(always)]
    pub fn min(self, b: F8) -> F8 {
        F8(lanewise!(self, i => if self.0[i] < b.0[i] { self.0[i] } else { b.0[i] }))
    }
    /// aᵢ > bᵢ ? aᵢ : bᵢ (`vmaxps`).
    #[inline(always)]
    pub fn max(self, b: F8) -> F8 {
        F8(lanewise!(self, i => if self.0[i] > b.0[i] { self.0[i] } else { b.0[i] }))
    }
    #[inline(always)]
    pub fn lt(self, b: F8) -> M8 {
        M8(lanewise!(self, i => -((self.0[i] < b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn le(self, b: F8) -> M8 {
        M8(lanewise!(self, i => -((self.0[i] <= b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn gt(self, b: F8) -> M8 {
        M8(lanewise!(self, i => -((self.0[i] > b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn ge(self, b: F8) -> M8 {
        M8(lanewise!(self, i => -((self.0[i] >= b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn eq(self, b: F8) -> M8 {
        M8(lanewise!(self, i => -((self.0[i] == b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn ne(self, b: F8) -> M8 {
        M8(lanewise!(self, i => -((self.0[i] != b.0[i]) as i32)))
    }
    /// Finite (not ±∞, not NaN).
    #[inline(always)]
    pub fn is_finite(self) -> M8 {
        self.abs().lt(F8::splat(f32::INFINITY))
    }
    #[inline(always)]
    pub fn to_bits(self) -> I8 {
        I8(lanewise!(self, i => self.0[i].to_bits() as i32))
    }
    #[inline(always)]
    pub fn from_bits(b: I8) -> F8 {
        F8(lanewise!(b, i => f32::from_bits(b.0[i] as u32)))
    }
    /// mᵢ ? aᵢ : bᵢ.
    #[inline(always)]
    pub fn select(m: M8, a: F8, b: F8) -> F8 {
        F8(lanewise!(m, i => if m.0[i] < 0 { a.0[i] } else { b.0[i] }))
    }
    /// The least lane of those in `m` (+∞ where `m` is empty).
    #[inline(always)]
    pub fn min_over(self, m: M8) -> f32 {
        let v = F8::select(m, self, F8::splat(f32::INFINITY));
        let mut least = v.0[0];
        for i in 1..LANES {
            least = if v.0[i] < least { v.0[i] } else { least };
        }
        least
    }
    /// 1.0 with the sign of each lane (±0 gives ±1), as `1.0f32.copysign(x)`.
    #[inline(always)]
    pub fn sign_of(self) -> F8 {
        F8(lanewise!(self, i => 1.0f32.copysign(self.0[i])))
    }
}

impl I8 {
    #[inline(always)]
    pub fn splat(x: i32) -> I8 {
        I8([x; LANES])
    }
    #[inline(always)]
    pub fn lt(self, b: I8) -> M8 {
        M8(lanewise!(self, i => -((self.0[i] < b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn ge(self, b: I8) -> M8 {
        M8(lanewise!(self, i => -((self.0[i] >= b.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn select(m: M8, a: I8, b: I8) -> I8 {
        I8(lanewise!(m, i => if m.0[i] < 0 { a.0[i] } else { b.0[i] }))
    }
}

impl M8 {
    pub const NONE: M8 = M8([0; LANES]);
    pub const ALL: M8 = M8([-1; LANES]);

    #[inline(always)]
    pub fn splat(b: bool) -> M8 {
        M8([-(b as i32); LANES])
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
    pub fn from_bits(bits: u32) -> M8 {
        M8(lanewise!(bits, i => -(((bits >> i) & 1) as i32)))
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
    pub fn and_not(self, b: M8) -> M8 {
        self & !b
    }
}

/// The sign bits of eight i32 lanes (`vmovmskps`).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn avx_bits(m: &M8) -> u32 {
    use std::arch::x86_64::{_mm256_castsi256_ps, _mm256_loadu_si256, _mm256_movemask_ps};
    _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_loadu_si256(m.0.as_ptr().cast()))) as u32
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
binary!(F8, Add, add, +);
binary!(F8, Sub, sub, -);
binary!(F8, Mul, mul, *);
binary!(F8, Div, div, /);
binary!(M8, BitAnd, bitand, &);
binary!(M8, BitOr, bitor, |);
binary!(M8, BitXor, bitxor, ^);

impl Add for I8 {
    type Output = I8;
    /// Wrapping, lane by lane.
    #[inline(always)]
    fn add(self, b: I8) -> I8 {
        I8(lanewise!(self, i => self.0[i].wrapping_add(b.0[i])))
    }
}

impl Mul<f32> for F8 {
    type Output = F8;
    #[inline(always)]
    fn mul(self, b: f32) -> F8 {
        self * F8::splat(b)
    }
}
impl Add<f32> for F8 {
    type Output = F8;
    #[inline(always)]
    fn add(self, b: f32) -> F8 {
        self + F8::splat(b)
    }
}
impl Sub<f32> for F8 {
    type Output = F8;
    #[inline(always)]
    fn sub(self, b: f32) -> F8 {
        self - F8::splat(b)
    }
}
impl Neg for F8 {
    type Output = F8;
    #[inline(always)]
    fn neg(self) -> F8 {
        F8(lanewise!(self, i => -self.0[i]))
    }
}
impl Not for M8 {
    type Output = M8;
    #[inline(always)]
    fn not(self) -> M8 {
        M8(lanewise!(self, i => !self.0[i]))
    }
}

/// Eight 3-vectors by component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3 {
    pub x: F8,
    pub y: F8,
    pub z: F8,
}

impl V3 {
    pub const ZERO: V3 = V3 { x: F8::ZERO, y: F8::ZERO, z: F8::ZERO };

    #[inline(always)]
    pub fn splat(v: Vec3) -> V3 {
        V3 { x: F8::splat(v.x), y: F8::splat(v.y), z: F8::splat(v.z) }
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
    pub fn dot(self, b: V3) -> F8 {
        self.x * b.x + self.y * b.y + self.z * b.z
    }
    #[inline(always)]
    pub fn cross(self, b: V3) -> V3 {
        V3 { x: self.y * b.z - self.z * b.y, y: self.z * b.x - self.x * b.z, z: self.x * b.y - self.y * b.x }
    }
    #[inline(always)]
    pub fn length_squared(self) -> F8 {
        self.dot(self)
    }
    #[inline(always)]
    pub fn scale(self, s: F8) -> V3 {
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
    pub fn max_element(self) -> F8 {
        self.x.max(self.y).max(self.z)
    }
    /// v/|v| (glam's `normalize`: no guard).
    #[inline(always)]
    pub fn normalize(self) -> V3 {
        self.scale(F8::ONE / self.length_squared().sqrt())
    }
    /// glam's `normalize_or_zero`: v/|v| where 1/|v| is finite and positive, else 0.
    #[inline(always)]
    pub fn normalize_or_zero(self) -> V3 {
        let rcp = F8::ONE / self.length_squared().sqrt();
        let ok = rcp.is_finite() & rcp.gt(F8::ZERO);
        V3::select(ok, self.scale(rcp), V3::ZERO)
    }
    #[inline(always)]
    pub fn select(m: M8, a: V3, b: V3) -> V3 {
        V3 { x: F8::select(m, a.x, b.x), y: F8::select(m, a.y, b.y), z: F8::select(m, a.z, b.z) }
    }
    /// Any component ≠ 0 (a colour that is not black).
    #[inline(always)]
    pub fn any_nonzero(self) -> M8 {
        self.x.ne(F8::ZERO) | self.y.ne(F8::ZERO) | self.z.ne(F8::ZERO)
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

impl crate::mc::lane::Lane for F8 {
    type Mask = M8;
    #[inline(always)]
    fn splat(v: f32) -> F8 {
        F8::splat(v)
    }
    #[inline(always)]
    fn abs(self) -> F8 {
        F8::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> F8 {
        F8::sqrt(self)
    }
    #[inline(always)]
    fn max(self, b: F8) -> F8 {
        F8::max(self, b)
    }
    #[inline(always)]
    fn gt(self, b: F8) -> M8 {
        F8::gt(self, b)
    }
    #[inline(always)]
    fn eq(self, b: F8) -> M8 {
        F8::eq(self, b)
    }
    #[inline(always)]
    fn is_finite(self) -> M8 {
        F8::is_finite(self)
    }
    #[inline(always)]
    fn select(m: M8, a: F8, b: F8) -> F8 {
        F8::select(m, a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Routines written once over `mc::lane::Lane` give, on eight lanes, each lane's f32
    /// result bit for bit (the cosine warp with its centre and diagonals, the MIS weights
    /// with zero, infinite and NaN densities).
    #[test]
    fn render_lanes_math_written_once_agrees_lane_for_lane() {
        use crate::render::strategy::{mis_ratio, power_heuristic};
        use crate::scene::bsdf::cosine::cosine_hemisphere_of;
        let mut rng = crate::mc::rng::Pcg32::new(4, 1);
        let special = [0.0, 0.5, 0.25, 0.75, 1.0 - f32::EPSILON, f32::INFINITY, f32::NAN, 1e-30];
        for round in 0..2000 {
            let (a, b) = if round == 0 {
                (F8(special), F8([0.5, 0.5, 0.75, 0.25, 0.0, 0.0, 1.0, 0.0]))
            } else {
                (F8(std::array::from_fn(|_| rng.next_f32())), F8(std::array::from_fn(|_| rng.next_f32())))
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
        let a = F8([1.0, -2.0, 0.0, -0.0, f32::NAN, f32::INFINITY, 3.5, 1e-30]);
        let b = F8::splat(0.5);
        for i in 0..LANES {
            let (x, y) = (a.0[i], b.0[i]);
            assert_eq!((a + b).0[i].to_bits(), (x + y).to_bits());
            assert_eq!(a.gt(b).at(i), x > y);
            assert_eq!(a.le(b).at(i), x <= y);
            assert_eq!(F8::select(a.lt(b), a, b).0[i].to_bits(), if x < y { x } else { y }.to_bits());
            assert_eq!(a.sign_of().0[i], 1.0f32.copysign(x));
        }
        assert_eq!(a.is_finite().bits(), 0b1100_1111);
        let v = V3 { x: a, y: b, z: F8::ONE };
        for i in 0..LANES {
            let s = v.lane(i);
            let n = v.normalize_or_zero().lane(i);
            let r = s.normalize_or_zero();
            assert!(n == r || (n.is_nan() && r.is_nan()), "{s}: {n} vs {r}");
        }
    }
}
