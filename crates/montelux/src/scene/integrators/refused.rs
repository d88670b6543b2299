//! Integrators montelux reads but does not render: their parameters are read (the depths
//! as Mitsuba's `MonteCarloIntegrator` reads them, every other scalar kept by name) so a
//! scene using them loads, is summarised and can be rendered with another integrator
//! (`--integrator path`); rendering them is refused with a message naming the plugin.
//!
//! | plugin | why refused |
//! |---|---|
//! | `stokes` | polarisation is outside montelux's scope |
//! | `prb`, `prb_basic`, `prbvolpath`, `direct_projective`, `prb_projective` | differentiable rendering is outside montelux's scope |
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `max_depth` | integer | −1 | kept (reported by `montelux info`) |
//! | `rr_depth` | integer | 5 | kept |
//! | `hide_emitters` | boolean | false | kept |
//! | any other scalar | | | kept by name in `params` |

use std::collections::BTreeMap;

use super::{depths, other_params, Integrator, IntegratorContext, ParamValue};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

/// The plugins of this file.
pub const NAMES: &[&str] = &["stokes", "prb", "prb_basic", "prbvolpath", "direct_projective", "prb_projective"];

#[derive(Clone, Debug, PartialEq)]
pub struct Refused {
    pub plugin: String,
    pub max_depth: i32,
    pub rr_depth: i32,
    pub hide_emitters: bool,
    pub params: BTreeMap<String, ParamValue>,
}

impl Refused {
    /// Why it is not rendered (header table).
    pub fn reason(&self) -> &'static str {
        match self.plugin.as_str() {
            "stokes" => "polarisation is outside montelux's scope",
            _ => "differentiable rendering is outside montelux's scope",
        }
    }
}

/// Any plugin of `NAMES` (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn IntegratorContext) -> SceneResult<Integrator> {
    let (max_depth, rr_depth) = depths(props)?;
    let hide_emitters = props.bool("hide_emitters", false)?;
    let params = other_params(props, &["max_depth", "rr_depth", "hide_emitters"])?;
    Ok(Integrator::Refused(Refused { plugin: props.plugin.to_string(), max_depth, rr_depth, hide_emitters, params }))
}
