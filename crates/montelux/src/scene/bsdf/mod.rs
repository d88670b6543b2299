//! BSDF building blocks and the non-diffuse materials, in the local shading frame.

pub mod types;
pub mod cosine;
pub mod fresnel;
pub mod dielectric;
pub mod thindielectric;
pub mod plastic;
pub mod microfacet;
pub mod conductor;
pub mod roughconductor;
// The wrapping BSDFs (mask, blendbsdf, normalmap, bumpmap) over a `nested::NestedBsdf`.
pub mod blend;
pub mod bumpmap;
pub mod mask;
pub mod nested;
pub mod normalmap;
pub mod roughplastic;
pub mod roughdielectric;
