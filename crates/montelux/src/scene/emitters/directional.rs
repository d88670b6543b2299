//! `directional`: parallel light of irradiance E (W·m⁻²) travelling along `direction`
//! (render/light/directional.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `direction` | vector | (0, 0, 1) | where the light travels (not with `to_world`) |
//! | `to_world` | transform | identity | direction = to_world·(0, 0, 1) |
//! | `irradiance` | spectrum | 1 | E on a surface facing the light |

use glam::Vec3;

use crate::scene::emitter::Emitter;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `directional` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Emitter> {
    let to_world = props.transform("to_world")?;
    let dir = props.opt_vector("direction")?;
    let d = match (dir, to_world) {
        (Some(_), Some(_)) => return Err(props.loc.err("give either direction or to_world, not both")),
        (Some(d), None) => d,
        (None, Some(t)) => t.vector(Vec3::Z),
        (None, None) => Vec3::Z,
    };
    let direction = d.try_normalize().ok_or_else(|| props.loc.err("the direction must be non-zero"))?;
    Ok(Emitter::Directional { direction, irradiance: props.emission(cx, "irradiance", 1.0)? })
}
