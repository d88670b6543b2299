//! Checks of the arguments that `render`, the radiance probes and the studies share: counts,
//! seeds and depths as the engine's integers, points as vectors, and the estimator chosen by
//! keyword as the engine's `MethodChoice` (whose rules decide). Errors are ValueErrors naming
//! the argument.

use glam::Vec3;
use pyo3::prelude::*;

use montelux::render::{IntegratorKind, Method, MethodChoice, Strategy, World};

use crate::arrays::vector;
use crate::errors::value_error;

pub(crate) fn positive_u32(name: &str, v: i64) -> PyResult<u32> {
    if v < 1 {
        return Err(value_error(format!("`{name}` must be ≥ 1, got {v}")));
    }
    u32::try_from(v).map_err(|_| value_error(format!("`{name}` must be at most {}, got {v}", u32::MAX)))
}

pub(crate) fn seed_of(seed: i128) -> PyResult<u64> {
    crate::errors::unsigned("seed", seed)
}

pub(crate) fn depth_of(name: &str, v: i64, min: i64) -> PyResult<i32> {
    if v < min || v > i32::MAX as i64 {
        return Err(value_error(format!("`{name}` must be ≥ {min}{}, got {v}", if min < 0 { " (−1: unbounded)" } else { "" })));
    }
    Ok(v as i32)
}

pub(crate) fn point_of(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec3> {
    let v = vector(py, obj, name)?;
    if v.len() != 3 {
        return Err(value_error(format!("`{name}` must have shape (3,), got ({},)", v.len())));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(value_error(format!("`{name}` must be finite, got {v:?}")));
    }
    Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
}

/// The estimator asked for: `integrator` "path" | "direct" | None (the scene's own, or
/// "direct" when a `strategy` is given); the engine's rules (`MethodChoice`) decide.
pub(crate) fn resolve_method(
    world: &World,
    integrator: Option<&str>,
    strategy: Option<&str>,
    max_depth: Option<i64>,
    rr_depth: Option<i64>,
) -> PyResult<Method> {
    let choice = method_choice(integrator, strategy, max_depth, rr_depth)?;
    check_scene_integrator(world, &choice)?;
    choice.resolve(&world.scene_integrator).map_err(|e| value_error(e.to_string()))
}

/// A scene whose own integrator the renderer lacks, rendered with no integrator chosen: say
/// which keyword picks one.
pub(crate) fn check_scene_integrator(world: &World, choice: &MethodChoice) -> PyResult<()> {
    let kind = world.scene_integrator.name();
    if choice.integrator.is_none() && choice.strategy.is_none() {
        if let Err(e) = Method::from_scene(&world.scene_integrator) {
            return Err(value_error(format!("the scene's integrator \"{kind}\": {e}; pass integrator=\"path\" or integrator=\"direct\"")));
        }
    }
    Ok(())
}

/// The keyword arguments of the estimator, as the engine's `MethodChoice`.
pub(crate) fn method_choice(integrator: Option<&str>, strategy: Option<&str>, max_depth: Option<i64>, rr_depth: Option<i64>) -> PyResult<MethodChoice> {
    let integrator = integrator.map(IntegratorKind::parse).transpose().map_err(|e| value_error(format!("`integrator`: {e}")))?;
    let strategy = strategy.map(Strategy::parse).transpose().map_err(|e| value_error(format!("`strategy`: {e}")))?;
    let max_depth = max_depth.map(|d| depth_of("max_depth", d, -1)).transpose()?;
    let rr_depth = rr_depth.map(|d| depth_of("rr_depth", d, 1)).transpose()?;
    Ok(MethodChoice { integrator, strategy, max_depth, rr_depth })
}
