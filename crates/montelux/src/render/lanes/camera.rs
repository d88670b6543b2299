//! The pinhole camera's rays for a packet of film positions (x, y), lane for lane the
//! operations of `CameraModel::ray` in its order (so each lane's ray is bit for bit the
//! scalar one):
//!   s = 1 − 2(x/W + offset_x),  t = 1 − 2(y/H + offset_y),
//!   d = normalize(s·tan(fov_x/2), t·tan(fov_x/2)/aspect, 1),
//!   ray: o + M·d/|M·d| · near/d_z, direction M·d/|M·d|, t ∈ (0, (far − near)/d_z),
//! M the camera-to-world matrix (its columns `axes`), o the camera's position. Other
//! cameras (thin lens, orthographic, sensors of their own, batches) take the scalar
//! `CameraModel::ray` lane by lane (path.rs).

use super::rays::Rays;
use super::simd::{F8, V3};
use crate::render::camera::Pinhole;

/// The rays through film positions (x, y) (pixels of the full film).
#[inline(always)]
pub fn pinhole_rays(c: &Pinhole, x: F8, y: F8) -> Rays {
    let two = F8::splat(2.0);
    let sx = F8::ONE - two * (x * F8::splat(c.inv_width) + F8::splat(c.offset_x));
    let sy = F8::ONE - two * (y * F8::splat(c.inv_height) + F8::splat(c.offset_y));
    let tan = F8::splat(c.tan_half_fov_x);
    let d = V3 { x: sx * tan, y: sy * tan / F8::splat(c.aspect), z: F8::ONE }.normalize();
    let inv_z = F8::ONE / d.z;
    let (near_t, far_t) = (F8::splat(c.near) * inv_z, F8::splat(c.far) * inv_z);
    let [ax, ay, az] = c.axes.map(V3::splat);
    let dw = (ax.scale(d.x) + ay.scale(d.y) + az.scale(d.z)).normalize();
    Rays { o: V3::splat(c.origin) + dw.scale(near_t), d: dw, t_max: far_t - near_t }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Transform;
    use crate::mc::rng::Pcg32;
    use crate::render::camera::CameraModel;
    use crate::render::lanes::simd::LANES;
    use crate::scene::sensor::{FovAxis, Perspective};
    use crate::scene::{Camera, Film};
    use glam::Vec3;

    /// Every lane's ray is the scalar camera's, bit for bit, over cameras of several
    /// placements, fields of view, principal-point offsets and film shapes.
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
                let (mut x, mut y) = (F8::ZERO, F8::ZERO);
                for i in 0..LANES {
                    (x.0[i], y.0[i]) = (rng.next_f32() * w as f32, rng.next_f32() * h as f32);
                }
                let rays = pinhole_rays(&pinhole, x, y);
                for i in 0..LANES {
                    let r = camera.ray(x.0[i], y.0[i]);
                    let lane = rays.lane(i);
                    assert!(lane.o == r.o && lane.d == r.d && lane.t_max.to_bits() == r.t_max.to_bits(), "{lane:?} vs {r:?}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 24 * 50 * LANES);
    }
}
