//! `ellipsoidsmesh`: the ellipsoids of `ellipsoids.rs` (same file format, same parameters)
//! as triangle shells (geometry/ellipsoid.rs): each ellipsoid's template shell, scaled so
//! that its vertices and face centres lie outside the unit sphere, placed by its centre,
//! rotation and scales times the extent, as Mitsuba 3 builds them. Triangles are hit only
//! from the front (Mitsuba's back-face cull), shade flat (no vertex normals) and report
//! uv = (b₁, b₂); a hit's primitive index is its ellipsoid's.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename`, `scale_factor`, `extent`, `extent_adaptive_clamping` | | | as `ellipsoids` |
//! | `shell` | string | `ico_sphere` | `ico_sphere` (or `default`: 20 triangles) or `box` (12); `uv_sphere` and a nested mesh are refused |
//!
//! No area emitter (refused by the reader): the shells are not sampled by area here.

use crate::geometry::ellipsoid::ShellKind;
use crate::geometry::{Shape, Transform};
use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

use super::ellipsoids::{build, load};

/// The `ellipsoidsmesh` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let kind = match props.opt_string("shell")? {
        None => ShellKind::IcoSphere,
        Some((s, loc)) => match s.as_str() {
            "default" | "ico_sphere" => ShellKind::IcoSphere,
            "box" => ShellKind::Box,
            "uv_sphere" => return Err(loc.err("ellipsoidsmesh: shell \"uv_sphere\" is not supported yet (use \"ico_sphere\" or \"box\")")),
            other => {
                return Err(loc.err(format!(
                    "ellipsoidsmesh: shell type {} is not supported: one of \"default\", \"box\", \"ico_sphere\", \"uv_sphere\"",
                    excerpt(other)
                )))
            }
        },
    };
    let items = load(props, cx, to_world, "ellipsoidsmesh")?;
    build(props, items, kind, "ellipsoidsmesh")
}
