//! `ptracer`: Mitsuba 3's particle tracer (an `AdjointIntegrator`): light paths traced from
//! the emitters, every surface vertex (and, unless `hide_emitters`, a point sampled on an
//! emitter) connected to the camera and splatted into the film where the connection lands
//! (the estimator and its error bars: render/ptracer.rs). Mitsuba's depth convention:
//! `max_depth` 1 sees emitters only, 2 adds direct light, −1 is unbounded; Russian
//! roulette once the path has more than `rr_depth` segments.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `max_depth` | integer | −1 | longest path, in segments (−1: unbounded) |
//! | `rr_depth` | integer | 5 | Russian roulette after this many segments; must be > 0 (Mitsuba's check) |
//! | `hide_emitters` | boolean | false | no direct emitter-to-camera connections |
//! | `samples_per_pass` | integer | the whole count | light paths per pixel in each pass; spp must be a multiple of it (Mitsuba's check) |
//! | any other scalar | | | kept by name in `params` (Mitsuba's `timeout`; not used) |

use std::collections::BTreeMap;

use super::{depths, other_params, Integrator, IntegratorContext, ParamValue, DEFAULT_MAX_DEPTH, DEFAULT_RR_DEPTH};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

#[derive(Clone, Debug, PartialEq)]
pub struct PTracer {
    pub max_depth: i32,
    pub rr_depth: i32,
    pub hide_emitters: bool,
    /// Light paths per pixel in each pass (None: Mitsuba's default, all in one).
    pub samples_per_pass: Option<u32>,
    pub params: BTreeMap<String, ParamValue>,
}

impl Default for PTracer {
    fn default() -> Self {
        PTracer { max_depth: DEFAULT_MAX_DEPTH, rr_depth: DEFAULT_RR_DEPTH, hide_emitters: false, samples_per_pass: None, params: BTreeMap::new() }
    }
}

/// The `ptracer` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn IntegratorContext) -> SceneResult<Integrator> {
    let (max_depth, rr_depth) = depths(props)?;
    if rr_depth <= 0 {
        return Err(props.loc.err(format!("ptracer: rr_depth must be greater than zero, got {rr_depth}")));
    }
    let hide_emitters = props.bool("hide_emitters", false)?;
    let samples_per_pass = match props.opt_int("samples_per_pass")? {
        None => None,
        Some(n) if n > 0 && n <= u32::MAX as i64 => Some(n as u32),
        // Mitsuba reads it as uint32, (uint32) −1 meaning "all in one pass"
        Some(-1) => None,
        Some(n) => return Err(props.loc.err(format!("ptracer: samples_per_pass must be ≥ 1, got {n}"))),
    };
    let params = other_params(props, &["max_depth", "rr_depth", "hide_emitters", "samples_per_pass"])?;
    Ok(Integrator::PTracer(PTracer { max_depth, rr_depth, hide_emitters, samples_per_pass, params }))
}
