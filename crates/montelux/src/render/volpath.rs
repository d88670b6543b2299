//! Volumetric path tracing (Mitsuba 3's `volpath` and `volpathmis`): the path tracer of
//! path.rs extended to the radiative transfer equation. Between surfaces a path flies
//! through the medium it is in (free_flight.rs: delta tracking against a majorant); at a
//! real collision x it scatters by the medium's phase function p:
//!
//!   L(x, ωi) = Σ over vertices: throughput · [emission met, MIS-weighted
//!              + light sample · f (BSDF·cos or phase) · T(x → y) · Le / p_light, MIS-weighted]
//!
//! where the light sample's transmittance T is estimated through every medium and every
//! `null` surface on the way (ratio tracking; any other surface blocks it). The MIS weights
//! are the power heuristic between the light sample and the BSDF / phase sample that could
//! have produced the same direction (as in path.rs); a vertex without a light sample
//! (a Dirac BSDF sample, or a medium with `sample_emitters` false) counts what its
//! sample meets whole.
//!
//! Media are entered and left at shapes with `interior` / `exterior` media: a ray leaving
//! such a surface along d is in the exterior when d points along the geometric normal,
//! else in the interior. A `null` surface is index-matched: the path passes through it
//! without counting a bounce, and so does a `mask`'s null lobe; shadow rays pass both,
//! weighted by what goes straight through (1, or 1 − opacity: `Bsdf::null_transmission`).
//! The camera's rays start in the sensor's medium.
//!
//! Chromatic media: one hero channel per path samples the distances (free_flight.rs);
//! `volpath` weights the path by f / p_hero (Mitsuba's volpath), `volpathmis` by
//! f / mean_k(p_k), the one-sample MIS (balance heuristic) over the three channels' ways of
//! sampling it (Miller et al. 2019's spectral MIS, as Mitsuba's volpathmis uses): both are
//! unbiased, the second has far less colour noise where σ_t differs between channels.
//! Depth counts scattering events (surfaces and media, not null surfaces), Mitsuba's
//! convention: max_depth 1 sees emitters, 2 adds single scattering and direct light.
//! Russian roulette from depth > rr_depth: continue with q = min(max(T)·η², 0.95).

use glam::Vec3;

use super::free_flight::{self, Flight, Weights};
use super::light::Emission;
use super::sampler::Sampler;
use super::strategy::Heuristic;
use super::world::{Interaction, World};
use crate::geometry::hit::SHADOW_EPSILON;
use crate::geometry::Ray;
use crate::scene::{Bsdf, Material};

/// The settings of one volumetric path tracer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolPath {
    pub max_depth: i32,
    pub rr_depth: i32,
    pub hide_emitters: bool,
    /// `volpathmis`: weight chromatic paths by the spectral MIS over channels.
    pub spectral_mis: bool,
}

/// Most surfaces a shadow ray passes through (null boundaries) before it counts as blocked.
const MAX_CROSSINGS: usize = 256;

/// Where a light sample starts: a surface point (offset along its normal, which may be a
/// medium boundary) or a point in a medium.
#[derive(Clone, Copy)]
pub enum From<'a> {
    Surface(&'a Interaction),
    Point(Vec3),
}

