//! `point`: an isotropic point light of intensity I (W·sr⁻¹): irradiance I cosθ / r² at
//! distance r (render/light/point.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `position` | point | (0, 0, 0) | where (not with `to_world`) |
//! | `to_world` | transform | identity | position = to_world·(0, 0, 0) |
//! | `intensity` | spectrum | 1 | I (a plain number is the grey (v, v, v), as in Mitsuba's RGB variants) |

use glam::Vec3;

use crate::scene::emitter::Emitter;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `point` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Emitter> {
    let to_world = props.transform("to_world")?;
    let pos = props.opt_vector("position")?;
    let position = match (pos, to_world) {
        (Some(_), Some(_)) => return Err(props.loc.err("give either position or to_world, not both")),
        (Some(p), None) => p,
        (None, Some(t)) => t.point(Vec3::ZERO),
        (None, None) => Vec3::ZERO,
    };
    Ok(Emitter::Point { position, intensity: props.emission(cx, "intensity", 1.0)? })
}
