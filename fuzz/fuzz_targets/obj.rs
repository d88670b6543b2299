//! OBJ reader: any bytes (read as lossy UTF-8, as a file would be after decoding) must give
//! a valid mesh or an error, never a panic, hang or huge allocation.
#![no_main]
use libfuzzer_sys::fuzz_target;
use montelux::scene::meshes::obj::parse_obj;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(mesh) = parse_obj(&text, Path::new("fuzz.obj")) {
        assert!(mesh.validate().is_ok());
    }
});
