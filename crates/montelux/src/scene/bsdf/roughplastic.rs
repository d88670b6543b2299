//! Rough plastic (Mitsuba 3's `roughplastic`): a diffuse base of albedo ρ under a rough
//! dielectric coating of relative index η = n_int/n_ext with an isotropic microfacet
//! distribution D (Beckmann or GGX, roughness α), one-sided.
//!
//! With h = (wi + wo)/|wi + wo| and cos θi, cos θo > 0:
//!   specular: f·cos θo = k_s · F(wi·h) D(h) G(wi, wo, h) / (4 cos θi)
//!   diffuse:  f·cos θo = ρ′ · T(cos θi) T(cos θo) / η² · cos θo/π,
//!   ρ′ = ρ/(1 − ρ R_i) (`nonlinear`) or ρ/(1 − R_i),
//! where T(μ) is the rough coating's transmittance from outside at cos θ = μ and R_i the
//! cosine-weighted internal reflectance, both precomputed as Mitsuba does (numerically the
//! same recipe, with visible-normal sampling whatever `sample_visible` says):
//!   T(μ) = ∫∫ G₁(wt, m)(1 − F(wi·m, η)) du², m ~ D_wi visible normals, wt = refract(wi, m)
//!          (0 unless wt is on the other side), at μ_k = max(10⁻⁶, k/63), k = 0..63, by a
//!          32×32 (η > 1) or 128×128 Gauss–Legendre rule on u ∈ [0,1]², looked up linearly;
//!   R(μ) = ∫∫ G₁(wr, m) F(wi·m, 1/η) du², wr = reflect(wi, m) (0 below the horizon), with
//!          the 128×128 rule for 1/η < 1, and R_i = 2·mean_k(R(μ_k)·μ_k) over the same 64 μ.
//!
//! Sampling: with t_i = T(cos θi) and w the specular sampling weight (as in `plastic`, from
//! the textures' means), the specular lobe is picked with probability
//! P_s = (1 − t_i)w / ((1 − t_i)w + t_i(1 − w)): wo = reflect(wi, m) with m from the
//! microfacet sampler; otherwise cosine-weighted. `pdf` is the mixture
//!   P_s·p_spec + (1 − P_s)·cos θo/π,
//!   p_spec = D(h) G₁(wi, h)/(4 cos θi) (visible normals; else D(h) cos θh/(4 wo·h)),
//! and the sample's weight is eval/pdf (no Dirac lobe).
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `diffuse_reflectance` | spectrum or texture | 0.5 | albedo of the diffuse base (no mesh attributes: its mean sets the sampling weight) |
//! | `specular_reflectance` | spectrum or texture | 1 | a factor on the coat's reflection |
//! | `nonlinear` | boolean | false | account for the colour shift of internal scattering (Mitsuba's `nonlinear`) |
//! | `int_ior` | float or string | `polypropylene` (1.49) | IOR of the coat |
//! | `ext_ior` | float or string | `air` | exterior IOR |
//! | `distribution`, `alpha`, `sample_visible` | | beckmann, 0.1 | roughness (microfacet.rs); isotropic and untextured only |

use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::cosine::cosine_hemisphere;
use super::fresnel::{fresnel_dielectric, reflect_about, refract_about};
use super::ior::ior;
use super::microfacet::RoughnessParams;
use super::microfacet::{Microfacet, MicrofacetType, MIN_ALPHA};
use super::plastic::{internal_scattering, specular_probability, specular_sampling_weight};
use super::types::{surface_bsdf, BsdfSample};
use crate::mc::quadrature::gauss_legendre;
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::Unevaluable;
use crate::scene::properties::{color, BuildContext, Built, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::SurfaceContext;
use crate::scene::texture::{Color, RenderTexture, Scalar};

/// Number of cos θ samples of the external transmittance table (Mitsuba's
/// `MI_ROUGH_TRANSMITTANCE_RES`).
pub const TRANSMITTANCE_RES: usize = 64;

/// Mitsuba's default roughness of `roughplastic`.
pub const DEFAULT_ALPHA: f32 = 0.1;

/// The rough plastic BSDF (see the module comment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughPlastic {
    pub diffuse_reflectance: Color,
    /// k_s, Mitsuba's `specular_reflectance` (1 unless given).
    pub specular_reflectance: Color,
    /// η = int_ior / ext_ior.
    pub eta: f32,
    pub nonlinear: bool,
    pub kind: MicrofacetType,
    /// Isotropic roughness, clamped to ≥ 10⁻⁴ as Mitsuba does.
    pub alpha: f32,
    pub sample_visible: bool,
    /// 1/η².
    pub inv_eta_2: f32,
    /// w = s̄/(d̄ + s̄) from the textures' means.
    pub specular_sampling_weight: f32,
    /// R_i: cosine-weighted reflectance of the rough coating from inside.
    pub internal_reflectance: f32,
    /// T(μ_k) at μ_k = max(10⁻⁶, k/63).
    pub external_transmittance: [f32; TRANSMITTANCE_RES],
}

/// Gauss–Legendre nodes and weights (f32, as Mitsuba stores them) of order `n` on [−1, 1].
fn gl_f32(n: usize) -> (Vec<f32>, Vec<f32>) {
    let (x, w) = gauss_legendre(n);
    (x.iter().map(|&v| v as f32).collect(), w.iter().map(|&v| v as f32).collect())
}

/// The 64 incidence cosines of the tables.
#[inline]
fn table_mu(k: usize) -> f32 {
    (k as f32 * (1.0 / (TRANSMITTANCE_RES - 1) as f32)).max(1e-6)
}

/// ∫∫ over u ∈ [0,1]² of `f(m)` with m the visible normal sampled from u for `wi`, by the
/// n×n Gauss–Legendre rule (u = (x + 1)/2, weight w_x w_y / 4), summed in f32 in Mitsuba's
/// order (x fastest).
fn visible_normal_integral(distr: &Microfacet, wi: Vec3, n: usize, f: impl Fn(Vec3) -> f32) -> f32 {
    let (x, w) = gl_f32(n);
    let mut sum = 0.0f32;
    for j in 0..n {
        for i in 0..n {
            let u = Vec2::new(x[i] * 0.5 + 0.5, x[j] * 0.5 + 0.5);
            let m = distr.sample(wi, u).0;
            sum += f(m) * (w[i] * w[j]) * 0.25;
        }
    }
    sum
}

