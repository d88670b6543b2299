//! `constant`: the same radiance L from every direction, met by every ray that escapes
//! (render/light/constant.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `radiance` | spectrum | 1 | L (W·m⁻²·sr⁻¹) |
//! | `to_world` | transform | | accepted (a constant sky has no orientation) |

use crate::scene::emitter::Emitter;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `constant` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Emitter> {
    props.transform("to_world")?;
    Ok(Emitter::Constant { radiance: props.emission(cx, "radiance", 1.0)? })
}
