//! The first-hit quantities of the `depth` and `aov` integrators (scene/integrators/depth.rs
//! and aov.rs hold their definitions and Mitsuba's conventions): one camera ray, its nearest
//! surface, and the value a channel records there; 0 everywhere for a ray that meets
//! nothing. No random numbers are drawn, so an AOV film and a radiance film rendered with the
//! same seed see the same camera rays.

use glam::Vec3;

use super::world::World;
use crate::geometry::Ray;
use crate::scene::integrators::aov::AovType;

/// One channel of an AOV: its type and which component (x, y, z / u, v).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AovSlot {
    pub kind: AovType,
    pub component: u8,
}

/// The distance to the first hit along the ray (its direction's length taken out), 0 for none.
#[inline]
pub fn depth(world: &World, ray: &Ray) -> f32 {
    match world.intersect(ray) {
        Some(it) => it.hit.t * ray.d.length(),
        None => 0.0,
    }
}

/// The three channels of `slots` at the ray's first hit.
pub fn channels(world: &World, ray: &Ray, slots: &[Option<AovSlot>; 3]) -> Vec3 {
    let Some(it) = world.intersect(ray) else { return Vec3::ZERO };
    let h = &it.hit;
    let mut out = [0.0f32; 3];
    for (o, slot) in out.iter_mut().zip(slots) {
        let Some(AovSlot { kind, component }) = *slot else { continue };
        let c = component as usize;
        *o = match kind {
            AovType::Depth => h.t * ray.d.length(),
            AovType::Position => h.p[c],
            AovType::Uv => h.uv[c],
            AovType::GeoNormal => h.n_geo[c],
            AovType::ShNormal => h.n_shading[c],
            AovType::DpDu => h.dp_du[c],
            AovType::DpDv => h.dp_dv[c],
            AovType::PrimIndex => h.prim as f32,
            AovType::ShapeIndex => world.shape_index.get(h.shape as usize).map_or(0.0, |&i| i as f32),
            // refused before rendering (outputs.rs)
            AovType::Albedo | AovType::DuvDx | AovType::DuvDy => 0.0,
        };
    }
    Vec3::from(out)
}
