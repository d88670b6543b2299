//! The plugin registry: Mitsuba's plugin names, per kind of element, and the constructor
//! each names — one line per plugin. The scene reader (load/mitsuba_xml.rs) looks a
//! plugin up here, hands it the element's [`Properties`] and a context, and checks
//! afterwards that every property was read.
//!
//! Adding a plugin: its file (parameter table in the header, `from_properties`, its math)
//! and its line below. A BSDF's line also names its type (it implements
//! [`Bsdf`](super::bsdf::types::Bsdf)): the list generates the closed enum [`Material`] the
//! renderer matches on, its dispatch, and the `BSDFS` table.

use glam::{Vec2, Vec3};

use super::bsdf::hair;
use super::bsdf::nested::BsdfContext;
use super::bsdf::types::{Bsdf, BsdfSample, MaterialContext};
use super::bsdf::{blend, bumpmap, conductor, dielectric, diffuse, mask, measured, normalmap, null, plastic, pplastic, principled, principledthin};
use super::bsdf::{roughconductor, roughdielectric, roughplastic, thindielectric, twosided};
use super::emitters::types::{BoundingSphere, Emission, LightContext, LightSample, RaySample};
use super::emitters::{area, constant, directional, envmap, point, projector, spot, sunsky};
use super::error::SceneResult;
use super::films::hdrfilm;
use super::integrators::{self, IntegratorContext};
use super::media::{heterogeneous, homogeneous, Medium};
use super::phase::{blendphase, hg, isotropic, rayleigh, tabphase, Phase, PhaseContext};
use super::properties::{BuildContext, Built, Properties};
use super::sensor::{Camera, Film, RFilter};
use super::sensors::{batch, irradiancemeter, orthographic, perspective, radiancemeter, thinlens};
use super::settings::Sampler;
use super::shapes::{bsplinecurve, cube, cylinder, disk, ellipsoids, ellipsoidsmesh, linearcurve, obj, ply, rectangle, sdfgrid, serialized, sphere};
use super::spectra;
use super::textures::{bitmap, checkerboard, mesh_attribute, rawconstant, TexturePlugin};
use super::volumes::{constvolume, gridvolume, Volume};
use super::{rfilters, samplers};
use std::sync::Arc;

use crate::geometry::{Shape, Transform};

pub type BsdfPlugin = fn(&Properties, &mut dyn BsdfContext<Material>) -> SceneResult<Built<Material>>;
pub type TexturePluginFn = fn(&Properties, &mut dyn BuildContext) -> SceneResult<TexturePlugin>;
/// A sensor plugin, given the film its `<sensor>` holds.
pub type SensorPluginFn = fn(&Properties, &mut dyn BuildContext, &Film) -> SceneResult<Camera>;
pub type ShapePluginFn = fn(&Properties, &mut dyn BuildContext, &Transform) -> SceneResult<Shape>;
pub type EmitterPluginFn = fn(&Properties, &mut dyn BuildContext) -> SceneResult<Built<Emitter>>;
pub type FilmPluginFn = fn(&Properties, &mut dyn BuildContext, Option<RFilter>) -> SceneResult<Film>;
pub type RFilterPluginFn = fn(&Properties) -> SceneResult<RFilter>;
pub type SamplerPluginFn = fn(&Properties) -> SceneResult<Sampler>;

