//! `irradiancemeter`: the irradiance E(x) = ∫_H² L(x, ω) cos θ dω averaged over the surface of
//! the shape it is attached to (`<shape …><sensor type="irradiancemeter">…</sensor></shape>`),
//! as Mitsuba 3's: a point x drawn uniformly by area (pdf 1/A), a direction drawn
//! cosine-weighted about its normal (pdf cos θ/π), so the sample's weight is
//! L cos θ / (cos θ/π) = π L and the pixel's mean estimates (1/A) ∫_A E(x) dA, in W·m⁻².
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `shutter_open`, `shutter_close` | float | | accepted |
//!
//! Its `<film>` must be 1×1 pixels. Light arrives on the side the normal points to
//! (`flip_normals` turns it).

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::radiancemeter::one_pixel;
use super::{shutter, SensorModel};
use crate::geometry::frame::Frame;
use crate::geometry::{offset_ray_origin, Ray, Shape, Transform};
use crate::scene::bsdf::cosine::cosine_hemisphere;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::sensor::{Camera, Film};

#[derive(Clone, Debug)]
pub struct IrradianceMeter {
    /// Index of the shape measured over (in the scene's and the world's shapes).
    pub shape: usize,
    pub flip_normals: bool,
    /// At the shape's bounding-box centre, looking +z (for summaries).
    to_world: Transform,
}

impl SensorModel for IrradianceMeter {
    fn kind(&self) -> &'static str {
        "irradiancemeter"
    }
    fn to_world(&self) -> &Transform {
        &self.to_world
    }
    fn ray(&self, _x: f32, _y: f32) -> Ray {
        Ray::new(self.to_world.point(Vec3::ZERO), Vec3::Z)
    }
    fn sample(&self, _film_ray: &Ray, shapes: &[Shape], next_2d: &mut dyn FnMut() -> Vec2) -> Option<(Ray, f32)> {
        let shape = shapes.get(self.shape)?;
        let (u_position, u_direction, u_choice) = (next_2d(), next_2d(), next_2d().x);
        let s = shape.sample_area(u_position, u_choice);
        let n = if self.flip_normals { -s.n } else { s.n };
        let d = Frame::from_normal(n).to_world(cosine_hemisphere(u_direction));
        let p_error = Vec3::splat(s.p.abs().max_element().max(1.0) * 1e-6);
        Some((Ray::new(offset_ray_origin(s.p, p_error, n, d), d), std::f32::consts::PI))
    }
}

/// The `irradiancemeter` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, film: &Film) -> SceneResult<Camera> {
    one_pixel(props, film)?;
    shutter(props)?;
    let Some((shape, geometry, flip_normals)) = cx.attached_shape() else {
        return Err(props.loc.err("an irradiancemeter is attached to a shape: nest it in the <shape>"));
    };
    let b = geometry.bounds();
    let to_world = Transform::translate((b.min + b.max) * 0.5);
    Ok(Camera::Plugin(Arc::new(IrradianceMeter { shape, flip_normals, to_world })))
}
