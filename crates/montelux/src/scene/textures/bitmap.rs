//! `bitmap`: an image looked up at uv' = M·(u, v, 1) (evaluated by `RenderTexture::Bitmap`,
//! scene/texture.rs: nearest or bilinear, repeat / mirror / clamp; as a scalar its
//! luminance). PNG, JPEG, BMP, EXR, HDR and PFM files (`image::read_texture`).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the image (searched in the `<path>` folders and the scene's) |
//! | `filter_type` | string | `bilinear` | `nearest` or `bilinear` |
//! | `wrap_mode` | string | `repeat` | `repeat`, `mirror` or `clamp` |
//! | `raw` | boolean | false | values as stored (no sRGB decoding), as normal and bump maps need |
//! | `to_uv` | transform | identity | M, the uv map (0.x files: `uoffset`, `voffset`, `uscale`, `vscale`) |
//! | `accel` | boolean | true | accepted |
//! | `format` | string | `auto` | `auto` (or `variant`) only |

use glam::{Mat3, Mat4, Vec2, Vec3};

use super::TexturePlugin;
use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::texture::{FilterType, RenderTexture, WrapMode};

/// The `bitmap` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let raw = props.bool("raw", false)?;
    let (_, image) = cx.load_image(props, raw)?;
    let filter = match props.opt_string("filter_type")? {
        None => FilterType::Bilinear,
        Some((s, loc)) => match s.as_str() {
            "bilinear" => FilterType::Bilinear,
            "nearest" => FilterType::Nearest,
            _ => return Err(loc.err(format!("unknown filter_type {} (expected nearest or bilinear)", excerpt(&s)))),
        },
    };
    let wrap = match props.opt_string("wrap_mode")? {
        None => WrapMode::Repeat,
        Some((s, loc)) => match s.as_str() {
            "repeat" => WrapMode::Repeat,
            "mirror" => WrapMode::Mirror,
            "clamp" => WrapMode::Clamp,
            _ => return Err(loc.err(format!("unknown wrap_mode {} (expected repeat, mirror or clamp)", excerpt(&s)))),
        },
    };
    props.bool("accel", true)?;
    if let Some((f, loc)) = props.opt_string("format")? {
        if !matches!(f.as_str(), "auto" | "variant") {
            return Err(loc.err(format!("bitmap format {} is not supported (auto only)", excerpt(&f))));
        }
    }
    let to_uv = to_uv(props)?;
    Ok(TexturePlugin::Texture(Some(RenderTexture::Bitmap { image, filter, wrap, to_uv })))
}

/// The uv map M of a texture: `to_uv`, or in 0.x files `uoffset`, `voffset`, `uscale`,
/// `vscale` (M = scale · translate, as Mitsuba's upgrade writes it).
pub fn to_uv(props: &Properties) -> SceneResult<Mat3> {
    let legacy = props.legacy && ["uoffset", "voffset", "uscale", "vscale"].iter().any(|k| props.has(k));
    if legacy {
        let uo = props.float("uoffset", 0.0)?;
        let vo = props.float("voffset", 0.0)?;
        let us = props.float("uscale", 1.0)?;
        let vs = props.float("vscale", 1.0)?;
        return Ok(Mat3::from_scale(Vec2::new(us, vs)) * Mat3::from_translation(Vec2::new(uo, vo)));
    }
    Ok(props.transform("to_uv")?.map(|t| uv_matrix(&t.matrix)).unwrap_or(Mat3::IDENTITY))
}

/// The 2-D affine part of a 4×4 `to_uv` transform: rows/columns x, y and the translation.
pub fn uv_matrix(m: &Mat4) -> Mat3 {
    Mat3::from_cols(Vec3::new(m.x_axis.x, m.x_axis.y, 0.0), Vec3::new(m.y_axis.x, m.y_axis.y, 0.0), Vec3::new(m.w_axis.x, m.w_axis.y, 1.0))
}
