//! Direct illumination at a surface point x seen along ωᵢ:
//!
//!   L(x→ωᵢ) = Le(x→ωᵢ) + ∫_{H²} f(ωᵢ, ω) Le(y(x, ω) → −ω) cos θ dω        (hemisphere form)
//!           = Le(x→ωᵢ) + ∫_{A} f(ωᵢ, ω_xy) Le(y→x) V(x, y) G(x, y) dA_y     (area form)
//!
//! with G = cos θ_x cos θ_y / |x − y|². Direction strategies estimate the first form with
//! f·cos·Le/p(ω): p = 1/2π (hemisphere-uniform), cos θ/π (hemisphere-cosine) or the BSDF's
//! own density (bsdf); `light` estimates the second with a point y on a light chosen with
//! a pmf based on its power (World::sample_light, light::LightSelection), converted to
//! solid angle (p_ω = p_A |x − y|²/cos θ_y), which turns V·G·dA into V·cos θ_x dω; environment lights
//! (constant, envmap) give directions directly, with their own solid-angle density. `mis`
//! takes one of each and weights them by Veach's power (or balance) heuristic,
//! w_light + w_bsdf = 1 for every direction both can produce; a direction that
//! meets light i (or escapes to the environment) is weighted with pmf_i · p_ω of that light.
//! Dirac lights (point, spot, directional) cannot be met by a direction: every direction
//! strategy adds them exactly, f·cos θ·V·E (E = I/r² or the directional irradiance), so all
//! five estimate the same quantity.

use glam::Vec3;

use super::light::{Emission, Emitter};
use super::sampler::Sampler;
use super::strategy::{Heuristic, Strategy};
use super::world::{Interaction, World};
use crate::geometry::frame::Frame;
use crate::geometry::{Hit, Ray};
use crate::mc::warp;
use crate::scene::{Bsdf, Material, MaterialContext};

/// A point to shade: where, its frame, the direction towards the viewer (local) and the
/// material (by value, so probes can shade a virtual surface).
#[derive(Clone, Copy, Debug)]
pub struct ShadingPoint<'a> {
    pub hit: &'a Hit,
    pub frame: Frame,
    pub wi: Vec3,
    pub material: &'a Material,
    pub ctx: MaterialContext<'a>,
}

impl<'a> ShadingPoint<'a> {
    #[inline]
    pub fn of(world: &'a World, it: &'a Interaction) -> ShadingPoint<'a> {
        ShadingPoint { hit: &it.hit, frame: it.frame, wi: it.wi, material: &world.materials[it.material as usize], ctx: world.material_context(it) }
    }
}

/// The techniques of a `direct` estimate: the strategy, the heuristic that weights `mis`,
/// and the light and direction samples per camera sample (the single-technique strategies
/// use the count of their own kind).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Techniques {
    pub strategy: Strategy,
    pub heuristic: Heuristic,
    pub emitter_samples: u32,
    pub bsdf_samples: u32,
}

impl Techniques {
    /// The light samples per vertex where the estimate takes light samples only (`light`,
    /// or `mis` with no BSDF sample), else None.
    pub fn light_only(&self) -> Option<u32> {
        match self.strategy {
            Strategy::Light => Some(self.emitter_samples.max(1)),
            Strategy::Mis if self.bsdf_samples == 0 && self.emitter_samples > 0 => Some(self.emitter_samples),
            _ => None,
        }
    }
}

/// Radiance along a camera ray by direct illumination.
pub fn radiance(world: &World, ray: &Ray, sampler: &mut Sampler, techniques: &Techniques, hide_emitters: bool) -> Vec3 {
    // hidden emitters are passed, not black (Mitsuba's skip_area_emitters)
    let (found, _) = if hide_emitters { world.intersect_past_emitters(ray) } else { (world.intersect(ray), *ray) };
    seen(world, found.as_ref(), ray.d, sampler, techniques, hide_emitters)
}

/// Radiance along a camera ray in direction `d` whose query found `found` (past the
/// emitters where they are hidden), by direct illumination: `radiance` after its ray query,
/// which the lane kernel makes for a packet (render/lanes/path.rs `direct_vertices`).
pub fn seen(world: &World, found: Option<&Interaction>, d: Vec3, sampler: &mut Sampler, techniques: &Techniques, hide_emitters: bool) -> Vec3 {
    let Some(it) = found else {
        return if hide_emitters { Vec3::ZERO } else { world.environment_radiance(d) };
    };
    let emitted = if hide_emitters { Vec3::ZERO } else { world.emitted(it) };
    let Techniques { strategy, heuristic, emitter_samples, bsdf_samples } = *techniques;
    emitted + reflected(world, &ShadingPoint::of(world, it), sampler, strategy, heuristic, emitter_samples, bsdf_samples)
}

/// One light sample from the shading point: (f·cos·Le/p, p_light (incl. pmf), p_bsdf, delta).
#[inline]
pub fn light_sample(world: &World, sp: &ShadingPoint, sampler: &mut Sampler) -> Option<(Vec3, f32, f32, bool)> {
    let u_light = sampler.next_1d();
    let u = sampler.next_2d();
    let u_choice = sampler.next_1d();
    let (index, pmf) = world.sample_light(u_light)?;
    let light = &world.lights[index];
    let ls = light.sample(&world.light_context(), sp.hit.p, u, u_choice)?;
    let wo = sp.frame.to_local(ls.wi);
    let ctx = &sp.ctx;
    let (f, pdf) = sp.material.eval_and_pdf(ctx, sp.wi, wo);
    if f == Vec3::ZERO {
        return None;
    }
    let shadow = if ls.infinite { sp.hit.spawn_ray(ls.wi) } else { sp.hit.spawn_ray_to(ls.p) };
    if world.occluded(&shadow) {
        return None;
    }
    let p_light = ls.pdf * pmf;
    let p_bsdf = if ls.delta { 0.0 } else { pdf.unwrap_or_else(|| sp.material.pdf(ctx, sp.wi, wo)) };
    Some((f * ls.radiance / p_light, p_light, p_bsdf, ls.delta))
}

