//! OpenEXR reader (`image::decode_image` on `.exr` bytes; the `exr` crate decodes): any bytes
//! give an image of consistent shape or an error, never a panic of ours, a hang or a huge
//! allocation. montelux turns a panic inside the `exr` crate into an error (`catch_unwind`
//! in `image/exr.rs`); libFuzzer's panic hook would abort on it first, so panics located in
//! that crate's sources are let through to montelux's handler, every other one aborts.
#![no_main]
use libfuzzer_sys::fuzz_target;
use montelux::image::decode_image;
use std::path::Path;
use std::sync::Once;

fn let_exr_panics_unwind() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let fuzzer_hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let in_exr = info.location().is_some_and(|l| l.file().contains("/exr-"));
            if !in_exr {
                fuzzer_hook(info);
            }
        }));
    });
}

fuzz_target!(|data: &[u8]| {
    let_exr_panics_unwind();
    if let Ok(img) = decode_image(Path::new("fuzz.exr"), data.to_vec()) {
        assert_eq!(img.data.len(), img.width * img.height * img.channels.len());
    }
});
