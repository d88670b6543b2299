//! Mitsuba 3 XML scene loader: any valid UTF-8 text must give a scene or a `SceneError`,
//! never a panic, hang or huge allocation. The base folder is the shared `bsdf_spheres`
//! test scene (read-only), so `<include filename="fragments/…">`, meshes and textures the
//! seeds name can resolve; nothing is written.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

const BASE: &str = "/work/shared/scenes/mitsuba-tests/tests/scenes/bsdf_spheres";

fuzz_target!(|data: &[u8]| {
    let Ok(xml) = std::str::from_utf8(data) else { return };
    let params = [("spp".to_string(), "4".to_string()), ("res".to_string(), "8".to_string())];
    let _ = montelux::scene::load_string(xml, Path::new(BASE), &params);
});
