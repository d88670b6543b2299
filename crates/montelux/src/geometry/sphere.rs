//! Sphere |p − c| = r, stored in world space (Mitsuba's `sphere`: center, radius; a
//! to_world made of translation, rotation and uniform scale folds into them).
//!
//! Intersection in f64 with pbrt-v4's robust discriminant: with o' = o − c,
//! a = d·d, b = 2 d·o', c = o'·o' − r², f = o' − (b/2a) d (the closest approach),
//! Δ = 4a (r + |f|)(r − |f|) avoids the cancellation of b² − 4ac; roots
//! q = −½(b ± √Δ), t₀ = q/a, t₁ = c/q. The hit is re-projected onto the sphere,
//! p ← c + r (p − c)/|p − c|, so p_error = γ₄|p| bounds the rounding to f32.
//! uv = (φ/2π, θ/π) with φ = atan2(y, x) ∈ [0, 2π), θ = acos z in the sphere's local frame
//! (`frame`: the rotation of its to_world, as Mitsuba measures uv in object space).
//!
//! Sampling: by area, w uniform on S², p = c + r w, pdf_A = 1/(4πr²). Seen from a point x
//! outside (|x − c| = d_c > r) the visible cap subtends sin θ_max = r/d_c: directions
//! uniform in that cone (mc::warp::uniform_cone), pdf_ω = 1/(2π(1 − cos θ_max)); the point
//! is the near root p = x + s w, s = d_c cos θ − √(r² − d_c² sin² θ).

use std::f64::consts::{FRAC_1_PI, PI, TAU};

use glam::{DMat3, DVec2, DVec3, Mat3, Vec2, Vec3};

use super::bounds::Bounds3;
use super::ray::gamma;
use super::transform::Transform;
use crate::mc::warp;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f32,
    /// World ← local rotation (orthonormal columns: the local axes in the world); identity
    /// unless the to_world rotates. Only uv and the tangents depend on it.
    pub frame: Mat3,
}

/// Orthonormal basis (s, t) with s × t = n for unit n (Duff et al. 2017).
pub(crate) fn onb(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), DVec3::new(b, sign + n.y * n.y * a, -n.y))
}

