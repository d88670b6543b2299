//! montelux: a Monte Carlo light-transport engine and the integration toolkit beneath it.
//! No Python, no terminal, no process exit: errors are values.

pub mod geometry;
pub mod image;
pub mod input;
pub mod mc;
pub mod render;
pub mod scene;
