//! What a light gives back: a sample towards it from a reference point, and what lights
//! read of the world to make one.

use glam::Vec3;

use crate::geometry::Shape;
use crate::scene::texture::RenderTexture;

/// What lights read of the world: the shapes (area lights) and the textures (textured
/// area lights, spot projections).
#[derive(Clone, Copy, Debug)]
pub struct LightContext<'a> {
    pub shapes: &'a [Shape],
    pub textures: &'a [RenderTexture],
}

/// A direction towards a light from a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the reference point to the light.
    pub wi: Vec3,
    /// The point on the light (for shadow rays); unused when `infinite`.
    pub p: Vec3,
    /// Radiance arriving along −wi (for a Dirac light: the irradiance it delivers).
    pub radiance: Vec3,
    /// Solid-angle density of wi (1 for Dirac lights).
    pub pdf: f32,
    pub delta: bool,
    /// At infinite distance (environment, directional): the shadow ray has no end.
    pub infinite: bool,
}
