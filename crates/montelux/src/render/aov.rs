//! The first-hit quantities of the `depth` and `aov` integrators (scene/integrators/depth.rs
//! and aov.rs hold their definitions and Mitsuba's conventions): one camera ray, its nearest
//! surface, and the value a channel records there; 0 everywhere for a ray that meets
//! nothing. No random numbers are drawn, so an AOV film and a radiance film rendered with the
//! same seed see the same camera rays.
//!
//! `albedo` is Mitsuba 3's `BSDF::eval_diffuse_reflectance` of the material met: the
//! `reflectance` of `diffuse`, the `diffuse_reflectance` of `plastic` and `roughplastic`, the
//! `base_color` of `principled` and `principledthin`, (1 − w)·a + w·b for `blendbsdf`, the
//! nested BSDF's for `mask`, `bumpmap` and `normalmap` (unperturbed), the side's BSDF for
//! `twosided` (the world resolves the side); every other BSDF Mitsuba's default, π·f(wi,
//! n)·cos θ = π · eval(wi, wo = n): 0 for Dirac BSDFs (smooth conductor, dielectric) and for
//! one-sided BSDFs seen from behind, the glossy value of a rough conductor or dielectric.

use glam::Vec3;

use super::world::World;
use crate::geometry::Ray;
use crate::scene::integrators::aov::AovType;
use crate::scene::{Bsdf, Material, MaterialContext};

/// Mitsuba's `eval_diffuse_reflectance` of `m` for the local direction wi (header).
pub fn diffuse_reflectance(m: &Material, mc: &MaterialContext, wi: Vec3) -> Vec3 {
    match m {
        Material::Diffuse(d) => mc.color(&d.reflectance),
        Material::Plastic(p) => mc.color(&p.diffuse_reflectance),
        Material::RoughPlastic(p) => mc.color(&p.diffuse_reflectance),
        Material::Principled(p) => mc.color(&p.base_color),
        Material::PrincipledThin(p) => mc.color(&p.base_color),
        Material::Blend(b) => {
            let w = mc.scalar(&b.weight).clamp(0.0, 1.0);
            diffuse_reflectance(&b.bsdfs[0], mc, wi) * (1.0 - w) + diffuse_reflectance(&b.bsdfs[1], mc, wi) * w
        }
        Material::Mask(b) => diffuse_reflectance(&b.nested, mc, wi),
        Material::BumpMap(b) => diffuse_reflectance(&b.nested, mc, wi),
        Material::NormalMap(b) => diffuse_reflectance(&b.nested, mc, wi),
        // a twosided nested in another BSDF: the side wi is on, seen from the front
        Material::TwoSided(t) => {
            if wi.z >= 0.0 {
                diffuse_reflectance(&t.bsdfs[0], mc, wi)
            } else {
                diffuse_reflectance(&t.bsdfs[1], mc, Vec3::new(wi.x, wi.y, -wi.z))
            }
        }
        _ => m.eval(mc, wi, Vec3::Z) * std::f32::consts::PI,
    }
}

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
    let albedo = if slots.iter().flatten().any(|s| s.kind == AovType::Albedo) {
        diffuse_reflectance(&world.materials[it.material as usize], &world.material_context(&it), it.wi)
    } else {
        Vec3::ZERO
    };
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
            AovType::Albedo => albedo[c],
            // refused before rendering (outputs.rs)
            AovType::DuvDx | AovType::DuvDy => 0.0,
        };
    }
    Vec3::from(out)
}
