//! `rayleigh`: scattering by particles much smaller than the wavelength (Mitsuba 3's
//! `RayleighPhaseFunction`, unpolarised), with μ = cos θ:
//!   p(wi → wo) = 3/(16π) (1 + μ²),
//! symmetric, so the sign convention of μ does not matter. Sampling inverts the CDF
//! (3μ + μ³ + 4)/8 = u₁ by Cardano's formula: with z = 2(2u₁ − 1),
//!   μ = ∛(z + √(z² + 1)) + ∛(z − √(z² + 1)),
//! φ = 2πu₂ (local (sin θ cos φ, sin θ sin φ, μ) in the frame of wi, as Mitsuba).
//!
//! No parameters.

use glam::{Vec2, Vec3};

use super::PhaseContext;
use super::{around, Phase};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

/// p at cos θ = `mu` (either sign).
#[inline]
pub fn eval(mu: f32) -> f32 {
    3.0 / 16.0 * std::f32::consts::FRAC_1_PI * (1.0 + mu * mu)
}

/// μ from u₁.
#[inline]
pub fn sample_mu(u1: f32) -> f32 {
    let z = 2.0 * (2.0 * u1 - 1.0);
    let t = (z * z + 1.0).sqrt();
    ((z + t).cbrt() + (z - t).cbrt()).clamp(-1.0, 1.0)
}

/// A direction and its density.
#[inline]
pub fn sample(wi: Vec3, u: Vec2) -> (Vec3, f32) {
    let mu = sample_mu(u.x);
    (around(wi, mu, u.y), eval(mu))
}

/// The `rayleigh` plugin (no parameters).
pub fn from_properties(_props: &Properties, _cx: &mut dyn PhaseContext) -> SceneResult<Phase> {
    Ok(Phase::Rayleigh)
}
