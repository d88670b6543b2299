//! Render settings from the scene file: the sampler (how many samples per pixel, from which
//! point set) and the integrator (which estimator, with its parameters).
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

use std::collections::BTreeMap;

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

/// A parameter value kept by name for integrators (those not given their own field).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Float(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Float(v) => write!(f, "{v}"),
            ParamValue::Integer(v) => write!(f, "{v}"),
            ParamValue::Boolean(v) => write!(f, "{v}"),
            ParamValue::String(v) => write!(f, "{v:?}"),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Integrator {
    /// Mitsuba's plugin name: "path", "direct", "ptracer", "volpath", … (`moment` is unwrapped
    /// to the integrator it wraps).
    pub kind: String,
    /// Longest path (−1: unbounded). Mitsuba default −1.
    pub max_depth: i32,
    /// Depth from which Russian roulette starts (default 5).
    pub rr_depth: i32,
    pub hide_emitters: bool,
    /// `direct`: emitter and BSDF samples per shading point (default `shading_samples`, 1).
    pub emitter_samples: Option<u32>,
    pub bsdf_samples: Option<u32>,
    /// Every other parameter given, by name.
    pub params: BTreeMap<String, ParamValue>,
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator {
            kind: "path".into(),
            max_depth: -1,
            rr_depth: 5,
            hide_emitters: false,
            emitter_samples: None,
            bsdf_samples: None,
            params: BTreeMap::new(),
        }
    }
}
