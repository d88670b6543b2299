//! `cylinder`: the open cylinder from `p0` to `p1` of `radius`, under `to_world`
//! (geometry/cylinder.rs).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `p0`, `p1` | point | (0, 0, 0), (0, 0, 1) | the axis' ends |
//! | `radius` | float | 1 | |

use glam::Vec3;

use crate::geometry::Cylinder;
use crate::geometry::{Shape, Transform};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `cylinder` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let p0 = props.opt_vector("p0")?.unwrap_or(Vec3::ZERO);
    let p1 = props.opt_vector("p1")?.unwrap_or(Vec3::Z);
    let radius = props.float("radius", 1.0)?;
    let c = Cylinder::new(p0, p1, radius).map_err(|m| props.loc.err(m))?;
    Ok(Shape::Cylinder(Cylinder::from_transform(to_world.compose(&c.to_world))))
}
