//! What a user asks of a render, as both faces (the CLI and Python) take it: every field
//! optional, the scene's own settings filling the gaps. `RenderRequest::resolve` turns it
//! into `RenderOptions` by one set of rules, so the two faces cannot drift apart:
//!
//! * estimator: `integrator` (path | direct), or direct when a `strategy` is given, else the
//!   scene's integrator (path, direct, depth; aov and moment with their further films,
//!   outputs.rs). Path depths default to the scene's path integrator, or Mitsuba's
//!   defaults (max_depth −1, rr_depth 5) when the scene's integrator is another kind; a
//!   strategy with the path tracer, or a depth with direct lighting, is refused.
//! * samples: `spp`; else under `target_error` the goal is `max_spp` (default 65,536, or
//!   `spp` when given); else with a `time_limit` the render goes on until the time is spent;
//!   else the scene's sampler count.
//! * seed and sampler: the scene's `<sampler>` unless given.

use super::error::RenderError;
use super::film::Reconstruction;
use super::lanes::Kernel;
use super::method::Method;
use super::method::PTracer;
use super::options::{RenderOptions, UNBOUNDED_SPP};
use super::outputs::{self, Channels};
use super::sampler::SamplerType;
use super::strategy::{Heuristic, Strategy};
use super::volpath::VolPath;
use super::world::World;
use crate::scene::integrators::ptracer::PTracer as PTracerSettings;
use crate::scene::Integrator;

/// The radiance integrators a user can choose by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    Path,
    Direct,
    /// Volumetric path tracing (Mitsuba's `volpath`).
    VolPath,
    /// Volumetric path tracing with spectral MIS (Mitsuba's `volpathmis`).
    VolPathMis,
    /// Particle tracing from the emitters (Mitsuba's `ptracer`, ptracer.rs).
    PTracer,
}

impl IntegratorKind {
    pub const ALL: [IntegratorKind; 5] =
        [IntegratorKind::Path, IntegratorKind::Direct, IntegratorKind::VolPath, IntegratorKind::VolPathMis, IntegratorKind::PTracer];

    pub fn name(&self) -> &'static str {
        match self {
            IntegratorKind::Path => "path",
            IntegratorKind::Direct => "direct",
            IntegratorKind::VolPath => "volpath",
            IntegratorKind::VolPathMis => "volpathmis",
            IntegratorKind::PTracer => "ptracer",
        }
    }

    /// The kind of a scene's `<integrator>` when it is one of these.
    pub fn of_scene(integrator: &Integrator) -> Option<IntegratorKind> {
        match integrator {
            Integrator::Path(_) => Some(IntegratorKind::Path),
            Integrator::Direct(_) => Some(IntegratorKind::Direct),
            Integrator::VolPath(v) if v.spectral_mis => Some(IntegratorKind::VolPathMis),
            Integrator::VolPath(_) => Some(IntegratorKind::VolPath),
            Integrator::PTracer(_) => Some(IntegratorKind::PTracer),
            _ => None,
        }
    }

    /// Whether it traces paths (max_depth and rr_depth apply).
    pub fn has_depth(&self) -> bool {
        !matches!(self, IntegratorKind::Direct)
    }

    pub fn parse(name: &str) -> Result<IntegratorKind, RenderError> {
        IntegratorKind::ALL
            .into_iter()
            .find(|k| k.name() == name.trim())
            .ok_or_else(|| RenderError::InvalidArgument(format!("unknown integrator \"{name}\" (expected path, direct, volpath, volpathmis or ptracer)")))
    }
}

/// The estimator asked for; None everywhere: the scene's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MethodChoice {
    pub integrator: Option<IntegratorKind>,
    pub strategy: Option<Strategy>,
    pub max_depth: Option<i32>,
    pub rr_depth: Option<i32>,
}

