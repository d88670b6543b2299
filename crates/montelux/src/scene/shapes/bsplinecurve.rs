//! `bsplinecurve`: Mitsuba 3's cubic B-spline curves (geometry/bsplinecurve.rs: the circle of
//! radius r(u) swept along a uniform cubic B-spline c(u) normal to its tangent, as Embree's
//! round B-spline curves; open tubes without end caps, back faces culled).
//!
//! The file is the one `linearcurve` reads (`x y z radius` a line, a blank line between
//! curves; same reader and the same errors, naming the file and the line), with at least four
//! control points a curve: n points make n − 3 segments. Positions are moved by `to_world`;
//! the radii are not (Mitsuba: "the control points' radii are invariant to this
//! transformation").
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the curve file |
//! | `silhouette_sampling_weight` | float | 1 | read and unused: it weighs the shape in Mitsuba's projective-sampling (differentiable) integrators, never in a forward render |
//!
//! A curve cannot carry an area emitter or a sensor (Mitsuba has no point sampling on curves).

use crate::geometry::{BSplineCurve, Shape, Transform};
use crate::scene::error::{SceneError, SceneResult};
use crate::scene::properties::{BuildContext, Properties};

use super::linearcurve::read_curves;

/// The `bsplinecurve` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let (path, _) = cx.resolve_file(props, "filename")?;
    let _ = props.float("silhouette_sampling_weight", 1.0)?;
    let (points, curves) = read_curves(&path, to_world, 4, "B-spline")?;
    BSplineCurve::new(points, &curves).map(Shape::BSplineCurve).map_err(|m| SceneError::new(m).in_file(&path))
}
