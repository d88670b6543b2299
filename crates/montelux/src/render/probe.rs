//! Radiance probes: one query answered with an Estimate, for checking estimators against
//! closed forms and for users who want a number rather than an image.
//!
//! radiance(x, ω): the chosen method's estimate of L(x → −ω)... precisely, the radiance
//! arriving at x from direction ω, i.e. along the ray x + tω (what a camera at x looking
//! along ω measures). irradiance(x, n): E = ∫_{H²(n)} L_in cos θ dω from the lights, by a
//! direct strategy: the reflected radiance of a virtual white Lambertian surface (ρ = 1)
//! at x is E/π, so E is π times that estimate.
//!
//! In a scene with participating media both see through them as the volumetric path tracers
//! do (volpath.rs): radiance by a volpath / volpathmis method starts in the medium the point
//! is in (`volpath::medium_at`), and irradiance is the light arriving from the emitters
//! attenuated by the media and passing null surfaces on the way (light samples with their
//! transmittance, directions traced through media; in-scattered light is not counted, as
//! indirect light is not in vacuum).

use glam::{Vec2, Vec3};

use super::direct::{reflected, ShadingPoint};
use super::error::RenderError;
use super::light::Emission;
use super::method::Method;
use super::sampler::Sampler;
use super::strategy::{Heuristic, Strategy};
use super::world::World;
use crate::geometry::frame::Frame;
use crate::geometry::{Hit, Ray};
use crate::mc::estimate::EstimateN;
use crate::scene::bsdf::diffuse::Diffuse;
use crate::scene::texture::Color;
use crate::scene::texture::SurfaceContext;
use crate::scene::{Material, MaterialContext};

fn check(p: Vec3, d: Vec3, n: u64, what: &str) -> Result<Vec3, RenderError> {
    if n == 0 {
        return Err(RenderError::InvalidArgument("n must be ≥ 1".into()));
    }
    if !p.is_finite() {
        return Err(RenderError::InvalidArgument(format!("point must be finite, got {p}")));
    }
    match d.try_normalize() {
        Some(d) if d.is_finite() => Ok(d),
        _ => Err(RenderError::InvalidArgument(format!("{what} must be a non-zero finite vector, got {d}"))),
    }
}

/// RGB Estimate of the radiance arriving at `point` from `direction` (the ray point + t·direction).
pub fn radiance(world: &World, point: Vec3, direction: Vec3, n: u64, method: &Method, seed: u64) -> Result<EstimateN<3>, RenderError> {
    let d = check(point, direction, n, "direction")?;
    if let Method::PTracer(_) = method {
        return Err(RenderError::InvalidArgument("ptracer estimates the film by light paths, not the radiance along one ray: use path".into()));
    }
    let ray = Ray::new(point, d);
    let mut e = EstimateN::<3>::new();
    let medium = super::volpath::medium_at(world, point);
    for s in 0..n {
        let mut sampler = Sampler::new(seed, u64::MAX, s);
        let l = match method {
            Method::VolPath(v) => super::volpath::radiance(world, &ray, &mut sampler, v, medium),
            _ => method.radiance(world, &ray, &mut sampler),
        };
        e.add([l.x as f64, l.y as f64, l.z as f64]);
    }
    Ok(e)
}