impl MethodChoice {
    /// The estimator for a scene whose integrator is `scene`.
    pub fn resolve(&self, scene: &Integrator) -> Result<Method, RenderError> {
        let bad = |m: String| Err(RenderError::InvalidArgument(m));
        if let (Some(k), Some(s)) = (self.integrator, self.strategy) {
            if k.has_depth() {
                return bad(format!("strategy {} selects a direct-lighting estimator; it cannot be combined with the {} integrator", s.name(), k.name()));
            }
        }
        let kind = match (self.integrator, self.strategy) {
            (Some(k), _) => k,
            (None, Some(_)) => IntegratorKind::Direct,
            (None, None) => match IntegratorKind::of_scene(scene) {
                Some(k) => k,
                None => {
                    let given = [("max_depth", self.max_depth.is_some()), ("rr_depth", self.rr_depth.is_some())];
                    if let Some((name, _)) = given.iter().find(|(_, g)| *g) {
                        return bad(format!("{name} applies to the path integrator; the scene's integrator is \"{}\"", scene.name()));
                    }
                    return match outputs::plan(scene) {
                        Ok((method, _)) => Ok(method),
                        Err(e) => bad(format!("{e} (the scene's integrator \"{}\"): choose the path or direct integrator", scene.name())),
                    };
                }
            },
        };
        match kind {
            IntegratorKind::Direct => {
                let given = [("max_depth", self.max_depth.is_some()), ("rr_depth", self.rr_depth.is_some())];
                if let Some((name, _)) = given.iter().find(|(_, g)| *g) {
                    return bad(format!("{name} applies to the path integrator only; direct illumination has no depth"));
                }
                let d = match scene {
                    Integrator::Direct(d) => d.clone(),
                    _ => Default::default(),
                };
                Ok(Method::Direct {
                    strategy: self.strategy.unwrap_or(Strategy::Mis),
                    heuristic: Heuristic::Power,
                    emitter_samples: d.emitter_samples,
                    bsdf_samples: d.bsdf_samples,
                    hide_emitters: hide_emitters(scene),
                })
            }
            IntegratorKind::Path => {
                let base = match scene {
                    Integrator::Path(p) => p.clone(),
                    _ => Default::default(),
                };
                let max_depth = self.max_depth.unwrap_or(base.max_depth);
                let rr_depth = self.rr_depth.unwrap_or(base.rr_depth);
                if max_depth < -1 {
                    return bad(format!("max_depth must be ≥ −1 (−1: unbounded), got {max_depth}"));
                }
                if rr_depth < 1 {
                    return bad(format!("rr_depth must be ≥ 1, got {rr_depth}"));
                }
                Ok(Method::Path { max_depth, rr_depth, hide_emitters: hide_emitters(scene) })
            }
            IntegratorKind::VolPath | IntegratorKind::VolPathMis => {
                let (base_max, base_rr) = match scene {
                    Integrator::VolPath(v) => (v.max_depth, v.rr_depth),
                    Integrator::Path(p) => (p.max_depth, p.rr_depth),
                    _ => (crate::scene::settings::DEFAULT_MAX_DEPTH, crate::scene::settings::DEFAULT_RR_DEPTH),
                };
                let max_depth = self.max_depth.unwrap_or(base_max);
                let rr_depth = self.rr_depth.unwrap_or(base_rr);
                if max_depth < -1 {
                    return bad(format!("max_depth must be ≥ −1 (−1: unbounded), got {max_depth}"));
                }
                if rr_depth < 1 {
                    return bad(format!("rr_depth must be ≥ 1, got {rr_depth}"));
                }
                let spectral_mis = kind == IntegratorKind::VolPathMis;
                Ok(Method::VolPath(VolPath { max_depth, rr_depth, hide_emitters: hide_emitters(scene), spectral_mis }))
            }
            IntegratorKind::PTracer => {
                let base = match scene {
                    Integrator::PTracer(p) => p.clone(),
                    Integrator::Path(p) => PTracerSettings { max_depth: p.max_depth, rr_depth: p.rr_depth, ..Default::default() },
                    _ => Default::default(),
                };
                let max_depth = self.max_depth.unwrap_or(base.max_depth);
                let rr_depth = self.rr_depth.unwrap_or(base.rr_depth);
                if max_depth < -1 {
                    return bad(format!("max_depth must be ≥ −1 (−1: unbounded), got {max_depth}"));
                }
                if rr_depth < 1 {
                    return bad(format!("rr_depth must be ≥ 1, got {rr_depth}"));
                }
                Ok(Method::PTracer(PTracer { max_depth, rr_depth, hide_emitters: hide_emitters(scene), samples_per_pass: base.samples_per_pass }))
            }
        }
    }

