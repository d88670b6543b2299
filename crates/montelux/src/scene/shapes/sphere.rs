//! `sphere`: an analytic sphere (geometry/sphere.rs): the unit sphere under
//! to_world · translate(center) (a similarity), scaled by |radius| about its centre.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `center` | point | (0, 0, 0) | |
//! | `radius` | float | 1 | non-zero; its square must stay finite and non-zero in f32 |

use glam::Vec3;

use crate::geometry::Sphere;
use crate::geometry::{Shape, Transform};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::properties::{Prop, Value};

/// The `sphere` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let center = props.opt_vector("center")?.unwrap_or(Vec3::ZERO);
    let radius = props.float("radius", 1.0)?;
    // checked as written (f64): 1e-200 is too small for f32, not zero
    let given = props.all().iter().find(|p| p.name == "radius");
    let written = match given {
        Some(Prop { value: Value::Float(v), .. }) => *v,
        Some(Prop { value: Value::Integer(v), .. }) => *v as f64,
        _ => radius as f64,
    };
    check_radius(written).map_err(|m| given.map_or(props.loc, |p| &p.loc).err(m))?;
    let t = to_world.compose(&Transform::translate(center));
    let unit = Sphere::from_transform(&t).map_err(|m| props.loc.err(m))?;
    let sphere = Sphere::new(unit.center, unit.radius * radius.abs()).map_err(|m| props.loc.err(m))?;
    // uv in the local frame of to_world, as Mitsuba's
    Ok(Shape::Sphere(Sphere { frame: unit.frame, ..sphere }))
}

/// A sphere's `radius`: non-zero, and small enough that its square (the sphere's area and
/// sampling density need it) stays finite in f32 — 1e30 is "too large", not "zero" (as the
/// scale transform it used to make said, its determinant r³ having overflowed).
fn check_radius(r: f64) -> Result<(), String> {
    if r == 0.0 {
        return Err("sphere radius must be non-zero".into());
    }
    let area = 4.0 * std::f64::consts::PI * r.powi(2);
    if !(r as f32).is_finite() || !(area as f32).is_finite() {
        return Err(format!("sphere radius {r:e} is too large (its square overflows f32)"));
    }
    if (area as f32) == 0.0 {
        return Err(format!("sphere radius {r:e} is too small (its square underflows f32)"));
    }
    Ok(())
}
