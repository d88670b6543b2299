//! BSDFs as the renderer evaluates them, in the local shading frame (z = shading normal),
//! with wi towards the viewer and wo towards the light, both unit. Conventions (Mitsuba 3's):
//! `eval` returns f(wi, wo)·cos θo, `pdf` the solid-angle density of `sample`, and `sample`
//! returns the direction with its weight f·cos θo / pdf. One-sided: a surface seen from
//! behind (wi.z ≤ 0) reflects nothing unless wrapped by `twosided`, which the world resolves
//! by giving each shape a front and an optional back material.
//!
//! diffuse: f = ρ/π; sampled cosine-weighted, pdf = cos θo/π, so the weight is ρ.

use glam::{Vec2, Vec3};

use super::bsdf::conductor::Conductor;
use super::bsdf::dielectric::Dielectric;
use super::bsdf::nested::NestedBsdf;
use super::bsdf::plastic::Plastic;
use super::bsdf::roughconductor::RoughConductor;
use super::bsdf::roughdielectric::RoughDielectric;
use super::bsdf::roughplastic::RoughPlastic;
use super::bsdf::thindielectric::ThinDielectric;
pub use super::bsdf::types::BsdfSample;
use super::bsdf::{blend, bumpmap, mask, normalmap};
pub use super::texture::SurfaceContext;
use super::texture::{Color, Scalar};
use crate::geometry::frame::Frame;

/// The closed set of materials, matched. Wrappers (mask, blend, normal and bump maps) hold
/// what they wrap; `twosided` is resolved by the world into a front and a back material.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    Diffuse {
        reflectance: Color,
    },
    Conductor(Conductor),
    RoughConductor(RoughConductor),
    Dielectric(Dielectric),
    ThinDielectric(ThinDielectric),
    RoughDielectric(RoughDielectric),
    Plastic(Plastic),
    RoughPlastic(Box<RoughPlastic>),
    /// Opacity-weighted mix of `nested` and a pass-through (null) interface.
    Mask {
        opacity: Scalar,
        nested: Box<Material>,
    },
    /// (1 − w)·f₀ + w·f₁.
    Blend {
        weight: Scalar,
        bsdfs: Box<[Material; 2]>,
    },
    /// `nested` in the shading frame of a tangent-space normal map (texture index).
    NormalMap {
        texture: u32,
        nested: Box<Material>,
    },
    /// `nested` in the shading frame tilted by the gradient of a height texture · scale.
    BumpMap {
        texture: u32,
        scale: f32,
        nested: Box<Material>,
    },
    /// `twosided` inside another wrapper: seen from behind (wi.z < 0), the back material
    /// with wi.z and wo.z mirrored. (At the top level the world resolves it instead.)
    TwoSided {
        bsdfs: Box<[Material; 2]>,
    },
    /// Mitsuba's `null`: light passes straight through (a Dirac lobe wo = −wi, weight 1);
    /// nothing is reflected.
    Null,
}

#[inline]
fn mirror(v: Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, -v.z)
}

/// The surface point as the wrappers see it: the leaf context plus the geometry a
/// normal or bump map perturbs (world space).
#[derive(Clone, Copy, Debug)]
pub struct MaterialContext<'a> {
    pub surface: SurfaceContext<'a>,
    /// The unperturbed shading frame on the shape's front side.
    pub front: Frame,
    pub n_geo: Vec3,
    pub dp_du: Vec3,
    pub dp_dv: Vec3,
}

impl<'a> MaterialContext<'a> {
    /// A context with no surface geometry (virtual surfaces of probes).
    pub fn flat(surface: SurfaceContext<'a>, frame: Frame) -> Self {
        MaterialContext { surface, front: frame, n_geo: frame.n, dp_du: frame.s, dp_dv: frame.t }
    }

    #[inline]
    pub fn color(&self, c: &Color) -> Vec3 {
        c.at(&self.surface)
    }

    #[inline]
    pub fn scalar(&self, s: &Scalar) -> f32 {
        s.at(&self.surface)
    }
}