    /// The further films of the render: those of the scene's integrator when no estimator
    /// is asked for (outputs.rs), else none.
    pub fn channels(&self, scene: &Integrator) -> Channels {
        if self.integrator.is_some() || self.strategy.is_some() {
            return Channels::default();
        }
        outputs::plan(scene).map(|(_, c)| c).unwrap_or_default()
    }
}

/// The scene integrator's `hide_emitters` (false for those without it).
fn hide_emitters(scene: &Integrator) -> bool {
    match scene {
        Integrator::Path(p) => p.hide_emitters,
        Integrator::Direct(d) => d.hide_emitters,
        Integrator::VolPath(v) => v.hide_emitters,
        Integrator::PTracer(p) => p.hide_emitters,
        Integrator::Refused(r) => r.hide_emitters,
        _ => false,
    }
}

impl Method {
    /// The method a scene's `<integrator>` describes, with its own settings (the main film's
    /// for aov and moment, outputs.rs).
    pub fn from_scene(integrator: &Integrator) -> Result<Method, RenderError> {
        outputs::plan(integrator).map(|(m, _)| m)
    }
}

/// A render as asked for; None: the scene's setting or the engine's default.
#[derive(Clone, Debug, Default)]
pub struct RenderRequest {
    pub method: MethodChoice,
    pub spp: Option<u32>,
    pub seed: Option<u64>,
    pub sampler: Option<SamplerType>,
    pub threads: Option<usize>,
    pub time_limit: Option<f64>,
    pub target_error: Option<f64>,
    pub target_fraction: Option<f64>,
    pub max_spp: Option<u32>,
    pub adaptive: bool,
    pub reconstruction: Option<Reconstruction>,
    /// Keep each pixel's mean only, not its second moments (32 bytes a pixel, not 64; the
    /// standard errors are then NaN).
    pub without_error_bars: bool,
    /// Render the denoiser's feature films (albedo, normal: features.rs) after the image.
    pub features: bool,
    /// Which kernel runs the camera samples (None: `Kernel::Auto`).
    pub kernel: Option<Kernel>,
}

impl RenderRequest {
    /// The options for rendering `world`, validated (every error names its parameter).
    pub fn resolve(&self, world: &World) -> Result<RenderOptions, RenderError> {
        let bad = |m: &str| Err(RenderError::InvalidArgument(m.to_string()));
        if self.target_error.is_none() {
            if self.max_spp.is_some() {
                return bad("max_spp applies with target_error only; without it, give spp");
            }
            if self.target_fraction.is_some() {
                return bad("target_fraction applies with target_error only");
            }
            if self.adaptive {
                return bad("adaptive needs target_error (it decides which pixels have converged)");
            }
        }
        let method = self.method.resolve(&world.scene_integrator)?;
        let spp = match (self.spp, self.target_error, self.time_limit) {
            (Some(n), _, _) => n,
            (None, Some(_), _) => 1,
            (None, None, Some(_)) => UNBOUNDED_SPP,
            (None, None, None) if world.scene_spp == 0 => return bad("spp: the scene's sampler asks for 0 samples per pixel (sample_count); give spp ≥ 1"),
            (None, None, None) => world.scene_spp,
        };
        let mut o = RenderOptions::new(method, spp);
        o.channels = self.method.channels(&world.scene_integrator);
        o.seed = self.seed.unwrap_or(world.scene_seed as u64);
        o.sampler = self.sampler.unwrap_or(world.scene_sampler);
        o.threads = self.threads;
        o.time_limit = self.time_limit;
        o.target_error = self.target_error;
        o.target_fraction = self.target_fraction.unwrap_or(o.target_fraction);
        if self.target_error.is_some() {
            o.max_spp = self.max_spp.or(self.spp).unwrap_or(o.max_spp);
        }
        o.adaptive = self.adaptive;
        o.reconstruction = self.reconstruction.unwrap_or(o.reconstruction);
        o.error_bars = !self.without_error_bars;
        o.kernel = self.kernel.unwrap_or_default();
        if self.features {
            let features = super::feature_films::of(&o.method, super::feature_films::has_fine_emission(&o));
            o.channels = std::mem::take(&mut o.channels).with_features(features);
        }
        o.validate()?;
        Ok(o)
    }
}

