//! `spot`: a cone along +z of `to_world`, full intensity within `beam_width`, falling off
//! smoothly to zero at `cutoff_angle` (render/light/spot.rs), optionally projecting a texture.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `to_world` | transform | identity | position and orientation |
//! | `intensity` | spectrum | 1 | I (W·sr⁻¹) on the axis |
//! | `cutoff_angle` | float | 20 | degrees, in (0, 180] |
//! | `beam_width` | float | ¾ `cutoff_angle` | degrees |
//! | `texture` | texture | | projected over the cone |

use crate::scene::emitter::Emitter;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `spot` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Emitter> {
    let to_world = props.transform("to_world")?;
    let intensity = props.emission(cx, "intensity", 1.0)?;
    let cutoff_angle = props.float("cutoff_angle", 20.0)?;
    let beam_width = props.float("beam_width", cutoff_angle * 0.75)?;
    if !(cutoff_angle > 0.0 && cutoff_angle <= 180.0 && beam_width > 0.0) {
        return Err(props.loc.err(format!("spot angles must be positive (cutoff_angle {cutoff_angle}, beam_width {beam_width})")));
    }
    let texture = match props.get("texture") {
        Some(p) => Some(props.texture_of(cx, p)?),
        None => None,
    };
    Ok(Emitter::Spot { to_world: to_world.unwrap_or_default(), intensity, cutoff_angle, beam_width, texture })
}
