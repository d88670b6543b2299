//! Polarised plastic (Mitsuba 3's `pplastic`, after Baek et al. 2018), as its RGB
//! (unpolarised) variants evaluate it: a rough dielectric reflection added to a Lambertian
//! lobe attenuated by two smooth refractions, one-sided. With η the relative index
//! (`eta`, else int_ior/ext_ior), F the unpolarised dielectric Fresnel reflectance, D and
//! the separable Smith G of [`Microfacet`] (Beckmann or GGX, α_u, α_v), h = (wi + wo)/|wi + wo|
//! and cos θi, cos θo > 0:
//!
//!   specular: f·cos θo = k_s · F(wi·h, η) D(h) G(wi, wo, h) / (4 cos θi)
//!   diffuse:  f·cos θo = ρ (1 − F(cos θi, η)) (1 − F(cos θo, η)) cos θo / π
//!
//! (not energy conserving: Mitsuba calls the sum "ad hoc"; no internal reflections).
//!
//! Sampling: the specular lobe with probability w = k̄_s/(ρ̄ + k̄_s) (the textures' means;
//! k̄_s = 1 when `specular_reflectance` is not given), wo = reflect(wi, m) with m from the
//! microfacet sampler; otherwise cosine-weighted. `pdf` is the mixture
//!   w·p_spec + (1 − w)·cos θo/π,
//!   p_spec = D(h) G₁(wi, h)/(4 cos θi) (visible normals) or D(h) cos θh/(4 wo·h),
//!   p_spec = 0 unless wi·h > 0 and wo·h > 0,
//! and the sample's weight is eval/pdf.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `diffuse_reflectance` | spectrum or texture | 0.5 | ρ, the Lambertian albedo |
//! | `specular_reflectance` | spectrum or texture | 1 | k_s, a factor on the specular reflection |
//! | `int_ior` | float or string | `polypropylene` (1.49) | interior IOR (ior.rs) |
//! | `ext_ior` | float or string | `air` | exterior IOR; must differ from `int_ior` |
//! | `eta` | float or texture | int_ior/ext_ior | relative IOR (instead of int_ior/ext_ior, not with them) |
//! | `distribution` | string | beckmann | `beckmann` or `ggx` |
//! | `alpha` (or `alpha_u` and `alpha_v`) | float or texture | 0.1 | roughness (≥ 10⁻⁴) |
//! | `sample_visible` | boolean | true | sample visible normals |

use glam::{Vec2, Vec3};

use super::cosine::cosine_hemisphere;
use super::fresnel::{fresnel_dielectric, reflect_about};
use super::ior::ior;
use super::microfacet::{Microfacet, MicrofacetType, RoughnessParams};
use super::plastic::specular_sampling_weight;
use super::types::{surface_bsdf, BsdfSample};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, scalar, BuildContext, Built, Properties};
use crate::scene::spectrum::{FloatParam, SpectrumParam};
use crate::scene::texture::{Color, RenderTexture, Scalar, SurfaceContext};

/// The polarised plastic BSDF, unpolarised (see the module comment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PPlastic {
    pub diffuse_reflectance: Color,
    /// k_s (1 unless given).
    pub specular_reflectance: Color,
    /// η, the relative index (inside over outside).
    pub eta: Scalar,
    pub kind: MicrofacetType,
    pub alpha_u: Scalar,
    pub alpha_v: Scalar,
    pub sample_visible: bool,
    /// w = k̄_s/(ρ̄ + k̄_s), the probability of sampling the specular lobe.
    pub specular_sampling_weight: f32,
}

