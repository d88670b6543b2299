//! BSDFs as the renderer evaluates them, in the local shading frame (z = shading normal),
//! with wi towards the viewer and wo towards the light, both unit. Conventions (Mitsuba 3's):
//! `eval` returns f(wi, wo)·cos θo, `pdf` the solid-angle density of `sample`, and `sample`
//! returns the direction with its weight f·cos θo / pdf. One-sided: a surface seen from
//! behind (wi.z ≤ 0) reflects nothing unless wrapped by `twosided`, which the world resolves
//! by giving each shape a front and an optional back material.
//!
//! diffuse: f = ρ/π; sampled cosine-weighted, pdf = cos θo/π, so the weight is ρ.

use glam::{Vec2, Vec3};

use super::texture::{Color, RenderTexture};
use crate::mc::warp;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Material {
    Diffuse { reflectance: Color },
}

/// A direction drawn by a BSDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    pub wo: Vec3,
    pub pdf: f32,
    /// f·cos θo / pdf.
    pub weight: Vec3,
    /// Drawn from a Dirac lobe (pdf is then a probability, not a density).
    pub delta: bool,
    /// Relative index of refraction along the sampled direction (1 for reflection).
    pub eta: f32,
}

/// What a material needs to know of the surface point besides the directions.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceContext<'a> {
    pub uv: Vec2,
    pub textures: &'a [RenderTexture],
}

#[inline]
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    warp::cosine_hemisphere(u.as_dvec2()).as_vec3()
}

impl Material {
    /// Whether the material has a non-Dirac component (light sampling can help).
    pub fn is_smooth(&self) -> bool {
        match self {
            Material::Diffuse { .. } => true,
        }
    }

    #[inline]
    pub fn eval(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        match self {
            Material::Diffuse { reflectance } => {
                if wi.z <= 0.0 || wo.z <= 0.0 {
                    return Vec3::ZERO;
                }
                reflectance.eval(ctx.textures, ctx.uv) * (wo.z * std::f32::consts::FRAC_1_PI)
            }
        }
    }

    #[inline]
    pub fn pdf(&self, _ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> f32 {
        match self {
            Material::Diffuse { .. } => {
                if wi.z <= 0.0 || wo.z <= 0.0 {
                    0.0
                } else {
                    wo.z * std::f32::consts::FRAC_1_PI
                }
            }
        }
    }

    /// A direction for `wi` from two uniform numbers (u1 picks a lobe in layered materials).
    #[inline]
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, _u1: f32, u2: Vec2) -> Option<BsdfSample> {
        match self {
            Material::Diffuse { reflectance } => {
                if wi.z <= 0.0 {
                    return None;
                }
                let wo = cosine_hemisphere(u2);
                let pdf = wo.z * std::f32::consts::FRAC_1_PI;
                if !(pdf > 0.0) {
                    return None;
                }
                Some(BsdfSample { wo, pdf, weight: reflectance.eval(ctx.textures, ctx.uv), delta: false, eta: 1.0 })
            }
        }
    }

    /// Hemispherical albedo for normal-ish incidence (for summaries and tests).
    pub fn albedo(&self, ctx: &SurfaceContext) -> Vec3 {
        match self {
            Material::Diffuse { reflectance } => reflectance.eval(ctx.textures, ctx.uv),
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
        let ctx = SurfaceContext { uv: Vec2::ZERO, textures: &[] };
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
