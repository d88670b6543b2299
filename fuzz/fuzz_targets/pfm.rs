//! PFM reader (`image::decode_image` on `.pfm` bytes, `image/pfm.rs`): any bytes give an
//! image of consistent shape or an error, never a panic, hang or huge allocation.
#![no_main]
use libfuzzer_sys::fuzz_target;
use montelux::image::decode_image;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(img) = decode_image(Path::new("fuzz.pfm"), data.to_vec()) {
        assert_eq!(img.data.len(), img.width * img.height * img.channels.len());
    }
});
