//! `batch`: several sensors rendered side by side into one film (Mitsuba 3's
//! src/sensors/batch.cpp). With n sub-sensors and a W × H film (W a multiple of n), a
//! film position x ∈ [0, W) picks sub-sensor i = min(⌊x·n/W⌋, n − 1), which maps
//! x − i·W/n on its own film of W/n × H pixels (its `fov` and `fov_axis` resolved, as in
//! Mitsuba, against the aspect of the film it was given, by default 768 × 576, before
//! being drawn on W/n × H). The sub-sensors' own films and samplers are ignored; the
//! batch's film and sampler are the render's.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | (nested `<sensor>`s) | sensor | — (at least one) | `perspective` or `orthographic`, left to right |
//! | `srf` | spectrum | | refused (RGB renders only) |
//!
//! Its film may not have a crop window (montelux; Mitsuba resets the sub-films' crops).
//! Sub-sensors that draw their own numbers (`thinlens`, the meters) are refused for now.

use super::loc_of;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::sensor::{Camera, Film};

/// The `batch` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, film: &Film) -> SceneResult<Camera> {
    if props.has("srf") {
        return Err(loc_of(props, "srf").err("\"srf\" (a sensor response function) is not supported: montelux renders RGB"));
    }
    let subs = cx.take_nested_sensors();
    if subs.is_empty() {
        return Err(props.err("batch needs at least one nested <sensor>"));
    }
    let n = subs.len() as u32;
    if !film.width.is_multiple_of(n) {
        return Err(props.err(format!("batch: the film's \"width\" ({}) must be a multiple of the number of nested sensors ({n})", film.width)));
    }
    if (film.crop_offset_x, film.crop_offset_y, film.crop_width, film.crop_height) != (0, 0, film.width, film.height) {
        return Err(props.err("batch: a crop window on its film is not supported"));
    }
    let mut cameras = Vec::with_capacity(subs.len());
    for s in subs {
        match s.camera {
            c @ (Camera::Perspective(_) | Camera::Orthographic(_)) => cameras.push(c),
            c => return Err(props.err(format!("batch: a nested {} sensor is not supported yet (perspective and orthographic are)", c.kind()))),
        }
    }
    Ok(Camera::Batch(cameras))
}