/// The BSDF list → `enum Material` (one variant per evaluated BSDF), `impl Bsdf for
/// Material` (a match forwarding to the variant; the first variant's `sample` and
/// `eval_and_pdf` are inlined into the renderer's loop, the rest dispatched out of line) and
/// `BSDFS` (the evaluated ones, then those read and refused at render time).
macro_rules! bsdf_registry {
    (
        $hot_name:literal => $Hot:ident($hot_ty:ty, $hot_ctor:path),
        $($name:literal => $Var:ident($ty:ty, $ctor:path),)*
        refused: $($refused_name:literal => $refused_ctor:path,)*
    ) => {
        /// The closed set of BSDFs the renderer evaluates (generated from the registry).
        /// Wrappers hold what they wrap; a `twosided` at the top of a shape's BSDF is
        /// resolved by the world into a front and a back material.
        #[derive(Clone, Debug, PartialEq)]
        pub enum Material {
            $Hot($hot_ty),
            $($Var($ty),)*
        }

        impl Material {
            #[inline(never)]
            fn sample_dispatch(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
                match self {
                    Material::$Hot(b) => Bsdf::sample(b, mc, wi, u1, u2),
                    $(Material::$Var(b) => Bsdf::sample(b, mc, wi, u1, u2),)*
                }
            }
        }

        impl Bsdf for Material {
            fn is_smooth(&self) -> bool {
                match self {
                    Material::$Hot(b) => Bsdf::is_smooth(b),
                    $(Material::$Var(b) => Bsdf::is_smooth(b),)*
                }
            }
            #[inline]
            fn eval(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3 {
                match self {
                    Material::$Hot(b) => Bsdf::eval(b, mc, wi, wo),
                    $(Material::$Var(b) => Bsdf::eval(b, mc, wi, wo),)*
                }
            }
            #[inline]
            fn pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32 {
                match self {
                    Material::$Hot(b) => Bsdf::pdf(b, mc, wi, wo),
                    $(Material::$Var(b) => Bsdf::pdf(b, mc, wi, wo),)*
                }
            }
            #[inline(always)]
            fn sample(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
                match self {
                    Material::$Hot(b) => Bsdf::sample(b, mc, wi, u1, u2),
                    _ => self.sample_dispatch(mc, wi, u1, u2),
                }
            }
            #[inline(always)]
            fn eval_and_pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> (Vec3, Option<f32>) {
                match self {
                    Material::$Hot(b) => Bsdf::eval_and_pdf(b, mc, wi, wo),
                    _ => (self.eval(mc, wi, wo), None),
                }
            }
            fn may_pass(&self) -> bool {
                match self {
                    Material::$Hot(b) => Bsdf::may_pass(b),
                    $(Material::$Var(b) => Bsdf::may_pass(b),)*
                }
            }
            fn null_transmission(&self, mc: &MaterialContext) -> Vec3 {
                match self {
                    Material::$Hot(b) => Bsdf::null_transmission(b, mc),
                    $(Material::$Var(b) => Bsdf::null_transmission(b, mc),)*
                }
            }
        }

        /// `<bsdf type="…">`.
        pub const BSDFS: &[(&str, BsdfPlugin)] = &[
            ($hot_name, |p, cx| Ok($hot_ctor(p, cx)?.map(|b| Material::$Hot(b.into())))),
            $(($name, |p, cx| Ok($ctor(p, cx)?.map(|b| Material::$Var(b.into())))),)*
            $(($refused_name, |p, cx| Ok($refused_ctor(p, cx)?.map(|never| match never {}))),)*
        ];
    };
}

bsdf_registry! {
    "diffuse" => Diffuse(diffuse::Diffuse, diffuse::from_properties),
    "twosided" => TwoSided(twosided::TwoSided<Material>, twosided::from_properties),
    "conductor" => Conductor(conductor::Conductor, conductor::from_properties),
    "roughconductor" => RoughConductor(roughconductor::RoughConductor, roughconductor::from_properties),
    "dielectric" => Dielectric(dielectric::Dielectric, dielectric::from_properties),
    "thindielectric" => ThinDielectric(thindielectric::ThinDielectric, thindielectric::from_properties),
    "roughdielectric" => RoughDielectric(roughdielectric::RoughDielectric, roughdielectric::from_properties),
    "plastic" => Plastic(plastic::Plastic, plastic::from_properties),
    "roughplastic" => RoughPlastic(Box<roughplastic::RoughPlastic>, roughplastic::from_properties),
    "mask" => Mask(mask::Mask<Material>, mask::from_properties),
    "bumpmap" => BumpMap(bumpmap::BumpMap<Material>, bumpmap::from_properties),
    "normalmap" => NormalMap(normalmap::NormalMap<Material>, normalmap::from_properties),
    "blendbsdf" => Blend(blend::Blend<Material>, blend::from_properties),
    "null" => Null(null::Null, null::from_properties),
    "principled" => Principled(Box<principled::Principled>, principled::from_properties),
    "principledthin" => PrincipledThin(Box<principledthin::PrincipledThin>, principledthin::from_properties),
    "pplastic" => PPlastic(pplastic::PPlastic, pplastic::from_properties),
    "measured" => Measured(Box<measured::Measured>, measured::from_properties),
    "hair" => Hair(hair::Hair, hair::from_properties),
    refused:
}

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
    ("sdfgrid", sdfgrid::from_properties),
    ("ellipsoids", ellipsoids::from_properties),
    ("ellipsoidsmesh", ellipsoidsmesh::from_properties),
    ("linearcurve", linearcurve::from_properties),
    ("bsplinecurve", bsplinecurve::from_properties),
];

