//! `area`: a shape emitting radiance L(y) from its front side (the side of its normal,
//! or the opposite side under flip_normals), L a constant or a texture of the surface uv
//! (Mitsuba's `area` emitter with a spatially varying `radiance`):
//!
//!   Le(y → ω) = L(uv(y)) if ⟨n(y), ω⟩ > 0 (front), else 0.
//!
//! Sampling from x: a point y by the shape's solid-angle sampler (uniform by area converted
//! by |x − y|²/|cos θ_y|, or the visible cap of a sphere; geometry::shape), which carries the
//! uv of y, so the radiance arriving along ω = (y − x)/|y − x| is L(uv(y)). The density is
//! the shape's, whatever the texture: unbiased for any texture, if not importance-sampled
//! by it as Mitsuba does (it samples the texture's uv distribution instead).
//!
//! Meshes are sampled from a table built once (triangles.rs: the same density, in f32,
//! without per-sample normals); the analytic shapes by their own samplers.
//!
//! Power: Φ = π A L̄ (Lambertian emission over area A), L̄ the texture's mean.
//!
//! Ray sampling (particle tracing; Mitsuba's `area::sample_ray`): y uniform by area
//! (density 1/A, the shape's `sample_area`), ω cosine-distributed about the emitting normal
//! (density cos θ/π), so weight = L(uv(y)) cos θ / (cos θ/π · 1/A) = π A L(uv(y)); the
//! origin is offset off the surface along the emitting side.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `radiance` | spectrum or texture | 1 | L (W·m⁻²·sr⁻¹) |

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::triangles::EmitterTriangles;
use super::types::{BoundingSphere, Emission, LightContext, LightSample, RaySample};
use crate::geometry::frame::Frame;
use crate::geometry::ray::offset_ray_origin;
use crate::geometry::{Ray, Shape};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, BuildContext, Built, Properties};
use crate::scene::texture::Color;

#[derive(Clone, Debug, PartialEq)]
pub struct AreaLight {
    /// Index of the emitting shape.
    pub shape: u32,
    pub radiance: Color,
    /// The emitting side is opposite to the shape's normal (flip_normals).
    pub flip: bool,
    /// The mesh's triangles prepared for sampling (None for analytic or degenerate shapes).
    pub triangles: Option<Arc<EmitterTriangles>>,
}

impl AreaLight {
    /// The area light of shape `index` (`shape` its geometry).
    pub fn new(index: u32, shape: &Shape, radiance: Color, flip: bool) -> AreaLight {
        let triangles = match shape {
            Shape::Mesh(m) => EmitterTriangles::new(m).map(Arc::new),
            _ => None,
        };
        AreaLight { shape: index, radiance, flip, triangles }
    }

    /// Radiance leaving the surface point of normal n (already flipped where the shape's
    /// normals are) and uv in direction w.
    #[inline]
    pub fn emitted(&self, ctx: &LightContext, uv: Vec2, n: Vec3, w: Vec3) -> Vec3 {
        Self::emitted_towards(self.radiance, ctx, uv, n.dot(w), false)
    }

    #[inline]
    fn emitted_towards(radiance: Color, ctx: &LightContext, uv: Vec2, cos: f32, flip: bool) -> Vec3 {
        if (cos > 0.0) != flip && cos != 0.0 {
            radiance.eval(ctx.textures, uv)
        } else {
            Vec3::ZERO
        }
    }

