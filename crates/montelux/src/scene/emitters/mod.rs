//! The emitter plugins, one file each (its parameter table in its header, `from_properties`
//! reading them, and its math: sampling, evaluation, power), and what they share (types:
//! the [`Emission`](types::Emission) trait and the light sample; triangles: a mesh emitter's
//! sampling table). The registry (scene/registry.rs) names them.

pub mod area;
pub mod constant;
pub mod directional;
pub mod envmap;
pub mod point;
pub mod projector;
#[cfg(test)]
mod ray_tests;
pub mod spot;
pub mod sun_position;
pub mod sunsky;
pub mod triangles;
pub mod types;
