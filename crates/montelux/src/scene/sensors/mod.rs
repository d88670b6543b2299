//! The sensor plugins, one file each: what measures the light. A sensor plugin gives a
//! `sensor::Camera`: the pinhole cameras as described values (evaluated by
//! `render::camera::CameraModel`), any other sensor as a [`SensorModel`] it implements
//! itself, so that adding one is its file and its registry line.

pub mod irradiancemeter;
pub mod orthographic;
pub mod perspective;
pub mod radiancemeter;

use glam::Vec2;

use crate::geometry::{Ray, Shape, Transform};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

/// A sensor that generates its own rays (not in the hot loop: one call per camera sample).
pub trait SensorModel: Send + Sync + std::fmt::Debug {
    /// Mitsuba's plugin name.
    fn kind(&self) -> &'static str;
    /// Sensor to world (its origin and +z viewing direction, for summaries).
    fn to_world(&self) -> &Transform;
    /// The ray through film position (x, y) (pixels of the full film).
    fn ray(&self, x: f32, y: f32) -> Ray;
    /// For sensors that need more random numbers than the film position (a point and a
    /// direction on a surface): the sample's ray and its weight, drawing 2-D uniforms from
    /// `next_2d`; `shapes` are the scene's, by index. None: `ray(x, y)` as it is, weight 1.
    fn sample(&self, _film_ray: &Ray, _shapes: &[Shape], _next_2d: &mut dyn FnMut() -> Vec2) -> Option<(Ray, f32)> {
        None
    }
}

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
