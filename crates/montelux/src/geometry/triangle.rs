//! Watertight ray–triangle intersection (Woop, Benthin & Wald 2013, as in pbrt-v4).
//!
//! Translate the vertices by −o, permute axes so the dominant direction axis is z, shear so
//! the ray becomes the +z axis: x' = x + Sx·z, y' = y + Sy·z with (Sx, Sy, Sz) =
//! (−dx/dz, −dy/dz, 1/dz). The 2D edge functions
//!   e₀ = x₁y₂ − y₁x₂,  e₁ = x₂y₀ − y₂x₀,  e₂ = x₀y₁ − y₀x₁
//! are the signed areas of the sub-triangles opposite each vertex; the ray hits iff they
//! share one sign (zeros allowed, det = e₀ + e₁ + e₂ ≠ 0). An edge shared by two triangles is
//! evaluated from the same two transformed vertices in both (x_a·y_b − y_a·x_b negates
//! exactly under swapping), so a ray through an edge hits at least one of them. When an
//! edge function rounds to exactly 0 it is recomputed in f64. Barycentrics bᵢ = eᵢ/det,
//! t = Σ eᵢ·Sz·zᵢ / det, accepted only above pbrt's error bound δt (so t > 0 truly).
//! Hit point error (pbrt): |p − p̃| ≤ γ₇ Σ |bᵢ pᵢ| per axis.
//! Zero-area triangles (f64 edge cross product exactly 0) are never intersected.

use glam::{DVec3, Vec2, Vec3};

use super::ray::{gamma, PreparedRay};
use super::tangent::triangle_dp_duv;

/// Whether (a, b, c) has zero area (its f64 edge cross product vanishes, or not finite).
pub fn is_degenerate(a: Vec3, b: Vec3, c: Vec3) -> bool {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let n = (b - a).cross(c - a);
    !(n.is_finite() && n != DVec3::ZERO)
}

/// A candidate hit: distance and barycentrics of vertices 1 and 2 (b₀ = 1 − b₁ − b₂).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    pub t: f32,
    pub b1: f32,
    pub b2: f32,
}

