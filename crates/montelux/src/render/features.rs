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
//! film sees the camera rays of the radiance film of the same seed (outputs.rs).

use glam::Vec3;

use super::direct::ShadingPoint;
use super::error::RenderError;
use super::film::{Film, Reconstruction};
use super::method::Method;
use super::options::RenderOptions;
use super::render_loop::{new_film, render_with, Progress, RenderOutput};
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
    /// The features of a render by `method`: albedo, normal and, for radiance, its
    /// directly seen emission (with `fine`, both films: `has_fine_emission`).
    pub fn of(method: &Method, fine: bool) -> Vec<Feature> {
        let emission = match *method {
            Method::Path { max_depth, hide_emitters, .. } => {
                Some((if max_depth < 0 { MAX_SPECULAR + 1 } else { (max_depth as u32).min(MAX_SPECULAR + 1) }, hide_emitters))
            }
            Method::Direct { hide_emitters, .. } => Some((1, hide_emitters)),
            _ => None,
        };
        let emission = emission.into_iter().flat_map(|(vertices, hide_first)| [false, true].map(|fine| Feature::Emission { vertices, hide_first, fine }));
        let emission = emission.filter(|f| fine || !matches!(f, Feature::Emission { fine: true, .. }));
        [Feature::Albedo, Feature::Normal].into_iter().chain(emission).collect()
    }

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

    /// The options of its film in a render whose image has `image_spp` samples per pixel
    /// (`options`: the image's, its estimator replaced by this feature).
    pub fn film_options(&self, options: &mut RenderOptions, image_spp: u32) {
        (options.time_limit, options.target_error, options.adaptive) = (None, None, false);
        options.spp = match self {
            Feature::Emission { fine: false, .. } => image_spp,
            Feature::Emission { fine: true, .. } => {
                options.target_error = Some(FINE_EMISSION_TARGET);
                options.target_fraction = 1.0;
                options.adaptive = true;
                // every pixel of the mask to the full count: an edge pixel's samples may all
                // fall on one side of it, which no stop rule could tell from convergence
                options.max_spp = image_spp.saturating_mul(FINE_EMISSION_SPP_FACTOR).clamp(64, 4096);
                options.min_spp = 2 * options.max_spp;
                options.max_spp
            }
            _ => image_spp.min(FEATURE_SPP),
        };
    }
}

/// The fine emission film is an adaptive film for its pixel mask only; every pixel of the
/// mask takes this many times the image's spp (64 to 4096), its deciding samples as many again.
pub const FINE_EMISSION_SPP_FACTOR: u32 = 64;
const FINE_EMISSION_TARGET: f64 = 0.01;

/// The fine emission film samples at most 1/this of the pixels (else none: `fine_start`), so
/// it costs at most 2·64/32 = 4 emission films (one ray a sample) at the image's spp, about
/// one image of the path tracer.
pub const FINE_EMISSION_MAX_SHARE: usize = 32;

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

/// The feature films of a render of `options` (its size, filter, reconstruction, sampler and
/// seed) whose image has `image_spp` samples per pixel: what a denoiser needs for a render
/// that has none (a merged or resumed one; its emission film then holds other samples than
/// the image, so only in expectation what the image saw directly).
pub fn render_films(world: &World, options: &RenderOptions, image_spp: u32) -> Result<Vec<(Feature, Film)>, RenderError> {
    let mut films: Vec<(Feature, Film)> = Vec::new();
    for feature in Feature::of(&options.method, has_fine_emission(options)) {
        let mut o = options.clone();
        o.method = Method::Feature(feature);
        o.channels = Default::default();
        feature.film_options(&mut o, image_spp);
        let emission = films.last().map(|(_, f)| f);
        let out = render_feature(world, &o, emission, &mut |_| true, |o, start, progress| render_with(world, o, None, start, progress))?;
        films.push((feature, out.film));
    }
    Ok(films)
}

/// A feature film rendered by `run` (its options, the film to start from, the progress): for
/// the fine emission film, from and after the emission film before it (`fine_start`,
/// `fill_unsampled`).
pub fn render_feature<R>(
    world: &World,
    options: &RenderOptions,
    before: Option<&Film>,
    progress: &mut dyn FnMut(&Progress) -> bool,
    run: R,
) -> Result<RenderOutput, RenderError>
where
    R: FnOnce(&RenderOptions, Option<Film>, &mut dyn FnMut(&Progress) -> bool) -> Result<RenderOutput, RenderError>,
{
    let fine = matches!(options.method, Method::Feature(Feature::Emission { fine: true, .. }));
    let emission = before.filter(|_| fine);
    let start = emission.map(|e| fine_start(new_film(world, options), e));
    let mut out = run(options, start, progress)?;
    if let Some(e) = emission {
        fill_unsampled(&mut out.film, e);
    }
    Ok(out)
}

/// Whether a render of these options has a fine emission film: with the `sampled` film only,
/// where a pixel is made of its own samples (a splatting film would lend the pixels it
/// leaves out its neighbours' samples).
pub fn has_fine_emission(options: &RenderOptions) -> bool {
    options.reconstruction == Reconstruction::Sampled
}

/// The fine emission film before its samples: adaptive, sampling only the pixels where the
/// emission film's own samples differ (stderr > 0, or unknown) and their 8 neighbours (an
/// edge whose samples all fell on one side of it); the others are filled in afterwards
/// (`fill_unsampled`).
pub fn fine_start(fine: Film, emission: &Film) -> Film {
    let (w, h) = (emission.width as usize, emission.height as usize);
    let varies: Vec<bool> = emission.pixel_values().map(|p| p.std_error[..3].iter().any(|&s| !(s == 0.0))).collect();
    let near = |x: usize, y: usize| (y.saturating_sub(1)..(y + 2).min(h)).any(|yy| (x.saturating_sub(1)..(x + 2).min(w)).any(|xx| varies[yy * w + xx]));
    let active: Vec<bool> = (0..w * h).map(|p| near(p % w, p / w)).collect();
    // an environment seen behind most of the image varies everywhere: the emission film
    // stands in for the fine one there (its cost would be the image's several times over)
    let sample = active.iter().filter(|&&a| a).count() <= w * h / FINE_EMISSION_MAX_SHARE;
    let mut fine = fine;
    for (p, &a) in active.iter().enumerate() {
        let (t, i) = fine.locate_mut((p % w) as u32, (p / w) as u32);
        t.active[i] = a && sample;
    }
    fine
}

/// Pixels of the fine emission film that took no samples get the emission film's sums (their
/// emission was the same in every one of the image's samples).
pub fn fill_unsampled(fine: &mut Film, emission: &Film) {
    for y in 0..fine.height {
        for x in 0..fine.width {
            let (t, i) = fine.locate_mut(x, y);
            if t.next_sample[i] > 0 {
                continue;
            }
            let (e, j) = emission.locate(x, y);
            // as if it had drawn the emission film's samples (an adaptive pixel of n sample
            // indices has (n + 1)/2 image samples)
            t.next_sample[i] = (2 * emission.samples).saturating_sub(1);
            t.first[i] = e.first[j];
            if let (Some(s), Some(es)) = (t.second.get_mut(i), e.second.get(j)) {
                *s = *es;
            }
        }
    }
}
