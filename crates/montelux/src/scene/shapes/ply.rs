//! `ply`: a PLY mesh, ASCII or binary (scene/meshes/ply.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the file |
//! | `face_normals` | boolean | false | shade flat (ignore the file's normals) |
//! | `flip_tex_coords` | boolean | false | v ↦ 1 − v |

use crate::geometry::{Shape, Transform};
use crate::scene::error::SceneResult;
use crate::scene::meshes::ply::read_ply_with;
use crate::scene::properties::{BuildContext, Properties};

/// The `ply` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let (path, _) = cx.resolve_file(props, "filename")?;
    let face_normals = props.bool("face_normals", false)?;
    let mesh = read_ply_with(&path, cx.interrupt());
    let flip_uv = props.bool("flip_tex_coords", false)?;
    super::mesh::finish(props, mesh, &path, to_world, flip_uv, face_normals)
}