/// The emitter list → `enum Emitter` (one variant per plugin), `impl Emission for Emitter`
/// (a match forwarding to the variant; the first variant's `sample` inlined into the
/// renderer's loop) and `EMITTERS` (name → constructor, and whether it emits from the
/// surface of the shape it is written in).
macro_rules! emitter_registry {
    (
        $hot_name:literal => $Hot:ident($hot_ty:ty, $hot_ctor:path),
        $($name:literal => $Var:ident($ty:ty, $ctor:path),)*
    ) => {
        /// The scene's emitters as the renderer samples them (generated from the registry).
        #[derive(Clone, Debug)]
        pub enum Emitter {
            $Hot($hot_ty),
            $($Var($ty),)*
        }

        impl Emitter {
            /// Its plugin name.
            pub fn kind(&self) -> &'static str {
                match self {
                    Emitter::$Hot(_) => $hot_name,
                    $(Emitter::$Var(_) => $name,)*
                }
            }

            #[inline(never)]
            fn sample_dispatch(&self, ctx: &LightContext, x: Vec3, u: Vec2, u_choice: f32) -> Option<LightSample> {
                match self {
                    Emitter::$Hot(e) => Emission::sample(e, ctx, x, u, u_choice),
                    $(Emitter::$Var(e) => Emission::sample(e, ctx, x, u, u_choice),)*
                }
            }
        }

        impl Emission for Emitter {
            #[inline(always)]
            fn sample(&self, ctx: &LightContext, x: Vec3, u: Vec2, u_choice: f32) -> Option<LightSample> {
                match self {
                    Emitter::$Hot(e) => Emission::sample(e, ctx, x, u, u_choice),
                    _ => self.sample_dispatch(ctx, x, u, u_choice),
                }
            }
            fn power(&self, ctx: &LightContext, scene_radius: f32) -> Vec3 {
                match self {
                    Emitter::$Hot(e) => Emission::power(e, ctx, scene_radius),
                    $(Emitter::$Var(e) => Emission::power(e, ctx, scene_radius),)*
                }
            }
            fn is_delta(&self) -> bool {
                match self {
                    Emitter::$Hot(e) => Emission::is_delta(e),
                    $(Emitter::$Var(e) => Emission::is_delta(e),)*
                }
            }
            fn is_infinite(&self) -> bool {
                match self {
                    Emitter::$Hot(e) => Emission::is_infinite(e),
                    $(Emitter::$Var(e) => Emission::is_infinite(e),)*
                }
            }
            fn is_environment(&self) -> bool {
                match self {
                    Emitter::$Hot(e) => Emission::is_environment(e),
                    $(Emitter::$Var(e) => Emission::is_environment(e),)*
                }
            }
            fn position(&self) -> Option<Vec3> {
                match self {
                    Emitter::$Hot(e) => Emission::position(e),
                    $(Emitter::$Var(e) => Emission::position(e),)*
                }
            }
            #[inline]
            fn pdf(&self, ctx: &LightContext, x: Vec3, p: Vec3, n: Vec3) -> f32 {
                match self {
                    Emitter::$Hot(e) => Emission::pdf(e, ctx, x, p, n),
                    $(Emitter::$Var(e) => Emission::pdf(e, ctx, x, p, n),)*
                }
            }
            #[inline]
            fn pdf_direction(&self, d: Vec3) -> f32 {
                match self {
                    Emitter::$Hot(e) => Emission::pdf_direction(e, d),
                    $(Emitter::$Var(e) => Emission::pdf_direction(e, d),)*
                }
            }
            #[inline]
            fn eval_direction(&self, d: Vec3) -> Vec3 {
                match self {
                    Emitter::$Hot(e) => Emission::eval_direction(e, d),
                    $(Emitter::$Var(e) => Emission::eval_direction(e, d),)*
                }
            }
            #[inline]
            fn emitted(&self, ctx: &LightContext, uv: Vec2, n: Vec3, w: Vec3) -> Vec3 {
                match self {
                    Emitter::$Hot(e) => Emission::emitted(e, ctx, uv, n, w),
                    $(Emitter::$Var(e) => Emission::emitted(e, ctx, uv, n, w),)*
                }
            }
            fn on_shape(&mut self, index: u32, shape: &Shape, flip: bool) {
                match self {
                    Emitter::$Hot(e) => Emission::on_shape(e, index, shape, flip),
                    $(Emitter::$Var(e) => Emission::on_shape(e, index, shape, flip),)*
                }
            }
            fn samples_rays(&self) -> bool {
                match self {
                    Emitter::$Hot(e) => Emission::samples_rays(e),
                    $(Emitter::$Var(e) => Emission::samples_rays(e),)*
                }
            }
            #[inline]
            fn sample_ray(&self, ctx: &LightContext, sphere: &BoundingSphere, u_pos: Vec2, u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
                match self {
                    Emitter::$Hot(e) => Emission::sample_ray(e, ctx, sphere, u_pos, u_choice, u_dir),
                    $(Emitter::$Var(e) => Emission::sample_ray(e, ctx, sphere, u_pos, u_choice, u_dir),)*
                }
            }
        }

        /// `<emitter type="…">`: the constructor, and whether the emitter is written in a
        /// `<shape>` (it emits from that shape's surface).
        pub const EMITTERS: &[(&str, (EmitterPluginFn, bool))] = &[
            ($hot_name, (|p, cx| Ok($hot_ctor(p, cx)?.map(|e| Emitter::$Hot(e.into()))), <$hot_ty as Emission>::ON_SURFACE)),
            $(($name, (|p, cx| Ok($ctor(p, cx)?.map(|e| Emitter::$Var(e.into()))), <$ty as Emission>::ON_SURFACE)),)*
        ];
    };
}

