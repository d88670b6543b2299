//! Directional light: parallel light travelling along the unit direction d with irradiance
//! E (W/m²) on a surface facing it, a Dirac direction. From any x the only direction is
//! ω = −d and the irradiance delivered normal to ω is E, returned as the sample's
//! "radiance" with pdf 1; a receiver of normal n gets E max(0, ⟨n, −d⟩).
//!
//! Mitsuba places the sample point at distance 2r behind x (r the scene's bounding-sphere
//! radius); here the shadow ray is simply unbounded (`infinite`), which is the same for
//! every x inside that sphere. Power: the flux through the scene's disk, Φ = π r² E.

use glam::Vec3;

use super::sample::LightSample;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Unit direction of travel.
    pub direction: Vec3,
    pub irradiance: Vec3,
}

impl DirectionalLight {
    #[inline]
    pub fn sample(&self, x: Vec3) -> LightSample {
        let wi = -self.direction;
        LightSample { wi, p: x + wi, radiance: self.irradiance, pdf: 1.0, delta: true, infinite: true }
    }

    pub fn power(&self, scene_radius: f32) -> Vec3 {
        self.irradiance * (std::f32::consts::PI * scene_radius * scene_radius)
    }
}
