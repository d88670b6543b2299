//! A film's state as read from an EXR that says it is montelux's (render/film_state.rs, what a
//! resume or merge reads): any bytes give a film state of consistent shape or an error, never
//! a panic, a hang or an allocation beyond what the bytes hold; a decoded state encodes back
//! to the same bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;
use montelux::render::film_state::TileSet;

fuzz_target!(|data: &[u8]| {
    if let Ok(set) = TileSet::decode(data) {
        assert_eq!(set.encode(), data);
    }
});