impl RenderRequest {
    /// The request as one line of `key=value` pairs (fields left to the scene are omitted;
    /// floats to the bit), for another process to resolve against the same scene
    /// (bands.rs). `threads` stays with each process.
    pub fn to_text(&self) -> String {
        let mut parts: Vec<String> = Vec::new();
        let mut put = |k: &str, v: Option<String>| {
            if let Some(v) = v {
                parts.push(format!("{k}={v}"));
            }
        };
        put("integrator", self.method.integrator.map(|k| k.name().to_string()));
        put("strategy", self.method.strategy.map(|s| s.name().to_string()));
        put("max_depth", self.method.max_depth.map(|v| v.to_string()));
        put("rr_depth", self.method.rr_depth.map(|v| v.to_string()));
        put("spp", self.spp.map(|v| v.to_string()));
        put("seed", self.seed.map(|v| v.to_string()));
        put("sampler", self.sampler.map(|v| v.name().to_string()));
        put("time_limit", self.time_limit.map(|v| format!("{:016x}", v.to_bits())));
        put("target_error", self.target_error.map(|v| format!("{:016x}", v.to_bits())));
        put("target_fraction", self.target_fraction.map(|v| format!("{:016x}", v.to_bits())));
        put("max_spp", self.max_spp.map(|v| v.to_string()));
        put("adaptive", self.adaptive.then(|| "1".to_string()));
        put("reconstruction", self.reconstruction.map(|r| r.name().to_string()));
        put("without_error_bars", self.without_error_bars.then(|| "1".to_string()));
        put("features", self.features.then(|| "1".to_string()));
        put("kernel", self.kernel.map(|k| k.name().to_string()));
        parts.join(" ")
    }

