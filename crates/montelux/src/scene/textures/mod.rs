//! The texture plugins, one file each (parameter table in the header, `from_properties`,
//! and the math of its [`Texture`](super::texture::Texture)). A texture plugin gives a
//! [`TexturePlugin`]: a texture, or a constant spectrum (the `<spectrum type=…>` plugins,
//! scene/spectra.rs, are textures in Mitsuba too).

pub mod bitmap;
pub mod checkerboard;
pub mod mesh_attribute;
pub mod rawconstant;

use super::spectrum::Spectrum;
use super::texture::RenderTexture;

/// What a texture plugin builds.
#[derive(Clone, Debug)]
pub enum TexturePlugin {
    /// A constant spectrum (not stored as a texture).
    Constant(Spectrum),
    /// A texture; None: a kind the renderer cannot evaluate yet (an error where it is used).
    Texture(Option<RenderTexture>),
}
