//! Rays r(t) = o + t·d for t ∈ (0, t_max), and the floating-point error machinery that keeps
//! secondary rays from re-hitting the surface they leave (pbrt-v4, §6.8).
//!
//! Rounding: every f32 operation returns x(1 ± ε) with ε = 2⁻²⁴; n chained operations are
//! bounded by γₙ = nε/(1 − nε). A computed hit point p carries a per-axis bound `p_error`
//! on |p − p_true|. To spawn a ray we move p along the geometric normal n by
//! d = |n|·p_error (the support of the error box in direction n), to the side of the new
//! direction w, then round each coordinate one ulp further away: the new origin is then
//! guaranteed to lie on the correct side of the surface.

use glam::{Vec3, Vec3A};

/// Machine epsilon for rounding to nearest (half an ulp of 1).
pub const MACHINE_EPSILON: f32 = f32::EPSILON * 0.5;

/// γₙ = nε/(1 − nε), the bound on the relative error of n chained f32 operations.
#[inline]
pub const fn gamma(n: i32) -> f32 {
    (n as f32 * MACHINE_EPSILON) / (1.0 - n as f32 * MACHINE_EPSILON)
}

/// A ray o + t·d, t ∈ (0, t_max). `d` need not be normalised: t is in units of |d|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub o: Vec3,
    pub d: Vec3,
    pub t_max: f32,
}

impl Ray {
    pub fn new(o: Vec3, d: Vec3) -> Ray {
        Ray { o, d, t_max: f32::INFINITY }
    }
    pub fn with_t_max(o: Vec3, d: Vec3, t_max: f32) -> Ray {
        Ray { o, d, t_max }
    }
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.o + t * self.d
    }
    /// Whether the ray can hit anything: finite origin, finite non-zero direction and
    /// t_max > 0 (NaN t_max counts as invalid).
    /// Field by field, without branches: a ray just written field by field would stall a
    /// vector load across its fields (store forwarding).
    #[inline]
    pub fn is_valid(&self) -> bool {
        let (o, d) = (self.o, self.d);
        let finite = o.x.is_finite() & o.y.is_finite() & o.z.is_finite() & d.x.is_finite() & d.y.is_finite() & d.z.is_finite();
        finite & ((d.x != 0.0) | (d.y != 0.0) | (d.z != 0.0)) & (self.t_max > 0.0)
    }
}

/// The next f32 above `v` (∞ stays, −0 → smallest positive).
#[inline]
pub fn next_float_up(v: f32) -> f32 {
    if v.is_infinite() && v > 0.0 || v.is_nan() {
        return v;
    }
    let v = if v == -0.0 { 0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v >= 0.0 { bits + 1 } else { bits - 1 };
    f32::from_bits(bits)
}

/// The next f32 below `v`.
#[inline]
pub fn next_float_down(v: f32) -> f32 {
    if v.is_infinite() && v < 0.0 || v.is_nan() {
        return v;
    }
    let v = if v == 0.0 { -0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v > 0.0 { bits - 1 } else { bits + 1 };
    f32::from_bits(bits)
}

/// Origin for a ray leaving `p` (error bound `p_error`, geometric normal `n`) in direction
/// `w`: p offset along ±n by |n|·p_error, to w's side, rounded away from the surface.
#[inline]
pub fn offset_ray_origin(p: Vec3, p_error: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let d = n.abs().dot(p_error);
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let mut po = p + offset;
    for i in 0..3 {
        if offset[i] > 0.0 {
            po[i] = next_float_up(po[i]);
        } else if offset[i] < 0.0 {
            po[i] = next_float_down(po[i]);
        }
    }
    po
}

/// A ray with everything traversal needs precomputed once: the reciprocal direction and
/// its signs for the slab tests, and the permutation/shear of the watertight triangle test
/// (Woop, Benthin, Wald 2013: kz = argmax |d|, kx, ky the next two axes, S = (−dx/dz,
/// −dy/dz, 1/dz) after permutation).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedRay {
    pub o: Vec3A,
    /// 1/(d + 0): zero components (either sign) give +∞.
    pub inv: Vec3A,
    pub neg: [bool; 3],
    pub k: [usize; 3],
    pub shear: Vec3,
}

impl PreparedRay {
    #[inline]
    pub fn new(ray: &Ray) -> PreparedRay {
        let d = ray.d + Vec3::ZERO; // −0 → +0
        let inv = Vec3A::ONE / Vec3A::from(d);
        let a = d.abs();
        let kz = if a.x > a.y && a.x > a.z {
            0
        } else if a.y > a.z {
            1
        } else {
            2
        };
        let kx = if kz == 2 { 0 } else { kz + 1 };
        let ky = if kx == 2 { 0 } else { kx + 1 };
        let dz = d[kz];
        PreparedRay {
            o: ray.o.into(),
            inv,
            neg: [inv.x < 0.0, inv.y < 0.0, inv.z < 0.0],
            k: [kx, ky, kz],
            shear: Vec3::new(-d[kx] / dz, -d[ky] / dz, 1.0 / dz),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_ray_next_float_steps_one_ulp() {
        assert!(next_float_up(1.0) > 1.0 && next_float_down(next_float_up(1.0)) == 1.0);
        assert!(next_float_up(-0.0) > 0.0 && next_float_down(0.0) < 0.0);
        assert_eq!(next_float_up(f32::INFINITY), f32::INFINITY);
        assert!(next_float_up(-1.0) > -1.0);
    }

    #[test]
    fn geometry_ray_offset_goes_to_the_side_of_w() {
        let p = Vec3::new(1e4, 2.0, -3.0);
        let e = Vec3::splat(1e-3);
        let n = Vec3::Z;
        assert!(offset_ray_origin(p, e, n, Vec3::Z).z > p.z);
        assert!(offset_ray_origin(p, e, n, -Vec3::Z).z < p.z);
        assert!(!Ray::new(Vec3::NAN, Vec3::X).is_valid());
        assert!(!Ray::new(Vec3::ZERO, Vec3::ZERO).is_valid());
    }
}
