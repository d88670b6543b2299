//! Disk: in object space the unit disk z = 0, x² + y² ≤ 1, normal +z; placed by `to_world`
//! (Mitsuba's `disk`). The surface is defined through M⁻¹: a world ray maps to o' = M⁻¹o,
//! d' = M⁻¹d (f64), t = −o'_z/d'_z, hit iff x'² + y'² ≤ 1. The hit point is taken on the
//! world ray in f64 (it lies on the M⁻¹-plane to f64 precision), so p_error = γ₄|p| + γ₂|t d| (the second term: t arrives rounded to f32) covers
//! the rounding to f32. Normal (M⁻¹)ᵀ ẑ; uv = (r, φ/2π) as in Mitsuba.
//!
//! Sampling: concentric map onto the unit disk, then M (an affine map scales all areas of
//! the plane alike, so uniform stays uniform): pdf_A = 1/(π |M x̂ × M ŷ|).

use std::f64::consts::{PI, TAU};

use glam::{DMat4, DVec2, DVec3, Vec2, Vec3};

use super::bounds::Bounds3;
use super::ray::gamma;
use super::transform::Transform;
use crate::mc::warp;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    pub to_world: Transform,
}

impl Disk {
    pub fn new(to_world: Transform) -> Disk {
        Disk { to_world }
    }

    pub fn bounds(&self) -> Bounds3 {
        let m = &self.to_world;
        let mut b = Bounds3::EMPTY;
        for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            b = b.extend(m.point(Vec3::new(x, y, 0.0)));
        }
        let pad = gamma(4) * b.min.abs().max(b.max.abs());
        Bounds3 { min: b.min - pad, max: b.max + pad }
    }

    pub fn area(&self) -> f32 {
        let m = self.to_world.matrix.as_dmat4();
        (PI * m.transform_vector3(DVec3::X).cross(m.transform_vector3(DVec3::Y)).length()) as f32
    }

    pub fn normal(&self) -> Vec3 {
        self.to_world.normal(Vec3::Z).normalize_or(Vec3::Z)
    }

    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        let inv: DMat4 = self.to_world.inverse.as_dmat4();
        let oo = inv.transform_point3(o.as_dvec3());
        let dd = inv.transform_vector3(d.as_dvec3());
        if dd.z == 0.0 {
            return None;
        }
        let t = -oo.z / dd.z;
        if !(t > 0.0) {
            return None;
        }
        let t32 = t as f32;
        if !(t32 > 0.0 && t32 < t_max) {
            return None;
        }
        let (x, y) = (oo.x + t * dd.x, oo.y + t * dd.y);
        (x * x + y * y <= 1.0).then_some(t32)
    }

    /// (p, p_error, n, uv) at the hit o + t d.
    pub fn surface(&self, o: Vec3, d: Vec3, t: f32) -> (Vec3, Vec3, Vec3, Vec2) {
        let pw = o.as_dvec3() + t as f64 * d.as_dvec3();
        let po = self.to_world.inverse.as_dmat4().transform_point3(pw);
        let r = (po.x * po.x + po.y * po.y).sqrt();
        let mut phi = po.y.atan2(po.x);
        if phi < 0.0 {
            phi += TAU;
        }
        let p = pw.as_vec3();
        (p, gamma(4) * p.abs() + gamma(2) * (t * d).abs(), self.normal(), DVec2::new(r, phi / TAU).as_vec2())
    }

    /// Uniform point by area: (p, n, uv), uv as in [`Disk::surface`].
    pub fn sample_area(&self, u: Vec2) -> (Vec3, Vec3, Vec2) {
        let q = warp::uniform_disk(u.as_dvec2());
        let p = self.to_world.matrix.as_dmat4().transform_point3(DVec3::new(q.x, q.y, 0.0));
        let mut phi = q.y.atan2(q.x);
        if phi < 0.0 {
            phi += TAU;
        }
        (p.as_vec3(), self.normal(), DVec2::new(q.length(), phi / TAU).as_vec2())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_disk_hits_lie_on_the_surface() {
        let t = Transform::translate(Vec3::new(1.0, 2.0, 3.0))
            .compose(&Transform::rotate(Vec3::new(1.0, 0.3, 0.0), 40.0).unwrap())
            .compose(&Transform::scale(Vec3::new(2.0, 0.5, 1.0)).unwrap());
        let disk = Disk::new(t);
        assert!((disk.area() - std::f32::consts::PI).abs() < 1e-4);
        let mut rng = crate::mc::rng::Pcg32::new(7, 1);
        let mut hits = 0;
        for _ in 0..2000 {
            let o = Vec3::new(rng.next_f32() * 8.0 - 4.0, rng.next_f32() * 8.0 - 4.0, 10.0);
            let target = t.point(Vec3::new(rng.next_f32() * 2.4 - 1.2, rng.next_f32() * 2.4 - 1.2, 0.0));
            let d = target - o;
            if let Some(th) = disk.intersect(o, d, f32::INFINITY) {
                hits += 1;
                let (p, _, n, uv) = disk.surface(o, d, th);
                let po = t.inverse().point(p);
                assert!(po.z.abs() < 1e-5 && po.truncate().length() <= 1.0 + 1e-5 && uv.x <= 1.0 + 1e-5);
                assert!((n.length() - 1.0).abs() < 1e-5 && (n.dot(t.vector(Vec3::X))).abs() < 1e-5);
            }
        }
        assert!(hits > 500);
    }
}
