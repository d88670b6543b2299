//! The plugin registry: Mitsuba's plugin names, per kind of element, and the constructor
//! each names — one line per plugin. The scene reader (load/mitsuba_xml.rs) looks a
//! plugin up here, hands it the element's [`Properties`] and a [`BsdfContext`], and checks
//! afterwards that every property was read.
//!
//! Adding a plugin: its file (parameter table in the header, `from_properties`, its math)
//! and its line below; a BSDF also a `Material` variant with its arms (scene/material.rs).

use super::bsdf::{blend, bumpmap, conductor, dielectric, diffuse, mask, normalmap, null, plastic, principled};
use super::bsdf::{roughconductor, roughdielectric, roughplastic, thindielectric, twosided};
use super::description::SceneBsdf;
use super::emitter::Emitter;
use super::emitters::{area, constant, directional, envmap, point, spot};
use super::error::SceneResult;
use super::films::hdrfilm;
use super::material::Material;
use super::properties::{BuildContext, Built, Properties};
use super::sensor::{Camera, Film, RFilter};
use super::sensors::{batch, irradiancemeter, orthographic, perspective, radiancemeter, thinlens};
use super::settings::Sampler;
use super::shapes::{cube, cylinder, disk, obj, ply, rectangle, serialized, sphere};
use super::spectra;
use super::textures::{bitmap, checkerboard, mesh_attribute, rawconstant, TexturePlugin};
use super::{rfilters, samplers};
use crate::geometry::{Shape, Transform};

/// What a BSDF constructor may ask besides [`BuildContext`]: the BSDFs built so far (a
/// wrapper takes the materials it wraps).
pub trait BsdfContext: BuildContext {
    fn bsdf(&self, i: usize) -> &SceneBsdf;
    /// Scene BSDF `i`'s material (a clone), or why the renderer cannot evaluate it.
    fn material(&self, i: usize) -> Built<Material> {
        self.bsdf(i).material.clone()
    }
}

pub type BsdfPlugin = fn(&Properties, &mut dyn BsdfContext) -> SceneResult<Built<Material>>;
pub type TexturePluginFn = fn(&Properties, &mut dyn BuildContext) -> SceneResult<TexturePlugin>;
/// A sensor plugin, given the film its `<sensor>` holds.
pub type SensorPluginFn = fn(&Properties, &mut dyn BuildContext, &Film) -> SceneResult<Camera>;
pub type ShapePluginFn = fn(&Properties, &mut dyn BuildContext, &Transform) -> SceneResult<Shape>;
pub type EmitterPluginFn = fn(&Properties, &mut dyn BuildContext) -> SceneResult<Emitter>;
pub type FilmPluginFn = fn(&Properties, &mut dyn BuildContext, Option<RFilter>) -> SceneResult<Film>;
pub type RFilterPluginFn = fn(&Properties) -> SceneResult<RFilter>;
pub type SamplerPluginFn = fn(&Properties) -> SceneResult<Sampler>;

/// `<bsdf type="…">`.
pub const BSDFS: &[(&str, BsdfPlugin)] = &[
    ("diffuse", |p, cx| Ok(diffuse::from_properties(p, cx)?.map(|reflectance| Material::Diffuse { reflectance }))),
    ("twosided", |p, cx| {
        let [f, b] = twosided::from_properties(p, cx)?;
        Ok((|| Ok(Material::TwoSided { bsdfs: Box::new([cx.material(f)?, cx.material(b)?]) }))())
    }),
    ("conductor", |p, cx| Ok(conductor::from_properties(p, cx)?.map(Material::Conductor))),
    ("roughconductor", |p, cx| Ok(roughconductor::from_properties(p, cx)?.map(Material::RoughConductor))),
    ("dielectric", |p, cx| Ok(dielectric::from_properties(p, cx)?.map(Material::Dielectric))),
    ("thindielectric", |p, cx| Ok(thindielectric::from_properties(p, cx)?.map(Material::ThinDielectric))),
    ("roughdielectric", |p, cx| Ok(roughdielectric::from_properties(p, cx)?.map(Material::RoughDielectric))),
    ("plastic", |p, cx| Ok(plastic::from_properties(p, cx)?.map(Material::Plastic))),
    ("roughplastic", |p, cx| Ok(roughplastic::from_properties(p, cx)?.map(Material::RoughPlastic))),
    ("mask", |p, cx| {
        let (opacity, n) = mask::from_properties(p, cx)?;
        Ok((|| Ok(Material::Mask { opacity: opacity?, nested: Box::new(cx.material(n)?) }))())
    }),
    ("bumpmap", |p, cx| {
        let (texture, scale, n) = bumpmap::from_properties(p, cx)?;
        Ok((|| Ok(Material::BumpMap { texture: texture?, scale, nested: Box::new(cx.material(n)?) }))())
    }),
    ("normalmap", |p, cx| {
        let (texture, n) = normalmap::from_properties(p, cx)?;
        Ok((|| Ok(Material::NormalMap { texture: texture?, nested: Box::new(cx.material(n)?) }))())
    }),
    ("blendbsdf", |p, cx| {
        let (weight, [a, b]) = blend::from_properties(p, cx)?;
        Ok((|| Ok(Material::Blend { weight: weight?, bsdfs: Box::new([cx.material(a)?, cx.material(b)?]) }))())
    }),
    ("null", |p, cx| null::from_properties(p, cx).map(|()| Ok(Material::Null))),
    ("principled", |p, cx| Ok(principled::from_properties(p, cx)?.map(|()| Material::Null))),
    ("principledthin", |p, cx| Ok(principled::from_properties(p, cx)?.map(|()| Material::Null))),
];

