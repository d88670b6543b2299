//! Surface tangents ∂p/∂u, ∂p/∂v of each shape's uv parametrisation, as Mitsuba 3 (v3.9.1)
//! computes them in `compute_surface_interaction` (not normalised: bump mapping needs their
//! lengths). They orient the shading frame (s along the part of ∂p/∂u orthogonal to n) and
//! carry height gradients into the bump-mapped normal.
//!
//! - triangle (p₀, p₁, p₂), without vertex uvs (uv = (b₁, b₂)): ∂p/∂u = p₁ − p₀,
//!   ∂p/∂v = p₂ − p₀. With uvs: Δuv₀ = uv₁ − uv₀, Δuv₁ = uv₂ − uv₀, Δp₀ = p₁ − p₀,
//!   Δp₁ = p₂ − p₀, det = Δuv₀.x Δuv₁.y − Δuv₀.y Δuv₁.x and, when det ≠ 0,
//!   ∂p/∂u = (Δuv₁.y Δp₀ − Δuv₀.y Δp₁)/det, ∂p/∂v = (Δuv₀.x Δp₁ − Δuv₁.x Δp₀)/det
//!   (the inverse of the 2×2 uv Jacobian); det = 0: Mitsuba's fallback, the orthonormal
//!   basis `coordinate_system(n_geo)` (Duff et al. 2017).
//! - sphere (centre c, radius r, l = R⁻¹(p − c)/r in its local frame R, uv = (φ/2π, θ/π), the
//!   tangents below rotated back by R): ∂p/∂u = 2π r (−l_y, l_x, 0),
//!   ∂p/∂v = π r (l_z cos φ, l_z sin φ, −ρ) with ρ = √(l_x² + l_y²); at the poles (ρ = 0)
//!   ∂p/∂v = π r (1, 0, 0).
//! - disk (object point l = M⁻¹p, uv = (ρ, φ/2π), ρ = |l_xy|): ∂p/∂u = M (cos φ, sin φ, 0),
//!   ∂p/∂v = 2π ρ M (−sin φ, cos φ, 0); cos φ = sin φ = 0 at the centre (so ∂p/∂u = 0 there).
//! - cylinder (l = M⁻¹p, uv = (φ/2π, l_z)): ∂p/∂u = 2π M (−l_y, l_x, 0), ∂p/∂v = M ẑ.
//!
//! M acts on vectors (no translation). The shading frame Mitsuba builds from these is
//! `render::bsdf::normalmap::shading_frame`.

use std::f64::consts::{PI, TAU};

use glam::{DVec3, Vec2, Vec3};

use super::cylinder::Cylinder;
use super::disk::Disk;
use super::sphere::Sphere;

/// Mitsuba's `coordinate_system(n)`: an orthonormal (s, t) with s × t = n for unit n
/// (Duff et al. 2017; the same formula as `render::frame::Frame::from_normal`).
#[inline]
pub fn coordinate_system(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), Vec3::new(b, sign + n.y * n.y * a, -n.y))
}

/// (∂p/∂u, ∂p/∂v) of a triangle with vertices `p`, optional vertex `uvs`, unit geometric
/// normal `n_geo` (used only by the degenerate-uv fallback).
#[inline]
pub fn triangle_dp_duv(p: [Vec3; 3], uvs: Option<[Vec2; 3]>, n_geo: Vec3) -> (Vec3, Vec3) {
    let (dp0, dp1) = (p[1] - p[0], p[2] - p[0]);
    let Some(t) = uvs else { return (dp0, dp1) };
    let (duv0, duv1) = (t[1] - t[0], t[2] - t[0]);
    let det = duv0.x * duv1.y - duv0.y * duv1.x;
    if det == 0.0 {
        return coordinate_system(n_geo);
    }
    let inv = 1.0 / det;
    ((duv1.y * dp0 - duv0.y * dp1) * inv, (duv0.x * dp1 - duv1.x * dp0) * inv)
}

