//! `thinlens`: the perspective camera with a thin lens of radius R at its origin, focused on
//! the plane z = F (camera space, +z forward, +y up; evaluated by `render::camera::CameraModel`,
//! after Mitsuba 3's src/sensors/thinlens.cpp).
//!
//! A film point (X, Y) ∈ [0,1]² of the full film gives, as for `perspective` (without a
//! principal-point offset), the pinhole direction p = ((1 − 2X)·t, (1 − 2Y)·t/aspect, 1) with
//! t = tan(fov_x/2), and its point on the focal plane f = F·p. Two more random numbers
//! u ∈ [0,1)² give the aperture point a = R·disk(u), z = 0 (Shirley–Chiu concentric map,
//! uniform on the disk), and the ray starts at to_world·a along to_world·(f − a)/|f − a|,
//! clipped to depths [near, far]: t ∈ [near/d_z, far/d_z] − near/d_z, weight 1 (Mitsuba's).
//! Every aperture point sends film point (X, Y) through the same f, so the plane z = F is
//! sharp; a point at depth z' is seen from film points spread over a disk (the circle of
//! confusion): for fixed (X, Y) the rays cross z = z' at f·z'/F + a·(1 − z'/F), a disk of
//! radius R·|1 − z'/F| around the pinhole ray's point. R → 0 is `perspective`.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `aperture_radius` | float | — (required) | R, in scene units; 0 becomes 2⁻²⁴ (as in Mitsuba) |
//! | `focus_distance` | float | `far_clip` | F, the depth of the plane in focus (> 0) |
//! | `to_world` | transform | identity | camera to world, rigid (a scale is refused, as in Mitsuba) |
//! | `fov` | float | — | field of view in degrees along `fov_axis` (or `focal_length`) |
//! | `fov_axis` | string | `x` | `x`, `y`, `diagonal`, `smaller` or `larger` |
//! | `focal_length` | string | `50mm` | 35 mm equivalent: fov = 2 atan(√(36² + 24²) / 2f), diagonal |
//! | `near_clip`, `far_clip` | float | 0.01, 10⁴ | the clip planes (depths) |
//! | `shutter_open`, `shutter_close` | float | | accepted |
//!
//! Its two aperture numbers are the camera sample's second 2-D draw (after the film
//! position), taken in `CameraModel::sample`; a pinhole camera draws none, so its images
//! do not change.

use super::{clip_planes, loc_of, refuse_scale};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::sensor::{Camera, Film, ThinLens};
use crate::scene::sensors::perspective::parse_fov;

/// Mitsuba's replacement of a zero aperture radius (`dr::Epsilon<float>`, 2⁻²⁴).
pub const ZERO_APERTURE: f32 = 5.960_464_5e-8;

/// The `thinlens` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, film: &Film) -> SceneResult<Camera> {
    let to_world = props.transform("to_world")?.unwrap_or_default();
    refuse_scale(props, &to_world)?;
    let (near_clip, far_clip) = clip_planes(props)?;
    let aperture_radius = props
        .opt_float("aperture_radius")?
        .ok_or_else(|| props.err("thinlens needs \"aperture_radius\" (the lens radius in scene units; Mitsuba 3 has no default)"))?;
    if !(aperture_radius.is_finite() && aperture_radius >= 0.0) {
        return Err(loc_of(props, "aperture_radius").err(format!("\"aperture_radius\" must be a finite number ≥ 0, got {aperture_radius}")));
    }
    let aperture_radius = if aperture_radius == 0.0 { ZERO_APERTURE } else { aperture_radius };
    let focus_distance = props.float("focus_distance", far_clip)?;
    if !(focus_distance.is_finite() && focus_distance > 0.0) {
        return Err(loc_of(props, "focus_distance").err(format!("\"focus_distance\" must be a finite number > 0, got {focus_distance}")));
    }
    let aspect = film.width as f64 / film.height as f64;
    let (fov, fov_axis, x_fov) = parse_fov(props, aspect)?;
    Ok(Camera::ThinLens(ThinLens { to_world, fov, fov_axis, x_fov, aperture_radius, focus_distance, near_clip, far_clip }))
}