/// Radiance arriving along `camera_ray`, the path starting in `medium`.
pub fn radiance(world: &World, camera_ray: &Ray, sampler: &mut Sampler, settings: &VolPath, medium: Option<u32>) -> Vec3 {
    let &VolPath { max_depth, rr_depth, hide_emitters, spectral_mis } = settings;
    if max_depth == 0 {
        return Vec3::ZERO;
    }
    let hero = ((sampler.next_1d() * 3.0) as usize).min(2);
    let mis = Heuristic::Power;
    let mut medium = medium;
    let mut ray = Ray::new(camera_ray.o, camera_ray.d.normalize());
    let mut path = Weights::ONE;
    let mut result = Vec3::ZERO;
    let mut eta = 1.0f32;
    let mut depth: i32 = 0;
    let mut prev_p = ray.o;
    let mut prev_pdf = 1.0f32;
    // the last scattering vertex drew no light sample: what its sample meets counts whole
    let mut prev_unsampled = true;
    // a null surface was crossed: no new bounce, no new roulette
    let mut crossed = false;
    loop {
        if depth > rr_depth && !crossed {
            let q = (path.throughput(spectral_mis).max_element() * eta * eta).min(0.95);
            if !(sampler.next_1d() < q) {
                break;
            }
            path.weight /= q;
        }
        crossed = false;
        if max_depth >= 0 && depth >= max_depth {
            break;
        }
        let found = if hide_emitters && depth == 0 && medium.is_none() {
            // hidden emitters seen directly are passed, not black (Mitsuba's skip_area_emitters)
            let (found, past) = world.intersect_past_emitters(&ray);
            ray = past;
            found
        } else {
            world.intersect(&ray)
        };
        let t_surface = found.as_ref().map_or(f32::INFINITY, |it| it.hit.t);

        if let Some(m) = medium {
            let med = &world.media[m as usize];
            if let Flight::Scatter { t } = free_flight::sample(med, ray.o, ray.d, t_surface, hero, sampler, &mut path) {
                depth += 1;
                if max_depth >= 0 && depth >= max_depth {
                    break;
                }
                let x = ray.at(t);
                let wi = -ray.d;
                if med.sample_emitters {
                    let f = |wo: Vec3| {
                        let p = med.phase.eval(x, wi, wo);
                        (Vec3::splat(p), med.phase.pdf(x, wi, wo))
                    };
                    if let Some((c, p_light, p_dir, delta)) = light_sample(world, From::Point(x), medium, sampler, f) {
                        let w = if delta { 1.0 } else { mis.weight(p_light, p_dir) };
                        result += path.throughput(spectral_mis) * c * w;
                    }
                }
                prev_unsampled = !med.sample_emitters;
                let Some(ps) = med.phase.sample(x, wi, sampler.next_1d(), sampler.next_2d()) else { break };
                path.weight *= ps.weight;
                prev_p = x;
                prev_pdf = ps.pdf;
                ray = Ray::new(x, ps.wo);
                if !(path.weight.max_element() > 0.0) {
                    break;
                }
                continue;
            }
        }

        let Some(it) = found else {
            if world.environment.is_some() && !(hide_emitters && depth == 0) {
                let em_pdf = if prev_unsampled { 0.0 } else { world.environment_pdf(ray.d) };
                result += path.throughput(spectral_mis) * world.environment_radiance(ray.d) * mis.weight(prev_pdf, em_pdf);
            }
            break;
        };
        if let Some(l) = it.light {
            if !(hide_emitters && depth == 0) {
                let le = world.emitted(&it);
                if le != Vec3::ZERO {
                    let em_pdf = if prev_unsampled { 0.0 } else { world.light_pdf(l, prev_p, &it) };
                    result += path.throughput(spectral_mis) * le * mis.weight(prev_pdf, em_pdf);
                }
            }
        }
        let info = world.shapes[it.hit.shape as usize];
        let material = &world.materials[it.material as usize];
        if matches!(material, Material::Null(_)) {
            if info.is_medium_boundary() {
                medium = info.medium_towards(it.hit.n_geo, ray.d);
            }
            ray = it.hit.spawn_ray(ray.d);
            crossed = true;
            continue;
        }
        let ctx = world.material_context(&it);
        if world.smooth[it.material as usize] && (max_depth < 0 || depth + 1 < max_depth) {
            let f = |wo: Vec3| {
                let (value, pdf) = material.eval_and_pdf(&ctx, it.wi, it.frame.to_local(wo));
                (value, pdf.unwrap_or_else(|| material.pdf(&ctx, it.wi, it.frame.to_local(wo))))
            };
            if let Some((c, p_light, p_bsdf, delta)) = light_sample(world, From::Surface(&it), medium, sampler, f) {
                let w = if delta { 1.0 } else { mis.weight(p_light, p_bsdf) };
                result += path.throughput(spectral_mis) * c * w;
            }
        }
        let Some(bs) = material.sample(&ctx, it.wi, sampler.next_1d(), sampler.next_2d()) else { break };
        path.weight *= bs.weight;
        eta *= bs.eta;
        let wo = it.frame.to_world(bs.wo);
        if info.is_medium_boundary() {
            medium = info.medium_towards(it.hit.n_geo, wo);
        }
        if bs.delta && bs.eta == 1.0 && bs.wo == -it.wi && world.passable[it.material as usize] {
            // a mask's null lobe: straight on, not a bounce (Mitsuba's BSDFFlags::Null)
            ray = it.hit.spawn_ray(wo);
            crossed = true;
            continue;
        }
        prev_p = it.hit.p;
        prev_pdf = bs.pdf;
        prev_unsampled = bs.delta;
        ray = it.hit.spawn_ray(wo);
        depth += 1;
        if !(path.weight.max_element() > 0.0) {
            break;
        }
    }
    result
}

