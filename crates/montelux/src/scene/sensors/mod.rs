//! The sensor plugins, one file each: what measures the light. A sensor plugin gives a
//! `sensor::Camera`: the pinhole cameras as described values (evaluated by
//! `render::camera::CameraModel`), any other sensor as a `sensor::SensorModel` it implements
//! itself, so that adding one is its file and its registry line.

pub mod irradiancemeter;
pub mod orthographic;
pub mod perspective;
pub mod radiancemeter;

use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;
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
