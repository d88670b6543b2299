//! What a render reports: the progress after each pass, why it stopped, and the finished
//! render (its film, further films and channels). Shared by the tile loop (render_loop.rs)
//! and the particle tracer's own loop (ptracer.rs).

use super::film::Film;
use super::method::Method;
use super::outputs::{self, Channels};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    SamplesReached,
    TargetErrorReached,
    MaxSamplesReached,
    TimeLimit,
    Cancelled,
}

impl StopReason {
    pub fn describe(&self) -> &'static str {
        match self {
            StopReason::SamplesReached => "samples per pixel reached",
            StopReason::TargetErrorReached => "target error reached",
            StopReason::MaxSamplesReached => "max spp reached before the target error",
            StopReason::TimeLimit => "time limit reached",
            StopReason::Cancelled => "cancelled",
        }
    }
}

/// The state after a pass, given to the progress callback.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub pass: u32,
    /// Image samples per pixel so far (the mean over pixels).
    pub spp: f64,
    /// The per-pixel goal (spp, or max_spp under a target error; `UNBOUNDED_SPP` when the
    /// render runs until its time limit).
    pub spp_goal: u32,
    /// Camera samples drawn so far (all pixels).
    pub samples: u64,
    pub elapsed: f64,
    pub samples_per_second: f64,
    /// Under a target error: the fraction of pixels that reached it.
    pub converged: Option<f64>,
    /// Seconds left at the current rate to reach the spp goal (or the time limit).
    pub eta: f64,
}

/// A finished render.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub film: Film,
    pub stop: StopReason,
    pub passes: u32,
    pub seconds: f64,
    pub samples: u64,
    /// Fraction of pixels at the target error (None without a target).
    pub converged: Option<f64>,
    pub method: Method,
    /// The further films (outputs.rs) and the channels they hold; empty and plain for one film.
    pub films: Vec<Film>,
    pub channels: Channels,
    /// The kernel that ran the camera samples (`Scalar` or `Lanes`; `Kernel::Auto` resolved).
    pub kernel: super::lanes::Kernel,
}

impl RenderOutput {
    /// The image: R, G, B (with `with_error` `stderr.R/G/B` and `spp`, Film::to_image) and,
    /// for an integrator of several films, their channels with their errors (outputs.rs).
    pub fn to_image(&self, with_error: bool) -> Result<crate::image::Image, crate::image::ImageError> {
        if self.channels.is_plain() {
            return self.film.to_image(with_error);
        }
        outputs::image(&self.film, &self.channels, &self.films, with_error)
    }

    pub fn samples_per_second(&self) -> f64 {
        self.samples as f64 / self.seconds.max(1e-9)
    }
}
