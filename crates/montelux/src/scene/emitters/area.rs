//! `area`: uniform emission L from the front side of the shape it is nested in (its
//! normals' side; `flip_normals` turns it), render/light/area.rs.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `radiance` | spectrum or texture | 1 | L (W·m⁻²·sr⁻¹) |

use crate::scene::emitter::Emitter;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `area` plugin (parameters in the header); the reader attaches it to its shape
/// (`shape` is set there).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Emitter> {
    Ok(Emitter::Area { radiance: props.emission(cx, "radiance", 1.0)?, shape: usize::MAX })
}
