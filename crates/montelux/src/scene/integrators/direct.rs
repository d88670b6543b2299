//! `direct`: direct illumination, L = Le + ∫ f Le cos θ dω, estimated from `emitter_samples`
//! light samples and `bsdf_samples` BSDF samples per camera sample, combined by the power
//! heuristic (the estimator is render/direct.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `shading_samples` | integer | 1 | default of both counts below (not with them: an error, as in Mitsuba 3) |
//! | `emitter_samples` | integer | `shading_samples` | light samples per shading point |
//! | `bsdf_samples` | integer | `shading_samples` | BSDF samples per shading point |
//! | `hide_emitters` | boolean | false | directly seen emitters are black |
//! | any other scalar | | | kept by name in `params` (not used) |

use std::collections::BTreeMap;

use super::{other_params, Integrator, IntegratorContext, ParamValue};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

#[derive(Clone, Debug, PartialEq)]
pub struct Direct {
    pub emitter_samples: u32,
    pub bsdf_samples: u32,
    pub hide_emitters: bool,
    pub params: BTreeMap<String, ParamValue>,
}

impl Default for Direct {
    fn default() -> Self {
        Direct { emitter_samples: 1, bsdf_samples: 1, hide_emitters: false, params: BTreeMap::new() }
    }
}

/// The `direct` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn IntegratorContext) -> SceneResult<Integrator> {
    if props.has("shading_samples") && (props.has("emitter_samples") || props.has("bsdf_samples")) {
        return Err(props.err("cannot give both shading_samples and emitter_samples / bsdf_samples (as Mitsuba 3)"));
    }
    let shading = props.u32("shading_samples", 1)?;
    let emitter_samples = props.u32("emitter_samples", shading)?;
    let bsdf_samples = props.u32("bsdf_samples", shading)?;
    let hide_emitters = props.bool("hide_emitters", false)?;
    let params = other_params(props, &["shading_samples", "emitter_samples", "bsdf_samples", "hide_emitters"])?;
    Ok(Integrator::Direct(Direct { emitter_samples, bsdf_samples, hide_emitters, params }))
}