/// (∂p/∂u, ∂p/∂v) at the point p of the sphere.
pub fn sphere_dp_duv(s: &Sphere, p: Vec3) -> (Vec3, Vec3) {
    let r = s.radius as f64;
    // in the sphere's local frame, then rotated to the world
    let f = s.frame.as_dmat3();
    let l = f.transpose() * ((p.as_dvec3() - s.center.as_dvec3()) / r);
    let dp_du = TAU * r * DVec3::new(-l.y, l.x, 0.0);
    let rho = (l.x * l.x + l.y * l.y).sqrt();
    let dp_dv = if rho == 0.0 { DVec3::X } else { DVec3::new(l.z * l.x / rho, l.z * l.y / rho, -rho) } * (PI * r);
    ((f * dp_du).as_vec3(), (f * dp_dv).as_vec3())
}

/// (∂p/∂u, ∂p/∂v) at the point p of the disk.
pub fn disk_dp_duv(d: &Disk, p: Vec3) -> (Vec3, Vec3) {
    let m = d.to_world.matrix.as_dmat4();
    let l = d.to_world.inverse.as_dmat4().transform_point3(p.as_dvec3());
    let rho = (l.x * l.x + l.y * l.y).sqrt();
    let inv = if rho > 0.0 { 1.0 / rho } else { 0.0 };
    let (c, s) = (l.x * inv, l.y * inv);
    let dp_du = m.transform_vector3(DVec3::new(c, s, 0.0));
    let dp_dv = m.transform_vector3(DVec3::new(-s, c, 0.0)) * (TAU * rho);
    (dp_du.as_vec3(), dp_dv.as_vec3())
}

/// (∂p/∂u, ∂p/∂v) at the point p of the cylinder.
pub fn cylinder_dp_duv(c: &Cylinder, p: Vec3) -> (Vec3, Vec3) {
    let m = c.to_world.matrix.as_dmat4();
    let l = c.to_world.inverse.as_dmat4().transform_point3(p.as_dvec3());
    let dp_du = m.transform_vector3(TAU * DVec3::new(-l.y, l.x, 0.0));
    let dp_dv = m.transform_vector3(DVec3::Z);
    (dp_du.as_vec3(), dp_dv.as_vec3())
}

