//! `directional`: parallel light travelling along the unit direction d with irradiance
//! E (W/m²) on a surface facing it, a Dirac direction. From any x the only direction is
//! ω = −d and the irradiance delivered normal to ω is E, returned as the sample's
//! "radiance" with pdf 1; a receiver of normal n gets E max(0, ⟨n, −d⟩).
//!
//! Mitsuba places the sample point at distance 2r behind x (r the scene's bounding-sphere
//! radius); here the shadow ray is simply unbounded (`infinite`), which is the same for
//! every x inside that sphere. Power: the flux through the scene's disk, Φ = π r² E.
//!
//! Ray sampling (particle tracing; Mitsuba's `directional::sample_ray`): a point o′ uniform
//! on the disk of radius r through the sphere's centre c perpendicular to d (concentric
//! map), moved back to o = o′ − r d (outside the sphere), the ray o + t d; density 1/(π r²)
//! over the disk, so weight = E π r²: the rays carry irradiance E across every plane
//! perpendicular to d within the sphere.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `direction` | vector | (0, 0, 1) | where the light travels (not with `to_world`) |
//! | `to_world` | transform | identity | direction = to_world·(0, 0, 1) |
//! | `irradiance` | spectrum | 1 | E on a surface facing the light |

use glam::{Vec2, Vec3};

use super::types::{BoundingSphere, Emission, LightContext, LightSample, RaySample};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{constant_color, BuildContext, Built, Properties};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Unit direction of travel.
    pub direction: Vec3,
    pub irradiance: Vec3,
}

impl Emission for DirectionalLight {
    fn is_delta(&self) -> bool {
        true
    }

    fn is_infinite(&self) -> bool {
        true
    }

    #[inline]
    fn sample(&self, _ctx: &LightContext, x: Vec3, _u: Vec2, _u_choice: f32) -> Option<LightSample> {
        let wi = -self.direction;
        Some(LightSample { wi, p: x + wi, radiance: self.irradiance, pdf: 1.0, delta: true, infinite: true })
    }

    fn power(&self, _ctx: &LightContext, scene_radius: f32) -> Vec3 {
        self.irradiance * (std::f32::consts::PI * scene_radius * scene_radius)
    }

    fn samples_rays(&self) -> bool {
        true
    }

    #[inline]
    fn sample_ray(&self, _ctx: &LightContext, sphere: &BoundingSphere, u_pos: Vec2, _u_choice: f32, _u_dir: Vec2) -> Option<RaySample> {
        let (ray, area) = sphere.ray_from_infinity(self.direction, u_pos);
        Some(RaySample { ray, weight: self.irradiance * area })
    }
}

/// The `directional` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<DirectionalLight>> {
    let to_world = props.transform("to_world")?;
    let dir = props.opt_vector("direction")?;
    let d = match (dir, to_world) {
        (Some(_), Some(_)) => return Err(props.loc.err("give either direction or to_world, not both")),
        (Some(d), None) => d,
        (None, Some(t)) => t.vector(Vec3::Z),
        (None, None) => Vec3::Z,
    };
    let direction = d.try_normalize().ok_or_else(|| props.loc.err("the direction must be non-zero"))?;
    let irradiance = props.emission(cx, "irradiance", 1.0)?;
    Ok(constant_color(&irradiance, SpectrumRole::Emission, "directional emitter irradiance").map(|irradiance| DirectionalLight { direction, irradiance }))
}
