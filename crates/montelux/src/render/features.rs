//! The feature buffers a denoiser is guided by (Open Image Denoise's `albedo` and `normal`)
//! and the emission it must not touch, estimated per camera sample like radiance, so each is
//! a film with its own error bars.
//!
//! All are taken along the camera path up to its first non-specular vertex: through surfaces
//! whose BSDF is purely Dirac (mirrors, smooth glass, …) the path follows one sampled
//! direction (a chosen branch of a dielectric) with throughput T *= f cos θ / p, as OIDN's
//! documentation asks, up to `MAX_SPECULAR` bounces.
//! * albedo: the directional albedo ρ(ωi) = ∫ f(ωi, ωo) cos θo dωo there, estimated by one
//!   BSDF sample, f cos θo / p (exact for a diffuse surface, unbiased for any other: the
//!   film's mean converges to T·ρ), so every material has one without a closed form. An
//!   emitter or the environment met on the way gives T·min(Le, 1), an escaped ray with no
//!   environment 0.
//! * normal: the shading normal there, in world space, turned towards the incoming ray; 0
//!   for an escaped ray (OIDN's "no surface").
//! * emission: Σ T·Le over the vertices before it (emitters and the environment seen
//!   directly or through Dirac surfaces), which is exactly what the path tracer adds at those
//!   vertices (their MIS weight is 1: every vertex before them is Dirac), drawn from the same
//!   numbers (the path tracer draws no light sample at a Dirac vertex, so both take the same
//!   branches). Rendered twice: at the image's spp and seed it is the directly seen part of
//!   the image, sample for sample, so the image less it is the light that surfaces reflect,
//!   which is what the denoiser is given; and `fine`, at 64× the image's spp on the pixels
//!   where the emission varies within a pixel (an emitter's antialiased edge: where the
//!   emission film's own samples differ, and their neighbours), which is added back. An emitter's pixels then never pass
//!   through the network, which would blur their brightness into the neighbours, and their
//!   edges are as clean as their own cheap samples (one ray each) make them.
//!
//! The estimators draw from the sample's own numbers after its pixel position, so a feature
//! film sees the camera rays of the radiance film of the same seed (outputs.rs). Which films
//! a render takes, and their options, are in feature_films.rs.

use glam::Vec3;

use super::direct::ShadingPoint;
use super::sampler::Sampler;
use super::world::World;
use crate::geometry::Ray;
use crate::scene::Bsdf;

/// The most samples per pixel the albedo and normal films take (a render of more takes this
/// many: the guides are clean long before the image is, and their cost stays small). The
/// emission film takes the image's count: it must hold the image's own samples.
pub const FEATURE_SPP: u32 = 8;

/// Dirac bounces followed before a path is given up (its features are then 0).
pub const MAX_SPECULAR: u32 = 16;

/// Which feature a film records.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Feature {
    Albedo,
    Normal,
    /// What the estimator adds before its first non-specular vertex: `vertices` the most
    /// vertices it looks at (1: the first hit only, as `direct`), `hide_first` without the
    /// first hit's emission (`hide_emitters`); `fine`: the adaptive, converged film.
    Emission {
        vertices: u32,
        hide_first: bool,
        fine: bool,
    },
}

impl Feature {
    /// Its layer in the image (channels `albedo.R/G/B`, `normal.X/Y/Z`, `emission.R/G/B`,
    /// `emission_fine.R/G/B`).
    pub fn layer(&self) -> &'static str {
        match self {
            Feature::Albedo => "albedo",
            Feature::Normal => "normal",
            Feature::Emission { fine: false, .. } => "emission",
            Feature::Emission { fine: true, .. } => "emission_fine",
        }
    }

    pub fn suffixes(&self) -> [&'static str; 3] {
        match self {
            Feature::Normal => ["X", "Y", "Z"],
            _ => ["R", "G", "B"],
        }
    }
}

/// The feature's value for one camera sample (module header).
pub fn estimate(world: &World, camera_ray: &Ray, sampler: &mut Sampler, feature: Feature) -> Vec3 {
    let mut ray = *camera_ray;
    let mut throughput = Vec3::ONE;
    let mut emitted = Vec3::ZERO;
    let vertices = match feature {
        Feature::Emission { vertices, .. } => vertices,
        _ => MAX_SPECULAR + 1,
    };
    for vertex in 0..vertices {
        let Some(it) = world.intersect(&ray) else {
            let le = if world.environment.is_some() { world.environment_radiance(ray.d) } else { Vec3::ZERO };
            return match feature {
                Feature::Albedo => throughput * le.clamp(Vec3::ZERO, Vec3::ONE),
                Feature::Normal => Vec3::ZERO,
                Feature::Emission { hide_first, .. } if !(hide_first && vertex == 0) => emitted + throughput * le,
                Feature::Emission { .. } => emitted,
            };
        };
        let le = if it.light.is_some() { world.emitted(&it) } else { Vec3::ZERO };
        let smooth = world.smooth[it.material as usize];
        match feature {
            Feature::Normal if smooth || le != Vec3::ZERO => {
                let n = it.frame.n;
                return if n.dot(ray.d) > 0.0 { -n } else { n };
            }
            Feature::Albedo if le != Vec3::ZERO => return throughput * le.clamp(Vec3::ZERO, Vec3::ONE),
            Feature::Emission { hide_first, .. } => {
                if !(hide_first && vertex == 0) {
                    emitted += throughput * le;
                }
                if smooth {
                    return emitted;
                }
            }
            _ => {}
        }
        if vertex + 1 == vertices {
            break;
        }
        let sp = ShadingPoint::of(world, &it);
        let u1 = sampler.next_1d();
        let u2 = sampler.next_2d();
        let sample = sp.material.sample(&sp.ctx, sp.wi, u1, u2);
        if smooth {
            // one BSDF sample estimates the directional albedo
            return sample.map_or(Vec3::ZERO, |bs| throughput * bs.weight);
        }
        let Some(bs) = sample else { break };
        throughput *= bs.weight;
        if !(throughput.max_element() > 0.0) {
            break;
        }
        ray = it.hit.spawn_ray(it.frame.to_world(bs.wo));
    }
    match feature {
        Feature::Emission { .. } => emitted,
        _ => Vec3::ZERO,
    }
}
