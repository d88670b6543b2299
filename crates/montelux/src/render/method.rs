//! Which estimator to use for a camera ray: what one film's three channels record.
//!
//! Direct illumination, L = Le + ∫ f Le cos θ dω, by five strategies (all unbiased for the
//! same quantity; see direct.rs), and global illumination by the path tracer (path.rs);
//! besides radiance, the distance to the first hit (`Depth`), up to three AOV channels of
//! the first hit (`Aov`, aov.rs), and the XYZ of a nested estimator or its square (`Moment`,
//! the `moment` integrator's first and second moments), and a denoiser's feature buffers
//! (`Feature`, features.rs). An integrator with more than three
//! channels renders one film per three (outputs.rs), each with the same samples.

use super::aov::AovSlot;
use super::features::{self, Feature};
use super::sampler::Sampler;
use super::strategy::{Heuristic, Strategy};
use super::volpath::VolPath;
use super::world::World;
use crate::geometry::Ray;

#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Direct illumination. `emitter_samples` light samples and `bsdf_samples` direction
    /// samples per camera sample (Mitsuba's `direct` is `Mis` with its two counts); the
    /// single-technique strategies use the count of their own kind.
    Direct { strategy: Strategy, heuristic: Heuristic, emitter_samples: u32, bsdf_samples: u32, hide_emitters: bool },
    /// Unidirectional path tracing with next-event estimation and MIS (power heuristic),
    /// Mitsuba 3's depth convention: max_depth = 1 sees emitters only, 2 adds direct light,
    /// −1 is unbounded; Russian roulette from `rr_depth` on.
    Path { max_depth: i32, rr_depth: i32, hide_emitters: bool },
    /// Mitsuba's `depth`: the distance t to the first hit (0 for none) in R, G and B.
    Depth,
    /// Up to three AOV channels of the first hit, one per film channel (None: 0).
    Aov { slots: [Option<AovSlot>; 3] },
    /// The `nested` estimate L as CIE XYZ = M·L (Mitsuba's sRGB → XYZ matrix), or with
    /// `square` its per-channel square (M·L)²: the `moment` integrator's two moments.
    Moment { nested: Box<Method>, square: bool },
    /// A denoiser's feature (albedo or normal) at the first non-specular hit (features.rs).
    Feature(Feature),
    /// Volumetric path tracing through participating media (volpath.rs): Mitsuba's
    /// `volpath`, or with spectral MIS its `volpathmis`.
    VolPath(VolPath),
    /// Particle tracing (ptracer.rs): rendered by its own loop, never per camera ray.
    PTracer(PTracer),
}

impl Method {
    pub fn name(&self) -> String {
        match self {
            Method::Direct { strategy, .. } => format!("direct ({})", strategy.name()),
            Method::Path { max_depth, .. } => format!("path (max_depth {max_depth})"),
            Method::Depth => "depth".to_string(),
            Method::Aov { .. } => "aov".to_string(),
            Method::Moment { nested, square } => format!("moment ({} of {})", if *square { "m2" } else { "xyz" }, nested.name()),
            Method::Feature(f) => f.layer().to_string(),
            Method::VolPath(v) => format!("{} (max_depth {})", if v.spectral_mis { "volpathmis" } else { "volpath" }, v.max_depth),
            Method::PTracer(p) => format!("ptracer (max_depth {})", p.max_depth),
        }
    }

    /// Direct illumination by one strategy, one sample of each kind.
    pub fn direct(strategy: Strategy) -> Method {
        Method::Direct { strategy, heuristic: Heuristic::Power, emitter_samples: 1, bsdf_samples: 1, hide_emitters: false }
    }

    /// Radiance along a camera ray.
    #[inline]
    pub fn radiance(&self, world: &World, ray: &Ray, sampler: &mut Sampler) -> glam::Vec3 {
        if let Method::Moment { nested, square } = self {
            // the moments of the nested integrator's whole sample (sensor weight included)
            return moment_of(nested.radiance(world, ray, sampler), *square);
        }
        // a sensor measuring over a surface (irradiancemeter) draws its own ray and weight
        if let Some((ray, weight)) = world.camera.sample(ray, world.geometry(), &mut || sampler.next_2d()) {
            return self.estimate(world, &ray, sampler) * weight;
        }
        self.estimate(world, ray, sampler)
    }

    /// Radiance along a ray, by this estimator.
    #[inline]
    fn estimate(&self, world: &World, ray: &Ray, sampler: &mut Sampler) -> glam::Vec3 {
        match self {
            &Method::Direct { strategy, heuristic, emitter_samples, bsdf_samples, hide_emitters } => {
                let techniques = super::direct::Techniques { strategy, heuristic, emitter_samples, bsdf_samples };
                super::direct::radiance(world, ray, sampler, &techniques, hide_emitters)
            }
            &Method::Path { max_depth, rr_depth, hide_emitters } => super::path::radiance(world, ray, sampler, max_depth, rr_depth, hide_emitters),
            Method::Depth => glam::Vec3::splat(super::aov::depth(world, ray)),
            Method::Aov { slots } => super::aov::channels(world, ray, slots),
            Method::Moment { nested, .. } => nested.estimate(world, ray, sampler),
            &Method::Feature(f) => features::estimate(world, ray, sampler, f),
            Method::VolPath(v) => super::volpath::radiance(world, ray, sampler, v, world.camera_medium),
            // light paths have no estimate per camera ray: render_loop hands the render to
            // ptracer.rs before any pixel is sampled
            Method::PTracer(_) => glam::Vec3::ZERO,
        }
    }
}

/// The `moment` integrator's sample of a nested sample L: its XYZ = M·L (Mitsuba's sRGB →
/// XYZ matrix, in f64), or with `square` the XYZ squared channel by channel.
#[inline]
pub fn moment_of(l: glam::Vec3, square: bool) -> glam::Vec3 {
    let xyz = glam::Vec3::from(crate::scene::color::srgb_to_xyz(l.as_dvec3().to_array()).map(|v| v as f32));
    if square {
        xyz * xyz
    } else {
        xyz
    }
}

/// The particle tracer's settings (scene/integrators/ptracer.rs). Its estimator and its own
/// render loop are ptracer.rs, which needs the render loop's types; the settings live here
/// so that `Method` does not import that loop (no import circle).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PTracer {
    pub max_depth: i32,
    pub rr_depth: i32,
    pub hide_emitters: bool,
    /// Samples per pixel of each pass (None: passes sized by the clock).
    pub samples_per_pass: Option<u32>,
}
