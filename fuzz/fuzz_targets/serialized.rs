//! `.serialized` reader. The first byte picks the mode and the shape index:
//! - even: the rest is a whole file, parsed for shape (byte >> 1) % 4;
//! - odd: the rest is a mesh's *inflated* stream (flags, name, counts, arrays), wrapped
//!   here in a valid header, zlib stream and table, so the fuzzer reaches the decoder's
//!   checks without having to forge Adler-32 checksums. Byte bit 1 picks version 3 or 4.
#![no_main]
use flate2::{write::ZlibEncoder, Compression};
use libfuzzer_sys::fuzz_target;
use montelux::scene::meshes::serialized::parse_serialized;
use std::io::Write;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else { return };
    let (bytes, index) = if mode & 1 == 0 {
        (rest.to_vec(), ((mode >> 1) % 4) as usize)
    } else {
        let version: u16 = if mode & 2 == 0 { 4 } else { 3 };
        let mut file = vec![0x1c, 0x04];
        file.extend_from_slice(&version.to_le_bytes());
        let mut enc = ZlibEncoder::new(Vec::new(), Compression::fast());
        enc.write_all(rest).unwrap();
        file.extend(enc.finish().unwrap());
        if version == 4 {
            file.extend_from_slice(&0u64.to_le_bytes());
        } else {
            file.extend_from_slice(&0u32.to_le_bytes());
        }
        file.extend_from_slice(&1u32.to_le_bytes());
        (file, 0)
    };
    if let Ok(mesh) = parse_serialized(&bytes, index, Path::new("fuzz.serialized")) {
        assert!(mesh.validate().is_ok());
    }
});
