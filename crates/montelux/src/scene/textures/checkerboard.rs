//! `checkerboard`: color0 where frac(u') and frac(v') are both ≤ ½ or both above, color1
//! elsewhere, on uv' = M·(u, v, 1) (evaluated by `RenderTexture::Checkerboard`; as a scalar
//! Mitsuba's `eval_1`, see scene/texture.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `color0` | spectrum | 0.4 | (constant colours only: a textured one is not evaluated yet) |
//! | `color1` | spectrum | 0.2 | |
//! | `to_uv` | transform | identity | M (0.x files: `uoffset` …, see bitmap.rs) |

use glam::Vec3;

use super::bitmap::to_uv;
use super::TexturePlugin;
use crate::scene::color::{spectrum_to_rgb, SpectrumRole};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::RenderTexture;

/// The `checkerboard` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let color0 = props.spectrum(cx, "color0", SpectrumParam::uniform(0.4))?;
    let color1 = props.spectrum(cx, "color1", SpectrumParam::uniform(0.2))?;
    let to_uv = to_uv(props)?;
    let constant = |s: &SpectrumParam| match s {
        SpectrumParam::Value(v) => spectrum_to_rgb(v, SpectrumRole::Reflectance).ok().map(Vec3::from),
        SpectrumParam::Texture(_) => None,
    };
    let t = match (constant(&color0), constant(&color1)) {
        (Some(color0), Some(color1)) => Some(RenderTexture::Checkerboard { color0, color1, to_uv }),
        _ => None,
    };
    Ok(TexturePlugin::Texture(t))
}
