//! `mesh_attribute`: a per-vertex (interpolated) or per-face attribute of the hit mesh,
//! times `scale`, evaluated at the hit (scene/mesh_attribute.rs reads the mesh's
//! attribute); uv alone gives 0. As one value: the luminance of the attribute.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `name` | string | required | `vertex_…` or `face_…` |
//! | `scale` | float | 1 | a factor on the value |

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::TexturePlugin;
use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::mesh_attribute::eval_attribute;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::texture::{luminance_or_grey, SurfaceContext, Texture};

/// The attribute `name` of the hit mesh, times `scale`.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshAttribute {
    pub name: String,
    pub scale: f32,
}

impl Texture for MeshAttribute {
    /// Needs the hit mesh: see `at` (uv alone cannot say).
    fn eval(&self, _uv: Vec2) -> Vec3 {
        Vec3::ZERO
    }
    #[inline]
    fn at(&self, ctx: &SurfaceContext) -> Vec3 {
        let v = ctx.mesh.and_then(|m| m.attribute_index(&self.name).map(|k| eval_attribute(m, k, ctx.prim, ctx.bary)));
        v.unwrap_or(Vec3::ZERO) * self.scale
    }
    #[inline]
    fn at_1(&self, ctx: &SurfaceContext) -> f32 {
        luminance_or_grey(self.at(ctx))
    }
    /// Never asked for: mesh attributes are allowed only where no mean is needed (diffuse
    /// reflectance, blend weight, mask opacity; `properties::usable`).
    fn average(&self) -> Vec3 {
        Vec3::splat(0.5 * self.scale)
    }
    fn needs_mesh(&self) -> bool {
        true
    }
}

/// The `mesh_attribute` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let (name, loc) = props.opt_string("name")?.ok_or_else(|| props.loc.err("missing required parameter \"name\""))?;
    if !(name.starts_with("vertex_") || name.starts_with("face_")) {
        return Err(loc.err(format!("mesh attribute {} must start with vertex_ or face_", excerpt(&name))));
    }
    let scale = props.float("scale", 1.0)?;
    Ok(TexturePlugin::Texture(Some(Arc::new(MeshAttribute { name, scale }))))
}
