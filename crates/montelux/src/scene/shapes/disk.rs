//! `disk`: the unit disk at z = 0 facing +z, under `to_world` (geometry/disk.rs).
//!
//! No parameters of its own.

use crate::geometry::Disk;
use crate::geometry::{Shape, Transform};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `disk` plugin.
pub fn from_properties(_props: &Properties, _cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    Ok(Shape::Disk(Disk::new(*to_world)))
}
