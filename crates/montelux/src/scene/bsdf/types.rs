//! Types every BSDF file shares with the material dispatch (`scene::material`), kept below
//! both so that neither imports the other: the sample a BSDF draws.

use glam::Vec3;

/// A direction drawn by a BSDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    pub wo: Vec3,
    pub pdf: f32,
    /// f·cos θo / pdf.
    pub weight: Vec3,
    /// Drawn from a Dirac lobe (pdf is then a probability, not a density).
    pub delta: bool,
    /// Relative index of refraction along the sampled direction (1 for reflection).
    pub eta: f32,
}
