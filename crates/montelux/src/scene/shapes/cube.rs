//! `cube`: the cube [−1, 1]³, facing outwards, under `to_world` (two triangles a face).
//!
//! No parameters of its own.

use crate::geometry::{Shape, Transform, TriangleMesh};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `cube` plugin.
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let mut m = TriangleMesh::cube();
    m.transform(to_world);
    Shape::mesh(m).map_err(|m| props.loc.err(m))
}
