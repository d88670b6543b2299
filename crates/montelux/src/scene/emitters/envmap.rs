//! `envmap`: a latitude-longitude environment image times `scale`, oriented by `to_world`,
//! importance-sampled by its luminance (render/light/envmap.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the image (EXR, HDR, PFM, PNG, …) |
//! | `scale` | float | 1 | a factor on the radiance |
//! | `to_world` | transform | identity | its orientation |

use crate::scene::emitter::Emitter;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `envmap` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Emitter> {
    let to_world = props.transform("to_world")?;
    let (filename, image) = cx.load_image(props, false)?;
    let scale = props.float("scale", 1.0)?;
    Ok(Emitter::Envmap { filename, image, scale, to_world: to_world.unwrap_or_default() })
}
