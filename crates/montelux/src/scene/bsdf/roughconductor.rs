//! Rough conductor: a Cook–Torrance microfacet reflector over a metal of complex index
//! η + ik, as Mitsuba 3's `roughconductor` plugin. With h = (wi + wo)/|wi + wo|, D and the
//! separable Smith G of [`Microfacet`], F_c the conductor Fresnel term of
//! [`fresnel_conductor`](super::conductor::fresnel_conductor) at wi·h:
//!
//!   eval = f·cos θo = specular · F_c(wi·h) · D(h) · G₁(wi, h) G₁(wo, h) / (4 cos θi),
//!
//! (f = F D G/(4 cos θi cos θo), symmetric in wi, wo). One-sided: 0 unless cos θi > 0 and
//! cos θo > 0. Sampling draws m from the microfacet distribution (visible normals by
//! default) and reflects, wo = 2(wi·m)m − wi; the Jacobian of h ↦ wo is 1/(4 wo·h), so
//!
//!   pdf = D(h) G₁(wi, h) / (4 cos θi)                    (visible normals)
//!   pdf = D(h) cos θ_h / (4 wo·h)                        (all normals),
//!
//! zero unless wi·h > 0 and wo·h > 0, and the weight eval/pdf is F_c·G₁(wo, m)·specular
//! (visible) or F_c·G·(wi·m)/(cos θi cos θ_m)·specular (all normals). α comes from the
//! roughness parameters at the surface point, clamped to ≥ 1e-4 by [`Microfacet::new`].
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `material`, `eta`, `k`, `specular_reflectance` | | | as `conductor` (conductor.rs) |
//! | `distribution`, `alpha`, `alpha_u`, `alpha_v`, `sample_visible` | | beckmann, 0.1 | roughness (microfacet.rs) |

use glam::{Vec2, Vec3};

use super::conductor::fresnel_conductor;
use super::conductor::ConductorIor;
use super::microfacet::RoughnessParams;
use super::microfacet::{Microfacet, MicrofacetType};
use super::types::{surface_bsdf, BsdfSample};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, BuildContext, Built, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::SurfaceContext;
use crate::scene::texture::{Color, Scalar};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughConductor {
    pub eta: Color,
    pub k: Color,
    pub specular_reflectance: Color,
    pub kind: MicrofacetType,
    pub alpha_u: Scalar,
    pub alpha_v: Scalar,
    pub sample_visible: bool,
}

impl RoughConductor {
    /// The distribution at the surface point.
    #[inline]
    pub fn distribution(&self, ctx: &SurfaceContext) -> Microfacet {
        Microfacet::new(self.kind, self.alpha_u.at(ctx), self.alpha_v.at(ctx), self.sample_visible)
    }

    /// specular · F_c at cos θ = c.
    #[inline]
    fn fresnel(&self, ctx: &SurfaceContext, c: f32) -> Vec3 {
        let (t, uv) = (ctx.textures, ctx.uv);
        self.specular_reflectance.eval(t, uv) * fresnel_conductor(c, self.eta.eval(t, uv), self.k.eval(t, uv))
    }

    /// A glossy lobe: light sampling helps.
    pub fn is_smooth(&self) -> bool {
        true
    }

    #[inline]
    pub fn eval(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return Vec3::ZERO;
        }
        let h = (wi + wo).normalize();
        let md = self.distribution(ctx);
        let d = md.d(h);
        if d == 0.0 {
            return Vec3::ZERO;
        }
        let value = d * md.g(wi, wo, h) / (4.0 * wi.z);
        self.fresnel(ctx, wi.dot(h)) * value
    }

    #[inline]
    pub fn pdf(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> f32 {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return 0.0;
        }
        let h = (wi + wo).normalize();
        if !(wi.dot(h) > 0.0 && wo.dot(h) > 0.0) {
            return 0.0;
        }
        let md = self.distribution(ctx);
        if self.sample_visible {
            md.d(h) * md.smith_g1(wi, h) / (4.0 * wi.z)
        } else {
            md.pdf(wi, h) / (4.0 * wo.dot(h))
        }
    }

    /// Reflection about a sampled micro-normal (u1 unused).
    #[inline]
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, _u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z.is_nan() || wi.z <= 0.0 {
            return None;
        }
        let md = self.distribution(ctx);
        let (m, pdf_m) = md.sample(wi, u2);
        let wi_m = wi.dot(m);
        let wo = 2.0 * wi_m * m - wi;
        if !(pdf_m > 0.0 && pdf_m.is_finite() && wo.z > 0.0) {
            return None;
        }
        let w = if self.sample_visible { md.smith_g1(wo, m) } else { md.g(wi, wo, m) * wi_m / (wi.z * m.z) };
        let pdf = pdf_m / (4.0 * wo.dot(m));
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BsdfSample { wo, pdf, weight: self.fresnel(ctx, wi_m) * w, delta: false, eta: 1.0 })
    }

    /// Reflectance at normal incidence of the smooth metal (for summaries).
    pub fn albedo(&self, ctx: &SurfaceContext) -> Vec3 {
        self.fresnel(ctx, 1.0)
    }
}

