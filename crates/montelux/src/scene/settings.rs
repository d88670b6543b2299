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

use super::error::SceneResult;
use super::properties::{Properties, Value};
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

/// Mitsuba 3's default depths of its path tracers (`max_depth` −1: unbounded; Russian
/// roulette from `rr_depth` 5), the one place they are written.
pub const DEFAULT_MAX_DEPTH: i32 = -1;
pub const DEFAULT_RR_DEPTH: i32 = 5;

impl Default for Integrator {
    fn default() -> Self {
        Integrator {
            kind: "path".into(),
            max_depth: DEFAULT_MAX_DEPTH,
            rr_depth: DEFAULT_RR_DEPTH,
            hide_emitters: false,
            emitter_samples: None,
            bsdf_samples: None,
            params: BTreeMap::new(),
        }
    }
}

impl Integrator {
    /// An `<integrator type="…">` (any of Mitsuba's by name; `moment` is unwrapped by the
    /// reader): `max_depth`, `rr_depth`, `hide_emitters`, for `direct` `emitter_samples` /
    /// `bsdf_samples` (default `shading_samples`, 1); every other scalar parameter kept by
    /// name in `params`.
    pub fn from_properties(props: &Properties) -> SceneResult<Integrator> {
        let mut it = Integrator { kind: props.plugin.to_string(), ..Integrator::default() };
        let int32 = |v: i64, p: &str| i32::try_from(v).map_err(|_| props.loc.err(format!("{p} out of range: {v}")));
        it.max_depth = int32(props.int("max_depth", DEFAULT_MAX_DEPTH as i64)?, "max_depth")?;
        if it.max_depth < -1 {
            return Err(props.loc.err(format!("max_depth must be -1 (unbounded) or ≥ 0, got {}", it.max_depth)));
        }
        it.rr_depth = int32(props.int("rr_depth", DEFAULT_RR_DEPTH as i64)?, "rr_depth")?;
        it.hide_emitters = props.bool("hide_emitters", false)?;
        if props.plugin == "direct" {
            let shading = props.u32("shading_samples", 1)?;
            it.emitter_samples = Some(props.u32("emitter_samples", shading)?);
            it.bsdf_samples = Some(props.u32("bsdf_samples", shading)?);
        }
        for p in props.all() {
            if props.has(&p.name) && !matches!(p.value, Value::Object(_) | Value::Ref(_)) {
                let Some(pp) = props.get(&p.name) else { continue };
                let v = match &pp.value {
                    Value::Float(v) => ParamValue::Float(*v),
                    Value::Integer(v) => ParamValue::Integer(*v),
                    Value::Bool(v) => ParamValue::Boolean(*v),
                    Value::Str(v) => ParamValue::String(v.clone()),
                    _ => return Err(props.type_err(pp, "a float, integer, boolean or string")),
                };
                if !matches!(p.name.as_str(), "max_depth" | "rr_depth" | "hide_emitters" | "emitter_samples" | "bsdf_samples" | "shading_samples") {
                    it.params.insert(p.name.clone(), v);
                }
            }
        }
        Ok(it)
    }
}
