//! `point`: an isotropic point light of intensity I (W·sr⁻¹) at position q, a Dirac
//! position. From x, the only direction is ω = (q − x)/|q − x| and the irradiance delivered
//! (normal to ω) is E = I / |q − x|², returned as the sample's "radiance" with pdf 1.
//! Power Φ = 4π I.
//!
//! Ray sampling (particle tracing; Mitsuba's `point::sample_ray`): from q, ω uniform on the
//! sphere (density 1/4π), weight = I / (1/4π) = 4π I.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `position` | point | (0, 0, 0) | where (not with `to_world`) |
//! | `to_world` | transform | identity | position = to_world·(0, 0, 0) |
//! | `intensity` | spectrum | 1 | I (a plain number is the grey (v, v, v), as in Mitsuba's RGB variants) |

use glam::{Vec2, Vec3};

use super::types::{BoundingSphere, Emission, LightContext, LightSample, RaySample};
use crate::geometry::Ray;
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{constant_color, BuildContext, Built, Properties};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    pub position: Vec3,
    pub intensity: Vec3,
}

impl Emission for PointLight {
    fn is_delta(&self) -> bool {
        true
    }

    fn position(&self) -> Option<Vec3> {
        Some(self.position)
    }

    #[inline]
    fn sample(&self, _ctx: &LightContext, x: Vec3, _u: Vec2, _u_choice: f32) -> Option<LightSample> {
        let d = self.position - x;
        let r2 = d.length_squared();
        if r2.is_nan() || r2 <= 0.0 {
            return None;
        }
        Some(LightSample { wi: d / r2.sqrt(), p: self.position, radiance: self.intensity / r2, pdf: 1.0, delta: true, infinite: false })
    }

    fn power(&self, _ctx: &LightContext, _scene_radius: f32) -> Vec3 {
        self.intensity * (4.0 * std::f32::consts::PI)
    }

    fn samples_rays(&self) -> bool {
        true
    }

    #[inline]
    fn sample_ray(&self, _ctx: &LightContext, _sphere: &BoundingSphere, _u_pos: Vec2, _u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
        let d = crate::mc::warp::uniform_sphere(u_dir.as_dvec2()).as_vec3();
        Some(RaySample { ray: Ray::new(self.position, d), weight: self.intensity * (4.0 * std::f32::consts::PI) })
    }
}

/// The `point` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<PointLight>> {
    let to_world = props.transform("to_world")?;
    let pos = props.opt_vector("position")?;
    let position = match (pos, to_world) {
        (Some(_), Some(_)) => return Err(props.loc.err("give either position or to_world, not both")),
        (Some(p), None) => p,
        (None, Some(t)) => t.point(Vec3::ZERO),
        (None, None) => Vec3::ZERO,
    };
    let intensity = props.emission(cx, "intensity", 1.0)?;
    Ok(constant_color(&intensity, SpectrumRole::Emission, "point emitter intensity").map(|intensity| PointLight { position, intensity }))
}