/// One light sample from `from` in `medium`, through media and null surfaces:
/// (f · T · Le / p_light, p_light (selection pmf included), p of the BSDF or phase
/// sampling the same direction, delta light); `f(wo)` gives the BSDF·cos or phase value
/// and density towards the light. None if it contributes nothing.
pub fn light_sample(world: &World, from: From, medium: Option<u32>, sampler: &mut Sampler, f: impl Fn(Vec3) -> (Vec3, f32)) -> Option<(Vec3, f32, f32, bool)> {
    let u_light = sampler.next_1d();
    let u = sampler.next_2d();
    let u_choice = sampler.next_1d();
    let (index, pmf) = world.sample_light(u_light)?;
    let x = match from {
        From::Surface(it) => it.hit.p,
        From::Point(x) => x,
    };
    let ls = world.lights[index].sample(&world.light_context(), x, u, u_choice)?;
    if !(ls.pdf > 0.0) {
        return None;
    }
    let (value, pdf) = f(ls.wi);
    if value == Vec3::ZERO {
        return None;
    }
    let (ray, medium) = match from {
        From::Surface(it) => {
            let ray = if ls.infinite { it.hit.spawn_ray(ls.wi) } else { it.hit.spawn_ray_to(ls.p) };
            let info = world.shapes[it.hit.shape as usize];
            let medium = if info.is_medium_boundary() { info.medium_towards(it.hit.n_geo, ls.wi) } else { medium };
            (ray, medium)
        }
        From::Point(x) => {
            let ray = if ls.infinite { Ray::new(x, ls.wi) } else { Ray::with_t_max(x, ls.p - x, 1.0 - SHADOW_EPSILON) };
            (ray, medium)
        }
    };
    let tr = transmittance(world, &ray, medium, sampler)?;
    let p_light = ls.pdf * pmf;
    Some((value * tr * ls.radiance / p_light, p_light, if ls.delta { 0.0 } else { pdf }, ls.delta))
}

