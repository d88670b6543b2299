//! Cylinder: in object space x² + y² = 1, 0 ≤ z ≤ 1, open ends, normals outward (x, y, 0);
//! placed by `to_world`. Mitsuba's (p0, p1, radius) becomes to_world = [r ŝ, r t̂, (p1 − p0),
//! p0] with (ŝ, t̂) an orthonormal frame around the axis.
//!
//! Intersection in object space (f64): a = d_x² + d_y², b = 2(o_x d_x + o_y d_y),
//! c = o_x² + o_y² − 1 with the closest-approach discriminant Δ = 4a(1 + |f|)(1 − |f|),
//! f = o_xy − (b/2a) d_xy; the nearest root with 0 ≤ z ≤ 1 wins. The point is taken on the
//! world ray in f64, p_error = γ₄|p| + γ₂|t d| (the second term: t arrives rounded to f32). uv = (φ/2π, z) as in Mitsuba.
//!
//! Sampling: (φ, z) = (2πu₀, u₁), pdf_A = 1/area. Uniform by area for circular cylinders
//! (the Mitsuba form); for a to_world that makes the section elliptic the density varies with
//! φ and 1/area is only approximate. Area = ∫₀^{2π} |M ∂_φ × M ∂_z| dφ (64-point rule,
//! exact for circular sections).

use std::f64::consts::TAU;

use glam::{DMat4, DVec2, DVec3, Mat4, Vec2, Vec3};

use super::bounds::Bounds3;
use super::ray::gamma;
use super::sphere::{onb, quadratic_roots};
use super::transform::Transform;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    pub to_world: Transform,
}

impl Cylinder {
    pub fn from_transform(to_world: Transform) -> Cylinder {
        Cylinder { to_world }
    }

    /// Mitsuba's parameters: axis from p0 to p1, radius r.
    pub fn new(p0: Vec3, p1: Vec3, radius: f32) -> Result<Cylinder, String> {
        let axis = p1 - p0;
        if !(p0.is_finite() && p1.is_finite() && radius.is_finite() && radius > 0.0) || axis.length_squared() == 0.0 {
            return Err(format!("cylinder needs distinct finite p0, p1 and radius > 0 (got {p0:?}, {p1:?}, {radius})"));
        }
        let (s, t) = onb(axis.as_dvec3().normalize());
        let (s, t) = (s.as_vec3() * radius, t.as_vec3() * radius);
        let m = Mat4::from_cols(s.extend(0.0), t.extend(0.0), axis.extend(0.0), p0.extend(1.0));
        Transform::from_matrix(m).map(Cylinder::from_transform).ok_or_else(|| "cylinder transform is singular".to_string())
    }

    pub fn bounds(&self) -> Bounds3 {
        let mut b = Bounds3::EMPTY;
        for i in 0..8 {
            let c = Vec3::new(if i & 1 == 0 { -1.0 } else { 1.0 }, if i & 2 == 0 { -1.0 } else { 1.0 }, (i >> 2) as f32);
            b = b.extend(self.to_world.point(c));
        }
        let pad = gamma(4) * b.min.abs().max(b.max.abs());
        Bounds3 { min: b.min - pad, max: b.max + pad }
    }

    pub fn area(&self) -> f32 {
        let m = self.to_world.matrix.as_dmat4();
        let dz = m.transform_vector3(DVec3::Z);
        const N: usize = 64;
        let sum: f64 = (0..N)
            .map(|i| {
                let phi = TAU * (i as f64 + 0.5) / N as f64;
                m.transform_vector3(DVec3::new(-phi.sin(), phi.cos(), 0.0)).cross(dz).length()
            })
            .sum();
        (sum * TAU / N as f64) as f32
    }

    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        let inv: DMat4 = self.to_world.inverse.as_dmat4();
        let o = inv.transform_point3(o.as_dvec3());
        let d = inv.transform_vector3(d.as_dvec3());
        let a = d.x * d.x + d.y * d.y;
        if a == 0.0 {
            return None;
        }
        let b = 2.0 * (o.x * d.x + o.y * d.y);
        let c = o.x * o.x + o.y * o.y - 1.0;
        let f = DVec2::new(o.x - b / (2.0 * a) * d.x, o.y - b / (2.0 * a) * d.y).length();
        let (t0, t1) = quadratic_roots(a, b, c, 4.0 * a * (1.0 + f) * (1.0 - f))?;
        for t in [t0, t1] {
            let t32 = t as f32;
            if t > 0.0 && t32 > 0.0 && t32 < t_max {
                let z = o.z + t * d.z;
                if (0.0..=1.0).contains(&z) {
                    return Some(t32);
                }
            }
        }
        None
    }

    fn normal_at(&self, po: DVec3) -> Vec3 {
        let n = self.to_world.inverse.as_dmat4().transpose().transform_vector3(DVec3::new(po.x, po.y, 0.0));
        n.normalize_or(DVec3::Z).as_vec3()
    }

    /// (p, p_error, n, uv) at the hit o + t d.
    pub fn surface(&self, o: Vec3, d: Vec3, t: f32) -> (Vec3, Vec3, Vec3, Vec2) {
        let pw = o.as_dvec3() + t as f64 * d.as_dvec3();
        let po = self.to_world.inverse.as_dmat4().transform_point3(pw);
        let mut phi = po.y.atan2(po.x);
        if phi < 0.0 {
            phi += TAU;
        }
        let p = pw.as_vec3();
        (p, gamma(4) * p.abs() + gamma(2) * (t * d).abs(), self.normal_at(po), DVec2::new(phi / TAU, po.z).as_vec2())
    }

    /// Uniform point by area: (p, n, uv), uv = (φ/2π, z) as in [`Cylinder::surface`].
    pub fn sample_area(&self, u: Vec2) -> (Vec3, Vec3, Vec2) {
        let phi = TAU * u.x as f64;
        let po = DVec3::new(phi.cos(), phi.sin(), u.y as f64);
        let p = self.to_world.matrix.as_dmat4().transform_point3(po);
        (p.as_vec3(), self.normal_at(po), DVec2::new(phi / TAU, po.z).as_vec2())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_cylinder_hits_lie_on_the_surface() {
        let (p0, p1, r) = (Vec3::new(1.0, -1.0, 0.5), Vec3::new(2.0, 3.0, 1.0), 0.7);
        let cyl = Cylinder::new(p0, p1, r).unwrap();
        let h = (p1 - p0).length();
        assert!((cyl.area() - std::f32::consts::TAU * r * h).abs() < 1e-4 * cyl.area());
        let axis = (p1 - p0) / h;
        let mut rng = crate::mc::rng::Pcg32::new(9, 2);
        let mut hits = 0;
        for _ in 0..4000 {
            let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0 - 5.0;
            let target = p0 + (p1 - p0) * rng.next_f32() + Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5;
            let d = target - o;
            if let Some(t) = cyl.intersect(o, d, f32::INFINITY) {
                hits += 1;
                let (p, _, n, uv) = cyl.surface(o, d, t);
                let q = p - p0;
                let along = q.dot(axis);
                let radial = q - along * axis;
                assert!((radial.length() - r).abs() < 1e-4, "{}", radial.length());
                assert!(along >= -1e-4 && along <= h + 1e-4 && (0.0..=1.0 + 1e-5).contains(&uv.y));
                assert!((n - radial / r).length() < 1e-3);
            }
        }
        assert!(hits > 1000, "{hits}");
        assert!(Cylinder::new(p0, p0, 1.0).is_err());
    }
}
