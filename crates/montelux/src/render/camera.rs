//! Primary rays. A film position (x, y) in pixels of the full film (crop offset included)
//! is normalised to X = x/W + principal-point offset, Y = y/H + offset; the perspective
//! camera shoots along ((1 − 2X)·tan(fov_x/2), (1 − 2Y)·tan(fov_x/2)/aspect, 1) in camera
//! space (+z forward, +y up; the image's right is the camera's −x, as in Mitsuba 3), from
//! the near plane to the far plane; the orthographic camera shoots along +z from
//! ((1 − 2X), (1 − 2Y)/aspect, near). Other sensors (scene/sensors/*.rs) generate their own
//! rays ([`SensorModel`]); those that need a point and a direction of their own (the
//! irradiancemeter) complete the ray in [`CameraModel::sample`], which the estimators'
//! entry point (`Method::radiance`) calls.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::geometry::{Ray, Shape, Transform};
use crate::scene::sensors::SensorModel;
use crate::scene::{Camera, Film};

#[derive(Clone, Debug)]
pub struct CameraModel {
    to_world: Transform,
    perspective: bool,
    tan_half_fov_x: f32,
    aspect: f32,
    inv_width: f32,
    inv_height: f32,
    offset_x: f32,
    offset_y: f32,
    near: f32,
    far: f32,
    /// A sensor generating its own rays; None: the pinhole camera above.
    sensor: Option<Arc<dyn SensorModel>>,
}

impl CameraModel {
    pub fn new(camera: &Camera, film: &Film) -> CameraModel {
        let (w, h) = (film.width.max(1) as f32, film.height.max(1) as f32);
        let aspect = w / h;
        match camera {
            Camera::Perspective(p) => CameraModel {
                to_world: p.to_world,
                perspective: true,
                tan_half_fov_x: (p.x_fov.to_radians() * 0.5).tan(),
                aspect,
                inv_width: 1.0 / w,
                inv_height: 1.0 / h,
                offset_x: p.principal_point_offset_x,
                offset_y: p.principal_point_offset_y,
                near: p.near_clip,
                far: p.far_clip,
                sensor: None,
            },
            Camera::Orthographic(o) => CameraModel {
                to_world: o.to_world,
                perspective: false,
                tan_half_fov_x: 1.0,
                aspect,
                inv_width: 1.0 / w,
                inv_height: 1.0 / h,
                offset_x: 0.0,
                offset_y: 0.0,
                near: o.near_clip,
                far: o.far_clip,
                sensor: None,
            },
            Camera::Plugin(s) => CameraModel {
                to_world: *s.to_world(),
                perspective: false,
                tan_half_fov_x: 1.0,
                aspect,
                inv_width: 1.0 / w,
                inv_height: 1.0 / h,
                offset_x: 0.0,
                offset_y: 0.0,
                near: 0.0,
                far: f32::INFINITY,
                sensor: Some(s.clone()),
            },
        }
    }

    /// The ray through film position (x, y) (pixels of the full film).
    #[inline]
    pub fn ray(&self, x: f32, y: f32) -> Ray {
        if let Some(s) = &self.sensor {
            return s.ray(x, y);
        }
        let sx = 1.0 - 2.0 * (x * self.inv_width + self.offset_x);
        let sy = 1.0 - 2.0 * (y * self.inv_height + self.offset_y);
        if self.perspective {
            let d = Vec3::new(sx * self.tan_half_fov_x, sy * self.tan_half_fov_x / self.aspect, 1.0).normalize();
            let inv_z = 1.0 / d.z;
            let (near_t, far_t) = (self.near * inv_z, self.far * inv_z);
            let o = self.to_world.point(Vec3::ZERO);
            let dw = self.to_world.vector(d).normalize();
            Ray::with_t_max(o + dw * near_t, dw, far_t - near_t)
        } else {
            let local = Vec3::new(sx, sy / self.aspect, self.near);
            let o = self.to_world.point(local);
            let dw = self.to_world.vector(Vec3::Z);
            let len = dw.length();
            let dw = dw / len;
            Ray::with_t_max(o, dw, (self.far - self.near) * len)
        }
    }

    /// The ray of a camera sample, for sensors that draw more than the film position (see
    /// the header), with its weight; None: `film_ray` as it is, weight 1 (every camera).
    #[inline]
    pub fn sample(&self, film_ray: &Ray, shapes: &[Shape], next_2d: &mut dyn FnMut() -> Vec2) -> Option<(Ray, f32)> {
        self.sensor.as_ref()?.sample(film_ray, shapes, next_2d)
    }
}
