//! PLY reader (ascii and binary): any bytes give a valid mesh or an error.
#![no_main]
use libfuzzer_sys::fuzz_target;
use montelux::scene::meshes::ply::parse_ply;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = parse_ply(data, Path::new("fuzz.ply")) {
        assert!(mesh.validate().is_ok());
    }
});
