//! Instances (Mitsuba's `shapegroup` + `instance`): a group's shapes live once, in the
//! group's object space, under one acceleration structure of their own (`Accel` over the
//! group's shapes: meshes, analytic shapes, any `Shape`, through the same per-shape paths as
//! the scene's); an instance is a leaf of the top-level BVH holding (group, to_world M).
//!
//! Ray queries: the world ray o + t·d is carried into object space as o' = M⁻¹o,
//! d' = M⁻¹d (d' not normalised), so o' + t·d' = M⁻¹(o + t·d) and a hit keeps its t. The
//! group is traversed with that ray (t_max the world query's current one), and the hit goes
//! back to world space: p = M p', n = normalise((M⁻¹)ᵀ n') for the geometric and shading
//! normals (normals are covectors: (M⁻¹)ᵀn' stays perpendicular to M·v for every tangent v
//! with n'·v = 0), ∂p/∂u = M ∂p'/∂u, ∂p/∂v = M ∂p'/∂v, uv / prim / barycentrics unchanged.
//! A mirroring M (det < 0) keeps n = (M⁻¹)ᵀn' as Mitsuba's instance does (a mesh's
//! winding normal of the transformed triangle would point the other way).
//!
//! Rounding: each coordinate of M p' is three products and three sums, so the world point
//! carries |Mp' − M p'_true| ≤ (1 + γ₃)|M₃|·e' + γ₃(|M₃|·|p'| + |m_t|) (pbrt-v4 §6.8.6;
//! |M₃| the element-wise absolute linear part, m_t the translation, e' the object-space
//! bound). Boxes are carried to world space through their eight corners, padded by the same
//! γ₃ bound.
//!
//! Ids: the flattened shape ids of a scene with instances are its own shapes 0..S, then for
//! instance j its group's shapes at `first_id(j) + k`; `Hit.shape` reports that id.

use glam::{Mat4, Vec3};

use super::bounds::Bounds3;
use super::hit::{Hit, Nearest};
use super::ray::{gamma, Ray};
use super::transform::Transform;

/// One instance: its group, its transform, and the first of its flattened shape ids.
#[derive(Clone, Copy, Debug)]
pub struct Instance {
    pub group: u32,
    pub to_world: Transform,
    pub first_id: u32,
}

impl Instance {
    /// The world ray in object space (t unchanged), with the bound `t_max`.
    #[inline]
    pub fn object_ray(&self, ray: &Ray, t_max: f32) -> Ray {
        let m = &self.to_world.inverse;
        Ray { o: m.transform_point3(ray.o), d: m.transform_vector3(ray.d), t_max }
    }

    /// An object-space hit moved to world space (`first_id` added to its shape id).
    pub fn hit_to_world(&self, h: Hit) -> Hit {
        let t = &self.to_world;
        Hit {
            p: t.point(h.p),
            p_error: point_error(&t.matrix, h.p, h.p_error),
            n_geo: t.normal(h.n_geo).normalize_or_zero(),
            n_shading: t.normal(h.n_shading).normalize_or_zero(),
            dp_du: t.vector(h.dp_du),
            dp_dv: t.vector(h.dp_dv),
            shape: self.first_id + h.shape,
            ..h
        }
    }

    /// An object-space `Nearest` moved to world space.
    pub fn nearest_to_world(&self, n: Nearest) -> Nearest {
        Nearest { n_geo: self.to_world.normal(n.n_geo).normalize_or_zero(), shape: self.first_id + n.shape, ..n }
    }

    /// World box of an object-space box (empty stays empty).
    pub fn bounds_to_world(&self, b: Bounds3) -> Bounds3 {
        if b.is_empty() {
            return b;
        }
        let m = &self.to_world.matrix;
        let mut out = Bounds3::EMPTY;
        for k in 0..8 {
            let c =
                Vec3::new(if k & 1 == 0 { b.min.x } else { b.max.x }, if k & 2 == 0 { b.min.y } else { b.max.y }, if k & 4 == 0 { b.min.z } else { b.max.z });
            let p = m.transform_point3(c);
            let e = point_error(m, c, Vec3::ZERO);
            out = out.extend(p - e).extend(p + e);
        }
        out
    }
}

/// The rounding bound of M·p for a point p with bound e (see the header).
#[inline]
pub fn point_error(m: &Mat4, p: Vec3, e: Vec3) -> Vec3 {
    let a = [m.x_axis.truncate().abs(), m.y_axis.truncate().abs(), m.z_axis.truncate().abs()];
    let lin = |v: Vec3| a[0] * v.x + a[1] * v.y + a[2] * v.z;
    let g = gamma(3);
    (1.0 + g) * lin(e) + g * (lin(p.abs()) + m.w_axis.truncate().abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_instance_object_ray_keeps_t() {
        let t = Transform::translate(Vec3::new(1.0, -2.0, 3.0))
            .compose(&Transform::rotate(Vec3::new(1.0, 2.0, 3.0), 40.0).unwrap())
            .compose(&Transform::scale(Vec3::new(2.0, 0.5, 3.0)).unwrap());
        let inst = Instance { group: 0, to_world: t, first_id: 0 };
        let ray = Ray::new(Vec3::new(0.3, 0.2, -5.0), Vec3::new(0.1, -0.2, 1.0));
        let o = inst.object_ray(&ray, 7.0);
        assert_eq!(o.t_max, 7.0);
        for s in [0.5f32, 2.0, 6.0] {
            let world = t.point(o.at(s));
            assert!((world - ray.at(s)).length() < 1e-5 * (1.0 + ray.at(s).length()), "{world} vs {}", ray.at(s));
        }
        // the transformed box holds the transformed corners and points inside
        let b = Bounds3::new(Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, 2.0, 0.5));
        let wb = inst.bounds_to_world(b);
        for p in [Vec3::new(-1.0, 2.0, 0.5), Vec3::new(0.2, 0.1, 0.0), Vec3::new(1.0, -1.0, -1.0)] {
            assert!(wb.contains(t.point(p), 0.0));
        }
        assert!(inst.bounds_to_world(Bounds3::EMPTY).is_empty());
    }
}