/// An unbiased estimate of the transmittance along a shadow ray (o + t·d, t < t_max)
/// starting in `medium`: through media and `null` surfaces; None if a surface blocks it.
pub fn transmittance(world: &World, ray: &Ray, mut medium: Option<u32>, sampler: &mut Sampler) -> Option<Vec3> {
    let length = ray.d.length();
    let d = ray.d / length;
    let end = (ray.t_max.is_finite()).then(|| ray.o + ray.d);
    let full = |o: Vec3, remaining: f32| end.map_or(remaining, |q| (q - o).dot(d));
    let through = |medium: Option<u32>, o: Vec3, t_end: f32, sampler: &mut Sampler| match medium {
        Some(m) => free_flight::transmittance(&world.media[m as usize], o, d, t_end, sampler),
        None => Vec3::ONE,
    };
    if !world.has_passable {
        // every surface blocks: one visibility query, the medium unchanged to the end
        if world.occluded(ray) {
            return None;
        }
        let tr = through(medium, ray.o, full(ray.o, ray.t_max * length), sampler);
        return (tr.max_element() > 0.0).then_some(tr);
    }
    let mut o = ray.o;
    let mut remaining = ray.t_max * length;
    let mut tr = Vec3::ONE;
    for _ in 0..MAX_CROSSINGS {
        let segment_ray = Ray::with_t_max(o, d, remaining);
        // the cheap query first: most shadow rays end at no surface or a blocking one
        let nearest = world.accel.nearest(&segment_ray);
        let crossing = match nearest {
            None => None,
            Some(n) if !world.may_pass_seen_from(n.shape, n.n_geo, d) => return None,
            Some(_) => world.intersect(&segment_ray),
        };
        // the medium goes on to the light itself (the ray stops short of it, not the medium)
        let segment = crossing.as_ref().map_or_else(|| full(o, remaining), |it| it.hit.t);
        tr *= through(medium, o, segment, sampler);
        if !(tr.max_element() > 0.0) {
            return None;
        }
        let Some(it) = crossing else { return Some(tr) };
        // what passes the surface straight through (1 for null, 1 − opacity for a mask)
        tr *= world.materials[it.material as usize].null_transmission(&world.material_context(&it));
        if !(tr.max_element() > 0.0) {
            return None;
        }
        let info = world.shapes[it.hit.shape as usize];
        if info.is_medium_boundary() {
            medium = info.medium_towards(it.hit.n_geo, d);
        }
        o = it.hit.spawn_ray(d).o;
        if end.is_some() {
            remaining = full(o, remaining) * (1.0 - SHADOW_EPSILON);
            if !(remaining > 0.0) {
                return Some(tr);
            }
        }
    }
    None
}

/// The medium a point is in: found from the first medium boundary along +z (then −z, ±x,
/// ±y if a direction meets none): its exterior if the ray meets the boundary's front, its
/// interior if its back; the camera's medium when no boundary is met (media without
/// boundaries, such as fog around the camera, fill the scene).
pub fn medium_at(world: &World, x: Vec3) -> Option<u32> {
    if world.media.is_empty() {
        return None;
    }
    for d in [Vec3::Z, Vec3::NEG_Z, Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y] {
        let mut ray = Ray::new(x, d);
        for _ in 0..MAX_CROSSINGS {
            let Some(it) = world.intersect(&ray) else { break };
            let info = world.shapes[it.hit.shape as usize];
            if info.is_medium_boundary() {
                // arriving along d, the point lies on the side −d points to
                return info.medium_towards(it.hit.n_geo, -d);
            }
            ray = it.hit.spawn_ray(d);
        }
    }
    world.camera_medium
}

/// What the ray from `x` along the unit direction d sees of the lights through media and
/// null surfaces: (Le · T̂, the density with which a light sample from x gives d,
/// selection included). (0, 0) where a surface that does not emit blocks it.
pub fn light_along(world: &World, x: Vec3, d: Vec3, mut medium: Option<u32>, sampler: &mut Sampler) -> (Vec3, f32) {
    let mut ray = Ray::new(x, d);
    let mut tr = Vec3::ONE;
    for _ in 0..MAX_CROSSINGS {
        let found = world.intersect(&ray);
        if let Some(m) = medium {
            let t_end = found.as_ref().map_or(f32::INFINITY, |it| it.hit.t);
            tr *= free_flight::transmittance(&world.media[m as usize], ray.o, d, t_end, sampler);
            if !(tr.max_element() > 0.0) {
                return (Vec3::ZERO, 0.0);
            }
        }
        let Some(it) = found else { return (tr * world.environment_radiance(d), world.environment_pdf(d)) };
        if let Some(l) = it.light {
            let le = world.emitted(&it);
            if le != Vec3::ZERO {
                return (tr * le, world.light_pdf(l, x, &it));
            }
        }
        let material = &world.materials[it.material as usize];
        if !material.may_pass() {
            return (Vec3::ZERO, 0.0);
        }
        tr *= material.null_transmission(&world.material_context(&it));
        let info = world.shapes[it.hit.shape as usize];
        if info.is_medium_boundary() {
            medium = info.medium_towards(it.hit.n_geo, d);
        }
        ray = it.hit.spawn_ray(d);
    }
    (Vec3::ZERO, 0.0)
}