    #[inline]
    pub fn sample(&self, ctx: &LightContext, x: Vec3, u: Vec2, u_choice: f32) -> Option<LightSample> {
        if let Some(t) = &self.triangles {
            let s = t.sample(x, u, u_choice)?;
            // front side: the normal faces x (cos < 0), or away from it under flip
            if (s.cos < 0.0) == self.flip {
                return None;
            }
            let le = match self.radiance {
                Color::Constant(c) => c,
                radiance => radiance.eval(ctx.textures, t.uv(s.prim, s.bary)),
            };
            if le == Vec3::ZERO {
                return None;
            }
            return Some(LightSample { wi: s.wi, p: s.p, radiance: le, pdf: s.pdf, delta: false, infinite: false });
        }
        let s = ctx.shapes[self.shape as usize].sample_solid_angle(x, u, u_choice)?;
        let d = s.p - x;
        let dist = d.length();
        if dist.is_nan() || dist <= 0.0 {
            return None;
        }
        let wi = d / dist;
        // s.n is the shape's own (unflipped) normal: the emitting side is chosen by `flip`
        let le = Self::emitted_towards(self.radiance, ctx, s.uv, s.n.dot(-wi), self.flip);
        if le == Vec3::ZERO {
            return None;
        }
        Some(LightSample { wi, p: s.p, radiance: le, pdf: s.pdf_sa, delta: false, infinite: false })
    }

    #[inline]
    pub fn pdf(&self, ctx: &LightContext, x: Vec3, p: Vec3, n: Vec3) -> f32 {
        if let Some(t) = &self.triangles {
            return t.pdf(x, p, n);
        }
        ctx.shapes[self.shape as usize].pdf_solid_angle(x, p, n)
    }

    /// A ray leaving the light (header): y from (u_pos, u_choice), ω from u_dir.
    #[inline]
    pub fn sample_ray(&self, ctx: &LightContext, u_pos: Vec2, u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
        let s = ctx.shapes[self.shape as usize].sample_area(u_pos, u_choice);
        if !(s.pdf_area > 0.0) {
            return None;
        }
        let n = if self.flip { -s.n } else { s.n };
        let d = Frame::from_normal(n).to_world(crate::mc::warp::cosine_hemisphere(u_dir.as_dvec2()).as_vec3());
        let weight = self.radiance.eval(ctx.textures, s.uv) * (std::f32::consts::PI / s.pdf_area);
        let err = (s.p.abs() + Vec3::ONE) * (64.0 * f32::EPSILON);
        Some(RaySample { ray: Ray::new(offset_ray_origin(s.p, err, n, d), d), weight })
    }

    pub fn power(&self, ctx: &LightContext) -> Vec3 {
        self.radiance.average(ctx.textures) * (std::f32::consts::PI * ctx.shapes[self.shape as usize].area())
    }
}
impl Emission for AreaLight {
    const ON_SURFACE: bool = true;

    #[inline(always)]
    fn sample(&self, ctx: &LightContext, x: Vec3, u: Vec2, u_choice: f32) -> Option<LightSample> {
        AreaLight::sample(self, ctx, x, u, u_choice)
    }
    #[inline]
    fn pdf(&self, ctx: &LightContext, x: Vec3, p: Vec3, n: Vec3) -> f32 {
        AreaLight::pdf(self, ctx, x, p, n)
    }
    #[inline]
    fn emitted(&self, ctx: &LightContext, uv: Vec2, n: Vec3, w: Vec3) -> Vec3 {
        AreaLight::emitted(self, ctx, uv, n, w)
    }
    fn power(&self, ctx: &LightContext, _scene_radius: f32) -> Vec3 {
        AreaLight::power(self, ctx)
    }
    fn on_shape(&mut self, index: u32, shape: &Shape, flip: bool) {
        *self = AreaLight::new(index, shape, self.radiance, flip);
    }
    fn samples_rays(&self) -> bool {
        true
    }
    #[inline]
    fn sample_ray(&self, ctx: &LightContext, _sphere: &BoundingSphere, u_pos: Vec2, u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
        AreaLight::sample_ray(self, ctx, u_pos, u_choice, u_dir)
    }
}

/// The `area` plugin (parameters in the header); the world attaches it to its shape
/// ([`Emission::on_shape`]).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<AreaLight>> {
    let radiance = props.emission(cx, "radiance", 1.0)?;
    Ok(color(cx, &radiance, SpectrumRole::Emission, "area emitter radiance", false).map(|radiance| AreaLight {
        shape: u32::MAX,
        radiance,
        flip: false,
        triangles: None,
    }))
}
