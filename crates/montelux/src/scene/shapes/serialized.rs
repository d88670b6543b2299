//! `serialized`: one mesh of a Mitsuba 0.x `.serialized` file (zlib-compressed records;
//! scene/meshes/serialized.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the file |
//! | `shape_index` | integer | 0 | which mesh of the file |
//! | `face_normals` | boolean | false | shade flat (ignore the file's normals) |

use crate::geometry::{Shape, Transform};
use crate::scene::error::SceneResult;
use crate::scene::meshes::serialized::read_serialized_with;
use crate::scene::properties::{BuildContext, Properties};

/// The `serialized` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let (path, _) = cx.resolve_file(props, "filename")?;
    let face_normals = props.bool("face_normals", false)?;
    let index = props.int("shape_index", 0)?;
    let index = usize::try_from(index).map_err(|_| props.err(format!("shape_index must be ≥ 0, got {index}")))?;
    let mesh = read_serialized_with(&path, index, cx.interrupt());
    super::mesh::finish(props, mesh, &path, to_world, false, face_normals)
}