/// Robust real roots of a t² + b t + c given the closest-approach discriminant Δ ≥ 0.
#[inline]
pub(crate) fn quadratic_roots(a: f64, b: f64, c: f64, discrim: f64) -> Option<(f64, f64)> {
    if !(discrim >= 0.0) || a == 0.0 {
        return None;
    }
    let root = discrim.sqrt();
    let q = if b < 0.0 { -0.5 * (b - root) } else { -0.5 * (b + root) };
    if q == 0.0 {
        return None;
    }
    let (t0, t1) = (q / a, c / q);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

impl Sphere {
    /// A sphere of finite `center` and `radius` > 0 whose area 4πr² is finite and non-zero
    /// in f32 (sampling divides by it).
    pub fn new(center: Vec3, radius: f32) -> Result<Sphere, String> {
        if !(center.is_finite() && radius.is_finite() && radius > 0.0) {
            return Err(format!("sphere needs a finite center and radius > 0 (got {center:?}, {radius})"));
        }
        let area = (4.0 * PI * (radius as f64).powi(2)) as f32;
        if !area.is_finite() {
            return Err(format!("sphere radius {radius:e} is too large (its square overflows f32)"));
        }
        if area == 0.0 {
            return Err(format!("sphere radius {radius:e} is too small (its square underflows f32)"));
        }
        Ok(Sphere { center, radius, frame: Mat3::IDENTITY })
    }

    /// The unit sphere at the origin under `t`: t must be a similarity (rotation, uniform
    /// scale, translation), otherwise the image is an ellipsoid and this is an error.
    pub fn from_transform(t: &Transform) -> Result<Sphere, String> {
        let m = t.matrix;
        let cols = [m.x_axis.truncate(), m.y_axis.truncate(), m.z_axis.truncate()];
        let l = cols.map(|c| c.length());
        let r = (l[0] + l[1] + l[2]) / 3.0;
        let tol = 1e-4 * r;
        let orthogonal = cols[0].dot(cols[1]).abs() <= tol * r && cols[1].dot(cols[2]).abs() <= tol * r && cols[0].dot(cols[2]).abs() <= tol * r;
        if !(r > 0.0) || l.iter().any(|li| (li - r).abs() > tol) || !orthogonal {
            return Err(format!("sphere to_world must be a uniform scale (column lengths {l:?}, not orthogonal or unequal)"));
        }
        let frame = DMat3::from_cols(cols[0].as_dvec3() / l[0] as f64, cols[1].as_dvec3() / l[1] as f64, cols[2].as_dvec3() / l[2] as f64);
        Ok(Sphere { frame: frame.as_mat3(), ..Sphere::new(t.point(Vec3::ZERO), r)? })
    }

    /// The uv of the unit outward direction w (world): `sphere_uv` in the local frame.
    #[inline]
    pub fn uv_of(&self, w: DVec3) -> Vec2 {
        sphere_uv(self.frame.as_dmat3().transpose() * w)
    }

    pub fn bounds(&self) -> Bounds3 {
        let r = Vec3::splat(self.radius * (1.0 + 2.0 * gamma(1)));
        Bounds3 { min: self.center - r, max: self.center + r }
    }

    pub fn area(&self) -> f32 {
        (4.0 * PI * (self.radius as f64).powi(2)) as f32
    }

    /// Nearest t ∈ (0, t_max) where o + t d meets the sphere.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        let oc = o.as_dvec3() - self.center.as_dvec3();
        let d = d.as_dvec3();
        let r = self.radius as f64;
        let a = d.length_squared();
        let b = 2.0 * d.dot(oc);
        let c = oc.length_squared() - r * r;
        let f = (oc - (b / (2.0 * a)) * d).length();
        let discrim = 4.0 * a * (r + f) * (r - f);
        let (t0, t1) = quadratic_roots(a, b, c, discrim)?;
        for t in [t0, t1] {
            if t > 0.0 {
                let t32 = t as f32;
                return (t32 > 0.0 && t32 < t_max).then_some(t32);
            }
        }
        None
    }

    /// Surface at the hit o + t d: (p, p_error, outward unit normal, uv).
    pub fn surface(&self, o: Vec3, d: Vec3, t: f32) -> (Vec3, Vec3, Vec3, Vec2) {
        let c = self.center.as_dvec3();
        let p = o.as_dvec3() + t as f64 * d.as_dvec3();
        let w = (p - c).normalize_or(DVec3::Z);
        let p = (c + self.radius as f64 * w).as_vec3();
        (p, gamma(4) * p.abs(), w.as_vec3(), self.uv_of(w))
    }

    /// Uniform point by area: (p, n, uv), uv as in [`Sphere::surface`].
    pub fn sample_area(&self, u: Vec2) -> (Vec3, Vec3, Vec2) {
        let w = warp::uniform_sphere(u.as_dvec2());
        ((self.center.as_dvec3() + self.radius as f64 * w).as_vec3(), w.as_vec3(), self.uv_of(w))
    }

    /// cos θ_max of the cone of directions from `x` that meet the sphere, if x is outside.
    pub fn cos_theta_max(&self, x: Vec3) -> Option<f64> {
        let dc2 = (x.as_dvec3() - self.center.as_dvec3()).length_squared();
        let r2 = (self.radius as f64).powi(2);
        // Slightly outside counts as inside: the cone would be a hemisphere of grazing rays.
        if dc2 <= r2 * (1.0 + 1e-4) {
            return None;
        }
        Some((1.0 - r2 / dc2).max(0.0).sqrt())
    }

    /// Sample the visible cap from `x` (outside): (p, n, pdf in solid angle).
    pub fn sample_cone(&self, x: Vec3, u: Vec2) -> Option<(Vec3, Vec3, f32)> {
        let cos_max = self.cos_theta_max(x)?;
        let (xd, c) = (x.as_dvec3(), self.center.as_dvec3());
        let axis_v = c - xd;
        let dc = axis_v.length();
        let axis = axis_v / dc;
        let local = warp::uniform_cone(u.as_dvec2(), cos_max);
        let (s, t) = onb(axis);
        let w = (s * local.x + t * local.y + axis * local.z).normalize();
        let cos_t = local.z.clamp(-1.0, 1.0);
        let sin2 = (1.0 - cos_t * cos_t).max(0.0);
        let r = self.radius as f64;
        let dist = dc * cos_t - (r * r - dc * dc * sin2).max(0.0).sqrt();
        let p = xd + dist * w;
        let n = (p - c).normalize_or(-axis);
        let p = c + r * n;
        let pdf = warp::uniform_cone_pdf(DVec3::Z, cos_max);
        Some((p.as_vec3(), n.as_vec3(), pdf as f32))
    }

    /// pdf in solid angle of [`Sphere::sample_cone`] for the direction towards `p`.
    pub fn pdf_cone(&self, x: Vec3, p: Vec3) -> Option<f32> {
        let cos_max = self.cos_theta_max(x)?;
        let (xd, c) = (x.as_dvec3(), self.center.as_dvec3());
        let w = (p.as_dvec3() - xd).normalize_or_zero();
        let axis = (c - xd).normalize();
        // a hair of tolerance at the silhouette, where the sampled point rounds outwards
        let inside = w.dot(axis) >= cos_max - 1e-7;
        Some(if inside { (1.0 / (TAU * (1.0 - cos_max))) as f32 } else { 0.0 })
    }
}