    /// The request `to_text` wrote.
    pub fn from_text(text: &str) -> Result<RenderRequest, RenderError> {
        let bad = |m: String| RenderError::InvalidArgument(format!("render request {text:?}: {m}"));
        let mut r = RenderRequest::default();
        for part in text.split_whitespace() {
            let (k, v) = part.split_once('=').ok_or_else(|| bad(format!("{part:?} is not key=value")))?;
            let int = |v: &str| v.parse::<i64>().map_err(|e| bad(format!("{k}: {e}")));
            let float = |v: &str| u64::from_str_radix(v, 16).map(f64::from_bits).map_err(|e| bad(format!("{k}: {e}")));
            let small = |v: i64| u32::try_from(v).map_err(|e| bad(format!("{k}: {e}")));
            match k {
                "integrator" => r.method.integrator = Some(IntegratorKind::parse(v)?),
                "strategy" => r.method.strategy = Some(Strategy::parse(v)?),
                "max_depth" => r.method.max_depth = Some(int(v)? as i32),
                "rr_depth" => r.method.rr_depth = Some(int(v)? as i32),
                "spp" => r.spp = Some(small(int(v)?)?),
                "seed" => r.seed = Some(v.parse::<u64>().map_err(|e| bad(format!("seed: {e}")))?),
                "sampler" => r.sampler = Some(v.parse::<SamplerType>().map_err(|e| bad(format!("sampler: {e}")))?),
                "time_limit" => r.time_limit = Some(float(v)?),
                "target_error" => r.target_error = Some(float(v)?),
                "target_fraction" => r.target_fraction = Some(float(v)?),
                "max_spp" => r.max_spp = Some(small(int(v)?)?),
                "adaptive" => r.adaptive = v == "1",
                "reconstruction" => r.reconstruction = Some(Reconstruction::from_name(v).ok_or_else(|| bad(format!("reconstruction {v:?}")))?),
                "without_error_bars" => r.without_error_bars = v == "1",
                "features" => r.features = v == "1",
                "kernel" => r.kernel = Some(Kernel::from_name(v).ok_or_else(|| bad(format!("kernel {v:?}")))?),
                _ => return Err(bad(format!("unknown key {k:?}"))),
            }
        }
        Ok(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrator(kind: &str) -> Integrator {
        use crate::scene::integrators::{direct::Direct, path::Path, refused::Refused};
        match kind {
            "path" => Integrator::Path(Path { max_depth: 8, rr_depth: 3, ..Default::default() }),
            "direct" => Integrator::Direct(Direct::default()),
            _ => Integrator::Refused(Refused { plugin: kind.into(), max_depth: 8, rr_depth: 3, hide_emitters: false, params: Default::default() }),
        }
    }

    #[test]
    fn methods_follow_the_scene_unless_asked() {
        let path = integrator("path");
        assert_eq!(MethodChoice::default().resolve(&path).unwrap(), Method::Path { max_depth: 8, rr_depth: 3, hide_emitters: false });
        let m = MethodChoice { max_depth: Some(2), ..Default::default() }.resolve(&path).unwrap();
        assert_eq!(m, Method::Path { max_depth: 2, rr_depth: 3, hide_emitters: false });
        let m = MethodChoice { strategy: Some(Strategy::Light), ..Default::default() }.resolve(&path).unwrap();
        assert!(matches!(m, Method::Direct { strategy: Strategy::Light, .. }));
        // the path tracer on a direct scene takes Mitsuba's path defaults
        let m = MethodChoice { integrator: Some(IntegratorKind::Path), ..Default::default() }.resolve(&integrator("direct")).unwrap();
        assert_eq!(m, Method::Path { max_depth: -1, rr_depth: 5, hide_emitters: false });
        assert!(matches!(MethodChoice::default().resolve(&integrator("direct")).unwrap(), Method::Direct { strategy: Strategy::Mis, .. }));
    }

    #[test]
    fn contradictions_are_refused() {
        let path = integrator("path");
        let e = MethodChoice { integrator: Some(IntegratorKind::Path), strategy: Some(Strategy::Bsdf), ..Default::default() }.resolve(&path).unwrap_err();
        assert!(e.to_string().contains("strategy bsdf"), "{e}");
        let e = MethodChoice { integrator: Some(IntegratorKind::Direct), rr_depth: Some(2), ..Default::default() }.resolve(&path).unwrap_err();
        assert!(e.to_string().contains("rr_depth"), "{e}");
        let e = MethodChoice { max_depth: Some(-2), ..Default::default() }.resolve(&path).unwrap_err();
        assert!(e.to_string().contains("max_depth"), "{e}");
        let e = MethodChoice::default().resolve(&integrator("volpath")).unwrap_err();
        assert!(e.to_string().contains("volpath"), "{e}");
        assert!(IntegratorKind::parse("bdpt").is_err());
    }

    #[test]
    fn requests_round_trip_through_text() {
        let r = RenderRequest {
            method: MethodChoice { integrator: Some(IntegratorKind::Direct), strategy: Some(Strategy::Light), max_depth: Some(-1), rr_depth: Some(3) },
            spp: Some(64),
            seed: Some(u64::MAX),
            sampler: Some(SamplerType::Sobol),
            threads: None,
            time_limit: Some(0.1),
            target_error: Some(1.0 / 3.0),
            target_fraction: Some(0.9),
            max_spp: Some(1 << 20),
            adaptive: true,
            reconstruction: Some(Reconstruction::Sampled),
            without_error_bars: true,
            features: true,
            kernel: Some(Kernel::Scalar),
        };
        let back = RenderRequest::from_text(&r.to_text()).unwrap();
        assert_eq!(format!("{back:?}"), format!("{r:?}"));
        assert_eq!(RenderRequest::from_text("").unwrap().to_text(), "");
        assert!(RenderRequest::from_text("spp=-1").is_err());
        assert!(RenderRequest::from_text("colour=red").unwrap_err().to_string().contains("colour"));
        assert!(RenderRequest::from_text("kernel=simd").unwrap_err().to_string().contains("kernel"));
    }
}
