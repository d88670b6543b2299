//! `mesh_attribute`: a per-vertex (interpolated) or per-face attribute of the hit mesh,
//! times `scale` (evaluated by the material dispatch, which knows the hit; see
//! scene/mesh_attribute.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `name` | string | required | `vertex_…` or `face_…` |
//! | `scale` | float | 1 | a factor on the value |

use super::TexturePlugin;
use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::texture::RenderTexture;

/// The `mesh_attribute` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let (name, loc) = props.opt_string("name")?.ok_or_else(|| props.loc.err("missing required parameter \"name\""))?;
    if !(name.starts_with("vertex_") || name.starts_with("face_")) {
        return Err(loc.err(format!("mesh attribute {} must start with vertex_ or face_", excerpt(&name))));
    }
    let scale = props.float("scale", 1.0)?;
    Ok(TexturePlugin::Texture(Some(RenderTexture::MeshAttribute { name, scale })))
}