pub(crate) fn sphere_uv(w: DVec3) -> Vec2 {
    let mut phi = w.y.atan2(w.x);
    if phi < 0.0 {
        phi += TAU;
    }
    let theta = w.z.clamp(-1.0, 1.0).acos();
    DVec2::new(phi / TAU, theta * FRAC_1_PI).as_vec2()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_sphere_closed_form_t() {
        let s = Sphere::new(Vec3::new(1.0, 2.0, 3.0), 2.0).unwrap();
        // from outside along the axis: t = distance − r
        let o = Vec3::new(1.0, 2.0, 13.0);
        let t = s.intersect(o, Vec3::new(0.0, 0.0, -2.0), f32::INFINITY).unwrap();
        assert!((t - 4.0).abs() < 1e-6, "{t}");
        // general: closed form t = −b/2 − √(b²/4 − c) for unit d
        let d = Vec3::new(-0.1, -0.05, -1.0).normalize();
        let oc = (o - s.center).as_dvec3();
        let b = d.as_dvec3().dot(oc);
        let t_ref = -b - (b * b - (oc.length_squared() - 4.0)).sqrt();
        let t = s.intersect(o, d, f32::INFINITY).unwrap();
        assert!(((t as f64 - t_ref) / t_ref).abs() < 1e-6);
        let (p, _, n, uv) = s.surface(o, d, t);
        assert!(((p - s.center).length() - 2.0).abs() < 1e-5 && (n.length() - 1.0).abs() < 1e-6);
        assert!(uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0);
        // from inside: the far root
        let t = s.intersect(s.center, Vec3::X, f32::INFINITY).unwrap();
        assert!((t - 2.0).abs() < 1e-6);
        // misses, t_max and NaN
        assert!(s.intersect(o, Vec3::Z, f32::INFINITY).is_none());
        assert!(s.intersect(o, Vec3::new(0.0, 0.0, -1.0), 5.0).is_none());
        assert!(s.intersect(Vec3::NAN, Vec3::Z, f32::INFINITY).is_none());
    }

    #[test]
    fn geometry_sphere_from_transform_rejects_non_uniform_scale() {
        let t = Transform::translate(Vec3::new(1.0, 0.0, 0.0))
            .compose(&Transform::rotate(Vec3::new(1.0, 1.0, 0.0), 30.0).unwrap())
            .compose(&Transform::scale(Vec3::splat(3.0)).unwrap());
        let s = Sphere::from_transform(&t).unwrap();
        assert!((s.radius - 3.0).abs() < 1e-5 && (s.center - Vec3::X).length() < 1e-6);
        assert!(Sphere::from_transform(&Transform::scale(Vec3::new(1.0, 2.0, 1.0)).unwrap()).is_err());
    }
}
