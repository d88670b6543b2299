//! `path`: unidirectional path tracing with next-event estimation and MIS (the estimator is
//! render/path.rs). Mitsuba 3's depth convention: `max_depth` 1 sees emitters only, 2 adds
//! direct light, −1 is unbounded; Russian roulette from `rr_depth` on.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `max_depth` | integer | −1 | longest path, in segments (−1: unbounded) |
//! | `rr_depth` | integer | 5 | depth from which Russian roulette starts |
//! | `hide_emitters` | boolean | false | directly seen emitters are black |
//! | any other scalar | | | kept by name in `params` (Mitsuba's `timeout`, `samples_per_pass`, …; not used) |

use std::collections::BTreeMap;

use super::{depths, other_params, Integrator, IntegratorContext, ParamValue, DEFAULT_MAX_DEPTH, DEFAULT_RR_DEPTH};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub max_depth: i32,
    pub rr_depth: i32,
    pub hide_emitters: bool,
    pub params: BTreeMap<String, ParamValue>,
}

impl Default for Path {
    fn default() -> Self {
        Path { max_depth: DEFAULT_MAX_DEPTH, rr_depth: DEFAULT_RR_DEPTH, hide_emitters: false, params: BTreeMap::new() }
    }
}

/// The `path` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn IntegratorContext) -> SceneResult<Integrator> {
    let (max_depth, rr_depth) = depths(props)?;
    let hide_emitters = props.bool("hide_emitters", false)?;
    let params = other_params(props, &["max_depth", "rr_depth", "hide_emitters"])?;
    Ok(Integrator::Path(Path { max_depth, rr_depth, hide_emitters, params }))
}
