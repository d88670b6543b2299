//! `obj`: a Wavefront OBJ mesh (scene/meshes/obj.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the file |
//! | `face_normals` | boolean | false | shade flat (ignore the file's normals) |
//! | `flip_tex_coords` | boolean | true | v ↦ 1 − v |

use crate::geometry::{Shape, Transform};
use crate::scene::error::SceneResult;
use crate::scene::meshes::obj::read_obj_with;
use crate::scene::properties::{BuildContext, Properties};

/// The `obj` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let (path, _) = cx.resolve_file(props, "filename")?;
    let face_normals = props.bool("face_normals", false)?;
    let mesh = read_obj_with(&path, cx.interrupt());
    let flip_uv = props.bool("flip_tex_coords", true)?;
    super::mesh::finish(props, mesh, &path, to_world, flip_uv, face_normals)
}