/// `<texture type="…">`.
pub const TEXTURES: &[(&str, TexturePluginFn)] = &[
    ("bitmap", bitmap::from_properties),
    ("checkerboard", checkerboard::from_properties),
    ("mesh_attribute", mesh_attribute::from_properties),
    ("rawconstant", rawconstant::from_properties),
];

/// `<spectrum type="…">`.
pub const SPECTRA: &[(&str, TexturePluginFn)] = &[
    ("uniform", spectra::uniform),
    ("srgb", spectra::srgb),
    ("regular", spectra::regular),
    ("irregular", spectra::irregular),
    ("blackbody", spectra::blackbody),
    ("rawconstant", rawconstant::from_properties),
];

/// `<sensor type="…">`.
pub const SENSORS: &[(&str, SensorPluginFn)] = &[
    ("perspective", perspective::from_properties),
    ("thinlens", thinlens::from_properties),
    ("orthographic", orthographic::from_properties),
    ("batch", batch::from_properties),
    ("radiancemeter", radiancemeter::from_properties),
    ("irradiancemeter", irradiancemeter::from_properties),
];

/// `<shape type="…">`, given its `to_world` (`shapegroup` and `instance` are the reader's).
pub const SHAPES: &[(&str, ShapePluginFn)] = &[
    ("obj", obj::from_properties),
    ("ply", ply::from_properties),
    ("serialized", serialized::from_properties),
    ("rectangle", rectangle::from_properties),
    ("cube", cube::from_properties),
    ("sphere", sphere::from_properties),
    ("disk", disk::from_properties),
    ("cylinder", cylinder::from_properties),
];

/// `<emitter type="…">` (`area` only nested in a shape).
pub const EMITTERS: &[(&str, EmitterPluginFn)] = &[
    ("area", area::from_properties),
    ("point", point::from_properties),
    ("spot", spot::from_properties),
    ("constant", constant::from_properties),
    ("envmap", envmap::from_properties),
    ("directional", directional::from_properties),
];

/// `<film type="…">`, given its nested `<rfilter>`.
pub const FILMS: &[(&str, FilmPluginFn)] = &[("hdrfilm", hdrfilm::from_properties)];

/// `<rfilter type="…">`.
pub const RFILTERS: &[(&str, RFilterPluginFn)] = &[("box", rfilters::box_filter), ("gaussian", rfilters::gaussian), ("tent", rfilters::tent)];

/// `<sampler type="…">`.
pub const SAMPLERS: &[(&str, SamplerPluginFn)] = &[
    ("independent", samplers::independent),
    ("stratified", samplers::stratified),
    ("multijitter", samplers::multijitter),
    ("ldsampler", samplers::ldsampler),
    ("orthogonal", samplers::orthogonal),
];

/// The constructor `name` of a table.
pub fn find<F: Copy>(table: &[(&str, F)], name: &str) -> Option<F> {
    table.iter().find(|(n, _)| *n == name).map(|(_, f)| *f)
}

/// The plugin names of a table, in order (for "supported: …" messages).
pub fn names<F>(table: &[(&'static str, F)]) -> Vec<&'static str> {
    table.iter().map(|(n, _)| *n).collect()
}