/// Rule order Mitsuba uses for a relative index `eta` (coarse from the denser side).
#[inline]
fn rule_order(eta: f32) -> usize {
    if eta > 1.0 {
        32
    } else {
        128
    }
}

/// T(μ_k) for k = 0..63: transmittance of the rough interface from outside.
pub fn external_transmittance_table(kind: MicrofacetType, alpha: f32, eta: f32) -> [f32; TRANSMITTANCE_RES] {
    let distr = Microfacet::new(kind, alpha, alpha, true);
    let n = rule_order(eta);
    let values: Vec<f32> = (0..TRANSMITTANCE_RES)
        .into_par_iter()
        .map(|k| {
            let mu = table_mu(k);
            let wi = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
            visible_normal_integral(&distr, wi, n, |m| {
                let (f, cos_t, _, eta_ti) = fresnel_dielectric(wi.dot(m), eta);
                let wt = refract_about(wi, m, cos_t, eta_ti);
                if wt.z * wi.z >= 0.0 {
                    0.0
                } else {
                    distr.smith_g1(wt, m) * (1.0 - f)
                }
            })
        })
        .collect();
    let mut table = [0.0; TRANSMITTANCE_RES];
    table.copy_from_slice(&values);
    table
}

/// R_i = 2·mean_k(R(μ_k) μ_k): cosine-weighted reflectance of the interface from inside
/// (relative index 1/η).
pub fn internal_reflectance(kind: MicrofacetType, alpha: f32, eta: f32) -> f32 {
    let distr = Microfacet::new(kind, alpha, alpha, true);
    let eta_inside = 1.0 / eta;
    let n = rule_order(eta_inside);
    let values: Vec<f32> = (0..TRANSMITTANCE_RES)
        .into_par_iter()
        .map(|k| {
            let mu = table_mu(k);
            let wi = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
            let r = visible_normal_integral(&distr, wi, n, |m| {
                let wr = reflect_about(wi, m);
                if wr.z <= 0.0 || wi.z <= 0.0 {
                    0.0
                } else {
                    distr.smith_g1(wr, m) * fresnel_dielectric(wi.dot(m), eta_inside).0
                }
            });
            r * wi.z
        })
        .collect();
    values.iter().sum::<f32>() / TRANSMITTANCE_RES as f32 * 2.0
}

/// (R_i, T table) for (kind, α, η), computed once per process and parameter set.
fn coating_tables(kind: MicrofacetType, alpha: f32, eta: f32) -> (f32, [f32; TRANSMITTANCE_RES]) {
    type Key = (MicrofacetType, u32, u32);
    type Tables = (f32, [f32; TRANSMITTANCE_RES]);
    static CACHE: OnceLock<Mutex<HashMap<Key, Tables>>> = OnceLock::new();
    let key = (kind, alpha.to_bits(), eta.to_bits());
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(t) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return *t;
    }
    let tables = (internal_reflectance(kind, alpha, eta), external_transmittance_table(kind, alpha, eta));
    cache.lock().unwrap_or_else(|e| e.into_inner()).insert(key, tables);
    tables
}

/// Linear interpolation in a table over cos θ ∈ [0, 1] (Mitsuba's `lerp_gather`).
#[inline]
fn lerp_table(table: &[f32; TRANSMITTANCE_RES], cos_theta: f32) -> f32 {
    let x = cos_theta * (TRANSMITTANCE_RES - 1) as f32;
    let i = (x as usize).min(TRANSMITTANCE_RES - 2);
    let t = x - i as f32;
    let (v0, v1) = (table[i], table[i + 1]);
    v0 + (v1 - v0) * t
}