emitter_registry! {
    "area" => Area(area::AreaLight, area::from_properties),
    "point" => Point(point::PointLight, point::from_properties),
    "spot" => Spot(spot::SpotLight, spot::from_properties),
    "constant" => Constant(constant::ConstantLight, constant::from_properties),
    "envmap" => Envmap(Arc<envmap::EnvmapLight>, envmap::from_properties),
    "directional" => Directional(directional::DirectionalLight, directional::from_properties),
    "projector" => Projector(projector::ProjectorLight, projector::from_properties),
    "sunsky" => Sunsky(Arc<sunsky::SunskyLight>, sunsky::from_properties),
}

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

// ---------------------------------------------------------------- media

pub type VolumePluginFn = fn(&Properties, &mut dyn BuildContext) -> SceneResult<Volume>;
pub type PhasePluginFn = fn(&Properties, &mut dyn PhaseContext) -> SceneResult<Phase>;
pub type MediumPluginFn = fn(&Properties, &mut dyn PhaseContext) -> SceneResult<Built<Medium>>;

/// `<volume type="…">`.
pub const VOLUMES: &[(&str, VolumePluginFn)] = &[("constvolume", constvolume::from_properties), ("gridvolume", gridvolume::from_properties)];

/// `<phase type="…">`.
pub const PHASES: &[(&str, PhasePluginFn)] = &[
    ("isotropic", isotropic::from_properties),
    ("hg", hg::from_properties),
    ("rayleigh", rayleigh::from_properties),
    ("blendphase", blendphase::from_properties),
    ("tabphase", tabphase::from_properties),
];

