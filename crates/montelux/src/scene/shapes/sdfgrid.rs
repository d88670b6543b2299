//! `sdfgrid`: a signed-distance grid read from a one-channel Mitsuba `.vol` file (the
//! reader of `volumes/gridvolume.rs`), its nodes spanning the unit cube, placed by
//! `to_world`; intersection and normals in geometry/sdfgrid.rs. As in Mitsuba 3, the file's
//! bounding box is ignored, it has no uv, and it cannot carry an area emitter (its surface
//! area is 0 and it samples no positions: the reader refuses one).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the `.vol` file (1 channel, at least 2 values per axis) |
//! | `normals` | string | `smooth` | shading normals: `smooth` (Hansson-Söderlund et al. 2022, continuous across voxels) or `analytic` (the interpolant's gradient) |
//! | `grid` | tensor | — | Mitsuba's Python-only alternative to `filename`: refused (no tensors in XML) |
//!
//! `to_world` (every shape's) may be any invertible affine map; Mitsuba warns on rotations
//! but intersects them exactly too (through the instance that holds it).

use std::sync::Arc;

use crate::geometry::sdfgrid::{SdfGrid, SdfNormals};
use crate::geometry::{Shape, Transform};
use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::volumes::gridvolume::load_vol;

/// The `sdfgrid` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    if let Some(p) = props.get("grid") {
        return Err(p.loc.err("sdfgrid: \"grid\" is a tensor that Mitsuba takes only from Python; give the values in a .vol file with \"filename\""));
    }
    let normals = match props.opt_string("normals")? {
        None => SdfNormals::Smooth,
        Some((s, loc)) => match s.as_str() {
            "smooth" => SdfNormals::Smooth,
            "analytic" => SdfNormals::Analytic,
            other => return Err(loc.err(format!("invalid normals mode {}: must be one of \"analytic\" or \"smooth\"", excerpt(other)))),
        },
    };
    if !props.has("filename") {
        return Err(props.err("sdfgrid: missing required parameter \"filename\" (the SDF values, a .vol file)"));
    }
    let (path, name) = cx.resolve_file(props, "filename")?;
    let file_loc = props.get("filename").map(|p| p.loc.clone()).unwrap_or_else(|| props.loc.clone());
    let fail = |msg: String| file_loc.err(format!("sdfgrid filename {} ({}): {msg}", excerpt(&name), path.display()));
    let vol = load_vol(&path, cx.interrupt()).map_err(|e| if e.is_interrupted() { e.in_file(&path) } else { fail(e.message) })?;
    if vol.channels != 1 {
        return Err(fail(format!("the grid has {} channels, expected 1", vol.channels)));
    }
    let grid = SdfGrid::new(vol.res, vol.data, *to_world, normals).map_err(fail)?;
    Ok(Shape::SdfGrid(Arc::new(grid)))
}
