//! Axis-aligned boxes B = [lo, hi] ⊂ ℝ³. Empty box: lo = +∞, hi = −∞ (the identity of ∪).
//! Surface area S(B) = 2(dx·dy + dy·dz + dz·dx) is what the SAH weighs: for rays uniformly
//! distributed in space, P(ray hits child | ray hits parent) = S(child)/S(parent).
//! The slab test (Kay–Kajiya) intersects [t_near, t_far] = ∩ₖ [(lo_k − o_k)/d_k,
//! (hi_k − o_k)/d_k] with (0, t_max), with t_far inflated by 1 + 2γ₃ to stay conservative.

use glam::Vec3;

use super::ray::{gamma, Ray};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds3 {
    pub min: Vec3,
    pub max: Vec3,
}

impl Default for Bounds3 {
    fn default() -> Self {
        Bounds3::EMPTY
    }
}

impl Bounds3 {
    pub const EMPTY: Bounds3 = Bounds3 { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };

    pub fn new(a: Vec3, b: Vec3) -> Bounds3 {
        Bounds3 { min: a.min(b), max: a.max(b) }
    }
    pub fn from_point(p: Vec3) -> Bounds3 {
        Bounds3 { min: p, max: p }
    }
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }
    pub fn union(&self, o: &Bounds3) -> Bounds3 {
        Bounds3 { min: self.min.min(o.min), max: self.max.max(o.max) }
    }
    pub fn extend(&self, p: Vec3) -> Bounds3 {
        Bounds3 { min: self.min.min(p), max: self.max.max(p) }
    }
    pub fn diagonal(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            self.max - self.min
        }
    }
    pub fn centroid(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }
    pub fn surface_area(&self) -> f32 {
        let d = self.diagonal();
        2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
    }
    /// Index of the longest axis.
    pub fn max_extent(&self) -> usize {
        let d = self.diagonal();
        if d.x >= d.y && d.x >= d.z {
            0
        } else if d.y >= d.z {
            1
        } else {
            2
        }
    }
    pub fn contains(&self, p: Vec3, tolerance: f32) -> bool {
        p.cmpge(self.min - tolerance).all() && p.cmple(self.max + tolerance).all()
    }
    /// Parametric range [t0, t1] ∩ (0, t_max) of the ray inside the box, if not empty
    /// (scalar reference version of the traversal's SIMD test).
    pub fn intersect_p(&self, ray: &Ray) -> Option<(f32, f32)> {
        let (mut t0, mut t1) = (0.0f32, ray.t_max);
        for i in 0..3 {
            let inv = 1.0 / (ray.d[i] + 0.0);
            let mut tn = (self.min[i] - ray.o[i]) * inv;
            let mut tf = (self.max[i] - ray.o[i]) * inv;
            if tn > tf {
                std::mem::swap(&mut tn, &mut tf);
            }
            tf *= 1.0 + 2.0 * gamma(3);
            // NaN (origin on a slab plane of a zero direction) leaves the slab unconstrained.
            if tn > t0 {
                t0 = tn;
            }
            if tf < t1 {
                t1 = tf;
            }
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_bounds_union_area_and_slabs() {
        let b = Bounds3::new(Vec3::ZERO, Vec3::ONE).union(&Bounds3::from_point(Vec3::new(2.0, 0.5, 0.5)));
        assert_eq!(b.max_extent(), 0);
        assert!((b.surface_area() - 10.0).abs() < 1e-6);
        assert!(Bounds3::EMPTY.is_empty() && Bounds3::EMPTY.surface_area() == 0.0);
        let r = Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::X);
        let (t0, t1) = b.intersect_p(&r).unwrap();
        assert!((t0 - 1.0).abs() < 1e-6 && (t1 - 3.0).abs() < 1e-5);
        // ray lying in a face plane with zero direction components still counts as inside
        let r = Ray::new(Vec3::new(-1.0, 1.0, 0.0), Vec3::X);
        assert!(b.intersect_p(&r).is_some());
        assert!(b.intersect_p(&Ray::new(Vec3::new(-1.0, 1.5, 0.0), Vec3::X)).is_none());
    }
}
