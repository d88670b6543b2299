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

#[cfg(test)]
mod tests {
    use std::path::Path;

    use glam::Vec3;

    use crate::geometry::Shape;
    use crate::scene::load_string;
    use crate::scene::volumes::gridvolume::write_vol;

    fn load(dir: &Path, body: &str) -> Result<crate::scene::Scene, String> {
        load_string(&format!("<scene version=\"3.0.0\">\n{body}\n</scene>"), dir, &[]).map_err(|e| e.to_string())
    }

    #[test]
    fn sdfgrid_plugin_reads_and_refuses() {
        let dir = tempfile::tempdir().unwrap();
        let plane: Vec<f32> = (0..27).map(|i| (i / 9) as f32 - 0.9).collect(); // z − 0.9 per node row
        std::fs::write(dir.path().join("ok.vol"), write_vol([3, 3, 3], 1, [Vec3::ZERO, Vec3::ONE], &plane)).unwrap();
        std::fs::write(dir.path().join("rgb.vol"), write_vol([3, 3, 3], 3, [Vec3::ZERO, Vec3::ONE], &[0.5; 81])).unwrap();
        std::fs::write(dir.path().join("thin.vol"), write_vol([1, 3, 3], 1, [Vec3::ZERO, Vec3::ONE], &[0.5; 9])).unwrap();
        std::fs::write(dir.path().join("empty.vol"), write_vol([2, 2, 2], 1, [Vec3::ZERO, Vec3::ONE], &[1.0; 8])).unwrap();
        std::fs::write(dir.path().join("junk.vol"), b"not a volume").unwrap();
        let s = load(dir.path(), r#"<shape type="sdfgrid"><string name="filename" value="ok.vol"/><string name="normals" value="analytic"/></shape>"#).unwrap();
        let Shape::SdfGrid(g) = &s.shapes[0].shape else { panic!() };
        assert_eq!((g.res(), g.normals()), ([3, 3, 3], crate::geometry::sdfgrid::SdfNormals::Analytic));
        for (body, want) in [
            (r#"<shape type="sdfgrid"><string name="filename" value="rgb.vol"/></shape>"#, "rgb.vol"),
            (r#"<shape type="sdfgrid"><string name="filename" value="thin.vol"/></shape>"#, "at least 2 values"),
            (r#"<shape type="sdfgrid"><string name="filename" value="empty.vol"/></shape>"#, "no voxel with surface"),
            (r#"<shape type="sdfgrid"><string name="filename" value="junk.vol"/></shape>"#, "not a .vol file"),
            (r#"<shape type="sdfgrid"><string name="filename" value="missing.vol"/></shape>"#, "missing.vol"),
            (r#"<shape type="sdfgrid"/>"#, "\"filename\""),
            (r#"<shape type="sdfgrid"><string name="filename" value="ok.vol"/><string name="normals" value="flat"/></shape>"#, "normals"),
            (r#"<shape type="sdfgrid"><string name="filename" value="ok.vol"/><float name="grid" value="1"/></shape>"#, "\"grid\""),
            (r#"<shape type="sdfgrid"><string name="filename" value="ok.vol"/><float name="radius" value="1"/></shape>"#, "radius"),
            (r#"<shape type="sdfgrid"><string name="filename" value="ok.vol"/><emitter type="area"/></shape>"#, "area emitter on a sdfgrid"),
        ] {
            let e = load(dir.path(), body).unwrap_err();
            assert!(e.contains(want) && e.contains(":2"), "{body}: {e}");
        }
        let e = load(dir.path(), r#"<shape type="sdfgrid"><string name="filename" value="rgb.vol"/></shape>"#).unwrap_err();
        assert!(e.contains("3 channels") && e.contains("filename"), "{e}");
    }
}