/// RGB Estimate of the irradiance at `point` on a surface facing `normal`, by a direct
/// strategy (`Mis` uses the power heuristic, one sample of each technique).
pub fn irradiance(world: &World, point: Vec3, normal: Vec3, n: u64, strategy: Strategy, seed: u64) -> Result<EstimateN<3>, RenderError> {
    let nrm = check(point, normal, n, "normal")?;
    if !world.media.is_empty() {
        let medium = super::volpath::medium_at(world, point);
        let mut e = EstimateN::<3>::new();
        for s in 0..n {
            let mut sampler = Sampler::new(seed, u64::MAX - 1, s);
            let l = irradiance_through_media(world, point, nrm, medium, strategy, &mut sampler);
            e.add([l.x as f64, l.y as f64, l.z as f64]);
        }
        return Ok(e);
    }
    // the point carries no rounding error of its own; offset by a relative epsilon
    let p_error = Vec3::splat(point.abs().max_element().max(1.0) * 1e-6);
    let hit = Hit {
        t: 0.0,
        p: point,
        p_error,
        n_geo: nrm,
        n_shading: nrm,
        uv: Vec2::ZERO,
        dp_du: Vec3::ZERO,
        dp_dv: Vec3::ZERO,
        bary: Vec2::ZERO,
        shape: u32::MAX,
        prim: 0,
    };
    let white = Material::Diffuse(Diffuse { reflectance: Color::Constant(Vec3::ONE) });
    let frame = Frame::from_normal(nrm);
    let ctx = MaterialContext::flat(SurfaceContext::new(Vec2::ZERO, &world.textures), frame);
    let sp = ShadingPoint { hit: &hit, frame, wi: Vec3::Z, material: &white, ctx };
    let mut e = EstimateN::<3>::new();
    for s in 0..n {
        let mut sampler = Sampler::new(seed, u64::MAX - 1, s);
        let l = reflected(world, &sp, &mut sampler, strategy, Heuristic::Power, 1, 1) * std::f32::consts::PI;
        e.add([l.x as f64, l.y as f64, l.z as f64]);
    }
    Ok(e)
}

/// One estimate of the irradiance at x facing n from the lights, through media and null
/// surfaces, by `strategy` (the direction strategies sample cos θ/π, or 1/2π for
/// hemisphere-uniform, and add the Dirac lights exactly; `Mis` weights light and cosine
/// samples by the power heuristic).
fn irradiance_through_media(world: &World, x: Vec3, n: Vec3, medium: Option<u32>, strategy: Strategy, sampler: &mut Sampler) -> Vec3 {
    use super::volpath::{light_along, light_sample, From};
    use std::f32::consts::FRAC_1_PI;
    let cosine = |wo: Vec3| (Vec3::splat(wo.dot(n).max(0.0)), wo.dot(n).max(0.0) * FRAC_1_PI);
    let heuristic = Heuristic::Power;
    let mut total = Vec3::ZERO;
    if matches!(strategy, Strategy::Light | Strategy::Mis) {
        if let Some((c, p_light, p_dir, delta)) = light_sample(world, From::Point(x), medium, sampler, cosine) {
            let w = if delta || strategy == Strategy::Light { 1.0 } else { heuristic.weight(p_light, p_dir) };
            total += c * w;
        }
    }
    if strategy != Strategy::Light {
        let u = sampler.next_2d();
        let frame = Frame::from_normal(n);
        let (local, pdf) = if strategy == Strategy::HemisphereUniform {
            (crate::mc::warp::uniform_hemisphere(u.as_dvec2()).as_vec3(), 0.5 * FRAC_1_PI)
        } else {
            let w = crate::scene::bsdf::cosine::cosine_hemisphere(u);
            (w, w.z * FRAC_1_PI)
        };
        if pdf > 0.0 && local.z > 0.0 {
            let (le, p_light) = light_along(world, x, frame.to_world(local), medium, sampler);
            let w = if strategy == Strategy::Mis { heuristic.weight(pdf, p_light) } else { 1.0 };
            total += le * local.z / pdf * w;
        }
        if strategy != Strategy::Mis {
            // the Dirac lights, which no direction meets
            let ctx = world.light_context();
            for light in world.lights.iter().filter(|l| l.is_delta()) {
                if let Some(ls) = light.sample(&ctx, x, Vec2::ZERO, 0.0) {
                    let cos = ls.wi.dot(n);
                    if cos > 0.0 {
                        let ray = if ls.infinite { Ray::new(x, ls.wi) } else { Ray::with_t_max(x, ls.p - x, 1.0 - crate::geometry::hit::SHADOW_EPSILON) };
                        if let Some(tr) = super::volpath::transmittance(world, &ray, medium, sampler) {
                            total += ls.radiance * tr * cos;
                        }
                    }
                }
            }
        }
    }
    total
}
