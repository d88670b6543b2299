//! `radiancemeter`: the radiance L(x, ω) arriving at a point x from the direction −ω, i.e.
//! along the ray x + tω (t > 0) — one ray, weight 1, so the estimate of its single pixel
//! is the integrator's estimate of L along that ray, with its standard error.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `origin` | point | (0, 0, 0) | x (not with `to_world`) |
//! | `direction` | vector | (0, 0, 1) | ω, normalised (not with `to_world`) |
//! | `to_world` | transform | identity | x = to_world·(0, 0, 0), ω along to_world·(0, 0, 1) |
//! | `shutter_open`, `shutter_close` | float | | accepted |
//!
//! Its `<film>` must be 1×1 pixels (as in Mitsuba 3).

use std::sync::Arc;

use glam::Vec3;

use super::{shutter, SensorModel};
use crate::geometry::{Ray, Transform};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::sensor::{Camera, Film};

#[derive(Clone, Debug)]
pub struct RadianceMeter {
    pub origin: Vec3,
    /// Unit.
    pub direction: Vec3,
    to_world: Transform,
}

impl SensorModel for RadianceMeter {
    fn kind(&self) -> &'static str {
        "radiancemeter"
    }
    fn to_world(&self) -> &Transform {
        &self.to_world
    }
    fn ray(&self, _x: f32, _y: f32) -> Ray {
        Ray::new(self.origin, self.direction)
    }
}

/// The `radiancemeter` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, film: &Film) -> SceneResult<Camera> {
    one_pixel(props, film)?;
    shutter(props)?;
    let to_world = props.transform("to_world")?;
    let origin = props.opt_vector("origin")?;
    let direction = props.opt_vector("direction")?;
    let (origin, direction) = match to_world {
        Some(_) if origin.is_some() || direction.is_some() => return Err(props.loc.err("give either origin/direction or to_world, not both")),
        Some(t) => (t.point(Vec3::ZERO), t.vector(Vec3::Z)),
        None => (origin.unwrap_or(Vec3::ZERO), direction.unwrap_or(Vec3::Z)),
    };
    let direction = direction.try_normalize().filter(|d| d.is_finite()).ok_or_else(|| props.loc.err("the direction must be non-zero"))?;
    let up = if direction.y.abs() < 0.9 { Vec3::Y } else { Vec3::X };
    let to_world = Transform::look_at(origin, origin + direction, up).ok_or_else(|| props.loc.err("degenerate origin or direction"))?;
    Ok(Camera::Plugin(Arc::new(RadianceMeter { origin, direction, to_world })))
}

/// A meter measures one value: its film must be 1×1.
pub fn one_pixel(props: &Properties, film: &Film) -> SceneResult<()> {
    if (film.width, film.height) != (1, 1) {
        return Err(props.loc.err(format!("a {} measures one value: its film must be 1×1 pixels, not {}×{}", props.plugin, film.width, film.height)));
    }
    Ok(())
}
