//! The options of a render (what `RenderRequest::resolve` makes of a user's request,
//! request.rs), each checked by `validate` with an error naming it.

use super::error::RenderError;
use super::film::Reconstruction;
use super::lanes::Kernel;
use super::method::Method;
use super::outputs::Channels;
use super::sampler::SamplerType;

/// The spp goal of a render that runs until its time limit is spent (no sample goal).
pub const UNBOUNDED_SPP: u32 = u32::MAX;

/// The most worker threads a render (or the CLI's integration) may ask for, in both faces.
pub const MAX_THREADS: usize = 1024;

#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub method: Method,
    /// Samples per pixel (the target when no target error is given).
    pub spp: u32,
    pub seed: u64,
    /// Worker threads (None: all cores).
    pub threads: Option<usize>,
    /// Wall-clock budget in seconds.
    pub time_limit: Option<f64>,
    /// Relative 95% CI half-width to reach.
    pub target_error: Option<f64>,
    /// Fraction of pixels that must reach it.
    pub target_fraction: f64,
    /// Most samples per pixel under a target error.
    pub max_spp: u32,
    /// Fewest samples per pixel before the error is trusted: the first convergence
    /// checkpoint (sample indices: image and pilot samples together when adaptive).
    pub min_spp: u32,
    /// Send further samples only to unconverged pixels.
    pub adaptive: bool,
    /// Splatted (Mitsuba's film, the default) or filter-importance-sampled pixels (film.rs).
    pub reconstruction: Reconstruction,
    /// Which numbers camera samples draw (independent PCG or per-pixel Owen-scrambled Sobol).
    pub sampler: SamplerType,
    /// Keep each pixel's second moments for its standard error (32 of the film's 64 bytes a
    /// pixel); without, the errors are NaN (a non-adaptive target-error render keeps them).
    pub error_bars: bool,
    /// The further films of an `aov` or `moment` integrator and the denoiser's feature films
    /// (outputs.rs); plain: none.
    pub channels: Channels,
    /// EXPERIMENTAL: which kernel runs the samples (render/lanes: `Lanes` renders only the
    /// Cornell-box class of scenes and refuses the others). Default: the scalar kernel.
    pub kernel: Kernel,
    /// For a further film (render_loop::film_options): the main film's samples per pixel its
    /// options were made from (another process makes the same from it, bands.rs); 0 for the
    /// main film.
    pub made_from_spp: u32,
}

impl RenderOptions {
    pub fn new(method: Method, spp: u32) -> RenderOptions {
        RenderOptions {
            method,
            spp,
            seed: 0,
            threads: None,
            time_limit: None,
            target_error: None,
            target_fraction: 0.95,
            max_spp: 1 << 16,
            min_spp: 16,
            adaptive: false,
            reconstruction: Reconstruction::Splat,
            sampler: SamplerType::Independent,
            error_bars: true,
            channels: Channels::default(),
            kernel: Kernel::Auto,
            made_from_spp: 0,
        }
    }

    /// Every option in range, or an error naming it.
    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |m: String| Err(RenderError::InvalidArgument(m));
        if self.spp == 0 && self.target_error.is_none() {
            return bad("spp must be ≥ 1".into());
        }
        if self.spp == UNBOUNDED_SPP && self.target_error.is_none() && self.time_limit.is_none() {
            return bad("an unbounded spp needs a time_limit (or a target_error) to stop".into());
        }
        if let Some(t) = self.time_limit {
            if !(t > 0.0 && t.is_finite()) {
                return bad(format!("time_limit must be > 0 seconds, got {t}"));
            }
        }
        if let Some(e) = self.target_error {
            if !(e > 0.0 && e.is_finite()) {
                return bad(format!("target_error must be > 0, got {e}"));
            }
        }
        if !(self.target_fraction > 0.0 && self.target_fraction <= 1.0) {
            return bad(format!("target_fraction must be in (0, 1], got {}", self.target_fraction));
        }
        if self.max_spp == 0 {
            return bad("max_spp must be ≥ 1".into());
        }
        if let Some(t) = self.threads {
            if t == 0 || t > MAX_THREADS {
                return bad(format!("threads must be in 1..={MAX_THREADS}, got {t}"));
            }
        }
        if !self.channels.is_radiance_only() {
            if self.adaptive {
                return bad("adaptive sampling is not available for an integrator of several images (aov, moment): give spp".into());
            }
            if self.target_error.is_some() {
                return bad("target_error is not available for an integrator of several images (aov, moment): give spp or a time_limit".into());
            }
        }
        if let Method::Path { max_depth, .. } | Method::VolPath(super::volpath::VolPath { max_depth, .. }) = self.method {
            if max_depth < -1 {
                return bad(format!("max_depth must be ≥ −1, got {max_depth}"));
            }
        }
        Ok(())
    }

    /// The per-pixel sample goal.
    pub fn goal(&self) -> u32 {
        if self.target_error.is_some() {
            self.max_spp
        } else {
            self.spp
        }
    }
}
