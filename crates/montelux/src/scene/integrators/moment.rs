//! `moment`: renders its nested integrators and records, per nested integrator `<name>`,
//! the first and second moments of its samples in CIE XYZ, as Mitsuba 3's `moment` writes
//! them: channels `<name>.X/Y/Z` (the mean of XYZ = M·L, M the sRGB → XYZ matrix) and
//! `m2_<name>.X/Y/Z` (the mean of (M·L)², squared per channel). The image's R, G, B are the
//! first nested integrator's. Every channel keeps montelux's own standard error. The
//! per-sample variance is m2 − m1²; with the film's filter both moments are the same
//! weighted means Σ wᵢ·xᵢ / Σ wᵢ, Σ wᵢ·xᵢ² / Σ wᵢ (Mitsuba's film does the same).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | nested `<integrator name="…">` | integrator | — (at least one) | the integrators whose moments are recorded (`path`, `direct`, `depth`) |
//! | `hide_emitters`, `timeout`, `samples_per_pass`, `block_size` | | | Mitsuba's base-class parameters: accepted, no effect |

use super::{base_params, nested, Integrator, IntegratorContext};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

#[derive(Clone, Debug, PartialEq)]
pub struct Moment {
    /// The nested integrators with the names of their channels.
    pub nested: Vec<(String, Integrator)>,
}

impl Moment {
    /// The integrator whose image is R, G, B.
    pub fn first(&self) -> &Integrator {
        &self.nested[0].1
    }
}

/// The `moment` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn IntegratorContext) -> SceneResult<Integrator> {
    base_params(props)?;
    props.bool("hide_emitters", false)?;
    let nested = nested(props, cx)?;
    if nested.is_empty() {
        return Err(props.err("a moment integrator needs a nested <integrator>"));
    }
    Ok(Integrator::Moment(Moment { nested }))
}