/// `<medium type="…">`.
pub const MEDIA: &[(&str, MediumPluginFn)] = &[("homogeneous", homogeneous::from_properties), ("heterogeneous", heterogeneous::from_properties)];

// ---------------------------------------------------------------- integrators

/// An integrator plugin, given the context through which a wrapper builds its nested ones.
pub type IntegratorPluginFn = fn(&Properties, &mut dyn IntegratorContext) -> SceneResult<integrators::Integrator>;

/// `<integrator type="…">` (those of `integrators::refused` are read and refused at render time).
pub const INTEGRATORS: &[(&str, IntegratorPluginFn)] = &[
    ("path", integrators::path::from_properties),
    ("direct", integrators::direct::from_properties),
    ("depth", integrators::depth::from_properties),
    ("aov", integrators::aov::from_properties),
    ("moment", integrators::moment::from_properties),
    ("ptracer", integrators::ptracer::from_properties),
    ("volpath", integrators::volpath::from_properties),
    ("volpathmis", integrators::volpath::from_properties),
    ("stokes", integrators::refused::from_properties),
    ("prb", integrators::refused::from_properties),
    ("prb_basic", integrators::refused::from_properties),
    ("prbvolpath", integrators::refused::from_properties),
    ("direct_projective", integrators::refused::from_properties),
    ("prb_projective", integrators::refused::from_properties),
];

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::*;
    use crate::geometry::frame::Frame;
    use crate::scene::bsdf::diffuse::Diffuse;
    use crate::scene::bsdf::null::Null;
    use crate::scene::bsdf::twosided::TwoSided;
    use crate::scene::texture::{Color, SurfaceContext};

    fn mirror(v: Vec3) -> Vec3 {
        Vec3::new(v.x, v.y, -v.z)
    }

    /// A nested twosided diffuse seen from behind reflects like its front, with the
    /// directions mirrored; sampling stays on the viewer's side.
    #[test]
    fn nested_twosided_mirrors_the_back() {
        let d = |c: f32| Material::Diffuse(Diffuse { reflectance: Color::Constant(Vec3::splat(c)) });
        let m = Material::TwoSided(TwoSided { bsdfs: Box::new([d(0.8), d(0.3)]) });
        let ctx = MaterialContext::flat(SurfaceContext::new(Vec2::ZERO, &[]), Frame::from_normal(Vec3::Z));
        let (wi, wo) = (Vec3::new(0.1, 0.2, 0.97).normalize(), Vec3::new(-0.3, 0.1, 0.95).normalize());
        assert!((m.eval(&ctx, wi, wo) - d(0.8).eval(&ctx, wi, wo)).abs().max_element() < 1e-7);
        assert!((m.eval(&ctx, mirror(wi), mirror(wo)) - d(0.3).eval(&ctx, wi, wo)).abs().max_element() < 1e-7);
        assert_eq!(m.eval(&ctx, mirror(wi), wo), Vec3::ZERO);
        let s = m.sample(&ctx, mirror(wi), 0.5, Vec2::new(0.3, 0.6)).unwrap();
        assert!(s.wo.z < 0.0 && (s.weight - Vec3::splat(0.3)).abs().max_element() < 1e-6);
        assert!((m.pdf(&ctx, mirror(wi), s.wo) - s.pdf).abs() < 1e-5);
    }

    #[test]
    fn null_passes_light_straight_through() {
        let ctx = MaterialContext::flat(SurfaceContext::new(Vec2::ZERO, &[]), Frame::from_normal(Vec3::Z));
        let wi = Vec3::new(0.3, -0.2, 0.9).normalize();
        for w in [wi, -wi] {
            let s = Material::Null(Null).sample(&ctx, w, 0.3, Vec2::new(0.1, 0.7)).unwrap();
            assert_eq!((s.wo, s.weight, s.delta), (-w, Vec3::ONE, true));
        }
        assert_eq!(Material::Null(Null).eval(&ctx, wi, Vec3::Z), Vec3::ZERO);
        assert!(!Material::Null(Null).is_smooth());
    }
}
