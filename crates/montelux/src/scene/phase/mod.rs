//! Phase functions: how a medium scatters light, Mitsuba 3's `<phase>` plugins. Every one is
//! a normalised density on the sphere (∫ p dωo = 1), so a sample's weight p/pdf is 1 but for
//! mixtures. Directions are world-space unit vectors; `wi` points back along the ray
//! (Mitsuba's convention: wi = −ray.d), so forward scattering is wo = −wi.
//! (Skeleton: filled in by the phase work.)

pub mod blendphase;
pub mod hg;
pub mod isotropic;
pub mod rayleigh;

use glam::{Vec2, Vec3};

/// A phase function as the renderer evaluates it.
#[derive(Clone, Debug, PartialEq)]
pub enum Phase {
    Isotropic,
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
    pub fn eval(&self, _x: Vec3, _wi: Vec3, _wo: Vec3) -> f32 {
        0.25 * std::f32::consts::FRAC_1_PI
    }
    /// Density with which `sample` produces wo.
    pub fn pdf(&self, x: Vec3, wi: Vec3, wo: Vec3) -> f32 {
        self.eval(x, wi, wo)
    }
    /// A direction drawn from (u1, u2).
    pub fn sample(&self, _x: Vec3, _wi: Vec3, _u1: f32, u2: Vec2) -> Option<PhaseSample> {
        let wo = crate::mc::warp::uniform_sphere(u2.as_dvec2()).as_vec3();
        Some(PhaseSample { wo, weight: 1.0, pdf: 0.25 * std::f32::consts::FRAC_1_PI })
    }
}
