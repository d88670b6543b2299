//! The record of a ray's nearest surface: where (p with its rounding bound p_error), which
//! way the surface faces (geometric normal per winding / outward, shading normal from
//! interpolated vertex normals), its uv with the tangents ∂p/∂u, ∂p/∂v of the shape's uv
//! parametrisation (Mitsuba's dp_du / dp_dv, see `tangent`), the triangle barycentrics, and
//! which shape and primitive. Secondary rays start at `offset_ray_origin(p, p_error, n_geo,
//! d)` so they cannot re-hit the surface at t ≈ 0; a shadow ray towards q ends at
//! t = 1 − ε_shadow, just short of q. `Nearest` is the lean part of a Hit (distance, ids,
//! barycentrics, geometric normal): what a distance or visibility query returns.

use glam::{Vec2, Vec3};

use super::ray::{offset_ray_origin, Ray};

/// Shadow rays to a point stop at t_max = 1 − SHADOW_EPSILON (d = q − o).
pub const SHADOW_EPSILON: f32 = 1e-4;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub p: Vec3,
    pub p_error: Vec3,
    /// Unit geometric normal: (p1 − p0) × (p2 − p0) for triangles, outward for analytic shapes.
    pub n_geo: Vec3,
    pub n_shading: Vec3,
    pub uv: Vec2,
    /// ∂p/∂u and ∂p/∂v at p (not normalised; `tangent` gives the formulas per shape).
    pub dp_du: Vec3,
    pub dp_dv: Vec3,
    /// Barycentrics (b₁, b₂) of triangle vertices 1 and 2 (b₀ = 1 − b₁ − b₂); zero for
    /// analytic shapes.
    pub bary: Vec2,
    pub shape: u32,
    pub prim: u32,
}

/// The part of a `Hit` that needs no shading data: the fields of the same names.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Nearest {
    pub t: f32,
    pub shape: u32,
    pub prim: u32,
    pub bary: Vec2,
    pub n_geo: Vec3,
}

impl Hit {
    pub fn nearest(&self) -> Nearest {
        Nearest { t: self.t, shape: self.shape, prim: self.prim, bary: self.bary, n_geo: self.n_geo }
    }

    /// A ray leaving the surface in direction d (t_max = ∞).
    pub fn spawn_ray(&self, d: Vec3) -> Ray {
        Ray { o: offset_ray_origin(self.p, self.p_error, self.n_geo, d), d, t_max: f32::INFINITY }
    }

    /// A shadow ray from the surface towards q: d = q − o, t ∈ (0, 1 − SHADOW_EPSILON).
    pub fn spawn_ray_to(&self, q: Vec3) -> Ray {
        let o = offset_ray_origin(self.p, self.p_error, self.n_geo, q - self.p);
        Ray { o, d: q - o, t_max: 1.0 - SHADOW_EPSILON }
    }

    /// A shadow ray between two surfaces, both ends offset (pbrt's SpawnRayTo(Interaction)).
    pub fn spawn_ray_to_hit(&self, other: &Hit) -> Ray {
        let o = offset_ray_origin(self.p, self.p_error, self.n_geo, other.p - self.p);
        let q = offset_ray_origin(other.p, other.p_error, other.n_geo, o - other.p);
        Ray { o, d: q - o, t_max: 1.0 - SHADOW_EPSILON }
    }
}
