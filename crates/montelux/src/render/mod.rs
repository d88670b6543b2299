//! The renderer: radiance L(x→Θ) estimated by Monte Carlo integration of the rendering
//! equation, in its hemisphere form (directions) and its area form (points on emitters),
//! accumulated per pixel into Estimates so that every pixel carries its own error bar.
//!
//! Flow: `World::new(&Scene)` (geometry, materials, lights, camera ready to sample) →
//! `Method` (which estimator) → `render(&World, &RenderOptions, progress)` → `Film`.

pub mod aov;
pub mod bands;
pub mod camera;
pub mod checkpoints;
pub mod companion;
pub mod compare;
pub mod convergence;
pub mod direct;
pub mod error;
pub mod feature_films;
pub mod features;
pub mod film;
pub mod film_state;
pub mod filter;
pub mod flushes;
pub mod free_flight;
pub mod lanes;
pub mod light;
pub mod method;
pub mod options;
pub mod outcome;
pub mod outputs;
pub mod path;
pub mod pixel_moments;
pub mod probe;
pub mod ptracer;
pub mod record;
pub mod render_loop;
pub mod request;
pub mod sampler;
pub mod sobol_sampler;
pub mod spans;
pub mod splat;
pub mod strategy;
pub mod tile_window;
pub mod volpath;
pub mod world;

pub use error::RenderError;
pub use film::Film;
pub use method::Method;
pub use render_loop::{render, Progress, RenderOptions, RenderOutput, StopReason, MAX_THREADS, UNBOUNDED_SPP};
pub use request::{IntegratorKind, MethodChoice, RenderRequest};
pub use sampler::SamplerType;
pub use strategy::Strategy;
pub use world::World;

#[cfg(test)]
mod features_tests;
#[cfg(test)]
mod ptracer_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod volpath_tests;
