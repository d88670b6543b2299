//! `rawconstant`: a constant stored without any colour conversion (1 or 3 values), e.g. a
//! normal-map value (0.5, 0.5, 1) meaning "unperturbed". A `<texture>` or a `<spectrum>`.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `value` | float, vector or rgb | required | the value |

use glam::Vec3;

use super::TexturePlugin;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Prop, Properties, Value};
use crate::scene::texture::ConstantTexture;

/// The `rawconstant` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let value = match props.get("value") {
        Some(Prop { value: Value::Float(v), .. }) => Vec3::splat(*v as f32),
        Some(Prop { value: Value::Integer(v), .. }) => Vec3::splat(*v as f32),
        Some(Prop { value: Value::Vector(v), .. }) => *v,
        Some(Prop { value: Value::Rgb(c), .. }) => Vec3::from(*c),
        Some(p) => return Err(props.type_err(p, "a <float> or a <vector>")),
        None => return Err(props.loc.err("missing required parameter \"value\"")),
    };
    Ok(TexturePlugin::Texture(Some(ConstantTexture::shared(value))))
}
