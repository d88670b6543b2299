//! `orthographic`: parallel rays along +z of `to_world`, which maps the [−1, 1]² square (x,
//! y; y scaled by 1/aspect) at z ∈ [near, far] to world space (evaluated by
//! `render::camera::CameraModel`).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `to_world` | transform | identity | camera to world |
//! | `near_clip`, `far_clip` | float | 0.01, 10⁴ | the clip planes |
//! | `shutter_open`, `shutter_close` | float | | accepted |

use super::clip_planes;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::sensor::{Camera, Film, Orthographic};

/// The `orthographic` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, _film: &Film) -> SceneResult<Camera> {
    let to_world = props.transform("to_world")?.unwrap_or_default();
    let (near_clip, far_clip) = clip_planes(props)?;
    Ok(Camera::Orthographic(Orthographic { to_world, near_clip, far_clip }))
}
