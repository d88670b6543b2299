//! Mitsuba 3 XML scene loader: any valid UTF-8 text must give a scene or a `SceneError`,
//! never a panic, hang or huge allocation. The base folder is the shared `bsdf_spheres`
//! test scene (read-only), so `<include filename="fragments/…">`, meshes and textures the
//! seeds name can resolve; nothing is written. The parameters `spp=4`, `res=8` are passed when
//! the input mentions them. `MONTELUX_FUZZ_BASE` names another base
//! folder: an empty one makes every named file missing, so runs stay in the XML reader
//! itself (thousands per second instead of a few: most corpus inputs load the scene's
//! OBJ meshes). `run.sh mitsuba_xml_parse` does that.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

const BASE: &str = "/work/shared/scenes/mitsuba-tests/tests/scenes/bsdf_spheres";

fn base() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| PathBuf::from(std::env::var("MONTELUX_FUZZ_BASE").unwrap_or_else(|_| BASE.to_string())))
}

fuzz_target!(|data: &[u8]| {
    let Ok(xml) = std::str::from_utf8(data) else { return };
    // Parameters must be used (an unused one is an error before the scene is built): pass
    // only those the input mentions, so inputs without them still reach the build pass.
    let mut params = vec![("spp".to_string(), "4".to_string()), ("res".to_string(), "8".to_string())];
    params.retain(|(name, _)| xml.contains(name.as_str()));
    let _ = montelux::scene::load_string(xml, base(), &params);
});
