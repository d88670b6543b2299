//! `isotropic`: the same density in every direction (Mitsuba 3's `IsotropicPhaseFunction`),
//!   p(wi → wo) = 1/(4π),
//! sampled uniformly on the sphere (cos θ = 1 − 2u₁, φ = 2πu₂, in world coordinates, as
//! Mitsuba's `square_to_uniform_sphere`).
//!
//! No parameters.

use glam::{Vec2, Vec3};

use super::Phase;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// 1/(4π).
#[inline]
pub fn eval() -> f32 {
    0.25 * std::f32::consts::FRAC_1_PI
}

/// A uniform direction and its density.
#[inline]
pub fn sample(u: Vec2) -> (Vec3, f32) {
    (crate::mc::warp::uniform_sphere(u.as_dvec2()).as_vec3(), eval())
}

/// The `isotropic` plugin (no parameters).
pub fn from_properties(_props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<Phase> {
    Ok(Phase::Isotropic)
}