#[cfg(test)]
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;
    use crate::geometry::transform::Transform;

    /// Central difference of a parametrisation uv ↦ p.
    fn numeric(f: impl Fn(f64, f64) -> DVec3, u: f64, v: f64) -> (DVec3, DVec3) {
        let h = 1e-6;
        ((f(u + h, v) - f(u - h, v)) / (2.0 * h), (f(u, v + h) - f(u, v - h)) / (2.0 * h))
    }

    fn close(a: Vec3, b: DVec3) -> bool {
        (a.as_dvec3() - b).length() <= 1e-4 * b.length().max(1.0)
    }

    #[test]
    fn geometry_tangents_are_the_uv_derivatives() {
        // triangle with uvs: p(uv) is affine, the formula inverts the uv Jacobian
        let p = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, 0.5, 0.0), Vec3::new(1.5, 2.0, 0.3)];
        let t = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.1), Vec2::new(0.9, 1.0)];
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        let (du, dv) = triangle_dp_duv(p, Some(t), n);
        // p(uv0 + a Δuv0 + b Δuv1) = p0 + a Δp0 + b Δp1: check J·(∂p/∂u, ∂p/∂v) = Δp
        let (duv0, duv1) = (t[1] - t[0], t[2] - t[0]);
        assert!((du * duv0.x + dv * duv0.y - (p[1] - p[0])).length() < 1e-5);
        assert!((du * duv1.x + dv * duv1.y - (p[2] - p[0])).length() < 1e-5);
        // Mitsuba 3.9.1 at this triangle: dp_du (2.03296685, 0.32967031, −0.032967031),
        // dp_dv (−0.32967025, 1.70329654, 0.32967031)
        assert!((du - Vec3::new(2.03296685, 0.32967031, -0.032967031)).length() < 1e-5, "{du}");
        assert!((dv - Vec3::new(-0.32967025, 1.70329654, 0.32967031)).length() < 1e-5, "{dv}");
        // no uvs: edges; degenerate uvs: an orthonormal basis around n
        assert_eq!(triangle_dp_duv(p, None, n), (p[1] - p[0], p[2] - p[0]));
        let (s, tt) = triangle_dp_duv(p, Some([Vec2::ZERO; 3]), n);
        assert!(s.dot(n).abs() < 1e-6 && tt.dot(n).abs() < 1e-6 && (s.cross(tt) - n).length() < 1e-5);

        // sphere: p(u, v) = c + r (sin θ cos φ, sin θ sin φ, cos θ), φ = 2πu, θ = πv
        let sp = Sphere::new(Vec3::new(0.5, -1.0, 2.0), 1.5).unwrap();
        let fs = |u: f64, v: f64| {
            let (phi, th) = (TAU * u, PI * v);
            sp.center.as_dvec3() + 1.5 * DVec3::new(th.sin() * phi.cos(), th.sin() * phi.sin(), th.cos())
        };
        for (u, v) in [(0.1, 0.3), (0.7, 0.8), (0.45, 0.5)] {
            let (nu, nv) = numeric(fs, u, v);
            let (du, dv) = sphere_dp_duv(&sp, fs(u, v).as_vec3());
            assert!(close(du, nu) && close(dv, nv), "sphere at {u},{v}: {du} {dv} vs {nu} {nv}");
        }

        // disk: p(u, v) = M (u cos 2πv, u sin 2πv, 0)
        let m = Transform::translate(Vec3::new(1.0, 2.0, 3.0))
            .compose(&Transform::rotate(Vec3::new(1.0, 0.3, 0.0), 40.0).unwrap())
            .compose(&Transform::scale(Vec3::new(2.0, 0.5, 1.0)).unwrap());
        let disk = Disk::new(m);
        let fd = |u: f64, v: f64| m.matrix.as_dmat4().transform_point3(DVec3::new(u * (TAU * v).cos(), u * (TAU * v).sin(), 0.0));
        for (u, v) in [(0.3, 0.1), (0.9, 0.6)] {
            let (nu, nv) = numeric(fd, u, v);
            let (du, dv) = disk_dp_duv(&disk, fd(u, v).as_vec3());
            assert!(close(du, nu) && close(dv, nv), "disk at {u},{v}: {du} {dv} vs {nu} {nv}");
        }
        // at the centre (exactly: ρ = 0) ∂p/∂u = 0, as in Mitsuba
        let moved = Disk::new(Transform::translate(Vec3::new(1.0, 2.0, 3.0)));
        assert_eq!(disk_dp_duv(&moved, Vec3::new(1.0, 2.0, 3.0)), (Vec3::ZERO, Vec3::ZERO));

        // cylinder: p(u, v) = M (cos 2πu, sin 2πu, v)
        let cyl = Cylinder::new(Vec3::new(1.0, -1.0, 0.5), Vec3::new(2.0, 3.0, 1.0), 0.7).unwrap();
        let mc = cyl.to_world.matrix.as_dmat4();
        let fc = |u: f64, v: f64| mc.transform_point3(DVec3::new((TAU * u).cos(), (TAU * u).sin(), v));
        for (u, v) in [(0.2, 0.3), (0.85, 0.9)] {
            let (nu, nv) = numeric(fc, u, v);
            let (du, dv) = cylinder_dp_duv(&cyl, fc(u, v).as_vec3());
            assert!(close(du, nu) && close(dv, nv), "cylinder at {u},{v}: {du} {dv} vs {nu} {nv}");
        }
    }
}
