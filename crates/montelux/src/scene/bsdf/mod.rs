//! The BSDF plugins, one file each (its parameter table in its header, `from_properties`
//! reading them, and its math), and their building blocks (fresnel, microfacet, cosine,
//! ior, nested, types), in the local shading frame. The registry (scene/registry.rs) names
//! them; its BSDF list generates the `Material` enum that dispatches to them.

pub mod conductor;
pub mod cosine;
pub mod dielectric;
pub mod diffuse;
pub mod fresnel;
pub mod hair;
pub mod ior;
pub mod measured;
pub mod microfacet;
pub mod null;
pub mod plastic;
pub mod pplastic;
pub mod principled;
pub mod principledhelpers;
pub mod principledthin;
pub mod roughconductor;
pub mod thindielectric;
pub mod twosided;
pub mod types;
// The wrapping BSDFs (mask, blendbsdf, normalmap, bumpmap) over a `nested::NestedBsdf`.
pub mod blend;
pub mod bumpmap;
pub mod mask;
pub mod nested;
pub mod normalmap;
pub mod roughdielectric;
pub mod roughplastic;
