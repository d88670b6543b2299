//! Scenes: what a scene file describes (shapes, materials, emitters, textures, the sensor
//! and film, the sampler and integrator settings), loaded into one `Scene`.

pub mod error;
pub mod load;

pub use error::{SceneError, SceneResult};