pub use super::bsdf::cosine::cosine_hemisphere;

/// The diffuse lobe's sample: cosine-weighted, weight ρ.
#[inline(always)]
fn diffuse_sample(reflectance: &Color, mc: &MaterialContext, wi: Vec3, u2: Vec2) -> Option<BsdfSample> {
    if wi.z <= 0.0 {
        return None;
    }
    let wo = cosine_hemisphere(u2);
    let pdf = wo.z * std::f32::consts::FRAC_1_PI;
    if !(pdf > 0.0) {
        return None;
    }
    Some(BsdfSample { wo, pdf, weight: mc.color(reflectance), delta: false, eta: 1.0 })
}

/// A material and its context, as a wrapper's nested BSDF.
struct Nested<'a, 'b>(&'a Material, &'a MaterialContext<'b>);

impl NestedBsdf for Nested<'_, '_> {
    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        self.0.eval(self.1, wi, wo)
    }
    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        self.0.pdf(self.1, wi, wo)
    }
    #[inline]
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        self.0.sample(self.1, wi, u1, u2)
    }
}

impl Material {
    /// Whether the material has a non-Dirac component (light sampling can help).
    pub fn is_smooth(&self) -> bool {
        match self {
            Material::Diffuse { .. } => true,
            Material::Conductor(b) => b.is_smooth(),
            Material::RoughConductor(b) => b.is_smooth(),
            Material::Dielectric(b) => b.is_smooth(),
            Material::ThinDielectric(b) => b.is_smooth(),
            Material::RoughDielectric(b) => b.is_smooth(),
            Material::Plastic(b) => b.is_smooth(),
            Material::RoughPlastic(b) => b.is_smooth(),
            Material::Mask { nested, .. } | Material::NormalMap { nested, .. } | Material::BumpMap { nested, .. } => nested.is_smooth(),
            Material::Blend { bsdfs, .. } | Material::TwoSided { bsdfs } => bsdfs[0].is_smooth() || bsdfs[1].is_smooth(),
            Material::Null => false,
        }
    }

    /// The perturbed frame of a normal or bump map, relative to the unperturbed one.
    #[inline]
    fn perturbation(&self, mc: &MaterialContext, wi: Vec3) -> Option<Frame> {
        let ctx = &mc.surface;
        match self {
            Material::NormalMap { texture, .. } => Some(normalmap::local_frame(ctx.textures[*texture as usize].eval(ctx.uv), wi, true)),
            Material::BumpMap { texture, scale, .. } => {
                let g = ctx.textures[*texture as usize].eval_gradient(ctx.uv).unwrap_or(Vec2::ZERO) * *scale;
                Some(bumpmap::local_frame(&mc.front, mc.n_geo, mc.dp_du, mc.dp_dv, g, wi, true))
            }
            _ => None,
        }
    }

    #[inline]
    pub fn eval(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3 {
        let ctx = &mc.surface;
        match self {
            Material::Diffuse { reflectance } => {
                if wi.z <= 0.0 || wo.z <= 0.0 {
                    return Vec3::ZERO;
                }
                mc.color(reflectance) * (wo.z * std::f32::consts::FRAC_1_PI)
            }
            Material::Conductor(b) => b.eval(ctx, wi, wo),
            Material::RoughConductor(b) => b.eval(ctx, wi, wo),
            Material::Dielectric(b) => b.eval(ctx, wi, wo),
            Material::ThinDielectric(b) => b.eval(ctx, wi, wo),
            Material::RoughDielectric(b) => b.eval(ctx, wi, wo),
            Material::Plastic(b) => b.eval(ctx, wi, wo),
            Material::RoughPlastic(b) => b.eval(ctx, wi, wo),
            Material::Mask { opacity, nested } => mask::eval(mask::opacity(mc.scalar(opacity)), &Nested(nested, mc), wi, wo),
            Material::Blend { weight, bsdfs } => blend::eval(blend::weight(mc.scalar(weight)), &Nested(&bsdfs[0], mc), &Nested(&bsdfs[1], mc), wi, wo),
            Material::NormalMap { nested, .. } | Material::BumpMap { nested, .. } => {
                let p = self.perturbation(mc, wi).unwrap_or(Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z });
                normalmap::eval_perturbed(&p, &Nested(nested, mc), wi, wo, true)
            }
            Material::Null => Vec3::ZERO,
            Material::TwoSided { bsdfs } => {
                if wi.z > 0.0 {
                    bsdfs[0].eval(mc, wi, wo)
                } else {
                    bsdfs[1].eval(mc, mirror(wi), mirror(wo))
                }
            }
        }
    }

