//! Light sources as described in the scene file. Radiance L (W·m⁻²·sr⁻¹) for area,
//! constant and environment emitters; intensity I (W·sr⁻¹) for point and spot lights, whose
//! irradiance at distance r is I cosθ / r²; irradiance E (W·m⁻²) for directional lights.

use std::path::PathBuf;
use std::sync::Arc;

use glam::Vec3;

use super::spectrum::SpectrumParam;
use crate::geometry::Transform;
use crate::image::Image;

#[derive(Clone, Debug)]
pub enum Emitter {
    /// Uniform emission from the front side of shape `shape` (index into `Scene::shapes`).
    Area {
        radiance: SpectrumParam,
        shape: usize,
    },
    Point {
        position: Vec3,
        intensity: SpectrumParam,
    },
    /// Cone along +z of `to_world`: full intensity within `beam_width`, falling off smoothly
    /// to zero at `cutoff_angle` (degrees); `texture` (index) projected over the cone.
    Spot {
        to_world: Transform,
        intensity: SpectrumParam,
        cutoff_angle: f32,
        beam_width: f32,
        texture: Option<usize>,
    },
    /// The same radiance from every direction.
    Constant {
        radiance: SpectrumParam,
    },
    /// Lat-long environment image times `scale`, oriented by `to_world`.
    Envmap {
        filename: PathBuf,
        image: Arc<Image>,
        scale: f32,
        to_world: Transform,
    },
    /// Parallel light travelling along `direction` (unit).
    Directional {
        direction: Vec3,
        irradiance: SpectrumParam,
    },
}

impl Emitter {
    pub fn kind(&self) -> &'static str {
        match self {
            Emitter::Area { .. } => "area",
            Emitter::Point { .. } => "point",
            Emitter::Spot { .. } => "spot",
            Emitter::Constant { .. } => "constant",
            Emitter::Envmap { .. } => "envmap",
            Emitter::Directional { .. } => "directional",
        }
    }
}