/// What a direction from the shading point sees of the lights: (Le, p_light incl. pmf).
#[inline]
pub fn trace_to_light(world: &World, sp: &ShadingPoint, wo_world: Vec3) -> (Vec3, f32) {
    let ray = sp.hit.spawn_ray(wo_world);
    match world.intersect(&ray) {
        Some(it) => match it.light {
            Some(l) => {
                let le = world.emitted(&it);
                if le == Vec3::ZERO {
                    return (Vec3::ZERO, 0.0);
                }
                (le, world.light_pdf(l, sp.hit.p, &it))
            }
            None => (Vec3::ZERO, 0.0),
        },
        None => (world.environment_radiance(wo_world), world.environment_pdf(wo_world)),
    }
}

/// f·cos·V·E summed over the Dirac lights (which no direction can meet).
fn dirac_lights(world: &World, sp: &ShadingPoint) -> Vec3 {
    let ctx = &sp.ctx;
    let lctx = world.light_context();
    let mut sum = Vec3::ZERO;
    for light in world.lights.iter().filter(|l| l.is_delta()) {
        if let Some(ls) = light.sample(&lctx, sp.hit.p, glam::Vec2::ZERO, 0.0) {
            let f = sp.material.eval(ctx, sp.wi, sp.frame.to_local(ls.wi));
            let shadow = if ls.infinite { sp.hit.spawn_ray(ls.wi) } else { sp.hit.spawn_ray_to(ls.p) };
            if f != Vec3::ZERO && !world.occluded(&shadow) {
                sum += f * ls.radiance;
            }
        }
    }
    sum
}

/// A direction by a direction strategy: (local direction, its density, f·cos/p).
#[inline]
fn direction_sample(sp: &ShadingPoint, ctx: &MaterialContext, strategy: Strategy, sampler: &mut Sampler) -> Option<(Vec3, f32, Vec3, bool)> {
    let u1 = sampler.next_1d();
    let u2 = sampler.next_2d();
    match strategy {
        Strategy::HemisphereUniform | Strategy::HemisphereCosine => {
            let (wo, pdf) = if strategy == Strategy::HemisphereUniform {
                (warp::uniform_hemisphere(u2.as_dvec2()).as_vec3(), 0.5 * std::f32::consts::FRAC_1_PI)
            } else {
                let w = crate::scene::bsdf::cosine::cosine_hemisphere(u2);
                (w, w.z * std::f32::consts::FRAC_1_PI)
            };
            if !(pdf > 0.0) {
                return None;
            }
            let f = sp.material.eval(ctx, sp.wi, wo);
            (f != Vec3::ZERO).then_some((wo, pdf, f / pdf, false))
        }
        _ => {
            let s = sp.material.sample(ctx, sp.wi, u1, u2)?;
            (s.weight != Vec3::ZERO).then_some((s.wo, s.pdf, s.weight, s.delta))
        }
    }
}

/// The reflected part ∫ f Le cos dω at the shading point, by the given strategy.
#[allow(clippy::too_many_arguments)]
pub fn reflected(
    world: &World,
    sp: &ShadingPoint,
    sampler: &mut Sampler,
    strategy: Strategy,
    heuristic: Heuristic,
    emitter_samples: u32,
    bsdf_samples: u32,
) -> Vec3 {
    let ctx = &sp.ctx;
    let mut total = Vec3::ZERO;
    match strategy {
        Strategy::Light => {
            let n = emitter_samples.max(1);
            for _ in 0..n {
                if let Some((c, ..)) = light_sample(world, sp, sampler) {
                    total += c;
                }
            }
            total / n as f32
        }
        Strategy::HemisphereUniform | Strategy::HemisphereCosine | Strategy::Bsdf => {
            let n = bsdf_samples.max(1);
            for _ in 0..n {
                if let Some((wo, _, weight, _)) = direction_sample(sp, ctx, strategy, sampler) {
                    let (le, _) = trace_to_light(world, sp, sp.frame.to_world(wo));
                    total += weight * le;
                }
            }
            total / n as f32 + dirac_lights(world, sp)
        }
        Strategy::Mis => {
            let (ne, nb) = (emitter_samples, bsdf_samples);
            if ne > 0 {
                let mut sum = Vec3::ZERO;
                for _ in 0..ne {
                    if let Some((c, p_light, p_bsdf, delta)) = light_sample(world, sp, sampler) {
                        let w = if delta { 1.0 } else { heuristic.weight(ne as f32 * p_light, nb as f32 * p_bsdf) };
                        sum += c * w;
                    }
                }
                total += sum / ne as f32;
            }
            if nb > 0 {
                let mut sum = Vec3::ZERO;
                for _ in 0..nb {
                    if let Some((wo, pdf, weight, delta)) = direction_sample(sp, ctx, Strategy::Bsdf, sampler) {
                        let (le, p_light) = trace_to_light(world, sp, sp.frame.to_world(wo));
                        if le != Vec3::ZERO {
                            let w = if delta { 1.0 } else { heuristic.weight(nb as f32 * pdf, ne as f32 * p_light) };
                            sum += weight * le * w;
                        }
                    }
                }
                total += sum / nb as f32;
            }
            if ne == 0 {
                total += dirac_lights(world, sp);
            }
            total
        }
    }
}

/// Whether a light is at a point (used by probes and tests).
pub fn is_dirac(light: &Emitter) -> bool {
    light.is_delta()
}
