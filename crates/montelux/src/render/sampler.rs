//! The random numbers of one camera sample: a pure function of (seed, pixel, sample index,
//! request number), so an image never depends on the thread count or the order tiles ran in.
//!
//! | `SamplerType` | numbers | per-pixel structure |
//! |---------------|---------|---------------------|
//! | `Independent` | a counter-seeded PCG32 (`mc::rng::Pcg32::for_sample`), dimension after dimension | none: i.i.d. |
//! | `Sobol`       | Owen-scrambled, shuffled Sobol (0,2)-sequence per request (`sobol_sampler`) | every aligned 2^m block of samples is a (0,m,2)-net in each 2D request |
//!
//! Both give each sample i.i.d. uniform coordinates (unbiased estimates); Sobol's samples of
//! one pixel are negatively correlated, which lowers the variance of the pixel mean. The
//! integrators only call `next_1d` / `next_2d`, whatever the type.

use std::str::FromStr;

use glam::Vec2;

use super::sobol_sampler::SobolSampler;
use crate::mc::rng::Pcg32;

/// Which numbers camera samples draw (see the table above).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SamplerType {
    #[default]
    Independent,
    Sobol,
}

impl SamplerType {
    pub const ALL: [SamplerType; 2] = [SamplerType::Independent, SamplerType::Sobol];

    /// Canonical name (parses back with `FromStr`).
    pub fn name(&self) -> &'static str {
        match self {
            SamplerType::Independent => "independent",
            SamplerType::Sobol => "sobol",
        }
    }

    /// Ours for a scene file's `<sampler type=…>` (table in `scene::settings`).
    pub fn from_scene(kind: crate::scene::SamplerKind) -> SamplerType {
        use crate::scene::SamplerKind as K;
        match kind {
            K::Independent => SamplerType::Independent,
            K::Stratified | K::Multijitter | K::LdSampler | K::Orthogonal => SamplerType::Sobol,
        }
    }
}

impl std::fmt::Display for SamplerType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SamplerType {
    type Err = String;
    /// `independent` (`random`, `mc`) or `sobol` (`sobol-owen`, `ldsampler`, `qmc`).
    fn from_str(s: &str) -> Result<SamplerType, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "independent" | "random" | "mc" => Ok(SamplerType::Independent),
            "sobol" | "sobol-owen" | "ldsampler" | "qmc" => Ok(SamplerType::Sobol),
            _ => Err(format!("unknown sampler `{s}`; expected independent or sobol")),
        }
    }
}

pub struct Sampler {
    inner: Inner,
}

enum Inner {
    Independent(Pcg32),
    Sobol(SobolSampler),
}

impl Sampler {
    /// The independent sampler (the default type).
    #[inline]
    pub fn new(seed: u64, pixel: u64, sample: u64) -> Sampler {
        Sampler { inner: Inner::Independent(Pcg32::for_sample(seed, pixel, sample)) }
    }

    /// The independent sampler drawing from `rng` (the lane kernel's hand-over).
    #[inline]
    pub(crate) fn independent(rng: Pcg32) -> Sampler {
        Sampler { inner: Inner::Independent(rng) }
    }

    /// The generator of an independent sampler, where it stands (None for Sobol).
    #[inline]
    pub(crate) fn into_independent(self) -> Option<Pcg32> {
        match self.inner {
            Inner::Independent(rng) => Some(rng),
            Inner::Sobol(_) => None,
        }
    }

    /// The Sobol sampler `s` (the lane kernel's hand-over).
    #[inline]
    pub(crate) fn sobol(s: SobolSampler) -> Sampler {
        Sampler { inner: Inner::Sobol(s) }
    }

    /// The Sobol sampler inside, where it stands (None for independent).
    #[inline]
    pub(crate) fn into_sobol(self) -> Option<SobolSampler> {
        match self.inner {
            Inner::Sobol(s) => Some(s),
            Inner::Independent(_) => None,
        }
    }

    /// Sample `sample` of pixel `pixel` under sampler type `kind`.
    #[inline]
    pub fn with_type(kind: SamplerType, seed: u64, pixel: u64, sample: u64) -> Sampler {
        match kind {
            SamplerType::Independent => Sampler::new(seed, pixel, sample),
            SamplerType::Sobol => Sampler { inner: Inner::Sobol(SobolSampler::new(seed, pixel, sample)) },
        }
    }

    /// Sample `sample` of a pixel whose even and odd samples are used apart (the adaptive
    /// render loop's image / pilot split). Sobol draws each half as a full sequence of nets
    /// of its own (`SobolSampler::new_interleaved`; plain Sobol's even samples cover only
    /// half the pixel); independent samples are the same as `with_type`'s.
    #[inline]
    pub fn with_type_interleaved(kind: SamplerType, seed: u64, pixel: u64, sample: u64) -> Sampler {
        match kind {
            SamplerType::Independent => Sampler::new(seed, pixel, sample),
            SamplerType::Sobol => Sampler { inner: Inner::Sobol(SobolSampler::new_interleaved(seed, pixel, sample)) },
        }
    }

    /// Uniform in [0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        match &mut self.inner {
            Inner::Independent(rng) => rng.next_f32(),
            Inner::Sobol(s) => s.next_1d(),
        }
    }

    /// Uniform in [0, 1)².
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        match &mut self.inner {
            Inner::Independent(rng) => {
                let x = rng.next_f32();
                Vec2::new(x, rng.next_f32())
            }
            Inner::Sobol(s) => Vec2::from(s.next_2d()),
        }
    }
}
