//! Point light of intensity I (W/sr) at position q: a Dirac position. From x, the only
//! direction is ω = (q − x)/|q − x| and the irradiance delivered (normal to ω) is
//! E = I / |q − x|², returned as the sample's "radiance" with pdf 1. Power Φ = 4π I.

use glam::Vec3;

use super::sample::LightSample;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    pub position: Vec3,
    pub intensity: Vec3,
}

impl PointLight {
    #[inline]
    pub fn sample(&self, x: Vec3) -> Option<LightSample> {
        let d = self.position - x;
        let r2 = d.length_squared();
        if r2.is_nan() || r2 <= 0.0 {
            return None;
        }
        Some(LightSample { wi: d / r2.sqrt(), p: self.position, radiance: self.intensity / r2, pdf: 1.0, delta: true, infinite: false })
    }

    pub fn power(&self) -> Vec3 {
        self.intensity * (4.0 * std::f32::consts::PI)
    }
}
