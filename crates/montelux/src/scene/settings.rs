//! Render settings from the scene file: the sampler (how many samples per pixel, from which
//! point set); the integrator is a plugin of scene/integrators/.
//!
//! Sampler mapping: the point set a study of the scene's integrand uses
//! (`mc::sequence::PointSetKind`), and the camera samples the renderer draws
//! (`render::SamplerType::from_scene`: per-pixel Owen-scrambled Sobol for every stratified kind):
//!
//! | Mitsuba       | point set        | camera samples | why |
//! |---------------|------------------|----------------|-----|
//! | `independent` | `Independent`    | `Independent`  | i.i.d. uniform |
//! | `stratified`  | `Stratified`     | `Sobol`        | jittered strata per pixel; a (0,2)-net per 2D request is stratified in every 2^m grid and in progressive (non-square) counts too |
//! | `multijitter` | `LatinHypercube` | `Sobol`        | (correlated) multi-jitter is stratified in every 1-D projection, as LHS is; so are the Sobol nets, in 2D as well |
//! | `ldsampler`   | `Sobol`          | `Sobol`        | Mitsuba's ldsampler is a scrambled (0,2)-sequence padded per dimension: the same construction |
//! | `orthogonal`  | `LatinHypercube` | `Sobol`        | orthogonal-array sampling, likewise stratified in projections |

use crate::mc::sequence::PointSetKind;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SamplerKind {
    Independent,
    Stratified,
    Multijitter,
    LdSampler,
    Orthogonal,
}

impl SamplerKind {
    pub fn name(&self) -> &'static str {
        match self {
            SamplerKind::Independent => "independent",
            SamplerKind::Stratified => "stratified",
            SamplerKind::Multijitter => "multijitter",
            SamplerKind::LdSampler => "ldsampler",
            SamplerKind::Orthogonal => "orthogonal",
        }
    }
    /// Our point set standing in for Mitsuba's sampler (table above).
    pub fn point_set(&self) -> PointSetKind {
        match self {
            SamplerKind::Independent => PointSetKind::Independent,
            SamplerKind::Stratified => PointSetKind::Stratified,
            SamplerKind::Multijitter | SamplerKind::Orthogonal => PointSetKind::LatinHypercube,
            SamplerKind::LdSampler => PointSetKind::Sobol,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Sampler {
    pub kind: SamplerKind,
    /// Samples per pixel (Mitsuba default 4).
    pub sample_count: u32,
    pub seed: u32,
    /// stratified / multijitter: jitter within strata (default true).
    pub jitter: bool,
}

impl Default for Sampler {
    fn default() -> Self {
        Sampler { kind: SamplerKind::Independent, sample_count: 4, seed: 0, jitter: true }
    }
}

// The integrators are plugins of their own: scene/integrators/.
pub use super::integrators::{Integrator, ParamValue, DEFAULT_MAX_DEPTH, DEFAULT_RR_DEPTH};