    /// `eval`, with the `pdf` where it comes at no extra cost (the diffuse lobe); None: call
    /// `pdf` if it is needed.
    #[inline(always)]
    pub fn eval_and_pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> (Vec3, Option<f32>) {
        match self {
            Material::Diffuse { reflectance } => {
                if wi.z <= 0.0 || wo.z <= 0.0 {
                    return (Vec3::ZERO, Some(0.0));
                }
                let pdf = wo.z * std::f32::consts::FRAC_1_PI;
                (mc.color(reflectance) * pdf, Some(pdf))
            }
            _ => (self.eval(mc, wi, wo), None),
        }
    }

    #[inline]
    pub fn pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32 {
        let ctx = &mc.surface;
        match self {
            Material::Diffuse { .. } => {
                if wi.z <= 0.0 || wo.z <= 0.0 {
                    0.0
                } else {
                    wo.z * std::f32::consts::FRAC_1_PI
                }
            }
            Material::Conductor(b) => b.pdf(ctx, wi, wo),
            Material::RoughConductor(b) => b.pdf(ctx, wi, wo),
            Material::Dielectric(b) => b.pdf(ctx, wi, wo),
            Material::ThinDielectric(b) => b.pdf(ctx, wi, wo),
            Material::RoughDielectric(b) => b.pdf(ctx, wi, wo),
            Material::Plastic(b) => b.pdf(ctx, wi, wo),
            Material::RoughPlastic(b) => b.pdf(ctx, wi, wo),
            Material::Mask { opacity, nested } => mask::pdf(mask::opacity(mc.scalar(opacity)), &Nested(nested, mc), wi, wo),
            Material::Blend { weight, bsdfs } => blend::pdf(blend::weight(mc.scalar(weight)), &Nested(&bsdfs[0], mc), &Nested(&bsdfs[1], mc), wi, wo),
            Material::NormalMap { nested, .. } | Material::BumpMap { nested, .. } => {
                let p = self.perturbation(mc, wi).unwrap_or(Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z });
                normalmap::pdf_perturbed(&p, &Nested(nested, mc), wi, wo)
            }
            Material::Null => 0.0,
            Material::TwoSided { bsdfs } => {
                if wi.z > 0.0 {
                    bsdfs[0].pdf(mc, wi, wo)
                } else {
                    bsdfs[1].pdf(mc, mirror(wi), mirror(wo))
                }
            }
        }
    }

    /// A direction for `wi` from two uniform numbers (u1 picks a lobe in layered materials).
    /// The diffuse lobe is inlined into the caller; every other material is dispatched.
    #[inline(always)]
    pub fn sample(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        match self {
            Material::Diffuse { reflectance } => diffuse_sample(reflectance, mc, wi, u2),
            _ => self.sample_dispatch(mc, wi, u1, u2),
        }
    }

    fn sample_dispatch(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        let ctx = &mc.surface;
        match self {
            Material::Diffuse { reflectance } => diffuse_sample(reflectance, mc, wi, u2),
            Material::Conductor(b) => b.sample(ctx, wi, u1, u2),
            Material::RoughConductor(b) => b.sample(ctx, wi, u1, u2),
            Material::Dielectric(b) => b.sample(ctx, wi, u1, u2),
            Material::ThinDielectric(b) => b.sample(ctx, wi, u1, u2),
            Material::RoughDielectric(b) => b.sample(ctx, wi, u1, u2),
            Material::Plastic(b) => b.sample(ctx, wi, u1, u2),
            Material::RoughPlastic(b) => b.sample(ctx, wi, u1, u2),
            Material::Mask { opacity, nested } => mask::sample(mask::opacity(mc.scalar(opacity)), &Nested(nested, mc), wi, u1, u2),
            Material::Blend { weight, bsdfs } => blend::sample(blend::weight(mc.scalar(weight)), &Nested(&bsdfs[0], mc), &Nested(&bsdfs[1], mc), wi, u1, u2),
            Material::NormalMap { nested, .. } | Material::BumpMap { nested, .. } => {
                let p = self.perturbation(mc, wi).unwrap_or(Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z });
                normalmap::sample_perturbed(&p, &Nested(nested, mc), wi, u1, u2, true)
            }
            Material::Null => Some(BsdfSample { wo: -wi, pdf: 1.0, weight: Vec3::ONE, delta: true, eta: 1.0 }),
            Material::TwoSided { bsdfs } => {
                if wi.z > 0.0 {
                    bsdfs[0].sample(mc, wi, u1, u2)
                } else {
                    bsdfs[1].sample(mc, mirror(wi), u1, u2).map(|s| BsdfSample { wo: mirror(s.wo), ..s })
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::mc::chi2::test_sphere_sampler;
    use crate::mc::rng::Pcg32;

    #[test]
    fn render_material_diffuse_sample_matches_pdf_and_eval() {
        let m = Material::Diffuse { reflectance: Color::Constant(Vec3::new(0.2, 0.5, 0.8)) };
        let ctx = MaterialContext::flat(SurfaceContext::new(Vec2::ZERO, &[]), Frame::from_normal(Vec3::Z));
        let wi = Vec3::new(0.3, 0.1, 0.9).normalize();
        let mut rng = Pcg32::new(3, 4);
        for _ in 0..1000 {
            let s = m.sample(&ctx, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())).unwrap();
            assert!((s.pdf - m.pdf(&ctx, wi, s.wo)).abs() < 1e-5);
            let w = m.eval(&ctx, wi, s.wo) / s.pdf;
            assert!((w - s.weight).abs().max_element() < 1e-4);
        }
        // chi-square of the sampled directions against pdf
        let result = test_sphere_sampler(
            |u: DVec2| m.sample(&ctx, wi, 0.5, u.as_vec2()).map(|s| s.wo.as_dvec3()).unwrap_or(glam::DVec3::ZERO),
            |w: glam::DVec3| m.pdf(&ctx, wi, w.as_vec3()) as f64,
            (20, 40),
            200_000,
            7,
        );
        assert!(result.passes(0.01), "{result}");
        // seen from behind: black
        assert_eq!(m.eval(&ctx, -wi, Vec3::Z), Vec3::ZERO);
        assert!(m.sample(&ctx, -wi, 0.5, Vec2::splat(0.5)).is_none());
    }
}

#[cfg(test)]
mod twosided_tests {
    use super::*;

    /// A nested twosided diffuse seen from behind reflects like its front, with the
    /// directions mirrored; sampling stays on the viewer's side.
    #[test]
    fn render_material_nested_twosided_mirrors_the_back() {
        let d = |c: f32| Material::Diffuse { reflectance: Color::Constant(Vec3::splat(c)) };
        let m = Material::TwoSided { bsdfs: Box::new([d(0.8), d(0.3)]) };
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
    fn render_material_null_passes_light_straight_through() {
        let ctx = MaterialContext::flat(SurfaceContext::new(Vec2::ZERO, &[]), Frame::from_normal(Vec3::Z));
        let wi = Vec3::new(0.3, -0.2, 0.9).normalize();
        for w in [wi, -wi] {
            let s = Material::Null.sample(&ctx, w, 0.3, Vec2::new(0.1, 0.7)).unwrap();
            assert_eq!((s.wo, s.weight, s.delta), (-w, Vec3::ONE, true));
        }
        assert_eq!(Material::Null.eval(&ctx, wi, Vec3::Z), Vec3::ZERO);
        assert!(!Material::Null.is_smooth());
    }
}
