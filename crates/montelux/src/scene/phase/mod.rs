//! Phase functions: how a medium scatters light, Mitsuba 3's `<phase>` plugins. Every one is
//! a normalised density on the sphere (∫ p dωo = 1), so a sample's weight p/pdf is 1 (a
//! mixture's too: eval and pdf are the same mixture). Directions are world-space unit
//! vectors; `wi` points back along the ray (Mitsuba's convention: wi = −ray.d), so forward
//! scattering is wo = −wi, and the scattering angle θ has cos θ = −wi·wo.
//!
//! Each plugin file holds its formula, its sampler and its parameter table: `isotropic`,
//! `hg` (Henyey–Greenstein), `rayleigh`, `blendphase` (a mixture whose weight is a volume),
//! `tabphase` (tabulated in cos θ). Samplers work in the frame of wi (Mitsuba's
//! `Frame3f(mi.wi)`, the same branchless basis as `geometry::Frame`), so a direction drawn from
//! the same (u1, u2) is Mitsuba's. Mitsuba's `sggx` is not supported (a 6-channel volume).

pub mod blendphase;
pub mod hg;
pub mod isotropic;
pub mod rayleigh;
pub mod tabphase;

#[cfg(test)]
mod tests;

use std::sync::Arc;

use glam::{Vec2, Vec3};

use self::blendphase::BlendPhase;
use self::tabphase::TabPhase;
use crate::geometry::frame::Frame;
use crate::scene::error::SceneResult;
use crate::scene::properties::Prop;
use crate::scene::volumes::VolumeContext;

/// What building a phase function (or a medium, which holds one) asks of the scene besides
/// volumes: the `<phase>` a property designates (implemented by the scene reader).
pub trait PhaseContext: VolumeContext {
    /// Build (or find, if built before) the `<phase>` `via` designates.
    fn build_phase(&mut self, via: &Prop) -> SceneResult<Phase>;
}

/// A phase function as the renderer evaluates it.
#[derive(Clone, Debug, PartialEq)]
pub enum Phase {
    /// 1/(4π) (isotropic.rs).
    Isotropic,
    /// Henyey–Greenstein with mean cosine g ∈ (−1, 1) (hg.rs).
    Hg { g: f32 },
    /// Rayleigh, 3/(16π)(1 + cos²θ) (rayleigh.rs).
    Rayleigh,
    /// A mixture of two phase functions (blendphase.rs).
    Blend(Box<BlendPhase>),
    /// Tabulated in cos θ (tabphase.rs).
    Tabulated(Arc<TabPhase>),
}

/// A sampled direction: wo, its weight p/pdf, and the density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseSample {
    pub wo: Vec3,
    pub weight: f32,
    pub pdf: f32,
}

impl Phase {
    /// p(wi → wo) at point x (x: for volume-valued parameters).
    #[inline]
    pub fn eval(&self, x: Vec3, wi: Vec3, wo: Vec3) -> f32 {
        match self {
            Phase::Isotropic => isotropic::eval(),
            Phase::Hg { g } => hg::eval(*g, wi.dot(wo)),
            Phase::Rayleigh => rayleigh::eval(wi.dot(wo)),
            Phase::Blend(b) => b.eval(x, wi, wo),
            Phase::Tabulated(t) => t.eval(-wi.dot(wo)),
        }
    }
    /// Density (solid angle) with which `sample` produces wo.
    #[inline]
    pub fn pdf(&self, x: Vec3, wi: Vec3, wo: Vec3) -> f32 {
        match self {
            Phase::Blend(b) => b.pdf(x, wi, wo),
            _ => self.eval(x, wi, wo),
        }
    }
    /// A direction drawn from (u1, u2) ∈ [0, 1)³ (u1: the mixture's choice); None when wi
    /// is not a finite direction.
    #[inline]
    pub fn sample(&self, x: Vec3, wi: Vec3, u1: f32, u2: Vec2) -> Option<PhaseSample> {
        if !wi.is_finite() {
            return None;
        }
        let (wo, pdf) = match self {
            Phase::Isotropic => isotropic::sample(u2),
            Phase::Hg { g } => hg::sample(*g, wi, u2),
            Phase::Rayleigh => rayleigh::sample(wi, u2),
            Phase::Blend(b) => return b.sample(x, wi, u1, u2),
            Phase::Tabulated(t) => t.sample(wi, u2),
        };
        (pdf > 0.0 && pdf.is_finite()).then_some(PhaseSample { wo, weight: 1.0, pdf })
    }
}

/// The world direction of local (sin θ cos φ, sin θ sin φ, z) in the frame of wi, for
/// z = cos θ and φ = 2π·u.
#[inline]
pub(crate) fn around(wi: Vec3, z: f32, u: f32) -> Vec3 {
    let z = z.clamp(-1.0, 1.0);
    let sin = (1.0 - z * z).max(0.0).sqrt();
    let (s, c) = (std::f32::consts::TAU * u).sin_cos();
    Frame::from_normal(wi).to_world(Vec3::new(sin * c, sin * s, z))
}
