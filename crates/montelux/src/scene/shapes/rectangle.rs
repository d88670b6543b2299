//! `rectangle`: the square [−1, 1]² at z = 0, facing +z, under `to_world` (two triangles a face).
//!
//! No parameters of its own.

use crate::geometry::{Shape, Transform, TriangleMesh};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `rectangle` plugin.
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let mut m = TriangleMesh::rectangle();
    m.transform(to_world);
    Shape::mesh(m).map_err(|m| props.loc.err(m))
}
