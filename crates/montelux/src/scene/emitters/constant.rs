//! `constant`: an environment of the same radiance L from every direction, L(x ← ω) = L. Sampled
//! uniformly on the sphere: ω = uniform_sphere(u), p(ω) = 1/4π. Power through the scene's
//! bounding sphere of radius r: Φ = π r² ∫ L dω = 4π² r² L.
//!
//! Ray sampling (particle tracing; Mitsuba's `constant::sample_ray`): an origin o = c + r v₀,
//! v₀ uniform on the sphere (the scene's bounding sphere, centre c, radius r; density
//! 1/(4π r²)), a direction cosine-distributed about the inward normal −v₀ (density cos θ/π),
//! weight = L cos θ / (cos θ/π · 1/(4π r²)) = 4π² r² L. A sphere emitting L inwards, as a
//! Lambertian surface, fills its inside with radiance L from every direction, the
//! environment's (the directions' marginal density is uniform, 1/4π, at every point inside).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `radiance` | spectrum | 1 | L (W·m⁻²·sr⁻¹) |
//! | `to_world` | transform | | accepted (a constant sky has no orientation) |

use glam::{Vec2, Vec3};

use super::types::{BoundingSphere, Emission, LightContext, LightSample, RaySample};
use crate::geometry::frame::Frame;
use crate::geometry::Ray;
use crate::mc::warp;
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{constant_color, BuildContext, Built, Properties};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantLight {
    pub radiance: Vec3,
}

const INV_FOUR_PI: f32 = 0.25 * std::f32::consts::FRAC_1_PI;

impl Emission for ConstantLight {
    fn is_environment(&self) -> bool {
        true
    }

    #[inline]
    fn sample(&self, _ctx: &LightContext, x: Vec3, u: Vec2, _u_choice: f32) -> Option<LightSample> {
        let wi = warp::uniform_sphere(u.as_dvec2()).as_vec3();
        Some(LightSample { wi, p: x + wi, radiance: self.radiance, pdf: INV_FOUR_PI, delta: false, infinite: true })
    }

    #[inline]
    fn pdf_direction(&self, _d: Vec3) -> f32 {
        INV_FOUR_PI
    }

    #[inline]
    fn eval_direction(&self, _d: Vec3) -> Vec3 {
        self.radiance
    }

    fn power(&self, _ctx: &LightContext, scene_radius: f32) -> Vec3 {
        let pi = std::f32::consts::PI;
        self.radiance * (4.0 * pi * pi * scene_radius * scene_radius)
    }

    fn samples_rays(&self) -> bool {
        true
    }

    #[inline]
    fn sample_ray(&self, ctx: &LightContext, sphere: &BoundingSphere, u_pos: Vec2, _u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
        let v0 = warp::uniform_sphere(u_pos.as_dvec2()).as_vec3();
        let o = sphere.center + v0 * sphere.radius;
        let d = Frame::from_normal(-v0).to_world(warp::cosine_hemisphere(u_dir.as_dvec2()).as_vec3());
        Some(RaySample { ray: Ray::new(o, d), weight: self.power(ctx, sphere.radius) })
    }
}

/// The `constant` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<ConstantLight>> {
    props.transform("to_world")?;
    let radiance = props.emission(cx, "radiance", 1.0)?;
    Ok(constant_color(&radiance, SpectrumRole::Emission, "constant emitter radiance").map(|radiance| ConstantLight { radiance }))
}
