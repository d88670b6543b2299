//! Constant environment: the same radiance L from every direction, L(x ← ω) = L. Sampled
//! uniformly on the sphere: ω = uniform_sphere(u), p(ω) = 1/4π. Power through the scene's
//! bounding sphere of radius r: Φ = π r² ∫ L dω = 4π² r² L.

use glam::{Vec2, Vec3};

use super::sample::LightSample;
use crate::mc::warp;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantLight {
    pub radiance: Vec3,
}

const INV_FOUR_PI: f32 = 0.25 * std::f32::consts::FRAC_1_PI;

impl ConstantLight {
    #[inline]
    pub fn sample(&self, x: Vec3, u: Vec2) -> LightSample {
        let wi = warp::uniform_sphere(u.as_dvec2()).as_vec3();
        LightSample { wi, p: x + wi, radiance: self.radiance, pdf: INV_FOUR_PI, delta: false, infinite: true }
    }

    #[inline]
    pub fn pdf_direction(&self, _d: Vec3) -> f32 {
        INV_FOUR_PI
    }

    pub fn power(&self, scene_radius: f32) -> Vec3 {
        let pi = std::f32::consts::PI;
        self.radiance * (4.0 * pi * pi * scene_radius * scene_radius)
    }
}
