//! Readers of scene and mesh files, one a format.

pub mod obj;
pub mod options;
pub mod ply;
pub mod serialized;
pub mod mitsuba_xml;

pub use options::{Interrupt, LoadOptions};

use std::path::Path;

use super::error::SceneResult;
use super::scene::Scene;
use super::studio::{studio_for_mesh, MESH_EXTENSIONS};

/// Load a scene file: Mitsuba 3 XML, or a bare mesh (.obj, .ply, .serialized) placed in the
/// default studio (studio.rs). `params` override the scene's `<default>`s, as
/// `mitsuba -D name=value` does.
pub fn load_file(path: &Path, params: &[(String, String)]) -> SceneResult<Scene> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if MESH_EXTENSIONS.contains(&ext.as_str()) {
        studio_for_mesh(path, params)
    } else {
        mitsuba_xml::load_file(path, params)
    }
}