surface_bsdf!(RoughConductor);

/// The `roughconductor` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<RoughConductor>> {
    let ior = ConductorIor::from_properties(props, cx)?;
    let specular_reflectance = props.spectrum(cx, "specular_reflectance", SpectrumParam::uniform(1.0))?;
    let roughness = RoughnessParams::from_properties(props, cx, true)?;
    let cx = &*cx;
    Ok((|| {
        let (eta, k) = ior.build(cx)?;
        let specular_reflectance = color(cx, &specular_reflectance, SpectrumRole::Reflectance, "specular_reflectance", true)?;
        let (kind, alpha_u, alpha_v, sample_visible) = roughness.build(cx)?;
        Ok(RoughConductor { eta, k, specular_reflectance, kind, alpha_u, alpha_v, sample_visible })
    })())
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::mc::chi2::{sidak_alpha, Chi2Result};
    use crate::mc::rng::Pcg32;
    use crate::scene::bsdf::conductor::named_conductor;
    use crate::scene::bsdf::microfacet::test_support::chi2_window;
    use crate::scene::bsdf::microfacet::visible_normalisation;

    const ALPHAS: [(f32, f32); 4] = [(0.05, 0.05), (0.2, 0.2), (0.6, 0.6), (0.1, 0.4)];
    const THETAS_DEG: [f32; 4] = [0.0, 30.0, 60.0, 85.0];

    fn ctx() -> SurfaceContext<'static> {
        SurfaceContext::new(Vec2::ZERO, &[])
    }

    fn c3(v: [f32; 3]) -> Color {
        Color::Constant(Vec3::from(v))
    }

    /// A perfect reflector (F ≡ 1) with the given roughness.
    fn white(kind: MicrofacetType, (au, av): (f32, f32), sample_visible: bool) -> RoughConductor {
        RoughConductor {
            eta: c3([0.0; 3]),
            k: c3([1.0; 3]),
            specular_reflectance: c3([1.0; 3]),
            kind,
            alpha_u: Scalar::Constant(au),
            alpha_v: Scalar::Constant(av),
            sample_visible,
        }
    }

    fn gold(kind: MicrofacetType, alpha: (f32, f32), sample_visible: bool) -> RoughConductor {
        let (eta, k) = named_conductor("Au").unwrap();
        RoughConductor { eta: c3(eta), k: c3(k), ..white(kind, alpha, sample_visible) }
    }

    /// wi at polar angle θ (degrees) and azimuth φ (degrees).
    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    /// Chi-square of the sampled wo against `pdf` over the window of the hemisphere around
    /// the mirror direction (azimuth φr) that holds nearly all of the lobe; the rest, and the
    /// draws `sample` rejects, go to the overflow cell.
    fn chi2_wo(b: &RoughConductor, wi: Vec3, n: usize, seed: u64) -> Chi2Result {
        let c = ctx();
        let norm = visible_normalisation(&b.distribution(&c), wi);
        let alpha_max = b.alpha_u.eval(&[], Vec2::ZERO).max(b.alpha_v.eval(&[], Vec2::ZERO)) as f64;
        let theta_r = (wi.z as f64).clamp(-1.0, 1.0).acos();
        let phi_r = if wi.x == 0.0 && wi.y == 0.0 { 0.0 } else { (-wi.y as f64).atan2(-wi.x as f64) };
        let spread = 2.0 * (3.0 * alpha_max).atan() + 0.02;
        let dphi = if theta_r <= spread { PI } else { 1.2 * (spread.sin() / theta_r.sin()).min(1.0).asin() };
        chi2_window(
            |u| b.sample(&c, wi, 0.5, u).map(|s| s.wo),
            // (Beckmann visible normals: scaled to the exact-Smith density the sampler draws)
            |wo| b.pdf(&c, wi, wo) as f64 * norm,
            ((theta_r - spread).max(0.0), theta_r + spread),
            phi_r,
            dphi,
            (48, 60),
            n,
            seed,
        )
    }

    fn chi2_grid(kind: MicrofacetType) {
        let n_tests = ALPHAS.len() * THETAS_DEG.len() * 2;
        let level = sidak_alpha(0.01, 2 * n_tests);
        let mut min_p = f64::INFINITY;
        let mut seed = if kind == MicrofacetType::Ggx { 1000 } else { 2000 };
        for alpha in ALPHAS {
            for theta in THETAS_DEG {
                for visible in [true, false] {
                    seed += 1;
                    let b = gold(kind, alpha, visible);
                    let wi = dir(theta, 30.0);
                    let r = chi2_wo(&b, wi, 200_000, seed);
                    assert!(r.passes(level), "{kind:?} α={alpha:?} θi={theta} visible={visible}: {r}");
                    min_p = min_p.min(r.p_value);
                }
            }
        }
        eprintln!("roughconductor {kind:?} chi-square: {n_tests} tests, min p = {min_p:.4} (level {level:.2e})");
    }

    #[test]
    fn render_bsdf_roughconductor_chi2_beckmann() {
        chi2_grid(MicrofacetType::Beckmann);
    }

    #[test]
    fn render_bsdf_roughconductor_chi2_ggx() {
        chi2_grid(MicrofacetType::Ggx);
    }

    #[test]
    fn render_bsdf_roughconductor_sample_weight_is_eval_over_pdf() {
        let c = ctx();
        let mut rng = Pcg32::new(21, 2);
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            for alpha in ALPHAS {
                for visible in [true, false] {
                    let b = gold(kind, alpha, visible);
                    for theta in THETAS_DEG {
                        let wi = dir(theta, 70.0);
                        for _ in 0..500 {
                            let u = Vec2::new(rng.next_f32(), rng.next_f32());
                            let Some(s) = b.sample(&c, wi, 0.5, u) else { continue };
                            assert!(!s.delta && s.eta == 1.0 && s.wo.z > 0.0);
                            assert!((s.wo.length() - 1.0).abs() < 1e-4);
                            let pdf = b.pdf(&c, wi, s.wo);
                            let what = format!("{kind:?} {alpha:?} visible={visible} θ={theta}");
                            assert!((pdf - s.pdf).abs() <= 2e-3 * pdf, "{what}: {} vs {pdf}", s.pdf);
                            let w = b.eval(&c, wi, s.wo) / pdf;
                            let tol = 2e-3 * s.weight.max_element().max(1e-3);
                            assert!((w - s.weight).abs().max_element() <= tol, "{what}: {w} vs {}", s.weight);
                        }
                    }
                }
            }
        }
    }

    /// A perfect reflector loses energy only to Smith shadowing: the mean sample weight
    /// (the albedo) is ≤ 1, and both sampling strategies estimate the same albedo.
    #[test]
    fn render_bsdf_roughconductor_white_furnace() {
        let c = ctx();
        let n = 40_000;
        let mut report = Vec::new();
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            for alpha in ALPHAS {
                for theta in THETAS_DEG {
                    let wi = dir(theta, 10.0);
                    let mut est = [(0.0, 0.0); 2];
                    for (j, visible) in [true, false].into_iter().enumerate() {
                        let b = white(kind, alpha, visible);
                        let mut rng = Pcg32::new(77, j as u64);
                        let (mut sum, mut sum2) = (0.0f64, 0.0f64);
                        for _ in 0..n {
                            let u = Vec2::new(rng.next_f32(), rng.next_f32());
                            let w = b.sample(&c, wi, 0.5, u).map_or(0.0, |s| s.weight.x as f64);
                            sum += w;
                            sum2 += w * w;
                        }
                        let mean = sum / n as f64;
                        let sigma = ((sum2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
                        let what = format!("{kind:?} α={alpha:?} θ={theta} visible={visible}");
                        assert!(mean <= 1.0 + 4.0 * sigma + 1e-6, "{what}: {mean} ± {sigma}");
                        est[j] = (mean, sigma);
                    }
                    let ((a, sa), (b, sb)) = (est[0], est[1]);
                    let ok = (a - b).abs() <= 5.0 * (sa * sa + sb * sb).sqrt() + 1e-4;
                    assert!(ok, "{kind:?} α={alpha:?} θ={theta}: {a} ± {sa} vs {b} ± {sb}");
                    report.push(format!("{kind:?} α={alpha:?} θ={theta}: {a:.4}"));
                }
            }
        }
        eprintln!("roughconductor furnace albedo (visible sampling):\n  {}", report.join("\n  "));
    }

    #[test]
    fn render_bsdf_roughconductor_reciprocity_and_one_sided() {
        let c = ctx();
        let mut rng = Pcg32::new(8, 9);
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            for alpha in ALPHAS {
                let b = gold(kind, alpha, true);
                for _ in 0..200 {
                    let wi = crate::scene::bsdf::cosine::cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                    let wo = crate::scene::bsdf::cosine::cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                    if wi.z < 1e-3 || wo.z < 1e-3 {
                        continue;
                    }
                    let f1 = b.eval(&c, wi, wo) / wo.z;
                    let f2 = b.eval(&c, wo, wi) / wi.z;
                    assert!((f1 - f2).abs().max_element() <= 1e-4 * f1.max_element().max(1e-6), "{f1} vs {f2}");
                    // nothing through or from below
                    let below = Vec3::new(wo.x, wo.y, -wo.z);
                    assert_eq!(b.eval(&c, wi, below), Vec3::ZERO);
                    assert_eq!(b.eval(&c, below, wi), Vec3::ZERO);
                    assert_eq!(b.pdf(&c, wi, below), 0.0);
                    assert_eq!(b.pdf(&c, below, wi), 0.0);
                    assert!(b.sample(&c, below, 0.5, Vec2::new(0.3, 0.6)).is_none());
                }
            }
        }
        assert!(gold(MicrofacetType::Ggx, (0.2, 0.2), true).is_smooth());
    }

    #[test]
    fn render_bsdf_roughconductor_textured_alpha() {
        // α from a (grey) texture behaves as the constant
        let textures = [crate::scene::texture::ConstantTexture::shared(Vec3::splat(0.3))];
        let ctx_t = SurfaceContext::new(Vec2::new(0.4, 0.6), &textures);
        let constant = gold(MicrofacetType::Ggx, (0.3, 0.3), true);
        let textured = RoughConductor { alpha_u: Scalar::Texture(0), alpha_v: Scalar::Texture(0), ..constant };
        let (wi, wo) = (dir(40.0, 20.0), dir(35.0, 190.0));
        assert_eq!(textured.eval(&ctx_t, wi, wo), constant.eval(&ctx(), wi, wo));
        assert_eq!(textured.pdf(&ctx_t, wi, wo), constant.pdf(&ctx(), wi, wo));
        assert_eq!(textured.distribution(&ctx_t), Microfacet::new(MicrofacetType::Ggx, 0.3, 0.3, true));
        // α = 0 is clamped, not a division by zero
        let tiny = gold(MicrofacetType::Beckmann, (0.0, 0.0), true);
        let s = tiny.sample(&ctx(), wi, 0.5, Vec2::new(0.4, 0.6)).unwrap();
        assert!(s.weight.is_finite() && s.pdf.is_finite() && (s.wo - Vec3::new(-wi.x, -wi.y, wi.z)).length() < 1e-2);
    }

    /// Mitsuba 3.9.1 `scalar_rgb`, `mi.load_dict({'type': 'roughconductor', …})` with
    /// A = {material: Au, distribution: ggx, alpha: 0.3};
    /// B = {eta: rgb(0.2, 0.9, 1.1), k: rgb(3.9, 2.4, 2.1), distribution: beckmann,
    ///      alpha_u: 0.1, alpha_v: 0.4, specular_reflectance: rgb(0.9, 0.8, 0.7)};
    /// C = {material: Cu, distribution: ggx, alpha_u: 0.35, alpha_v: 0.15, sample_visible: false};
    /// D = {material: Al, distribution: beckmann, alpha: 0.2, sample_visible: false};
    /// si.wi = normalize(wi), wo = normalize(wo): eval, pdf, and sample(ctx, si, 0.5, u) →
    /// (bs.wo, bs.pdf, weight).
    #[allow(clippy::type_complexity)]
    const MITSUBA: [(&str, [f32; 3], [f32; 3], [f32; 2], [f32; 3], f32, [f32; 3], f32, [f32; 3]); 8] = [
        (
            "A",
            [0.3, 0.2, 0.9],
            [-0.5, 0.1, 0.7],
            [0.3, 0.7],
            [0.3747027, 0.31082872, 0.12614976],
            0.39225903,
            [-0.48165828, -0.12699795, 0.8671081],
            0.76819587,
            [0.9594717, 0.79593027, 0.32278714],
        ),
        (
            "A",
            [0.9, -0.3, 0.15],
            [-0.8, 0.4, 0.3],
            [0.81, 0.12],
            [0.870693, 0.7666228, 0.45926538],
            1.0624933,
            [-0.05715981, -0.6046821, 0.7944131],
            0.0642909,
            [0.95364493, 0.7909723, 0.32518587],
        ),
        (
            "B",
            [0.3, 0.2, 0.9],
            [-0.5, 0.1, 0.7],
            [0.3, 0.7],
            [0.15343942, 0.08823507, 0.06289433],
            0.1791362,
            [-0.21537727, -0.0077176653, 0.97650045],
            1.6112273,
            [0.85672736, 0.49262142, 0.35083428],
        ),
        (
            "B",
            [0.9, -0.3, 0.15],
            [-0.8, 0.4, 0.3],
            [0.81, 0.12],
            [0.26116347, 0.16988586, 0.13345292],
            0.3077796,
            [-0.92059493, 0.37378016, 0.113108054],
            6.8974104,
            [0.772787, 0.5603512, 0.45929134],
        ),
        (
            "C",
            [0.3, 0.2, 0.9],
            [-0.5, 0.1, 0.7],
            [0.3, 0.7],
            [0.23075278, 0.150225, 0.12386578],
            0.24966201,
            [-0.43334684, -0.36973616, 0.82189167],
            0.86040133,
            [0.8976123, 0.5843707, 0.48194888],
        ),
        (
            "C",
            [0.9, -0.3, 0.15],
            [-0.8, 0.4, 0.3],
            [0.81, 0.12],
            [0.38807636, 0.28337827, 0.25636712],
            0.49532807,
            [-0.4721084, 0.4994628, 0.72639567],
            0.16398448,
            [2.0817306, 1.3760288, 1.1677791],
        ),
        (
            "D",
            [0.3, 0.2, 0.9],
            [-0.5, 0.1, 0.7],
            [0.3, 0.7],
            [0.5204134, 0.5146504, 0.5152875],
            0.56681466,
            [-0.3744518, -0.40641177, 0.83343583],
            1.6035215,
            [0.89277124, 0.88288116, 0.8839782],
        ),
        (
            "D",
            [0.9, -0.3, 0.15],
            [-0.8, 0.4, 0.3],
            [0.81, 0.12],
            [1.2954146, 1.2944412, 1.3182467],
            0.94770765,
            [-0.8393966, 0.40404323, 0.36354154],
            1.5512445,
            [1.4730526, 1.4683317, 1.4917306],
        ),
    ];

    fn mitsuba_config(name: &str) -> RoughConductor {
        let named = |m: &str| {
            let (eta, k) = named_conductor(m).unwrap();
            (c3(eta), c3(k))
        };
        let base = |(eta, k): (Color, Color), kind, (au, av): (f32, f32), sample_visible| RoughConductor {
            eta,
            k,
            specular_reflectance: c3([1.0; 3]),
            kind,
            alpha_u: Scalar::Constant(au),
            alpha_v: Scalar::Constant(av),
            sample_visible,
        };
        match name {
            "A" => base(named("Au"), MicrofacetType::Ggx, (0.3, 0.3), true),
            "B" => RoughConductor {
                specular_reflectance: c3([0.9, 0.8, 0.7]),
                ..base((c3([0.2, 0.9, 1.1]), c3([3.9, 2.4, 2.1])), MicrofacetType::Beckmann, (0.1, 0.4), true)
            },
            "C" => base(named("Cu"), MicrofacetType::Ggx, (0.35, 0.15), false),
            _ => base(named("Al"), MicrofacetType::Beckmann, (0.2, 0.2), false),
        }
    }

    #[test]
    fn render_bsdf_roughconductor_matches_mitsuba() {
        let c = ctx();
        for (name, wi, wo, u, eval, pdf, s_wo, s_pdf, s_weight) in MITSUBA {
            let b = mitsuba_config(name);
            let (wi, wo) = (Vec3::from(wi).normalize(), Vec3::from(wo).normalize());
            let close = |a: f32, m: f32, what: &str| assert!((a - m).abs() <= 1e-4 * m.abs().max(1.0), "{name} wi={wi} {what}: {a} vs Mitsuba {m}");
            let e = b.eval(&c, wi, wo);
            (0..3).for_each(|i| close(e[i], eval[i], "eval"));
            close(b.pdf(&c, wi, wo), pdf, "pdf");
            let s = b.sample(&c, wi, 0.5, Vec2::from(u)).unwrap();
            (0..3).for_each(|i| close(s.wo[i], s_wo[i], "sampled wo"));
            close(s.pdf, s_pdf, "sampled pdf");
            (0..3).for_each(|i| close(s.weight[i], s_weight[i], "sample weight"));
        }
    }
}
