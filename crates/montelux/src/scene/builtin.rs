//! The built-in scene: Mitsuba 3's Cornell box, shipped inside the crate as
//! `crates/montelux/scenes/cornell-box.xml` (so a published crate builds; the same file as the
//! validation scene `../shared/scenes/cornell-box/scene.xml`, a test keeps them identical) and
//! compiled into the library, so it needs no file at run time.

use std::path::Path;

use super::description::Scene;
use super::load::mitsuba_xml;

/// The Cornell box's XML, as compiled in.
pub const CORNELL_BOX_XML: &str = include_str!("../../scenes/cornell-box.xml");

impl Scene {
    /// Mitsuba 3's Cornell box: 256², path tracer with max_depth 8, 64 spp.
    pub fn cornell_box() -> Scene {
        Scene::cornell_box_with(&[]).expect("the built-in Cornell box loads")
    }

    /// The Cornell box with its `<default>`s overridden (`spp`, `res`, `max_depth`).
    pub fn cornell_box_with(params: &[(String, String)]) -> super::error::SceneResult<Scene> {
        mitsuba_xml::load_string(CORNELL_BOX_XML, Path::new("."), params)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn shipped_scene_is_the_validation_scene() {
        let Some(shared) = montelux_testdata::shared("cornell-box/scene.xml") else { return };
        let text = std::fs::read_to_string(&shared).unwrap();
        assert_eq!(text, super::CORNELL_BOX_XML, "crates/montelux/scenes/cornell-box.xml differs from {}", shared.display());
    }
}
