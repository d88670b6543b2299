//! A scene's fingerprint: a 64-bit hash (FNV-1a) of what made it — its XML text, the
//! parameters it was loaded with, and the bytes of every further file the load read
//! (includes, meshes, images, spectra). Two renders may be merged, or one resumed, only if
//! their scenes' fingerprints agree (render/record.rs): the same files with the same
//! parameters make the same scene, wherever they lie.

use std::path::Path;

use super::description::Scene;

const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0100_0000_01b3;

fn fnv(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(PRIME);
    }
    h
}

/// The hash of a scene's text and parameters (each length-prefixed, so no two lists of
/// strings run together alike).
pub fn of_text(text: &str, params: &[(String, String)]) -> u64 {
    let mut h = fnv(OFFSET, &(text.len() as u64).to_le_bytes());
    h = fnv(h, text.as_bytes());
    for (k, v) in params {
        for s in [k, v] {
            h = fnv(h, &(s.len() as u64).to_le_bytes());
            h = fnv(h, s.as_bytes());
        }
    }
    h
}

impl Scene {
    /// The fingerprint (module header); reading a file that is gone since the load is an
    /// error naming it.
    pub fn fingerprint(&self) -> Result<u64, String> {
        let mut h = self.origin;
        // the scene file's own text is in `origin`; the others are hashed as they are now
        let skip = usize::from(self.source.is_some() && self.files.first() == self.source.as_ref());
        for f in self.files.iter().skip(skip) {
            let bytes = crate::input::read_bounded(Path::new(f), u64::MAX).map_err(|e| format!("{}: {e}", f.display()))?;
            h = fnv(h, &(bytes.len() as u64).to_le_bytes());
            h = fnv(h, &bytes);
        }
        Ok(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprints_tell_texts_and_parameters_apart() {
        let p = |k: &str, v: &str| vec![(k.to_string(), v.to_string())];
        assert_eq!(of_text("<scene/>", &p("spp", "4")), of_text("<scene/>", &p("spp", "4")));
        assert_ne!(of_text("<scene/>", &p("spp", "4")), of_text("<scene/>", &p("spp", "8")));
        assert_ne!(of_text("<scene/>", &p("ab", "c")), of_text("<scene/>", &p("a", "bc")));
        assert_ne!(of_text("<scene/>", &[]), of_text("<scene />", &[]));
        let a = Scene::cornell_box_with(&[]).unwrap();
        let b = Scene::cornell_box_with(&p("res", "64")).unwrap();
        assert_eq!(a.fingerprint().unwrap(), Scene::cornell_box_with(&[]).unwrap().fingerprint().unwrap());
        assert_ne!(a.fingerprint().unwrap(), b.fingerprint().unwrap());
    }
}
