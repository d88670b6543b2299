//! Primary rays. A film position (x, y) in pixels of the full film (crop offset included)
//! is normalised to X = x/W + principal-point offset, Y = y/H + offset; the perspective
//! camera shoots along ((1 − 2X)·tan(fov_x/2), (1 − 2Y)·tan(fov_x/2)/aspect, 1) in camera
//! space (+z forward, +y up; the image's right is the camera's −x, as in Mitsuba 3), from
//! the near plane to the far plane; the orthographic camera shoots along +z from
//! ((1 − 2X), (1 − 2Y)/aspect, near), for t ∈ [0, far − near] (Mitsuba's, whatever the
//! scale of `to_world`). The thin lens (scene/sensors/thinlens.rs) takes the perspective
//! ray p as its ray through the lens centre, then in [`CameraModel::sample`] draws an
//! aperture point a = R·disk(u) and aims at the focal point f = p·F/p_z: ray from a along
//! (f − a)/|f − a|, t ∈ [near, far]/d_z − near/d_z. Other sensors (scene/sensors/*.rs)
//! generate their own rays ([`SensorModel`]); those that need a point and a direction of
//! their own (the irradiancemeter) complete the ray in [`CameraModel::sample`] too, which
//! the estimators' entry point (`Method::radiance`) calls. Pinhole and orthographic cameras
//! draw no numbers there, so their images do not depend on whether a lens exists. A
//! `batch` sensor's film position x picks camera i = min(⌊x/w⌋, n − 1) of its n (w = W/n),
//! which maps (x − i·w, y) on its own w × H film.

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
    /// The thin lens (aperture radius R, focus distance F) of a `thinlens` camera.
    lens: Option<(f32, f32)>,
    /// Width of the full film in pixels (a crop is a window of it).
    film_width: u32,
    /// A `batch` sensor's cameras, side by side, each on a `sub_width` × H film.
    subs: Vec<CameraModel>,
    sub_width: f32,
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
                lens: None,
                film_width: film.width,
                subs: Vec::new(),
                sub_width: 0.0,
                sensor: None,
            },
            Camera::ThinLens(t) => CameraModel {
                to_world: t.to_world,
                perspective: true,
                tan_half_fov_x: (t.x_fov.to_radians() * 0.5).tan(),
                aspect,
                inv_width: 1.0 / w,
                inv_height: 1.0 / h,
                offset_x: 0.0,
                offset_y: 0.0,
                near: t.near_clip,
                far: t.far_clip,
                lens: Some((t.aperture_radius, t.focus_distance)),
                film_width: film.width,
                subs: Vec::new(),
                sub_width: 0.0,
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
                lens: None,
                film_width: film.width,
                subs: Vec::new(),
                sub_width: 0.0,
                sensor: None,
            },
            Camera::Batch(cameras) => {
                let n = cameras.len().max(1) as u32;
                let sub_film = Film {
                    width: (film.width / n).max(1),
                    height: film.height,
                    crop_offset_x: 0,
                    crop_offset_y: 0,
                    crop_width: (film.width / n).max(1),
                    crop_height: film.height,
                    ..film.clone()
                };
                let subs: Vec<CameraModel> = cameras.iter().map(|c| CameraModel::new(c, &sub_film)).collect();
                let first = subs.first().cloned();
                CameraModel {
                    film_width: film.width,
                    sub_width: sub_film.width as f32,
                    subs,
                    ..first.unwrap_or_else(|| {
                        CameraModel::new(
                            &Camera::Orthographic(crate::scene::sensor::Orthographic { to_world: Transform::IDENTITY, near_clip: 0.01, far_clip: 1e4 }),
                            film,
                        )
                    })
                }
            }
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
                lens: None,
                film_width: film.width,
                subs: Vec::new(),
                sub_width: 0.0,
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
        if !self.subs.is_empty() {
            // batch: sub-camera i draws columns [i·w, (i+1)·w) as its own film
            let i = ((x / self.sub_width) as usize).min(self.subs.len() - 1);
            return self.subs[i].ray(x - i as f32 * self.sub_width, y);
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
            Ray::with_t_max(o, dw / len, self.far - self.near)
        }
    }

    /// Width of the full film in pixels (the row length of the pixel index that seeds a
    /// pixel's samples, so that a crop's pixels draw what the full film's draw).
    #[inline]
    pub fn film_width(&self) -> u32 {
        self.film_width
    }

    /// The thin lens's ray of a camera sample: `film_ray` is its ray through the lens centre
    /// (from `ray`), u the aperture sample (see the header).
    #[inline]
    fn lens_ray(&self, film_ray: &Ray, radius: f32, focus: f32, u: Vec2) -> Ray {
        // the pinhole direction in camera space, and its point on the focal plane z = F
        let p = self.to_world.inverse.transform_vector3(film_ray.d);
        let f = p * (focus / p.z);
        let disk = crate::mc::warp::uniform_disk(u.as_dvec2()).as_vec2() * radius;
        let a = Vec3::new(disk.x, disk.y, 0.0);
        let d = (f - a).normalize();
        let inv_z = 1.0 / d.z;
        let (near_t, far_t) = (self.near * inv_z, self.far * inv_z);
        let dw = self.to_world.vector(d).normalize();
        Ray::with_t_max(self.to_world.point(a) + dw * near_t, dw, far_t - near_t)
    }

    /// The ray of a camera sample, for sensors that draw more than the film position (see
    /// the header), with its weight; None: `film_ray` as it is, weight 1 (every camera).
    #[inline]
    pub fn sample(&self, film_ray: &Ray, shapes: &[Shape], next_2d: &mut dyn FnMut() -> Vec2) -> Option<(Ray, f32)> {
        if let Some((radius, focus)) = self.lens {
            return Some((self.lens_ray(film_ray, radius, focus, next_2d()), 1.0));
        }
        self.sensor.as_ref()?.sample(film_ray, shapes, next_2d)
    }
}
