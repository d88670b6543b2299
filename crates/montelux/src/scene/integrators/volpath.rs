//! `volpath` and `volpathmis`: volumetric path tracing through participating media (the
//! estimator is render/volpath.rs), Mitsuba 3's two integrators of that name. Depths as
//! `path`: `max_depth` counts scattering events on surfaces and in media (not null
//! surfaces); `volpathmis` weights chromatic paths by spectral MIS over the channels.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `max_depth` | integer | −1 | longest path, in scattering events (−1: unbounded) |
//! | `rr_depth` | integer | 5 | depth from which Russian roulette starts |
//! | `hide_emitters` | boolean | false | directly seen emitters are skipped |
//! | `use_spectral_mis` | boolean | true | `volpathmis` only: false makes it `volpath` |
//! | any other scalar | | | kept by name in `params` (Mitsuba's `timeout`, …; not used) |

use std::collections::BTreeMap;

use super::{depths, other_params, Integrator, IntegratorContext, ParamValue};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

#[derive(Clone, Debug, PartialEq)]
pub struct VolPath {
    pub max_depth: i32,
    pub rr_depth: i32,
    pub hide_emitters: bool,
    /// `volpathmis` (with `use_spectral_mis`).
    pub spectral_mis: bool,
    pub params: BTreeMap<String, ParamValue>,
}

/// The `volpath` and `volpathmis` plugins (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn IntegratorContext) -> SceneResult<Integrator> {
    let (max_depth, rr_depth) = depths(props)?;
    let hide_emitters = props.bool("hide_emitters", false)?;
    let spectral_mis = props.plugin == "volpathmis" && props.bool("use_spectral_mis", true)?;
    let params = other_params(props, &["max_depth", "rr_depth", "hide_emitters", "use_spectral_mis"])?;
    Ok(Integrator::VolPath(VolPath { max_depth, rr_depth, hide_emitters, spectral_mis, params }))
}
