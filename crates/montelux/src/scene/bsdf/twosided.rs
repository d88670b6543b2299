//! `twosided`: a one-sided BSDF made two-sided. The front BSDF on the side the normal points
//! to, the back one (the same if one is given) seen from behind with wi.z and wo.z mirrored.
//! At the top of a shape's BSDF the world resolves it into a front and a back material
//! (render/world.rs); nested in a wrapper it is `Material::TwoSided` (scene/material.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | (nested) | one or two bsdfs | — | the front (and back) BSDF |

use super::nested::nested_bsdfs;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `twosided` plugin (parameters in the header): the front and back BSDFs' indices.
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<[usize; 2]> {
    let v = nested_bsdfs(props, cx, 2)?;
    Ok([v[0], *v.get(1).unwrap_or(&v[0])])
}
