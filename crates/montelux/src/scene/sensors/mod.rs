//! The sensor plugins, one file each: what measures the light. A sensor plugin gives a
//! `sensor::Camera`: the pinhole cameras as described values (evaluated by
//! `render::camera::CameraModel`), any other sensor as a `sensor::SensorModel` it implements
//! itself, so that adding one is its file and its registry line.

pub mod batch;
pub mod irradiancemeter;
pub mod orthographic;
pub mod perspective;
pub mod radiancemeter;
pub mod thinlens;

use crate::geometry::Transform;
use crate::scene::error::SceneResult;
use crate::scene::properties::{Loc, Properties};
pub use crate::scene::sensor::SensorModel;

/// `near_clip` and `far_clip` (0 < near < far), and the accepted shutter times.
pub fn clip_planes(props: &Properties) -> SceneResult<(f32, f32)> {
    let near_clip = props.float("near_clip", 0.01)?;
    let far_clip = props.float("far_clip", 1e4)?;
    if !(near_clip > 0.0 && far_clip > near_clip) {
        return Err(props.loc.err(format!("need 0 < near_clip < far_clip, got {near_clip} and {far_clip}")));
    }
    shutter(props)?;
    Ok((near_clip, far_clip))
}

/// `shutter_open`, `shutter_close`: accepted (no motion blur).
pub fn shutter(props: &Properties) -> SceneResult<()> {
    props.opt_float("shutter_open")?;
    props.opt_float("shutter_close")?;
    Ok(())
}

/// Mitsuba's `has_scale` test of a projective camera's `to_world`: the linear part M must
/// satisfy |(M Mᵀ)ᵢⱼ − δᵢⱼ| ≤ 10⁻³ (a rotation or reflection), else "scale factors … are not
/// allowed".
pub fn refuse_scale(props: &Properties, to_world: &Transform) -> SceneResult<()> {
    let m = glam::Mat3::from_mat4(to_world.matrix);
    let g = m * m.transpose();
    let worst = (0..3).flat_map(|i| (0..3).map(move |j| (i, j))).map(|(i, j)| (g.col(j)[i] - if i == j { 1.0 } else { 0.0 }).abs()).fold(0.0f32, f32::max);
    if !(worst <= 1e-3) {
        return Err(loc_of(props, "to_world").err(format!(
            "\"to_world\" of a {} camera must be rigid (rotation, reflection, translation): scale factors are not allowed, as in Mitsuba 3 (|M·Mᵀ − I| = {worst:.3})",
            props.plugin
        )));
    }
    Ok(())
}

/// Where parameter `name` was written (the element when it was not).
pub fn loc_of<'a>(props: &Properties<'a>, name: &str) -> &'a Loc {
    props.all().iter().find(|p| p.name == name).map_or(props.loc, |p| &p.loc)
}
