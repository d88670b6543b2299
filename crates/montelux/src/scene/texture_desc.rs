//! Textures: functions of the surface point (its uv, or a mesh attribute) giving a spectrum
//! or a scalar. uv is mapped by `to_uv` (a 2-D affine map in homogeneous 3×3 form,
//! (u', v', 1)ᵀ = M (u, v, 1)ᵀ) before lookup.

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat3, Vec3};

use super::spectrum::SpectrumParam;
use crate::image::Image;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterType {
    Nearest,
    Bilinear,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrapMode {
    Repeat,
    Mirror,
    Clamp,
}

#[derive(Clone, Debug)]
pub enum Texture {
    /// An image looked up at M·uv. `raw`: values used as stored (no colour handling), as
    /// bump and normal maps need.
    Bitmap { filename: PathBuf, image: Arc<Image>, filter: FilterType, wrap: WrapMode, raw: bool, to_uv: Mat3 },
    /// color0 where ⌊u'·2⌋ + ⌊v'·2⌋ is even on the unit square tiled (Mitsuba: u' mod 1 and
    /// v' mod 1 both < ½ or both ≥ ½ → color0), color1 elsewhere.
    Checkerboard { color0: SpectrumParam, color1: SpectrumParam, to_uv: Mat3 },
    /// A per-vertex or per-face attribute of the mesh (`vertex_*` / `face_*`), times `scale`.
    MeshAttribute { name: String, scale: f32 },
    /// A constant stored without any colour conversion (1 or 3 values), e.g. a normal map
    /// value (0.5, 0.5, 1) meaning "unperturbed".
    RawConstant { value: Vec3, channels: u8 },
}

impl Texture {
    pub fn kind(&self) -> &'static str {
        match self {
            Texture::Bitmap { .. } => "bitmap",
            Texture::Checkerboard { .. } => "checkerboard",
            Texture::MeshAttribute { .. } => "mesh_attribute",
            Texture::RawConstant { .. } => "rawconstant",
        }
    }
}
