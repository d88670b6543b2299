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
//!
//! Importance (the particle tracer's connection to the camera, [`CameraModel::connect`]),
//! Mitsuba 3's `sample_direction` of the perspective and thin-lens cameras: a point q (camera
//! space, near ≤ q_z ≤ far) is seen through the film position that the inverse of the map
//! above gives (the pinhole direction q/q_z; for the thin lens, from an aperture point a =
//! R·disk(u), the point a + (q − a)·F/(q − a)_z of the focal plane). Camera rays leave the
//! film uniformly on the image rectangle of area A = (2 tan(fov_x/2))²/aspect at distance 1,
//! so their solid-angle density is 1/(A cos³θ); a pinhole's importance W = 1/(A cos⁴θ) per
//! unit area and solid angle makes ∫ W cos θ dω = 1 over the film, and the connection weight
//! is W cos θ_cam / d² = 1/(A cos³θ d²) (d = |q − a|; the thin lens's aperture density
//! 1/(πR²) cancels against its area). The measurement normalised this way is the film's
//! mean: a pixel's value is W·H times the expected splat into it (render/ptracer.rs).

use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::geometry::{Ray, Shape, Transform};
use crate::mc::lane::Lane;
use crate::scene::sensors::SensorModel;
use crate::scene::{Camera, Film};

/// A connection of a world point to the camera ([`CameraModel::connect`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraConnection {
    /// Film position, pixels of the full film.
    pub film: Vec2,
    /// The camera's end of the connection (world space).
    pub point: Vec3,
    /// W cos θ_cam / d² = 1/(A cos³θ d²).
    pub weight: f32,
}

/// The film-to-camera map that the perspective and orthographic cameras share (the header:
/// tan(fov_x/2), aspect, 1/W, 1/H, principal-point offset, near and far planes), with the
/// camera's position and the columns of its camera-to-world matrix: all that a pinhole's
/// ray is made of ([`pinhole_ray`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Projection {
    pub origin: Vec3,
    pub axes: [Vec3; 3],
    pub tan_half_fov_x: f32,
    pub aspect: f32,
    pub inv_width: f32,
    pub inv_height: f32,
    pub offset_x: f32,
    pub offset_y: f32,
    pub near: f32,
    pub far: f32,
}

impl Projection {
    /// On a W × H film, with the principal-point offset and the clip planes (near, far).
    fn new(to_world: &Transform, tan_half_fov_x: f32, (w, h): (f32, f32), (offset_x, offset_y): (f32, f32), (near, far): (f32, f32)) -> Projection {
        Projection {
            origin: to_world.point(Vec3::ZERO),
            axes: [0, 1, 2].map(|k| to_world.matrix.col(k).truncate()),
            tan_half_fov_x,
            aspect: w / h,
            inv_width: 1.0 / w,
            inv_height: 1.0 / h,
            offset_x,
            offset_y,
            near,
            far,
        }
    }

    /// The screen point (1 − 2X, 1 − 2Y) of film position (x, y): X = x/W + offset_x,
    /// Y = y/H + offset_y.
    #[inline(always)]
    fn screen<L: Lane>(&self, x: L, y: L) -> (L, L) {
        let (one, two) = (L::splat(1.0), L::splat(2.0));
        let sx = one - two * (x * L::splat(self.inv_width) + L::splat(self.offset_x));
        (sx, one - two * (y * L::splat(self.inv_height) + L::splat(self.offset_y)))
    }
}

/// v/|v| as glam's `normalize` computes it: v · 1/√(v·v).
#[inline(always)]
fn normalize<L: Lane>(v: [L; 3]) -> [L; 3] {
    let r = L::splat(1.0) / (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c * r)
}

/// The pinhole camera's ray through film position (x, y) (pixels of the full film), on
/// any lane type (`mc::lane::Lane`: one ray on f32, the scalar kernel's; a packet of rays
/// on the lane kernel's lanes, render/lanes/path.rs): for the screen point (s, t),
/// d = normalize(s·tan(fov_x/2), t·tan(fov_x/2)/aspect, 1), d_w = M·d/|M·d| (M: the
/// columns `axes`), the ray from o + d_w·near/d_z along d_w, t ∈ (0, (far − near)/d_z).
/// Returns origin, direction, t_max.
#[inline(always)]
pub(crate) fn pinhole_ray<L: Lane>(c: &Projection, x: L, y: L) -> ([L; 3], [L; 3], L) {
    let (sx, sy) = c.screen(x, y);
    let tan = L::splat(c.tan_half_fov_x);
    let d = normalize([sx * tan, sy * tan / L::splat(c.aspect), L::splat(1.0)]);
    let inv_z = L::splat(1.0) / d[2];
    let (near_t, far_t) = (L::splat(c.near) * inv_z, L::splat(c.far) * inv_z);
    let a = c.axes;
    let dw = normalize(std::array::from_fn(|k| L::splat(a[0][k]) * d[0] + L::splat(a[1][k]) * d[1] + L::splat(a[2][k]) * d[2]));
    (std::array::from_fn(|k| L::splat(c.origin[k]) + dw[k] * near_t), dw, far_t - near_t)
}