impl PPlastic {
    /// `textures` resolves the colours' means for the sampling weight.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        diffuse_reflectance: Color,
        specular_reflectance: Color,
        eta: Scalar,
        kind: MicrofacetType,
        alpha_u: Scalar,
        alpha_v: Scalar,
        sample_visible: bool,
        textures: &[RenderTexture],
    ) -> PPlastic {
        PPlastic {
            diffuse_reflectance,
            specular_reflectance,
            eta,
            kind,
            alpha_u,
            alpha_v,
            sample_visible,
            specular_sampling_weight: specular_sampling_weight(&diffuse_reflectance, &specular_reflectance, textures),
        }
    }

    /// Both lobes are smooth.
    pub fn is_smooth(&self) -> bool {
        true
    }

    #[inline]
    fn distribution(&self, ctx: &SurfaceContext) -> Microfacet {
        Microfacet::new(self.kind, self.alpha_u.at(ctx), self.alpha_v.at(ctx), self.sample_visible)
    }

    /// f·cos θo of both lobes.
    #[inline]
    pub fn eval(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        let (cos_i, cos_o) = (wi.z, wo.z);
        if !(cos_i > 0.0 && cos_o > 0.0) {
            return Vec3::ZERO;
        }
        let eta = self.eta.at(ctx);
        let distr = self.distribution(ctx);
        let h = (wo + wi).normalize();
        let f = fresnel_dielectric(wi.dot(h), eta).0;
        let specular = f * distr.d(h) * distr.g(wi, wo, h) / (4.0 * cos_i);
        let (r_i, r_o) = (fresnel_dielectric(cos_i, eta).0, fresnel_dielectric(cos_o, eta).0);
        let diffuse = self.diffuse_reflectance.at(ctx) * ((1.0 - r_o) * (1.0 - r_i) * std::f32::consts::FRAC_1_PI * cos_o);
        self.specular_reflectance.at(ctx) * specular + diffuse
    }

    /// Solid-angle density of `sample`: the lobes' mixture.
    #[inline]
    pub fn pdf(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> f32 {
        let (cos_i, cos_o) = (wi.z, wo.z);
        if !(cos_i > 0.0 && cos_o > 0.0) {
            return 0.0;
        }
        let p_s = self.specular_sampling_weight;
        let h = (wo + wi).normalize();
        let distr = self.distribution(ctx);
        let specular = if !(wi.dot(h) > 0.0 && wo.dot(h) > 0.0) {
            0.0
        } else if self.sample_visible {
            distr.d(h) * distr.smith_g1(wi, h) / (4.0 * cos_i)
        } else {
            distr.pdf(wi, h) / (4.0 * wo.dot(h))
        };
        p_s * specular + (1.0 - p_s) * cos_o * std::f32::consts::FRAC_1_PI
    }

    /// u1 < w: reflection about a sampled micro-normal; otherwise cosine-weighted. The weight
    /// is eval/pdf of the mixture; `None` below the horizon or where pdf = 0.
    #[inline]
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z.is_nan() || wi.z <= 0.0 {
            return None;
        }
        let wo = if u1 < self.specular_sampling_weight {
            let m = self.distribution(ctx).sample(wi, u2).0;
            reflect_about(wi, m)
        } else {
            cosine_hemisphere(u2)
        };
        let pdf = self.pdf(ctx, wi, wo);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let weight = self.eval(ctx, wi, wo) / pdf;
        Some(BsdfSample { wo, pdf, weight, delta: false, eta: 1.0 })
    }
}

surface_bsdf!(PPlastic);