/// Intersect the triangle (p0, p1, p2) for t ∈ (0, t_max). Degenerate triangles may be
/// passed: they return None or a hit with finite values, never panic.
#[inline(always)]
pub(crate) fn intersect_triangle(r: &PreparedRay, p0: Vec3, p1: Vec3, p2: Vec3, t_max: f32) -> Option<TriangleHit> {
    let o = Vec3::from(r.o);
    let [kx, ky, kz] = r.k;
    let s = r.shear;
    let (a, b, c) = (p0 - o, p1 - o, p2 - o);
    // permute and shear
    let (az, bz, cz) = (a[kz], b[kz], c[kz]);
    let ax = a[kx] + s.x * az;
    let ay = a[ky] + s.y * az;
    let bx = b[kx] + s.x * bz;
    let by = b[ky] + s.y * bz;
    let cx = c[kx] + s.x * cz;
    let cy = c[ky] + s.y * cz;
    let mut e0 = bx * cy - by * cx;
    let mut e1 = cx * ay - cy * ax;
    let mut e2 = ax * by - ay * bx;
    if e0 == 0.0 || e1 == 0.0 || e2 == 0.0 {
        let (ax, ay, bx, by, cx, cy) = (ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64);
        e0 = (bx * cy - by * cx) as f32;
        e1 = (cx * ay - cy * ax) as f32;
        e2 = (ax * by - ay * bx) as f32;
    }
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let (az, bz, cz) = (az * s.z, bz * s.z, cz * s.z);
    let t_scaled = e0 * az + e1 * bz + e2 * cz;
    if det < 0.0 && (t_scaled >= 0.0 || t_scaled < t_max * det) {
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > t_max * det) {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    // Conservative check that t > 0 (pbrt-v4 §6.8.7).
    let max_zt = az.abs().max(bz.abs()).max(cz.abs());
    let delta_z = gamma(3) * max_zt;
    let max_xt = ax.abs().max(bx.abs()).max(cx.abs());
    let max_yt = ay.abs().max(by.abs()).max(cy.abs());
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = e0.abs().max(e1.abs()).max(e2.abs());
    let delta_t = 3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    if !(t > delta_t) {
        return None;
    }
    Some(TriangleHit { t, b1: e1 * inv_det, b2: e2 * inv_det })
}

/// Surface quantities at barycentrics (b₀, b₁, b₂) of a triangle.
pub(crate) struct TriangleSurface {
    pub p: Vec3,
    pub p_error: Vec3,
    pub n_geo: Vec3,
    pub n_shading: Vec3,
    pub uv: Vec2,
    /// ∂p/∂u, ∂p/∂v (`tangent::triangle_dp_duv`).
    pub dp_du: Vec3,
    pub dp_dv: Vec3,
}

/// Unit normal (p1 − p0) × (p2 − p0) (counter-clockwise winding faces it), computed in f64
/// when the f32 cross product under- or overflows.
pub(crate) fn triangle_normal(p0: Vec3, p1: Vec3, p2: Vec3) -> Vec3 {
    let n = (p1 - p0).cross(p2 - p0);
    let l2 = n.length_squared();
    if l2 > 1e-30 && l2.is_finite() {
        return n / l2.sqrt();
    }
    let (a, b, c) = (p0.as_dvec3(), p1.as_dvec3(), p2.as_dvec3());
    (b - a).cross(c - a).normalize_or_zero().as_vec3()
}

pub(crate) fn triangle_surface(p: [Vec3; 3], normals: Option<[Vec3; 3]>, uvs: Option<[Vec2; 3]>, b1: f32, b2: f32) -> TriangleSurface {
    let b0 = 1.0 - b1 - b2;
    let point = b0 * p[0] + b1 * p[1] + b2 * p[2];
    let abs_sum = (b0 * p[0]).abs() + (b1 * p[1]).abs() + (b2 * p[2]).abs();
    let n_geo = triangle_normal(p[0], p[1], p[2]);
    let n_shading = normals.and_then(|n| (b0 * n[0] + b1 * n[1] + b2 * n[2]).try_normalize()).unwrap_or(n_geo);
    let uv = match uvs {
        Some(t) => b0 * t[0] + b1 * t[1] + b2 * t[2],
        None => Vec2::new(b1, b2),
    };
    let (dp_du, dp_dv) = triangle_dp_duv(p, uvs, n_geo);
    TriangleSurface { p: point, p_error: gamma(7) * abs_sum, n_geo, n_shading, uv, dp_du, dp_dv }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::ray::Ray;

    fn hit(o: Vec3, d: Vec3, tri: [Vec3; 3]) -> Option<TriangleHit> {
        intersect_triangle(&PreparedRay::new(&Ray::new(o, d)), tri[0], tri[1], tri[2], f32::INFINITY)
    }

    #[test]
    fn geometry_triangle_basic_hit_and_barycentrics() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let h = hit(Vec3::new(0.25, 0.25, 2.0), -Vec3::Z * 2.0, tri).unwrap();
        assert!((h.t - 1.0).abs() < 1e-6 && (h.b1 - 0.25).abs() < 1e-6 && (h.b2 - 0.25).abs() < 1e-6);
        // from behind (two-sided) and misses
        assert!(hit(Vec3::new(0.25, 0.25, -2.0), Vec3::Z, tri).is_some());
        assert!(hit(Vec3::new(0.75, 0.75, 2.0), -Vec3::Z, tri).is_none());
        assert!(hit(Vec3::new(0.25, 0.25, 2.0), Vec3::Z, tri).is_none());
        // degenerate triangles: never hit, never panic
        let line = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        assert!(is_degenerate(line[0], line[1], line[2]));
        assert!(hit(Vec3::new(0.5, 0.0, 1.0), -Vec3::Z, line).is_none());
        assert!(hit(Vec3::new(f32::NAN, 0.0, 1.0), -Vec3::Z, tri).is_none());
        let s = triangle_surface(tri, None, None, 0.25, 0.5);
        assert!((s.p - Vec3::new(0.25, 0.5, 0.0)).length() < 1e-6 && s.n_geo == Vec3::Z && s.uv == Vec2::new(0.25, 0.5));
    }
}