#[derive(Clone, Debug)]
pub struct CameraModel {
    to_world: Transform,
    perspective: bool,
    projection: Projection,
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
        let size = (film.width.max(1) as f32, film.height.max(1) as f32);
        match camera {
            Camera::Perspective(p) => CameraModel {
                to_world: p.to_world,
                perspective: true,
                projection: Projection::new(
                    &p.to_world,
                    (p.x_fov.to_radians() * 0.5).tan(),
                    size,
                    (p.principal_point_offset_x, p.principal_point_offset_y),
                    (p.near_clip, p.far_clip),
                ),
                lens: None,
                film_width: film.width,
                subs: Vec::new(),
                sub_width: 0.0,
                sensor: None,
            },
            Camera::ThinLens(t) => CameraModel {
                to_world: t.to_world,
                perspective: true,
                projection: Projection::new(&t.to_world, (t.x_fov.to_radians() * 0.5).tan(), size, (0.0, 0.0), (t.near_clip, t.far_clip)),
                lens: Some((t.aperture_radius, t.focus_distance)),
                film_width: film.width,
                subs: Vec::new(),
                sub_width: 0.0,
                sensor: None,
            },
            Camera::Orthographic(o) => CameraModel {
                to_world: o.to_world,
                perspective: false,
                projection: Projection::new(&o.to_world, 1.0, size, (0.0, 0.0), (o.near_clip, o.far_clip)),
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
                projection: Projection::new(s.to_world(), 1.0, size, (0.0, 0.0), (0.0, f32::INFINITY)),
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
        let c = &self.projection;
        if self.perspective {
            let (o, d, t_max) = pinhole_ray(c, x, y);
            Ray::with_t_max(Vec3::from(o), Vec3::from(d), t_max)
        } else {
            let (sx, sy) = c.screen(x, y);
            let o = self.to_world.point(Vec3::new(sx, sy / c.aspect, c.near));
            let dw = self.to_world.vector(Vec3::Z);
            let len = dw.length();
            Ray::with_t_max(o, dw / len, c.far - c.near)
        }
    }

    /// The pinhole camera's projection, where this is one (perspective, no lens, no sensor
    /// of its own, not a batch): its rays are `pinhole_ray`'s (the lane kernel makes them
    /// on lanes, render/lanes/path.rs).
    pub(crate) fn pinhole(&self) -> Option<&Projection> {
        (self.perspective && self.lens.is_none() && self.sensor.is_none() && self.subs.is_empty()).then_some(&self.projection)
    }

    /// Width of the full film in pixels (the row length of the pixel index that seeds a
    /// pixel's samples, so that a crop's pixels draw what the full film's draw).
    #[inline]
    pub fn film_width(&self) -> u32 {
        self.film_width
    }

    /// Height of the full film in pixels.
    #[inline]
    pub fn film_height(&self) -> u32 {
        (1.0 / self.projection.inv_height).round() as u32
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
        let (near_t, far_t) = (self.projection.near * inv_z, self.projection.far * inv_z);
        let dw = self.to_world.vector(d).normalize();
        Ray::with_t_max(self.to_world.point(a) + dw * near_t, dw, far_t - near_t)
    }

    /// The sensor's position (to_world·0: the pinhole, the lens centre).
    pub fn position(&self) -> Vec3 {
        self.to_world.point(Vec3::ZERO)
    }

    /// Whether the camera can be connected to by [`CameraModel::connect`] (perspective and
    /// thin lens; not the orthographic, batch or plugin sensors).
    pub fn connects(&self) -> bool {
        self.perspective && self.sensor.is_none() && self.subs.is_empty()
    }

    /// A connection from the world point p to the camera (see the header): the film position
    /// (pixels of the full film), the camera's point (the pinhole or the aperture point drawn
    /// from u) and the weight 1/(A cos³θ d²); None when p is outside the clip range or the
    /// frustum, or for a camera that does not `connect`.
    pub fn connect(&self, p: Vec3, u: Vec2) -> Option<CameraConnection> {
        if !self.connects() {
            return None;
        }
        let q = self.to_world.inverse.transform_point3(p);
        if !(q.z >= self.projection.near && q.z <= self.projection.far) {
            return None;
        }
        let (a, focus) = match self.lens {
            Some((radius, focus)) => {
                let disk = crate::mc::warp::uniform_disk(u.as_dvec2()).as_vec2() * radius;
                (Vec3::new(disk.x, disk.y, 0.0), Some(focus))
            }
            None => (Vec3::ZERO, None),
        };
        let v = q - a;
        let dist = v.length();
        if !(v.z > 0.0 && dist > 0.0 && dist.is_finite()) {
            return None;
        }
        // the pinhole direction whose film position sees q
        let f = match focus {
            Some(focus) => a + v * (focus / v.z),
            None => v,
        };
        let sx = f.x / (f.z * self.projection.tan_half_fov_x);
        let sy = f.y * self.projection.aspect / (f.z * self.projection.tan_half_fov_x);
        let fx = 0.5 * (1.0 - sx) - self.projection.offset_x;
        let fy = 0.5 * (1.0 - sy) - self.projection.offset_y;
        if !((0.0..=1.0).contains(&fx) && (0.0..=1.0).contains(&fy)) {
            return None;
        }
        let cos = v.z / dist;
        let area = 4.0 * self.projection.tan_half_fov_x * self.projection.tan_half_fov_x / self.projection.aspect;
        let weight = 1.0 / (area * cos * cos * cos * dist * dist);
        if !weight.is_finite() {
            return None;
        }
        Some(CameraConnection { film: Vec2::new(fx / self.projection.inv_width, fy / self.projection.inv_height), point: self.to_world.point(a), weight })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;
    use crate::render::lanes::simd::{Floats, LANES};
    use crate::scene::sensor::{FovAxis, Perspective};

    /// `pinhole_ray` on lanes gives every lane the scalar camera's ray bit for bit, over
    /// cameras of several placements, fields of view, principal-point offsets and film shapes.
    #[test]
    fn render_lanes_pinhole_rays_are_the_scalar_cameras_bit_for_bit() {
        let mut rng = Pcg32::new(5, 9);
        let mut checked = 0;
        for k in 0..24 {
            let mut u = || rng.next_f32();
            let origin = Vec3::new(u() * 10.0 - 5.0, u() * 10.0 - 5.0, u() * 10.0 - 5.0);
            let target = Vec3::new(u(), u(), u());
            let to_world = Transform::look_at(origin, target, Vec3::new(u() - 0.5, 1.0, u() - 0.5)).unwrap();
            let (w, h) = (16 + (k * 37) % 300, 9 + (k * 53) % 200);
            let fov = 10.0 + 150.0 * u();
            let offset = if k % 3 == 1 { (u() - 0.5, u() - 0.5) } else { (0.0, 0.0) };
            let p = Perspective {
                to_world,
                fov,
                fov_axis: FovAxis::X,
                x_fov: fov,
                principal_point_offset_x: offset.0,
                principal_point_offset_y: offset.1,
                near_clip: 10f32.powf(-3.0 + 3.0 * u()),
                far_clip: 1e3 + 1e4 * u(),
                focus_distance: 1.0,
            };
            let film = Film { width: w, height: h, crop_width: w, crop_height: h, ..Film::default() };
            let camera = CameraModel::new(&Camera::Perspective(p), &film);
            let pinhole = camera.pinhole().expect("a perspective camera is a pinhole");
            for _ in 0..50 {
                let (mut x, mut y) = (Floats::ZERO, Floats::ZERO);
                for i in 0..LANES {
                    (x.0[i], y.0[i]) = (rng.next_f32() * w as f32, rng.next_f32() * h as f32);
                }
                let (o, d, t_max) = pinhole_ray(pinhole, x, y);
                for i in 0..LANES {
                    let r = camera.ray(x.0[i], y.0[i]);
                    let (lo, ld) = (Vec3::new(o[0].0[i], o[1].0[i], o[2].0[i]), Vec3::new(d[0].0[i], d[1].0[i], d[2].0[i]));
                    assert!(lo == r.o && ld == r.d && t_max.0[i].to_bits() == r.t_max.to_bits(), "{lo} {ld} {} vs {r:?}", t_max.0[i]);
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 24 * 50 * LANES);
    }
}