impl RoughPlastic {
    /// `eta` = int_ior/ext_ior (must differ from 1 in Mitsuba), `alpha` the isotropic
    /// roughness (clamped to ≥ 10⁻⁴), `textures` resolves the colours' means for the
    /// specular sampling weight. Precomputes the coating's tables (~10⁶ microfacet
    /// samples, parallel; cached per (kind, α, η) for the process).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        diffuse_reflectance: Color,
        specular_reflectance: Color,
        eta: f32,
        nonlinear: bool,
        kind: MicrofacetType,
        alpha: f32,
        sample_visible: bool,
        textures: &[RenderTexture],
    ) -> RoughPlastic {
        let alpha = alpha.max(MIN_ALPHA);
        let (internal_reflectance, external_transmittance) = coating_tables(kind, alpha, eta);
        RoughPlastic {
            diffuse_reflectance,
            specular_reflectance,
            eta,
            nonlinear,
            kind,
            alpha,
            sample_visible,
            inv_eta_2: 1.0 / (eta * eta),
            specular_sampling_weight: specular_sampling_weight(&diffuse_reflectance, &specular_reflectance, textures),
            internal_reflectance,
            external_transmittance,
        }
    }

    /// Has a non-Dirac lobe (both are smooth).
    pub fn is_smooth(&self) -> bool {
        true
    }

    /// Mitsuba's `eval_diffuse_reflectance`: the base albedo ρ at the point.
    pub fn diffuse_albedo(&self, ctx: &SurfaceContext) -> Vec3 {
        self.diffuse_reflectance.at(ctx)
    }

    #[inline]
    fn distribution(&self) -> Microfacet {
        Microfacet::new(self.kind, self.alpha, self.alpha, self.sample_visible)
    }

    /// T(cos θ), interpolated.
    #[inline]
    pub fn transmittance(&self, cos_theta: f32) -> f32 {
        lerp_table(&self.external_transmittance, cos_theta)
    }

    /// P_s for a viewer whose transmittance is `t_i`.
    #[inline]
    fn prob_specular(&self, t_i: f32) -> f32 {
        let w = self.specular_sampling_weight;
        specular_probability((1.0 - t_i) * w, t_i * (1.0 - w))
    }

    /// f·cos θo of both lobes.
    #[inline]
    pub fn eval(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        let (cos_i, cos_o) = (wi.z, wo.z);
        if !(cos_i > 0.0 && cos_o > 0.0) {
            return Vec3::ZERO;
        }
        let distr = self.distribution();
        let h = (wo + wi).normalize();
        let f = fresnel_dielectric(wi.dot(h), self.eta).0;
        let specular = f * distr.d(h) * distr.g(wi, wo, h) / (4.0 * cos_i);
        let ks = self.specular_reflectance.at(ctx);

        let (t_i, t_o) = (self.transmittance(cos_i), self.transmittance(cos_o));
        let rho = internal_scattering(self.diffuse_albedo(ctx), self.internal_reflectance, self.nonlinear);
        let diffuse = rho * (std::f32::consts::FRAC_1_PI * self.inv_eta_2 * cos_o * t_i * t_o);
        ks * specular + diffuse
    }

    /// Solid-angle density of `sample`: the lobes' mixture.
    #[inline]
    pub fn pdf(&self, _ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> f32 {
        let (cos_i, cos_o) = (wi.z, wo.z);
        if !(cos_i > 0.0 && cos_o > 0.0) {
            return 0.0;
        }
        let p_s = self.prob_specular(self.transmittance(cos_i));
        let distr = self.distribution();
        let h = (wo + wi).normalize();
        let specular = if self.sample_visible { distr.d(h) * distr.smith_g1(wi, h) / (4.0 * cos_i) } else { distr.pdf(wi, h) / (4.0 * wo.dot(h)) };
        p_s * specular + (1.0 - p_s) * cos_o * std::f32::consts::FRAC_1_PI
    }

    /// u1 < P_s: reflection about a sampled micro-normal; otherwise cosine-weighted. The
    /// weight is eval/pdf of the mixture; `None` below the horizon or where pdf = 0.
    #[inline]
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z.is_nan() || wi.z <= 0.0 {
            return None;
        }
        let p_s = self.prob_specular(self.transmittance(wi.z));
        let wo = if u1 < p_s {
            let m = self.distribution().sample(wi, u2).0;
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

surface_bsdf!(RoughPlastic);

/// The `roughplastic` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Box<RoughPlastic>>> {
    let diffuse_reflectance = props.spectrum(cx, "diffuse_reflectance", SpectrumParam::uniform(0.5))?;
    let specular_reflectance = props.spectrum(cx, "specular_reflectance", SpectrumParam::uniform(1.0))?;
    let nonlinear = props.bool("nonlinear", false)?;
    let int_ior = ior(props, "int_ior", "polypropylene")?;
    let ext_ior = ior(props, "ext_ior", "air")?;
    let roughness = RoughnessParams::from_properties(props, cx, false)?;
    let cx = &*cx;
    Ok((|| {
        let (kind, alpha, _, sample_visible) = roughness.build(cx)?;
        let Scalar::Constant(alpha) = alpha else {
            return Err(Unevaluable::of_plugin("a textured roughplastic alpha"));
        };
        Ok(Box::new(RoughPlastic::new(
            color(cx, &diffuse_reflectance, SpectrumRole::Reflectance, "diffuse_reflectance", false)?,
            color(cx, &specular_reflectance, SpectrumRole::Reflectance, "specular_reflectance", false)?,
            int_ior / ext_ior,
            nonlinear,
            kind,
            alpha,
            sample_visible,
            cx.textures(),
        )))
    })())
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;

    use glam::{DVec2, DVec3};

    use super::*;
    use crate::mc::chi2::{sidak_alpha, test_sphere_sampler};
    use crate::mc::rng::Pcg32;
    use crate::scene::bsdf::plastic::{DEFAULT_EXT_IOR, DEFAULT_INT_IOR};

    const CTX: SurfaceContext<'static> = SurfaceContext::new(Vec2::new(0.3, 0.7), &[]);
    const ANGLES: [f32; 4] = [0.0, 30.0, 60.0, 85.0];
    const ALPHAS: [f32; 3] = [0.05, 0.2, 0.6];
    const KINDS: [MicrofacetType; 2] = [MicrofacetType::Beckmann, MicrofacetType::Ggx];
    /// Chi-square tests in this module's battery: kinds × α × θi (visible normals) plus
    /// kinds × θi at α = 0.2 (all normals).
    const N_CHI2: usize = 2 * 3 * 4 + 2 * 4;

    fn grey(v: f32) -> Color {
        Color::Constant(Vec3::splat(v))
    }

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    /// The grids' material: coloured base, white specular, η = 1.5 (shares cached tables).
    fn plastic(kind: MicrofacetType, alpha: f32, visible: bool) -> RoughPlastic {
        RoughPlastic::new(Color::Constant(Vec3::new(0.2, 0.5, 0.8)), grey(1.0), 1.5, false, kind, alpha, visible, &[])
    }

    /// Smith's G₁ of the Beckmann distribution from its exact Λ (erf form) for direction v.
    fn beckmann_g1_exact(alpha: f32, v: Vec3) -> f64 {
        let z = v.z as f64;
        let tan_theta = (1.0 - z * z).max(0.0).sqrt() / z;
        if tan_theta == 0.0 {
            return 1.0;
        }
        let a = 1.0 / (alpha as f64 * tan_theta);
        let lambda = 0.5 * (statrs::function::erf::erf(a) - 1.0) + (-a * a).exp() / (2.0 * a * std::f64::consts::PI.sqrt());
        1.0 / (1.0 + lambda)
    }

    /// Chi-square of `sample` (u1 from a side generator; failed samples off the sphere, in
    /// the overflow cell with expected N·(1 − ∫pdf)) against `pdf` over θi ∈ ANGLES; the
    /// (cos θ, φ) grid is finer for narrow lobes so that the harness's quadrature of the
    /// pdf stays exact (at grazing incidence the reflected lobe is ~2α·cos θi wide in φ).
    ///
    /// Beckmann: the visible normals are drawn exactly (exact G₁ normalisation) while `pdf`
    /// uses Mitsuba's rational G₁ fit (< 0.35 % off), so its specular part integrates to
    /// G₁_fit(wi)/G₁_exact(wi) of what is sampled: +0.3 % at θi = 85°, α = 0.6, which the
    /// overflow cell (reflections below the horizon, ~0.1 % of the mass) detects. The
    /// reference density is therefore `pdf` with its specular part scaled by that ratio
    /// (1 for GGX); `sample`'s weight and pdf are Mitsuba's regardless.
    /// Returns the smallest p-value.
    fn chi2_over_angles(kind: MicrofacetType, alpha: f32, visible: bool) -> f64 {
        let level = sidak_alpha(0.01, N_CHI2);
        let m = plastic(kind, alpha, visible);
        let mut min_p = 1.0f64;
        for (k, &theta) in ANGLES.iter().enumerate() {
            let res = match (alpha < 0.1, alpha < 0.4, theta > 80.0) {
                (true, _, true) => (100, 360),
                (true, _, false) => (100, 80),
                (false, true, _) => (50, 60),
                (false, false, _) => (20, 40),
            };
            let wi = dir(theta, 35.0);
            let p_s = m.prob_specular(m.transmittance(wi.z)) as f64;
            let g1_ratio = match kind {
                MicrofacetType::Beckmann => {
                    let fit = m.distribution().smith_g1(wi, Vec3::Z) as f64;
                    beckmann_g1_exact(m.alpha, wi) / fit
                }
                MicrofacetType::Ggx => 1.0,
            };
            let rng = RefCell::new(Pcg32::new(0x5eed + k as u64, (alpha * 100.0) as u64));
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
                    diffuse + (pdf - diffuse) * g1_ratio
                },
                res,
                200_000,
                k as u64 + 1,
            );
            assert!(r.passes(level), "{kind:?} α = {alpha} visible = {visible} θi = {theta}°: {r}");
            min_p = min_p.min(r.p_value);
        }
        eprintln!("roughplastic chi2 {kind:?} α = {alpha} visible = {visible}: min p = {min_p:.4}");
        min_p
    }

    #[test]
    fn render_bsdf_roughplastic_chi2_beckmann_a005() {
        chi2_over_angles(MicrofacetType::Beckmann, 0.05, true);
    }

    #[test]
    fn render_bsdf_roughplastic_chi2_beckmann_a02() {
        chi2_over_angles(MicrofacetType::Beckmann, 0.2, true);
    }

    #[test]
    fn render_bsdf_roughplastic_chi2_beckmann_a06() {
        chi2_over_angles(MicrofacetType::Beckmann, 0.6, true);
    }

    #[test]
    fn render_bsdf_roughplastic_chi2_ggx_a005() {
        chi2_over_angles(MicrofacetType::Ggx, 0.05, true);
    }

    #[test]
    fn render_bsdf_roughplastic_chi2_ggx_a02() {
        chi2_over_angles(MicrofacetType::Ggx, 0.2, true);
    }

    #[test]
    fn render_bsdf_roughplastic_chi2_ggx_a06() {
        chi2_over_angles(MicrofacetType::Ggx, 0.6, true);
    }

    #[test]
    fn render_bsdf_roughplastic_chi2_all_normals() {
        for kind in KINDS {
            chi2_over_angles(kind, 0.2, false);
        }
    }

    #[test]
    fn render_bsdf_roughplastic_eval_pdf_sample_consistent_beckmann() {
        eval_pdf_sample_consistent(MicrofacetType::Beckmann);
    }

    #[test]
    fn render_bsdf_roughplastic_eval_pdf_sample_consistent_ggx() {
        eval_pdf_sample_consistent(MicrofacetType::Ggx);
    }

    fn eval_pdf_sample_consistent(kind: MicrofacetType) {
        for &alpha in &ALPHAS {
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

    /// Mitsuba 3.9.1's white-furnace albedo (mean, standard error) of `roughplastic` with
    /// ρ = 1, int_ior 1.5, ext_ior 1, φi = 45°, θi ∈ ANGLES: the mean of `b.sample(...)`'s
    /// weight over 10⁵ random (u1, u2) (failed samples count 0), per (kind, α).
    type AlbedoCase = (MicrofacetType, f32, [(f64, f64); 4]);
    #[rustfmt::skip]
    const MITSUBA_ALBEDO: [AlbedoCase; 6] = [
        (MicrofacetType::Beckmann, 0.05, [(0.97628, 0.00033), (0.97608, 0.00033), (0.97758, 0.00033), (0.94141, 0.00059)]),
        (MicrofacetType::Beckmann, 0.2, [(0.93063, 0.00022), (0.93055, 0.00022), (0.92698, 0.00031), (0.90095, 0.00064)]),
        (MicrofacetType::Beckmann, 0.6, [(0.68134, 0.00014), (0.67644, 0.00017), (0.66526, 0.00021), (0.66774, 0.00039)]),
        (MicrofacetType::Ggx, 0.05, [(0.95702, 0.00029), (0.95645, 0.00029), (0.9572, 0.0003), (0.90658, 0.0006)]),
        (MicrofacetType::Ggx, 0.2, [(0.79488, 0.00019), (0.79309, 0.00019), (0.78384, 0.00027), (0.75023, 0.00052)]),
        (MicrofacetType::Ggx, 0.6, [(0.48537, 0.00027), (0.4765, 0.00029), (0.43576, 0.00033), (0.34216, 0.00028)]),
    ];

    #[test]
    fn render_bsdf_roughplastic_white_furnace_beckmann() {
        white_furnace(MicrofacetType::Beckmann);
    }

    #[test]
    fn render_bsdf_roughplastic_white_furnace_ggx() {
        white_furnace(MicrofacetType::Ggx);
    }

    fn white_furnace(which: MicrofacetType) {
        // ρ = 1, k_s = 1: the mean sample weight (failed samples count 0) is the albedo. It
        // never exceeds 1; Mitsuba's model loses much energy at high roughness (single
        // scattering on the coating, T from the single-scattering tables), which we
        // reproduce: the albedo agrees with Mitsuba's own estimate within 4σ.
        let mut worst = (0.0f64, 0.0f64);
        for (kind, alpha, reference) in MITSUBA_ALBEDO.into_iter().filter(|c| c.0 == which) {
            let m = RoughPlastic::new(grey(1.0), grey(1.0), 1.5, false, kind, alpha, true, &[]);
            for (&theta, &(a_mi, sigma_mi)) in ANGLES.iter().zip(&reference) {
                let wi = dir(theta, 45.0);
                let mut rng = Pcg32::new(17, theta as u64);
                let n = 50_000;
                let (mut s1, mut s2) = (0.0f64, 0.0f64);
                for _ in 0..n {
                    let w = m.sample(&CTX, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())).map_or(0.0, |s| s.weight.x as f64);
                    s1 += w;
                    s2 += w * w;
                }
                let a = s1 / n as f64;
                let sigma = ((s2 / n as f64 - a * a).max(0.0) / n as f64).sqrt();
                eprintln!("roughplastic furnace {kind:?} α = {alpha} θi = {theta}°: {a:.5} ± {sigma:.5} (Mitsuba {a_mi:.5} ± {sigma_mi:.5})");
                assert!(a <= 1.0 + 4.0 * sigma, "{kind:?} α = {alpha} θi = {theta}°: albedo {a} ± {sigma}");
                let tol = 4.0 * (sigma * sigma + sigma_mi * sigma_mi).sqrt();
                assert!((a - a_mi).abs() <= tol, "{kind:?} α = {alpha} θi = {theta}°: albedo {a} ± {sigma} vs Mitsuba {a_mi} ± {sigma_mi}");
                if a > worst.0 {
                    worst = (a, sigma);
                }
            }
        }
        eprintln!("roughplastic furnace {which:?}: max albedo {:.5} ± {:.5}", worst.0, worst.1);
    }

    #[test]
    fn render_bsdf_roughplastic_linear_vs_nonlinear() {
        let rho = Vec3::new(0.2, 0.5, 0.8);
        let mk = |nl| RoughPlastic::new(Color::Constant(rho), grey(1.0), 1.5, nl, MicrofacetType::Ggx, 0.2, true, &[]);
        let (lin, nl) = (mk(false), mk(true));
        assert_eq!(lin.internal_reflectance, nl.internal_reflectance);
        let (wi, wo) = (dir(30.0, 10.0), dir(50.0, 120.0));
        // the specular lobe is the same; the diffuse one scales by (1 − R_i)/(1 − ρ R_i)
        let spec = {
            let black = RoughPlastic::new(grey(0.0), grey(1.0), 1.5, false, MicrofacetType::Ggx, 0.2, true, &[]);
            black.eval(&CTX, wi, wo)
        };
        let (a, b) = (lin.eval(&CTX, wi, wo) - spec, nl.eval(&CTX, wi, wo) - spec);
        let ri = lin.internal_reflectance;
        let expect = (Vec3::ONE - Vec3::splat(ri)) / (Vec3::ONE - rho * ri);
        assert!(((b / a) - expect).abs().max_element() < 1e-4, "{} vs {expect}", b / a);
        assert!(expect.x < expect.y && expect.y < expect.z && expect.z < 1.0);
        assert!((a / a.x - rho / rho.x).abs().max_element() < 1e-4);
        assert_eq!(lin.pdf(&CTX, wi, wo), nl.pdf(&CTX, wi, wo));
    }

    #[test]
    fn render_bsdf_roughplastic_tables_match_mitsuba_beckmann() {
        tables_match_mitsuba(MicrofacetType::Beckmann);
    }

    #[test]
    fn render_bsdf_roughplastic_tables_match_mitsuba_ggx() {
        tables_match_mitsuba(MicrofacetType::Ggx);
    }

    fn tables_match_mitsuba(which: MicrofacetType) {
        let mut worst = 0.0f32;
        for (kind, alpha, ri, ts) in MITSUBA_TABLES.into_iter().filter(|c| c.0 == which) {
            let m = plastic(kind, alpha, true);
            let dev = ts.iter().fold((m.internal_reflectance - ri).abs(), |w, &(k, t)| w.max((m.external_transmittance[k] - t).abs()));
            worst = worst.max(dev);
            assert!((m.internal_reflectance - ri).abs() < 2e-5, "{kind:?} α = {alpha}: R_i {} vs Mitsuba {ri}", m.internal_reflectance);
            for (k, t) in ts {
                let ours = m.external_transmittance[k];
                assert!((ours - t).abs() < 2e-5, "{kind:?} α = {alpha}: T[{k}] {ours} vs Mitsuba {t}");
            }
            // the lookup interpolates linearly between the knots
            let mid = m.transmittance(16.5 / 63.0);
            let lerp = 0.5 * (m.external_transmittance[16] + m.external_transmittance[17]);
            assert!((mid - lerp).abs() < 1e-6);
        }
        eprintln!("roughplastic tables {which:?}: largest deviation from Mitsuba {worst:.1e}");
        // α is clamped as Mitsuba clamps it
        let m = RoughPlastic::new(grey(0.5), grey(1.0), 1.5, false, MicrofacetType::Ggx, 0.0, true, &[]);
        assert_eq!(m.alpha, MIN_ALPHA);
    }

    type TableCase = (MicrofacetType, f32, f32, [(usize, f32); 7]);

    /// Mitsuba 3.9.1 (scalar_rgb) `roughplastic`, via the diffuse-only context
    /// (`ctx.component = 1`) at wo = z: eval(ρ=½, linear) and eval(ρ=½, nonlinear) give
    /// R_i; eval at cos θi = k/63 gives T[k]·T[63], so T[k] (η = 1.5, ext_ior = 1).
    #[rustfmt::skip]
    const MITSUBA_TABLES: [TableCase; 6] = [
        (MicrofacetType::Beckmann, 0.05, 0.58594364, [(0, 0.21587658), (1, 0.24666572), (16, 0.74225646), (32, 0.9128896), (48, 0.9538683), (62, 0.959978), (63, 0.96000105)]),
        (MicrofacetType::Beckmann, 0.2, 0.5614046, [(0, 0.56400585), (1, 0.57741594), (16, 0.774175), (32, 0.90741485), (48, 0.9517379), (62, 0.9598457), (63, 0.95995235)]),
        (MicrofacetType::Beckmann, 0.6, 0.3935582, [(0, 0.7604546), (1, 0.7686262), (16, 0.85739833), (32, 0.906299), (48, 0.9365994), (62, 0.95644134), (63, 0.95732844)]),
        (MicrofacetType::Ggx, 0.05, 0.5761012, [(0, 0.43473727), (1, 0.41676337), (16, 0.7501663), (32, 0.911855), (48, 0.953224), (62, 0.95990354), (63, 0.95995814)]),
        (MicrofacetType::Ggx, 0.2, 0.48629853, [(0, 0.65407586), (1, 0.66351056), (16, 0.7959277), (32, 0.9010688), (48, 0.94450605), (62, 0.9568656), (63, 0.9572303)]),
        (MicrofacetType::Ggx, 0.6, 0.24084215, [(0, 0.45395795), (1, 0.4725784), (16, 0.68081033), (32, 0.80980664), (48, 0.8882535), (62, 0.9298552), (63, 0.93130165)]),
    ];

    /// (wi, wo, eval, pdf) and (wi, u1, u2, Some((wo, pdf, weight)) or None) from
    /// Mitsuba 3.9.1 scalar_rgb `roughplastic`:
    ///   b = mi.load_dict({'type': 'roughplastic', ...}); si.wi = wi; si.sh_frame = mi.Frame3f([0,0,1])
    ///   b.eval(mi.BSDFContext(), si, wo), b.pdf(...), b.sample(ctx, si, u1, u2) (None: pdf 0)
    /// configs: default (Beckmann α = 0.1); GGX α = 0.3, rgb diffuse [0.2,0.5,0.8], nonlinear,
    /// int_ior 1.9; Beckmann α = 0.6 without visible normals, rgb diffuse, rgb specular
    /// [0.9,0.6,0.3], int_ior 1.5 / ext_ior 1.2; GGX α = 0.05 without visible normals.
    type EvalCase = ([f32; 3], [f32; 3], [f32; 3], f32);
    type SampleCase = ([f32; 3], f32, [f32; 2], Option<([f32; 3], f32, [f32; 3])>);
    struct Case {
        plastic: RoughPlastic,
        evals: &'static [EvalCase],
        samples: &'static [SampleCase],
    }

    #[rustfmt::skip]
    fn mitsuba_cases() -> Vec<Case> {
        vec![
            Case {
                plastic: RoughPlastic::new(grey(0.5), grey(1.0), DEFAULT_INT_IOR / DEFAULT_EXT_IOR, false, MicrofacetType::Beckmann, DEFAULT_ALPHA, true, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.14282253, 0.14282253, 0.14282253], 0.2701514),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.023260372, 0.023260372, 0.023260372], 0.061095778),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.17462952, 0.17462952, 0.17462952], 0.3309633),
                    ([0.31448546, 0.104828484, 0.94345635], [-0.26327848, -0.104350105, 0.9590597], [0.45451796, 0.45451796, 0.45451796], 0.87208766),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.106060185, 0.106060185, 0.106060185], 0.16258474),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.017382424, 0.017382424, 0.017382424], 0.03700695),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.1164244, 0.1164244, 0.1164244], 0.17833441),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.8979544, 0.3562721, 0.25835657], [8.054486, 8.054486, 8.054486], 13.077825),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.1452945, 0.1452945, 0.1452945], 0.2749795),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.023268096, 0.023268096, 0.023268096], 0.06113484),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.46359393, 0.46359393, 0.46359393], 0.88721806),
                    ([0.0, 0.0, 1.0], [0.04896082, -0.0, 0.9988007], [0.44583228, 0.44583228, 0.44583228], 0.853023),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.072131164, 0.072131164, 0.072131164], 0.0937676),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.011821727, 0.011821727, 0.011821727], 0.021343041),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.07917982, 0.07917982, 0.07917982], 0.10285092),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.79580116, -0.59821963, 0.09398813], [2.8434696, 2.8434696, 2.8434696], 3.2512195),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([-0.2683091, -0.12528849, 0.95515096], 0.8719117, [0.52129346, 0.52129346, 0.52129346]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.1980273, [0.5211104, 0.5211104, 0.5211104]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.12833346, [0.48763025, 0.48763025, 0.48763025]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([0.17898692, -0.28907382, 0.94042546], 0.27717352, [0.5289536, 0.5289536, 0.5289536]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], Some(([-0.8962133, 0.32596198, 0.3009161], 12.972099, [0.55482656, 0.55482656, 0.55482656]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.119957864, [0.64287966, 0.64287966, 0.64287966]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.9181658, 0.384496, 0.09557388], 2.7112374, [0.89721024, 0.89721024, 0.89721024]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], Some(([-0.9066719, 0.3551368, 0.22764872], 14.005043, [0.6650656, 0.6650656, 0.6650656]))),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([0.03580571, -0.03580572, 0.998717], 0.85071194, [0.52265847, 0.52265847, 0.52265847]))),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.19815359, [0.5209503, 0.5209503, 0.5209503]))),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.12841552, [0.48748055, 0.48748055, 0.48748055]))),
                    ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([0.17898692, -0.28907382, 0.94042546], 0.306274, [0.5279183, 0.5279183, 0.5279183]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.7676497, -0.6076625, 0.2036178], 42.39666, [0.67620313, 0.67620313, 0.67620313]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.06917823, [0.758139, 0.758139, 0.758139]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], Some(([0.7718338, -0.6346978, 0.037833154], 16.669361, [0.7843001, 0.7843001, 0.7843001]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.76900715, -0.62385935, 0.13938244], 53.863014, [0.80251694, 0.80251694, 0.80251694]))),
                ],
            },
            Case {
                plastic: RoughPlastic::new(Color::Constant(Vec3::new(0.2, 0.5, 0.8)), grey(1.0), 1.9 / DEFAULT_EXT_IOR, true, MicrofacetType::Ggx, 0.3, true, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.05073459, 0.081458345, 0.1322968], 0.30693373),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.0045574177, 0.010334431, 0.019893628], 0.058167372),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.07040468, 0.10426455, 0.16029231], 0.3657285),
                    ([0.31448546, 0.104828484, 0.94345635], [-0.26327848, -0.104350105, 0.9590597], [0.10397623, 0.13639052, 0.19002631], 0.42352602),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.03670203, 0.062318064, 0.10470479], 0.26113203),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.0047805724, 0.009597177, 0.017567188], 0.051293846),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.02585792, 0.054088697, 0.10080203], 0.23895441),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.8979544, 0.3562721, 0.25835657], [0.7325295, 0.7386927, 0.7488908], 1.2094296),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.055057872, 0.08586467, 0.13684054], 0.3150975),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.005377982, 0.01117061, 0.020755645], 0.060265563),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.10113247, 0.13508385, 0.19126305], 0.42473632),
                    ([0.0, 0.0, 1.0], [0.04896082, -0.0, 0.9988007], [0.100085415, 0.13399452, 0.19010374], 0.42242807),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.018532483, 0.041860208, 0.08046049], 0.18630877),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.004863684, 0.009250016, 0.016508058], 0.05284851),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.02718879, 0.05289768, 0.09543806], 0.23282777),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.79580116, -0.59821963, 0.09398813], [0.78759265, 0.78944355, 0.7925062], 1.3304844),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([-0.36165702, -0.035774566, 0.9316246], 0.41207558, [0.24585287, 0.32214263, 0.44837892]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.20701575, [0.13214931, 0.23864998, 0.41487613]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.11993706, [0.08363006, 0.19586037, 0.38156733]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([-0.04597813, -0.13604261, 0.98963577], 0.38042334, [0.20746933, 0.2955174, 0.44121012]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], Some(([-0.7416744, 0.32321984, 0.5877482], 0.70142907, [0.3718807, 0.3944011, 0.43166545]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.35588077, [0.26217082, 0.313823, 0.39929166]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.06936111, -0.9167878, 0.39330485], 0.08722366, [0.08671312, 0.2010168, 0.39015454]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], Some(([-0.5216454, 0.08726598, 0.84868777], 0.3387598, [0.19492224, 0.26495934, 0.3808494]))),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([-0.086279035, 0.08627899, 0.992528], 0.41091952, [0.23094423, 0.3129262, 0.44858137]))),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.19741982, [0.11290039, 0.22487956, 0.41017097]))),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.12386143, [0.09514391, 0.20411208, 0.3844212]))),
                    ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([0.18228734, -0.112867534, 0.9767459], 0.38558024, [0.2171063, 0.30302948, 0.44520614]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.5601452, -0.50794375, 0.6543932], 0.6460321, [0.3411554, 0.36628467, 0.40786588]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.13448429, [0.09405957, 0.21853459, 0.42450282]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], Some(([0.35408148, 0.87092143, 0.34076643], 0.07615996, [0.09613235, 0.19721727, 0.36448202]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.3683528, -0.13295981, 0.92012924], 0.2936963, [0.16249727, 0.24270777, 0.37543175]))),
                ],
            },
            Case {
                plastic: RoughPlastic::new(Color::Constant(Vec3::new(0.2, 0.5, 0.8)), Color::Constant(Vec3::new(0.9, 0.6, 0.3)), 1.5 / 1.2, false, MicrofacetType::Beckmann, 0.6, false, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.047362726, 0.11384272, 0.1803227], 0.28873086),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.009423901, 0.022642115, 0.03586033], 0.0656534),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.051960785, 0.12523748, 0.19851416], 0.3163443),
                    ([0.31448546, 0.104828484, 0.94345635], [-0.26327848, -0.104350105, 0.9590597], [0.04993756, 0.120042674, 0.1901478], 0.30387285),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.048772696, 0.10504403, 0.16131537], 0.27530882),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.007867042, 0.019667605, 0.031468168], 0.055820376),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.04805606, 0.11190964, 0.17576323], 0.28483695),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.8979544, 0.3562721, 0.25835657], [0.11438161, 0.09467177, 0.07496193], 0.20992889),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.047344036, 0.11401948, 0.18069494], 0.2889214),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.009891447, 0.022991441, 0.036091436], 0.06658017),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.051986277, 0.12546284, 0.19893943], 0.31670526),
                    ([0.0, 0.0, 1.0], [0.04896082, -0.0, 0.9988007], [0.051923655, 0.1253084, 0.19869314], 0.3163281),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.03606732, 0.08933992, 0.14261253], 0.21847342),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.007082402, 0.017706003, 0.028329607], 0.049419902),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.04425886, 0.10141191, 0.15856497], 0.25595176),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.79580116, -0.59821963, 0.09398813], [0.22333618, 0.15432177, 0.085307345], 0.6356827),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([-0.14142135, 0.14142142, 0.9797959], 0.31011504, [0.16426331, 0.39553896, 0.6268146]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.21399099, [0.1629921, 0.38676095, 0.61052984]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.13794886, [0.15666768, 0.3749251, 0.59318256]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([0.17898692, -0.28907382, 0.94042546], 0.29750916, [0.16402097, 0.3950251, 0.6260293]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], None),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.23899616, [0.23478273, 0.37604848, 0.51731426]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.11725233, [0.15302865, 0.38257164, 0.6121146]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], None),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([-0.14142135, 0.14142142, 0.9797959], 0.31035098, [0.16410744, 0.395875, 0.6276426]))),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.21359253, [0.1620803, 0.38731274, 0.6125452]))),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.13883473, [0.15875636, 0.37520987, 0.5916634]))),
                    ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([0.17898692, -0.28907382, 0.94042546], 0.29796562, [0.16398902, 0.39522225, 0.6264554]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.6665842, -0.70411, 0.24473368], 0.30343732, [0.66115993, 0.4922087, 0.3232574]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.1601828, [0.16083953, 0.40209693, 0.64335436]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.26242033, [0.53344804, 0.46848354, 0.403519]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.51646346, -0.14615856, 0.84374356], 0.262834, [0.21538687, 0.37245634, 0.5295258]))),
                ],
            },
            Case {
                plastic: RoughPlastic::new(grey(0.5), grey(1.0), DEFAULT_INT_IOR / DEFAULT_EXT_IOR, false, MicrofacetType::Ggx, 0.05, false, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.1426289, 0.1426289, 0.1426289], 0.27272272),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.02310289, 0.02310289, 0.02310289], 0.061134387),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.16266243, 0.16266243, 0.16266243], 0.3102417),
                    ([0.31448546, 0.104828484, 0.94345635], [-0.26327848, -0.104350105, 0.9590597], [0.93636227, 0.93636227, 0.93636227], 1.796668),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.105886124, 0.105886124, 0.105886124], 0.16511397),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.017365519, 0.017365519, 0.017365519], 0.03728061),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.11578127, 0.11578127, 0.11578127], 0.17995676),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.8979544, 0.3562721, 0.25835657], [13.384873, 13.384873, 13.384873], 20.58913),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.14389431, 0.14389431, 0.14389431], 0.2754104),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.023132302, 0.023132302, 0.023132302], 0.061223704),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [1.3850614, 1.3850614, 1.3850614], 2.6673818),
                    ([0.0, 0.0, 1.0], [0.04896082, -0.0, 0.9988007], [0.9554313, 0.9554313, 0.9554313], 1.839255),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.06917379, 0.06917379, 0.06917379], 0.08994064),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.011437671, 0.011437671, 0.011437671], 0.02045158),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.07621401, 0.07621401, 0.07621401], 0.09906567),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.79580116, -0.59821963, 0.09398813], [1.303187, 1.303187, 1.303187], 1.5140032),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([-0.37585235, -0.14941417, 0.9145547], 1.1987301, [0.5141548, 0.5141548, 0.5141548]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.1989399, [0.51518136, 0.51518136, 0.51518136]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.12840565, [0.48265252, 0.48265252, 0.48265252]))),
                    ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([0.17898692, -0.28907382, 0.94042546], 0.27945796, [0.5232618, 0.5232618, 0.5232618]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], Some(([-0.92527056, 0.33201098, 0.18342073], 24.391148, [0.6580122, 0.6580122, 0.6580122]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.1306332, [0.62233293, 0.62233293, 0.62233293]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.8162163, 0.37290126, 0.44128865], 0.5037115, [0.5852248, 0.5852248, 0.5852248]))),
                    ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], Some(([-0.9227612, 0.36202997, 0.1320836], 11.21446, [0.64702713, 0.64702713, 0.64702713]))),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([-0.06594663, -0.04791306, 0.9966721], 1.1506468, [0.5198656, 0.5198656, 0.5198656]))),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.19867733, [0.5149825, 0.5149825, 0.5149825]))),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([0.57850885, -0.68943995, 0.43588996], 0.12858935, [0.48246595, 0.48246595, 0.48246595]))),
                    ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([0.17898692, -0.28907382, 0.94042546], 0.291324, [0.522597, 0.522597, 0.522597]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.77265495, -0.6270451, 0.09908999], 89.63361, [0.8631038, 0.8631038, 0.8631038]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([-0.5854841, 0.45255762, 0.6726068], 0.066281036, [0.75834525, 0.75834525, 0.75834525]))),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], None),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.7701237, -0.6075647, 0.19435704], 23.4436, [1.072864, 1.072864, 1.072864]))),
                ],
            },
        ]
    }

    #[test]
    fn render_bsdf_roughplastic_matches_mitsuba() {
        // relative to max(|Mitsuba|, 10⁻³); the largest deviation is reported
        let worst = std::cell::Cell::new(0.0f32);
        let close = |a: f32, b: f32| {
            let rel = (a - b).abs() / b.abs().max(1e-3);
            worst.set(worst.get().max(rel));
            rel <= 1e-4
        };
        for case in mitsuba_cases() {
            let m = &case.plastic;
            for &(wi, wo, e, p) in case.evals {
                let (wi, wo) = (Vec3::from(wi), Vec3::from(wo));
                let ours = m.eval(&CTX, wi, wo);
                let pdf = m.pdf(&CTX, wi, wo);
                assert!((0..3).all(|c| close(ours[c], e[c])), "{:?} α = {} eval {wi} {wo}: {ours} vs Mitsuba {e:?}", m.kind, m.alpha);
                assert!(close(pdf, p), "{:?} α = {} pdf {wi} {wo}: {pdf} vs Mitsuba {p}", m.kind, m.alpha);
            }
            for &(wi, u1, u2, expect) in case.samples {
                let s = m.sample(&CTX, Vec3::from(wi), u1, Vec2::from(u2));
                match (s, expect) {
                    (None, None) => {}
                    (Some(s), Some((wo, p, w))) => {
                        assert!((s.wo - Vec3::from(wo)).abs().max_element() < 1e-5, "{:?} α = {}: {} vs {wo:?}", m.kind, m.alpha, s.wo);
                        assert!(close(s.pdf, p), "{:?} α = {}: pdf {} vs Mitsuba {p}", m.kind, m.alpha, s.pdf);
                        assert!((0..3).all(|c| close(s.weight[c], w[c])), "weight {} vs Mitsuba {w:?}", s.weight);
                    }
                    (s, e) => panic!("{:?} α = {} wi {wi:?} u {u1} {u2:?}: {s:?} vs Mitsuba {e:?}", m.kind, m.alpha),
                }
            }
        }
        eprintln!("largest relative deviation from Mitsuba: {:.2e}", worst.get());
    }
}
