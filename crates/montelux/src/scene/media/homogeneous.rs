//! `homogeneous`: the same extinction everywhere inside the shapes that bound it (Mitsuba 3's
//! `homogeneous`); the albedo may vary in space (a volume).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `sigma_t` | float, rgb, spectrum, `constvolume` | 1 | extinction per scene unit (RGB: chromatic) |
//! | `albedo` | float, rgb, spectrum, volume | 0.75 | single-scattering albedo σ_s / σ_t |
//! | `scale` | float | 1 | multiplies `sigma_t` (unit conversion) |
//! | `sample_emitters` | boolean | true | next-event estimation from scattering points |
//! | `has_spectral_extinction` | boolean | true | read and ignored: montelux's estimator is exact either way |
//! | (nested) `<phase>` | phase | `isotropic` | the phase function |

use super::majorant::MajorantGrid;
use super::Medium;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Built, Properties};
use crate::scene::volumes::volume_param;

/// The `homogeneous` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Medium>> {
    let sigma_t = volume_param(props, cx, "sigma_t", 1.0)?;
    if !sigma_t.is_constant() {
        return Err(props.err("homogeneous: sigma_t must be constant (a number, <rgb> or constvolume); use a heterogeneous medium for a gridvolume"));
    }
    let albedo = volume_param(props, cx, "albedo", 0.75)?;
    let scale = super::heterogeneous::read_scale(props)?;
    let (phase, sample_emitters) = super::heterogeneous::read_common(props, cx)?;
    let majorant = MajorantGrid::build(&sigma_t, scale);
    Ok(Ok(Medium { homogeneous: true, sigma_t, albedo, scale, phase, sample_emitters, majorant, bounds: None }))
}
