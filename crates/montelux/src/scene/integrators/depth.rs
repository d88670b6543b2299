//! `depth`: the distance t from the sensor to the first surface a camera ray meets, 0 where
//! it meets none (Mitsuba 3's `depth`: `select(pi.is_valid(), pi.t, 0)`, written to R, G
//! and B alike). Camera rays have unit directions, so t is a distance in scene units,
//! measured, as in Mitsuba, from where the ray starts: a perspective camera's rays start
//! on its near plane (t = distance from the camera − near_clip/cos θ to the axis); a
//! pixel's value is the film's weighted mean of t over its samples (with its error bar,
//! like any image: t varies across a pixel at silhouettes and on slanted surfaces).
//! Emitters and BSDFs play no part; alpha-masked (`mask`) surfaces count as hits, as
//! Mitsuba's preliminary intersection does.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `hide_emitters`, `timeout`, `samples_per_pass`, `block_size` | | | Mitsuba's base-class parameters: accepted, no effect |
//! | anything else | | | an error (unreferenced property) |

use super::{base_params, Integrator, IntegratorContext};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Depth;

/// The `depth` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn IntegratorContext) -> SceneResult<Integrator> {
    base_params(props)?;
    props.bool("hide_emitters", false)?;
    Ok(Integrator::Depth(Depth))
}
