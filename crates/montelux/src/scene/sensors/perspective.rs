//! `perspective`: the pinhole camera, looking along +z of `to_world` with +y up (evaluated by
//! `render::camera::CameraModel`). A film point (x, y) ∈ [0,1]² maps to the camera-space
//! direction ∝ ((½ − x)·2 tan(fov_x/2), (½ − y)·2 tan(fov_x/2)/aspect, 1), shifted by the
//! principal-point offsets (in film units); rays start on the near plane, end on the far one.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `to_world` | transform | identity | camera to world (`lookat` …), rigid: a scale is refused, as in Mitsuba 3 |
//! | `fov` | float | — | field of view in degrees along `fov_axis` (or `focal_length`) |
//! | `fov_axis` | string | `x` | `x`, `y`, `diagonal`, `smaller` or `larger` |
//! | `focal_length` | string | `50mm` | 35 mm equivalent: fov = 2 atan(√(36² + 24²) / 2f), diagonal |
//! | `principal_point_offset_x`, `_y` | float | 0 | shift of the principal point (film units) |
//! | `near_clip`, `far_clip` | float | 0.01, 10⁴ | the clip planes |
//! | `focus_distance` | float | `far_clip` | accepted (a pinhole has no focus) |
//! | `shutter_open`, `shutter_close` | float | | accepted |

use super::{clip_planes, refuse_scale};
use crate::geometry::Transform;
use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::properties::{parse_f64, BuildContext, Properties};
use crate::scene::sensor::{Camera, Film, FovAxis, Perspective};

/// The `perspective` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, film: &Film) -> SceneResult<Camera> {
    let to_world = props.transform("to_world")?.unwrap_or_default();
    refuse_scale(props, &to_world)?;
    let (near_clip, far_clip) = clip_planes(props)?;
    let aspect = film.width as f64 / film.height as f64;
    let focus_distance = props.float("focus_distance", far_clip)?;
    let (fov, fov_axis, x_fov) = parse_fov(props, aspect)?;
    Ok(Camera::Perspective(Perspective {
        to_world,
        fov,
        fov_axis,
        x_fov,
        principal_point_offset_x: props.float("principal_point_offset_x", 0.0)?,
        principal_point_offset_y: props.float("principal_point_offset_y", 0.0)?,
        near_clip,
        far_clip,
        focus_distance,
    }))
}

/// The camera of a scene without a `<sensor>` (Mitsuba's: 50 mm, at the origin looking +z).
pub fn default_camera(film: &Film) -> Camera {
    let aspect = film.width as f64 / film.height as f64;
    let fov = 2.0 * ((36f64 * 36.0 + 24.0 * 24.0).sqrt() / 100.0).atan().to_degrees();
    let half = (0.5 * fov.to_radians()).tan();
    let width = 2.0 * half / (1.0 + 1.0 / (aspect * aspect)).sqrt();
    let x_fov = 2.0 * (width * 0.5).atan().to_degrees();
    Camera::Perspective(Perspective {
        to_world: Transform::IDENTITY,
        fov: fov as f32,
        fov_axis: FovAxis::Diagonal,
        x_fov: x_fov as f32,
        principal_point_offset_x: 0.0,
        principal_point_offset_y: 0.0,
        near_clip: 0.01,
        far_clip: 1e4,
        focus_distance: 1e4,
    })
}

/// Mitsuba's `parse_fov`: (fov as given, its axis, the horizontal fov) in degrees.
pub fn parse_fov(props: &Properties, aspect: f64) -> SceneResult<(f32, FovAxis, f32)> {
    if props.has("fov") && props.has("focal_length") {
        return Err(props.err("give either fov or focal_length, not both"));
    }
    let (fov, axis) = if let Some(f) = props.opt_float("fov")? {
        let axis = match props.opt_string("fov_axis")? {
            None => FovAxis::X,
            Some((s, loc)) => match s.to_ascii_lowercase().as_str() {
                "x" => FovAxis::X,
                "y" => FovAxis::Y,
                "diagonal" => FovAxis::Diagonal,
                "smaller" => FovAxis::Smaller,
                "larger" => FovAxis::Larger,
                _ => return Err(loc.err(format!("fov_axis must be x, y, diagonal, smaller or larger, not {}", excerpt(&s)))),
            },
        };
        (f as f64, axis)
    } else {
        props.opt_string("fov_axis")?;
        let (f, loc) = props.opt_string("focal_length")?.unwrap_or(("50mm".into(), props.loc));
        let num = f.strip_suffix("mm").unwrap_or(&f);
        let mm = parse_f64(num).map_err(|_| loc.err(format!("could not parse focal_length {} (expected e.g. \"50mm\")", excerpt(&f))))?;
        if mm <= 0.0 {
            return Err(loc.err(format!("focal_length must be positive, got {}", excerpt(&f))));
        }
        (2.0 * ((36f64 * 36.0 + 24.0 * 24.0).sqrt() / (2.0 * mm)).atan().to_degrees(), FovAxis::Diagonal)
    };
    let resolved = match axis {
        FovAxis::Smaller if aspect > 1.0 => FovAxis::Y,
        FovAxis::Smaller => FovAxis::X,
        FovAxis::Larger if aspect > 1.0 => FovAxis::X,
        FovAxis::Larger => FovAxis::Y,
        a => a,
    };
    let half = (0.5 * fov.to_radians()).tan();
    let x_fov = match resolved {
        FovAxis::Y => 2.0 * (half * aspect).atan().to_degrees(),
        FovAxis::Diagonal => {
            let width = 2.0 * half / (1.0 + 1.0 / (aspect * aspect)).sqrt();
            2.0 * (width * 0.5).atan().to_degrees()
        }
        _ => fov,
    };
    if !(x_fov > 0.0 && x_fov < 180.0 && fov > 0.0 && fov < 180.0) {
        return Err(props.err(format!("the field of view must lie in (0, 180) degrees, got {fov} (horizontal {x_fov})")));
    }
    Ok((fov as f32, axis, x_fov as f32))
}
