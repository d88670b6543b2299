//! `homogeneous`: the same extinction everywhere inside the shapes that bound it (Mitsuba 3's
//! `homogeneous`); the albedo may vary in space (a volume).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `sigma_t` | float, rgb, spectrum, `constvolume` | 1 | extinction per scene unit (RGB: chromatic) |
//! | `albedo` | float, rgb, spectrum, volume | 0.75 | single-scattering albedo σ_s / σ_t |
//! | `sigma_a`, `sigma_s` | float, rgb, spectrum | — | instead of `sigma_t` and `albedo` (both, constant; Mitsuba 0.6's and pbrt's form): σ_t = σ_a + σ_s, albedo = σ_s / σ_t |
//! | `scale` | float | 1 | multiplies `sigma_t` (unit conversion) |
//! | `sample_emitters` | boolean | true | next-event estimation from scattering points |
//! | `has_spectral_extinction` | boolean | true | read and ignored: montelux's estimator is exact either way |
//! | (nested) `<phase>` | phase | `isotropic` | the phase function |

use glam::Vec3;

use super::majorant::MajorantGrid;
use super::Medium;
use crate::scene::error::SceneResult;
use crate::scene::phase::PhaseContext;
use crate::scene::properties::{Built, Properties};
use crate::scene::volumes::{volume_param, Volume};

/// The `homogeneous` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn PhaseContext) -> SceneResult<Built<Medium>> {
    let (sigma_t, albedo) = if props.has("sigma_a") || props.has("sigma_s") {
        absorption_and_scattering(props, cx)?
    } else {
        (volume_param(props, cx, "sigma_t", 1.0)?, volume_param(props, cx, "albedo", 0.75)?)
    };
    if !sigma_t.is_constant() {
        return Err(props.err("homogeneous: sigma_t must be constant (a number, <rgb> or constvolume); use a heterogeneous medium for a gridvolume"));
    }
    let scale = super::heterogeneous::read_scale(props)?;
    let (phase, sample_emitters) = super::heterogeneous::read_common(props, cx)?;
    let majorant = MajorantGrid::build(&sigma_t, scale);
    Ok(Ok(Medium { homogeneous: true, sigma_t, albedo, scale, phase, sample_emitters, majorant, bounds: None }))
}

/// σ_t = σ_a + σ_s and albedo = σ_s / σ_t (0 where σ_t is 0) from `sigma_a` and `sigma_s`.
fn absorption_and_scattering(props: &Properties, cx: &mut dyn PhaseContext) -> SceneResult<(Volume, Volume)> {
    for name in ["sigma_t", "albedo"] {
        if props.has(name) {
            return Err(props.err(format!("homogeneous: give sigma_a and sigma_s, or sigma_t and albedo, not {name} with them")));
        }
    }
    for name in ["sigma_a", "sigma_s"] {
        if !props.has(name) {
            return Err(props.err(format!("homogeneous: sigma_a and sigma_s go together; {name} is missing")));
        }
    }
    let (a, s) = (volume_param(props, cx, "sigma_a", 0.0)?, volume_param(props, cx, "sigma_s", 0.0)?);
    if !(a.is_constant() && s.is_constant()) {
        return Err(props.err("homogeneous: sigma_a and sigma_s must be constant"));
    }
    let (a, s) = (a.eval(Vec3::ZERO), s.eval(Vec3::ZERO));
    if a.min_element() < 0.0 || s.min_element() < 0.0 {
        return Err(props.err(format!("homogeneous: sigma_a and sigma_s must be ≥ 0, got {a} and {s}")));
    }
    let t = a + s;
    let albedo = Vec3::select(t.cmpgt(Vec3::ZERO), s / t, Vec3::ZERO);
    Ok((Volume::constant(t), Volume::constant(albedo)))
}