/// The `pplastic` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<PPlastic>> {
    let diffuse_reflectance = props.spectrum(cx, "diffuse_reflectance", SpectrumParam::uniform(0.5))?;
    let specular_reflectance = props.spectrum(cx, "specular_reflectance", SpectrumParam::uniform(1.0))?;
    let eta = if props.has("eta") {
        if props.has("int_ior") || props.has("ext_ior") {
            return Err(props.err("give either eta or int_ior and ext_ior, not both"));
        }
        props.float_param(cx, "eta", None)?
    } else {
        let int_ior = ior(props, "int_ior", "polypropylene")?;
        let ext_ior = ior(props, "ext_ior", "air")?;
        if int_ior == ext_ior {
            return Err(props.err(format!("the interior and exterior indices of refraction must differ (both {int_ior})")));
        }
        FloatParam::Value(int_ior / ext_ior)
    };
    let roughness = RoughnessParams::from_properties(props, cx, true)?;
    let cx = &*cx;
    Ok((|| {
        let (kind, alpha_u, alpha_v, sample_visible) = roughness.build(cx)?;
        Ok(PPlastic::new(
            color(cx, &diffuse_reflectance, SpectrumRole::Reflectance, "diffuse_reflectance", true)?,
            color(cx, &specular_reflectance, SpectrumRole::Reflectance, "specular_reflectance", true)?,
            scalar(cx, &eta, "eta", true)?,
            kind,
            alpha_u,
            alpha_v,
            sample_visible,
            cx.textures(),
        ))
    })())
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;

    use glam::{DVec2, DVec3};

    use super::*;
    use crate::mc::chi2::{sidak_alpha, test_sphere_sampler};
    use crate::mc::rng::Pcg32;
    use crate::scene::bsdf::ior::lookup_ior;
    use crate::scene::bsdf::microfacet::visible_normalisation;

    const CTX: SurfaceContext<'static> = SurfaceContext::new(Vec2::new(0.3, 0.7), &[]);
    const ANGLES: [f32; 4] = [0.0, 30.0, 60.0, 85.0];
    /// (α_u, α_v) of the chi-square battery.
    const ALPHAS: [(f32, f32); 3] = [(0.05, 0.05), (0.3, 0.3), (0.1, 0.4)];
    const KINDS: [MicrofacetType; 2] = [MicrofacetType::Beckmann, MicrofacetType::Ggx];
    /// Chi-square tests in this module: kinds × α × θi (visible normals) + kinds × θi (all normals).
    const N_CHI2: usize = 2 * 3 * 4 + 2 * 4;

    fn c3(v: [f32; 3]) -> Color {
        Color::Constant(Vec3::from(v))
    }

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    fn plastic(kind: MicrofacetType, (au, av): (f32, f32), visible: bool) -> PPlastic {
        PPlastic::new(c3([0.2, 0.5, 0.8]), c3([0.7; 3]), Scalar::Constant(1.5), kind, Scalar::Constant(au), Scalar::Constant(av), visible, &[])
    }

    /// Chi-square of `sample` (u1 from a side generator) against `pdf` for θi ∈ ANGLES. The
    /// Beckmann visible normals are drawn exactly while `pdf` (as Mitsuba's) uses the rational
    /// G₁ fit, so the reference density scales the specular part by G₁_exact/G₁_fit
    /// (`visible_normalisation`, ≤ 0.35 %; 1 for GGX). Returns the smallest p-value.
    fn chi2_over_angles(kind: MicrofacetType, alpha: (f32, f32), visible: bool) -> f64 {
        let level = sidak_alpha(0.01, N_CHI2);
        let m = plastic(kind, alpha, visible);
        let md = m.distribution(&CTX);
        let mut min_p = 1.0f64;
        for (k, &theta) in ANGLES.iter().enumerate() {
            let narrow = alpha.0.min(alpha.1) < 0.1;
            let res = match (narrow, theta > 80.0) {
                (true, true) => (100, 360),
                (true, false) => (100, 80),
                (false, _) => (50, 60),
            };
            let wi = dir(theta, 35.0);
            let p_s = m.specular_sampling_weight as f64;
            let ratio = visible_normalisation(&md, wi);
            let rng = RefCell::new(Pcg32::new(0x5eed + k as u64, (alpha.0 * 100.0) as u64));
            let r = test_sphere_sampler(
                |u: DVec2| {
                    let u1 = rng.borrow_mut().next_f32();
                    m.sample(&CTX, wi, u1, u.as_vec2()).map_or(DVec3::ZERO, |s| s.wo.as_dvec3())
                },
                |w: DVec3| {
                    let pdf = m.pdf(&CTX, wi, w.as_vec3()) as f64;
                    if w.z <= 0.0 {
                        return pdf;
                    }
                    let diffuse = (1.0 - p_s) * w.z * std::f64::consts::FRAC_1_PI;
                    diffuse + (pdf - diffuse) * ratio
                },
                res,
                200_000,
                k as u64 + 1,
            );
            assert!(r.passes(level), "{kind:?} α = {alpha:?} visible = {visible} θi = {theta}°: {r}");
            min_p = min_p.min(r.p_value);
        }
        eprintln!("pplastic chi2 {kind:?} α = {alpha:?} visible = {visible}: min p = {min_p:.4}");
        min_p
    }

    #[test]
    fn render_bsdf_pplastic_chi2_beckmann() {
        for a in ALPHAS {
            chi2_over_angles(MicrofacetType::Beckmann, a, true);
        }
    }

    #[test]
    fn render_bsdf_pplastic_chi2_ggx() {
        for a in ALPHAS {
            chi2_over_angles(MicrofacetType::Ggx, a, true);
        }
    }

    #[test]
    fn render_bsdf_pplastic_chi2_all_normals() {
        for kind in KINDS {
            chi2_over_angles(kind, (0.3, 0.3), false);
        }
    }

    #[test]
    fn render_bsdf_pplastic_eval_pdf_sample_consistent() {
        for kind in KINDS {
            for alpha in ALPHAS {
                for visible in [true, false] {
                    let m = plastic(kind, alpha, visible);
                    let mut rng = Pcg32::new(3, 4);
                    for &theta in &ANGLES {
                        let wi = dir(theta, 200.0);
                        for _ in 0..500 {
                            let Some(s) = m.sample(&CTX, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())) else {
                                continue;
                            };
                            assert!(!s.delta && s.eta == 1.0 && s.wo.z > 0.0);
                            let pdf = m.pdf(&CTX, wi, s.wo);
                            assert!((s.pdf - pdf).abs() <= 1e-5 * pdf, "{} vs {pdf}", s.pdf);
                            let w = m.eval(&CTX, wi, s.wo) / pdf;
                            assert!((w - s.weight).abs().max_element() <= 1e-5 * w.max_element().max(1e-3));
                        }
                    }
                    assert!(m.sample(&CTX, Vec3::new(0.3, 0.0, -0.95).normalize(), 0.1, Vec2::splat(0.3)).is_none());
                    assert_eq!(m.eval(&CTX, -Vec3::Z, Vec3::Z), Vec3::ZERO);
                    assert_eq!(m.eval(&CTX, Vec3::Z, -Vec3::Z), Vec3::ZERO);
                    assert_eq!(m.pdf(&CTX, Vec3::Z, Vec3::new(0.6, 0.0, -0.8)), 0.0);
                    assert!(m.is_smooth());
                }
            }
        }
    }

    /// White furnace: ρ = 1, k_s = 1. The albedo ∫ f cos θo dωo estimated by importance
    /// sampling (the mean sample weight) and, independently, by cosine-weighted directions
    /// (mean of eval·π/cos θo) agree within 4.5σ, and never exceed 1 (the two refractions
    /// remove at least the specular reflection from the diffuse lobe; no internal bounces).
    #[test]
    fn render_bsdf_pplastic_white_furnace() {
        let mut worst = 0.0f64;
        for kind in KINDS {
            for alpha in [(0.05, 0.05), (0.3, 0.3), (0.8, 0.8)] {
                let m = PPlastic::new(c3([1.0; 3]), c3([1.0; 3]), Scalar::Constant(1.5), kind, Scalar::Constant(alpha.0), Scalar::Constant(alpha.1), true, &[]);
                for &theta in &ANGLES {
                    let wi = dir(theta, 45.0);
                    let mut rng = Pcg32::new(17, theta as u64);
                    let n = 40_000;
                    let (mut s1, mut s2, mut c1, mut c2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
                    for _ in 0..n {
                        let w = m.sample(&CTX, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())).map_or(0.0, |s| s.weight.x as f64);
                        s1 += w;
                        s2 += w * w;
                        let wo = cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                        let c = if wo.z > 0.0 { (m.eval(&CTX, wi, wo).x / wo.z) as f64 * std::f64::consts::PI } else { 0.0 };
                        c1 += c;
                        c2 += c * c;
                    }
                    let (a, b) = (s1 / n as f64, c1 / n as f64);
                    let sa = ((s2 / n as f64 - a * a).max(0.0) / n as f64).sqrt();
                    let sb = ((c2 / n as f64 - b * b).max(0.0) / n as f64).sqrt();
                    eprintln!("pplastic furnace {kind:?} α = {alpha:?} θi = {theta}°: {a:.5} ± {sa:.5} (cosine-sampled {b:.5} ± {sb:.5})");
                    assert!(a <= 1.0 + 4.0 * sa, "{kind:?} α = {alpha:?} θi = {theta}°: albedo {a} ± {sa}");
                    assert!((a - b).abs() <= 4.5 * (sa * sa + sb * sb).sqrt(), "{kind:?} α = {alpha:?} θi = {theta}°: {a} ± {sa} vs {b} ± {sb}");
                    worst = worst.max(a);
                }
            }
        }
        eprintln!("pplastic furnace: max albedo {worst:.5}");
    }

    type Eval = ([f32; 3], [f32; 3], [f32; 3], f32);
    type Sample = ([f32; 3], f32, [f32; 2], Option<([f32; 3], f32, [f32; 3])>);
    struct Case {
        plastic: PPlastic,
        evals: &'static [Eval],
        samples: &'static [Sample],
    }

    /// Mitsuba 3.9.1 scalar_rgb (scripts/mitsuba_bsdf_values.py pplastic): eval, pdf and
    /// sample (weight) at fixed directions and random numbers.
    #[rustfmt::skip]
    fn mitsuba_cases() -> Vec<Case> {
        let air = lookup_ior("air").unwrap();
        let s = Scalar::Constant;
        vec![
            Case {
                plastic: PPlastic::new(c3([0.2, 0.5, 0.8]), c3([0.9, 0.6, 0.3]), s(1.49 / air), MicrofacetType::Beckmann, s(0.3), s(0.3), true, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.07244952, 0.14655066, 0.22065179], 0.42636782),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.008579873, 0.021446902, 0.034313936], 0.030048393),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.083830714, 0.16372237, 0.24361405], 0.5365186),
                    ([0.31448546, 0.104828484, 0.94345635], [0.5, -0.3, 0.8124038], [0.051549338, 0.12167208, 0.1917948], 0.17902076),
                    ([0.31448546, 0.104828484, 0.94345635], [-0.30819574, -0.10273191, 0.9457598], [0.08841691, 0.16090862, 0.23340032], 0.6479734),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.045372725, 0.10255943, 0.15974614], 0.19932346),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.006313516, 0.015783789, 0.025254063], 0.030024484),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.04363884, 0.10845735, 0.17327586], 0.1495667),
                    ([0.91168463, -0.34188172, 0.22792116], [0.5, -0.3, 0.8124038], [0.035048474, 0.08762117, 0.1401939], 0.117543705),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.8934509, 0.3350441, 0.29915032], [0.7906299, 0.5466814, 0.30273286], 2.0087042),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.07378185, 0.14746225, 0.22114265], 0.44784993),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.008640209, 0.021490868, 0.034341525], 0.030925296),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.08960804, 0.16759959, 0.24559112], 0.626974),
                    ([0.0, 0.0, 1.0], [0.5, -0.3, 0.8124038], [0.059547704, 0.12702508, 0.19450247], 0.30348873),
                    ([0.0, 0.0, 1.0], [-0.0, -0.0, 1.0], [0.08960804, 0.16759959, 0.24559112], 0.626974),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.019870505, 0.049676254, 0.07948201], 0.13190828),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.0031806622, 0.007951655, 0.012722649], 0.030024484),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.021882454, 0.05457119, 0.08725992], 0.14564535),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.5, -0.3, 0.8124038], [0.08307103, 0.08775173, 0.09243244], 0.56014663),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.76292896, -0.61034316, 0.21312116], [2.4517446, 1.6405659, 0.8293869], 3.6179342),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([-0.15563749, -0.16054194, 0.9746809], 0.6175457, [0.14219104, 0.26498422, 0.3877774]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.22855015, [0.20871304, 0.45197704, 0.69524115]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([-0.82463473, 0.25739157, 0.5037137], 0.16313472, [0.21195623, 0.45778328, 0.70361036]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([-0.45359465, 0.029226176, 0.89072907], 0.5908682, [0.13905726, 0.25510517, 0.3711531]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], Some(([-0.78414637, 0.24832937, 0.568724], 1.469733, [0.2144106, 0.17267767, 0.13094473]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.61185193, [0.17668171, 0.20379165, 0.23090157]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.8907723, 0.44781286, 0.07738479], 0.6387635, [0.4023368, 0.27177218, 0.14120753]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], Some(([-0.8364294, 0.37610927, 0.3986574], 1.7553022, [0.31309107, 0.22501433, 0.13693753]))),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([0.10686874, -0.106868766, 0.9885131], 0.60056967, [0.14545074, 0.2745002, 0.4035496]))),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.175668, [0.25092578, 0.5743899, 0.8978541]))),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([-0.45474303, 0.5836563, 0.6727217], 0.17574523, [0.2508785, 0.5742547, 0.8976308]))),
                    ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([-0.12795295, 0.18426095, 0.97451323], 0.5697043, [0.14865391, 0.2835967, 0.41853952]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.67963, -0.50150067, 0.5353505], 2.1374733, [0.30801174, 0.21495456, 0.121897355]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.097316995, [0.14858681, 0.371467, 0.59434724]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], Some(([0.7264476, -0.67457837, 0.13121732], 1.2191486, [0.69318306, 0.46443978, 0.23569654]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.6921845, -0.60928303, 0.38685244], 2.7658148, [0.45548207, 0.30866763, 0.16185315]))),
                ],
            },
            Case {
                plastic: PPlastic::new(c3([0.5; 3]), c3([1.0; 3]), s(1.5 / 1.2), MicrofacetType::Ggx, s(0.05), s(0.05), false, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.14222924, 0.14222924, 0.14222924], 0.13534126),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.024395727, 0.024395727, 0.024395727], 0.022460474),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.15799494, 0.15799494, 0.15799494], 0.24681486),
                    ([0.31448546, 0.104828484, 0.94345635], [0.5, -0.3, 0.8124038], [0.12596571, 0.12596571, 0.12596571], 0.0897034),
                    ([0.31448546, 0.104828484, 0.94345635], [-0.30819574, -0.10273191, 0.9457598], [0.56279033, 0.56279033, 0.56279033], 22.345947),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.111804165, 0.111804165, 0.111804165], 0.09914173),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.019250136, 0.019250136, 0.019250136], 0.02210495),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.12248113, 0.12248113, 0.12248113], 0.106986225),
                    ([0.91168463, -0.34188172, 0.22792116], [0.5, -0.3, 0.8124038], [0.0992846, 0.0992846, 0.0992846], 0.086364724),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.8934509, 0.3350441, 0.29915032], [10.178428, 10.178428, 10.178428], 33.766518),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.14263104, 0.14263104, 0.14263104], 0.1579466),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.024405872, 0.024405872, 0.024405872], 0.022856282),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.54822457, 0.54822457, 0.54822457], 21.326763),
                    ([0.0, 0.0, 1.0], [0.5, -0.3, 0.8124038], [0.12617357, 0.12617357, 0.12617357], 0.10057084),
                    ([0.0, 0.0, 1.0], [-0.0, -0.0, 1.0], [0.54822457, 0.54822457, 0.54822457], 21.326763),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.058648124, 0.058648124, 0.058648124], 0.09693532),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.010127915, 0.010127915, 0.010127915], 0.022044394),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.06445355, 0.06445355, 0.06445355], 0.106723525),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.5, -0.3, 0.8124038], [0.055085573, 0.055085573, 0.055085573], 0.09301366),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.76292896, -0.61034316, 0.21312116], [16.95927, 16.95927, 16.95927], 17.71069),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([-0.37585235, -0.14941417, 0.9145547], 8.333867, [0.03534116, 0.03534116, 0.03534116]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.079780996, [1.300493, 1.300493, 1.300493]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([-0.037350375, -0.014781834, 0.99919283], 0.32940543, [0.48409817, 0.48409817, 0.48409817]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([-0.37207252, -7.8036624e-05, 0.92820376], 3.3862448, [0.060647007, 0.060647007, 0.060647007]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], Some(([-0.92527056, 0.33201098, 0.18342073], 37.224792, [0.33633953, 0.33633953, 0.33633953]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.086612314, [0.97138953, 0.97138953, 0.97138953]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.8162163, 0.37290126, 0.44128865], 0.6952951, [0.30323806, 0.30323806, 0.30323806]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], Some(([-0.9227612, 0.36202997, 0.1320836], 17.107044, [0.34247592, 0.34247592, 0.34247592]))),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([-0.06594663, -0.04791306, 0.9966721], 7.7705626, [0.03817913, 0.03817913, 0.03817913]))),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.076191224, [1.3609859, 1.3609859, 1.3609859]))),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([0.2790383, 0.09066504, 0.95599025], 0.3232978, [0.47175285, 0.47175285, 0.47175285]))),
                    ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([-0.06128584, 0.111478485, 0.99187535], 3.1945748, [0.06611135, 0.06611135, 0.06611135]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.77265495, -0.6270451, 0.09908999], 86.50395, [0.8109975, 0.8109975, 0.8109975]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.07144403, [0.6009183, 0.6009183, 0.6009183]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], None),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.7701237, -0.6075647, 0.19435704], 22.626913, [0.9501984, 0.9501984, 0.9501984]))),
                ],
            },
            Case {
                plastic: PPlastic::new(c3([0.7, 0.3, 0.1]), c3([1.0; 3]), s(1.7), MicrofacetType::Ggx, s(0.1), s(0.4), true, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.24011081, 0.13922045, 0.088775255], 0.77187705),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.02871708, 0.012773987, 0.004802439], 0.030878203),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.20515537, 0.094405785, 0.039030977], 0.20885609),
                    ([0.31448546, 0.104828484, 0.94345635], [0.5, -0.3, 0.8124038], [0.15720841, 0.06761263, 0.022814719], 0.073930055),
                    ([0.31448546, 0.104828484, 0.94345635], [-0.30819574, -0.10273191, 0.9457598], [0.3250228, 0.22030915, 0.16795233], 1.6191097),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.12915914, 0.05585777, 0.01920708], 0.08558702),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.020367067, 0.008783693, 0.0029920065], 0.018995587),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.14128362, 0.06081907, 0.020586789], 0.09013595),
                    ([0.91168463, -0.34188172, 0.22792116], [0.5, -0.3, 0.8124038], [0.11407196, 0.048976604, 0.016428918], 0.07106849),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.8934509, 0.3350441, 0.29915032], [1.6516938, 1.632064, 1.622249], 4.5925436),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.19780217, 0.09688145, 0.04642109], 0.3097263),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.034291785, 0.018343892, 0.010369945], 0.11730972),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.32759088, 0.21680795, 0.16141647], 1.5410856),
                    ([0.0, 0.0, 1.0], [0.5, -0.3, 0.8124038], [0.15894407, 0.069321305, 0.024509918], 0.092363514),
                    ([0.0, 0.0, 1.0], [-0.0, -0.0, 1.0], [0.32759088, 0.21680795, 0.16141647], 1.5410856),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.065465815, 0.028384268, 0.009843492], 0.08393666),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.011672895, 0.005813122, 0.002883235], 0.04120051),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.07221251, 0.031507265, 0.01115464], 0.094775364),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.5, -0.3, 0.8124038], [0.07314315, 0.040212836, 0.023747679], 0.16261664),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.76292896, -0.61034316, 0.21312116], [2.5049698, 2.4988708, 2.4958212], 5.000448),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([-0.34601617, -0.09352665, 0.93355554], 1.5382891, [0.20503709, 0.13785388, 0.10426226]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], Some(([-0.50038296, -0.08469545, 0.86165184], 0.44424683, [0.4525947, 0.23823464, 0.1310546]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([0.10630911, 0.31534, 0.94300514], 0.12769516, [1.4646077, 0.64699244, 0.23818482]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([-0.24256833, 0.031487927, 0.96962327], 1.217807, [0.24007586, 0.15190382, 0.10781782]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], Some(([-0.8903801, 0.2796895, 0.35916167], 4.091246, [0.3281878, 0.3220539, 0.31898698]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([-0.88592756, 0.4144885, 0.20816246], 2.6434658, [0.39147618, 0.38707367, 0.3848724]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.9188606, -0.38494596, 0.08667126], 0.20146441, [0.15714277, 0.14334668, 0.13644864]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], Some(([-0.8876858, 0.06963302, 0.45515394], 1.7579161, [0.27720279, 0.25793344, 0.24829875]))),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([-0.028765643, 0.11506251, 0.99294144], 1.4358765, [0.22045487, 0.14384627, 0.10554197]))),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], Some(([-0.11953524, 0.6185818, 0.7765741], 0.44389683, [0.41357827, 0.2210043, 0.12471733]))),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([0.2420611, -0.81245357, 0.53040147], 0.13504426, [0.7832192, 0.36850613, 0.1611495]))),
                    ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([0.061065618, -0.15124093, 0.9866088], 1.2382416, [0.24000014, 0.15173166, 0.1075974]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.7465988, -0.38736364, 0.5408694], 2.368902, [0.2913671, 0.28248012, 0.27803662]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([0.7391253, -0.57946366, 0.34338853], 2.324722, [0.4273056, 0.42215857, 0.41958505]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], Some(([0.86791825, 0.46932352, 0.16264556], 0.20448272, [0.13460188, 0.11493467, 0.10510106]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.7631827, -0.02828724, 0.64556336], 0.8970498, [0.21877636, 0.19009288, 0.17575113]))),
                ],
            },
            Case {
                plastic: PPlastic::new(c3([0.5; 3]), c3([1.0; 3]), s(2.419 / 1.333), MicrofacetType::Beckmann, s(0.6), s(0.6), true, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.14037359, 0.14037359, 0.14037359], 0.24527223),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.022779478, 0.022779478, 0.022779478], 0.059219927),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.1527398, 0.1527398, 0.1527398], 0.25867936),
                    ([0.31448546, 0.104828484, 0.94345635], [0.5, -0.3, 0.8124038], [0.12376328, 0.12376328, 0.12376328], 0.2112977),
                    ([0.31448546, 0.104828484, 0.94345635], [-0.30819574, -0.10273191, 0.9457598], [0.14597492, 0.14597492, 0.14597492], 0.25654438),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.13847885, 0.13847885, 0.13847885], 0.42687345),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.014043596, 0.014043596, 0.014043596], 0.022017965),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.12736543, 0.12736543, 0.12736543], 0.3305454),
                    ([0.91168463, -0.34188172, 0.22792116], [0.5, -0.3, 0.8124038], [0.079997085, 0.079997085, 0.079997085], 0.09670775),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.8934509, 0.3350441, 0.29915032], [0.20092295, 0.20092295, 0.20092295], 0.5164194),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.13954313, 0.13954313, 0.13954313], 0.23860319),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.025589814, 0.025589814, 0.025589814], 0.087321244),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.15212359, 0.15212359, 0.15212359], 0.25346896),
                    ([0.0, 0.0, 1.0], [0.5, -0.3, 0.8124038], [0.1250227, 0.1250227, 0.1250227], 0.22080904),
                    ([0.0, 0.0, 1.0], [-0.0, -0.0, 1.0], [0.15212359, 0.15212359, 0.15212359], 0.25346896),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.048459858, 0.048459858, 0.048459858], 0.12195839),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.0071652457, 0.0071652457, 0.0071652457], 0.022017954),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.08097849, 0.08097849, 0.08097849], 0.33063304),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.5, -0.3, 0.8124038], [0.15701795, 0.15701795, 0.15701795], 0.64739484),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.76292896, -0.61034316, 0.21312116], [0.3696865, 0.3696865, 0.3696865], 0.72220147),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([0.05921632, -0.19800928, 0.97841], 0.254969, [0.58703566, 0.58703566, 0.58703566]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.20795903, [0.5088819, 0.5088819, 0.5088819]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], None),
                    ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([-0.52923465, 0.17263292, 0.83072805], 0.23943536, [0.54204655, 0.54204655, 0.54204655]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], Some(([-0.46994287, 0.048890475, 0.8813418], 0.48173815, [0.30876148, 0.30876148, 0.30876148]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.49599728, [0.31302658, 0.31302658, 0.31302658]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.8200368, 0.5611632, 0.11240778], 0.28901458, [0.27332413, 0.27332413, 0.27332413]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], Some(([-0.60830885, 0.40911922, 0.68013364], 0.50951797, [0.31266892, 0.31266892, 0.31266892]))),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([0.21011704, -0.2101171, 0.9548304], 0.24597551, [0.59244215, 0.59244215, 0.59244215]))),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.19369638, [0.5359151, 0.5359151, 0.5359151]))),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([-0.6100175, 0.782949, 0.12194079], 0.066195495, [0.18320361, 0.18320361, 0.18320361]))),
                    ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([-0.2464828, 0.354952, 0.9018069], 0.23688528, [0.5830551, 0.5830551, 0.5830551]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.44800657, -0.22872196, 0.86427796], 0.6086891, [0.23050062, 0.23050062, 0.23050062]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.071375586, [0.45955133, 0.45955133, 0.45955133]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], Some(([0.624953, -0.7531431, 0.20544916], 0.41265327, [0.44134068, 0.44134068, 0.44134068]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.47021085, -0.55817294, 0.6836262], 0.67123735, [0.2815079, 0.2815079, 0.2815079]))),
                ],
            },
        ]
    }

    #[test]
    fn render_bsdf_pplastic_matches_mitsuba() {
        // relative to max(|Mitsuba|, 10⁻³); the largest deviation is reported
        let worst = std::cell::Cell::new(0.0f32);
        let close = |a: f32, b: f32| {
            let rel = (a - b).abs() / b.abs().max(1e-3);
            worst.set(worst.get().max(rel));
            rel <= 1e-4
        };
        for (k, case) in mitsuba_cases().iter().enumerate() {
            let m = &case.plastic;
            for &(wi, wo, e, p) in case.evals {
                let (wi, wo) = (Vec3::from(wi), Vec3::from(wo));
                let ours = m.eval(&CTX, wi, wo);
                let pdf = m.pdf(&CTX, wi, wo);
                assert!((0..3).all(|c| close(ours[c], e[c])), "case {k} eval {wi} {wo}: {ours} vs Mitsuba {e:?}");
                assert!(close(pdf, p), "case {k} pdf {wi} {wo}: {pdf} vs Mitsuba {p}");
            }
            for &(wi, u1, u2, expect) in case.samples {
                let s = m.sample(&CTX, Vec3::from(wi), u1, Vec2::from(u2));
                match (s, expect) {
                    (None, None) => {}
                    (Some(s), Some((wo, p, w))) => {
                        assert!((s.wo - Vec3::from(wo)).abs().max_element() < 1e-5, "case {k}: {} vs {wo:?}", s.wo);
                        assert!(close(s.pdf, p), "case {k}: pdf {} vs Mitsuba {p}", s.pdf);
                        assert!((0..3).all(|c| close(s.weight[c], w[c])), "case {k}: weight {} vs Mitsuba {w:?}", s.weight);
                    }
                    (s, e) => panic!("case {k} wi {wi:?} u {u1} {u2:?}: {s:?} vs Mitsuba {e:?}"),
                }
            }
        }
        eprintln!("pplastic: largest relative deviation from Mitsuba: {:.2e}", worst.get());
    }
}
