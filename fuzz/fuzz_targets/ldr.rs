//! 8/16-bit and RGBE readers (`image::decode_image`, `image/ldr.rs`, the `image` crate
//! decodes): the first byte picks the format — `% 4`: PNG, JPEG, BMP, Radiance HDR — and the
//! rest is the file. Any bytes give an image of consistent shape or an error, never a panic
//! (ldr.rs does not catch panics: one here is a bug to fix), hang or huge allocation.
#![no_main]
use libfuzzer_sys::fuzz_target;
use montelux::image::decode_image;
use std::path::Path;

const NAMES: [&str; 4] = ["fuzz.png", "fuzz.jpg", "fuzz.bmp", "fuzz.hdr"];

fuzz_target!(|data: &[u8]| {
    let Some((&which, file)) = data.split_first() else { return };
    let name = NAMES[(which % 4) as usize];
    if let Ok(img) = decode_image(Path::new(name), file.to_vec()) {
        assert_eq!(img.data.len(), img.width * img.height * img.channels.len());
    }
});
