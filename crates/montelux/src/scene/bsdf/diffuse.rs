//! `diffuse`: the Lambertian BSDF, f = ρ/π. Sampled cosine-weighted, pdf = cos θo/π, so the
//! weight f·cos θo/pdf is ρ. (The material dispatch inlines it: the first BSDF of the
//! registry, scene/registry.rs, and the hottest path of the renderer.)
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `reflectance` | spectrum or texture | 0.5 | albedo ρ (`diffuse_reflectance` in files older than 2.0) |

use glam::{Vec2, Vec3};

use super::cosine::cosine_hemisphere;
use super::types::{Bsdf, BsdfSample, MaterialContext};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, BuildContext, Built, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::Color;

/// The Lambertian BSDF of reflectance ρ.
#[derive(Clone, Debug, PartialEq)]
pub struct Diffuse {
    pub reflectance: Color,
}

impl Bsdf for Diffuse {
    fn is_smooth(&self) -> bool {
        true
    }

    #[inline]
    fn eval(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3 {
        self.eval_and_pdf(mc, wi, wo).0
    }

    #[inline]
    fn pdf(&self, _mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            0.0
        } else {
            wo.z * std::f32::consts::FRAC_1_PI
        }
    }

    /// Cosine-weighted: weight ρ.
    #[inline(always)]
    fn sample(&self, mc: &MaterialContext, wi: Vec3, _u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let wo = cosine_hemisphere(u2);
        let pdf = wo.z * std::f32::consts::FRAC_1_PI;
        if !(pdf > 0.0) {
            return None;
        }
        Some(BsdfSample { wo, pdf, weight: mc.color(&self.reflectance), delta: false, eta: 1.0 })
    }

    /// f·cos θo = ρ·pdf.
    #[inline(always)]
    fn eval_and_pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> (Vec3, Option<f32>) {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return (Vec3::ZERO, Some(0.0));
        }
        let pdf = wo.z * std::f32::consts::FRAC_1_PI;
        (mc.color(&self.reflectance) * pdf, Some(pdf))
    }
}

/// The `diffuse` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Diffuse>> {
    // Mitsuba's upgrade of 0.x files renames diffuse_reflectance to reflectance
    let name = if props.legacy && props.has("diffuse_reflectance") { "diffuse_reflectance" } else { "reflectance" };
    let reflectance = props.spectrum(cx, name, SpectrumParam::uniform(0.5))?;
    Ok(color(cx, &reflectance, SpectrumRole::Reflectance, "diffuse reflectance", true).map(|reflectance| Diffuse { reflectance }))
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::geometry::frame::Frame;
    use crate::mc::chi2::test_sphere_sampler;
    use crate::mc::rng::Pcg32;
    use crate::scene::texture::SurfaceContext;

    #[test]
    fn diffuse_sample_matches_pdf_and_eval() {
        let m = Diffuse { reflectance: Color::Constant(Vec3::new(0.2, 0.5, 0.8)) };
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
