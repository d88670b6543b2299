//! Opening a scene file of any kind montelux reads: Mitsuba 3 XML (load/mitsuba_xml.rs), or
//! a bare mesh (.obj, .ply, .serialized) placed in the default studio (studio.rs), chosen by
//! the file's extension.

use std::path::Path;

use super::description::Scene;
use super::error::SceneResult;
use super::load::{mitsuba_xml, LoadOptions};
use super::studio::{studio_for_mesh_with, MESH_EXTENSIONS};

/// Load a scene file. `params` override the scene's `<default>`s, as `mitsuba -D
/// name=value` does; one the scene does not use is an error.
pub fn load_file(path: &Path, params: &[(String, String)]) -> SceneResult<Scene> {
    load_file_with(path, &LoadOptions::new(params))
}

/// [`load_file`] with an interrupt check (`options.interrupt`, see load_options.rs).
pub fn load_file_with(path: &Path, options: &LoadOptions) -> SceneResult<Scene> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if MESH_EXTENSIONS.contains(&ext.as_str()) {
        studio_for_mesh_with(path, options)
    } else {
        mitsuba_xml::load_file_with(path, options)
    }
}
