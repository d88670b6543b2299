//! `bsplinecurve`: refused. Mitsuba 3's cubic B-spline curves (a sphere swept along a uniform
//! cubic B-spline with varying radius, Embree's round B-spline curves) need a curve
//! intersector (subdivision of each segment into bounded pieces plus Newton refinement) that
//! montelux does not have yet; a scene using one is refused at load, naming the element,
//! rather than rendered wrong. Its file format is the one `linearcurve` reads (at least four
//! control points a curve); `linearcurve` (round linear segments) is supported.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the curve file (not read: the plugin is refused) |

use crate::geometry::{Shape, Transform};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `bsplinecurve` plugin: always an error naming the element.
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, _to_world: &Transform) -> SceneResult<Shape> {
    Err(props.err(
        "<shape type=\"bsplinecurve\"> is not supported yet (no B-spline curve intersector); \
         `linearcurve` with the same control points renders round linear segments instead",
    ))
}
