//! `heterogeneous`: extinction from a volume (Mitsuba 3's `heterogeneous`), inside that
//! volume's box; sampled against a majorant grid (majorant.rs) by delta tracking, its
//! transmittance estimated by ratio tracking (render/volpath.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `sigma_t` | float, rgb, volume | 1 | extinction per scene unit (a `gridvolume`: density; RGB: chromatic) |
//! | `albedo` | float, rgb, spectrum, volume | 0.75 | single-scattering albedo σ_s / σ_t |
//! | `scale` | float | 1 | multiplies `sigma_t` |
//! | `sample_emitters` | boolean | true | next-event estimation from scattering points |
//! | `has_spectral_extinction` | boolean | true | read and ignored: montelux's estimator is exact either way |
//! | (nested) `<phase>` | phase | `isotropic` | the phase function |

use super::majorant::MajorantGrid;
use super::Medium;
use crate::scene::error::SceneResult;
use crate::scene::phase::{Phase, PhaseContext};
use crate::scene::properties::{Built, Properties};
use crate::scene::volumes::volume_param;

/// The `heterogeneous` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn PhaseContext) -> SceneResult<Built<Medium>> {
    let sigma_t = volume_param(props, cx, "sigma_t", 1.0)?;
    let albedo = volume_param(props, cx, "albedo", 0.75)?;
    let scale = read_scale(props)?;
    let (phase, sample_emitters) = read_common(props, cx)?;
    let majorant = MajorantGrid::build(&sigma_t, scale);
    let bounds = Some(sigma_t.bbox());
    Ok(Ok(Medium { homogeneous: false, sigma_t, albedo, scale, phase, sample_emitters, majorant, bounds }))
}

/// `scale`: finite and ≥ 0.
pub(super) fn read_scale(props: &Properties) -> SceneResult<f32> {
    let scale = props.float("scale", 1.0)?;
    if !(scale.is_finite() && scale >= 0.0) {
        return Err(props.err(format!("scale must be a finite number ≥ 0, got {scale}")));
    }
    Ok(scale)
}

/// What both media read besides their coefficients: the nested phase function (isotropic
/// when none), `sample_emitters`, and `has_spectral_extinction` (read, ignored).
pub(super) fn read_common(props: &Properties, cx: &mut dyn PhaseContext) -> SceneResult<(Phase, bool)> {
    let sample_emitters = props.bool("sample_emitters", true)?;
    props.bool("has_spectral_extinction", true)?;
    let mut phase = None;
    for p in props.objects() {
        if phase.is_some() {
            return Err(p.loc.err("a medium takes one <phase>"));
        }
        phase = Some(cx.build_phase(p)?);
    }
    Ok((phase.unwrap_or(Phase::Isotropic), sample_emitters))
}
