//! `isotropic`: the same density in every direction (Mitsuba 3's `IsotropicPhaseFunction`),
//!   p(wi → wo) = 1/(4π),
//! sampled uniformly on the sphere: z = 1 − 2u_y, φ = 2πu_x, wo = (√(1 − z²) cos φ,
//! √(1 − z²) sin φ, z) in world coordinates (Mitsuba's `square_to_uniform_sphere`).
//!
//! No parameters.

use glam::{Vec2, Vec3};

use super::Phase;
use super::PhaseContext;
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

/// 1/(4π).
#[inline]
pub fn eval() -> f32 {
    0.25 * std::f32::consts::FRAC_1_PI
}

/// A uniform direction and its density.
#[inline]
pub fn sample(u: Vec2) -> (Vec3, f32) {
    let z = 1.0 - 2.0 * u.y;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (s, c) = (std::f32::consts::TAU * u.x).sin_cos();
    (Vec3::new(r * c, r * s, z), eval())
}

/// The `isotropic` plugin (no parameters).
pub fn from_properties(_props: &Properties, _cx: &mut dyn PhaseContext) -> SceneResult<Phase> {
    Ok(Phase::Isotropic)
}
