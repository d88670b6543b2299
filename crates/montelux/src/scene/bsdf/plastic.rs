//! Smooth plastic (Mitsuba 3's `plastic`): a diffuse base of albedo ρ under a smooth
//! dielectric coating of relative index η = n_int/n_ext, one-sided (front side only).
//!
//! Two lobes, with F(c) the dielectric Fresnel reflectance and k_s, ρ textures at the point:
//!   specular (Dirac): weight F(cos θi)·k_s into the mirror direction R(wi) = (−x, −y, z);
//!   diffuse:  f·cos θo = ρ′ · (1 − F(cos θi))(1 − F(cos θo)) / η² · cos θo/π,
//! where the geometric series of internal bounces between base and coating gives
//!   ρ′ = ρ / (1 − ρ·F_dr,int)   (`nonlinear`, the physical colour shift), or
//!   ρ′ = ρ / (1 − F_dr,int)     (default: keeps the texture's hue),
//! F_dr,int = F_dr(1/η) being the diffuse reflectance of the coating seen from inside
//! (F_dr,ext = F_dr(η) is kept for reference, as Mitsuba does). `eval`/`pdf` cover only the
//! diffuse lobe.
//!
//! Sampling: the specular lobe is picked with probability
//!   P_s = F_i·w / (F_i·w + (1 − F_i)(1 − w)),  w = s̄/(d̄ + s̄),
//! the specular sampling weight, fixed at construction from the textures' means s̄ of k_s
//! and d̄ of ρ (Mitsuba's `Texture::mean`, see [`mitsuba_mean`]); otherwise a
//! cosine-weighted direction with pdf (1 − P_s)·cos θo/π.
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `diffuse_reflectance` | spectrum or texture | 0.5 | albedo of the diffuse base (no mesh attributes: its mean sets the sampling weight) |
//! | `specular_reflectance` | spectrum or texture | 1 | a factor on the coat's reflection |
//! | `nonlinear` | boolean | false | account for the colour shift of internal scattering (Mitsuba's `nonlinear`) |
//! | `int_ior` | float or string | `polypropylene` (1.49) | IOR of the coat |
//! | `ext_ior` | float or string | `air` | exterior IOR |

use glam::{Vec2, Vec3};

use super::cosine::cosine_hemisphere;
use super::fresnel::{fresnel_dielectric, fresnel_diffuse_reflectance, reflect};
use super::ior::ior;
use super::types::{surface_bsdf, BsdfSample};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, BuildContext, Built, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::SurfaceContext;
use crate::scene::texture::{Color, RenderTexture};

/// Mitsuba's default interior index of refraction ("polypropylene").
pub const DEFAULT_INT_IOR: f32 = 1.49;
/// Mitsuba's default exterior index of refraction ("air").
pub const DEFAULT_EXT_IOR: f32 = 1.000277;
/// Mitsuba's default diffuse reflectance of the plastics.
pub const DEFAULT_DIFFUSE_REFLECTANCE: f32 = 0.5;

/// The scalar mean Mitsuba's `Texture::mean()` reports in RGB variants: the channel mean for
/// constant colours (and for each colour of a checkerboard, averaged), the mean luminance
/// (Rec. 709 / sRGB primaries) of the texels for bitmaps.
pub fn mitsuba_mean(c: &Color, textures: &[RenderTexture]) -> f32 {
    match *c {
        Color::Constant(v) => (v.x + v.y + v.z) / 3.0,
        Color::Texture(i) => textures[i as usize].mitsuba_mean(),
    }
}

/// w = s̄/(d̄ + s̄), Mitsuba's specular sampling weight (½ when both means vanish, where
/// Mitsuba would produce NaN; such a material is black anyway).
pub fn specular_sampling_weight(diffuse: &Color, specular: &Color, textures: &[RenderTexture]) -> f32 {
    let (d, s) = (mitsuba_mean(diffuse, textures), mitsuba_mean(specular, textures));
    if d + s > 0.0 {
        s / (d + s)
    } else {
        0.5
    }
}

/// ρ′: the base albedo corrected for the internal bounces under the coating, whose diffuse
/// reflectance from inside is `r_int`.
#[inline]
pub(crate) fn internal_scattering(rho: Vec3, r_int: f32, nonlinear: bool) -> Vec3 {
    if nonlinear {
        rho / (Vec3::ONE - rho * r_int)
    } else {
        rho / (1.0 - r_int)
    }
}

/// Probability of picking the specular lobe, given its and the diffuse lobe's raw weights
/// (Mitsuba: prob_specular / (prob_specular + prob_diffuse)).
#[inline]
pub(crate) fn specular_probability(spec: f32, diff: f32) -> f32 {
    spec / (spec + diff)
}

/// The smooth plastic BSDF (see the module comment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plastic {
    pub diffuse_reflectance: Color,
    /// k_s, Mitsuba's `specular_reflectance` (1 unless given; physically it should stay 1).
    pub specular_reflectance: Color,
    /// η = int_ior / ext_ior.
    pub eta: f32,
    pub nonlinear: bool,
    /// 1/η².
    pub inv_eta_2: f32,
    /// F_dr(1/η): diffuse reflectance of the coating from inside.
    pub fdr_int: f32,
    /// F_dr(η): diffuse reflectance of the coating from outside (unused by the model).
    pub fdr_ext: f32,
    /// w = s̄/(d̄ + s̄) from the textures' means.
    pub specular_sampling_weight: f32,
}

impl Plastic {
    /// `eta` = int_ior/ext_ior (Mitsuba: 1.49/1.000277 by default); `textures` resolves the
    /// colours' means for the specular sampling weight.
    pub fn new(diffuse_reflectance: Color, specular_reflectance: Color, eta: f32, nonlinear: bool, textures: &[RenderTexture]) -> Plastic {
        Plastic {
            diffuse_reflectance,
            specular_reflectance,
            eta,
            nonlinear,
            inv_eta_2: 1.0 / (eta * eta),
            fdr_int: fresnel_diffuse_reflectance(1.0 / eta),
            fdr_ext: fresnel_diffuse_reflectance(eta),
            specular_sampling_weight: specular_sampling_weight(&diffuse_reflectance, &specular_reflectance, textures),
        }
    }

    /// Has a non-Dirac (diffuse) lobe: light sampling helps.
    pub fn is_smooth(&self) -> bool {
        true
    }

    /// Mitsuba's `eval_diffuse_reflectance`: the base albedo ρ at the point.
    pub fn diffuse_albedo(&self, ctx: &SurfaceContext) -> Vec3 {
        self.diffuse_reflectance.at(ctx)
    }

    #[inline]
    fn fresnel(&self, cos_theta: f32) -> f32 {
        fresnel_dielectric(cos_theta, self.eta).0
    }

    /// P_s for a viewer at cos θi whose Fresnel reflectance is `f_i`.
    #[inline]
    fn prob_specular(&self, f_i: f32) -> f32 {
        let w = self.specular_sampling_weight;
        specular_probability(f_i * w, (1.0 - f_i) * (1.0 - w))
    }

    /// Diffuse lobe f·cos θo, for cos θi, cos θo > 0 and F(cos θi) = `f_i`.
    #[inline]
    fn diffuse(&self, ctx: &SurfaceContext, f_i: f32, cos_o: f32) -> Vec3 {
        let rho = internal_scattering(self.diffuse_albedo(ctx), self.fdr_int, self.nonlinear);
        let f_o = self.fresnel(cos_o);
        rho * (cos_o * std::f32::consts::FRAC_1_PI * self.inv_eta_2 * (1.0 - f_i) * (1.0 - f_o))
    }

    /// f·cos θo of the diffuse lobe (the Dirac lobe is reached only by `sample`).
    #[inline]
    pub fn eval(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return Vec3::ZERO;
        }
        self.diffuse(ctx, self.fresnel(wi.z), wo.z)
    }

    /// Density of the diffuse lobe's samples: (1 − P_s)·cos θo/π.
    #[inline]
    pub fn pdf(&self, _ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> f32 {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return 0.0;
        }
        let p_s = self.prob_specular(self.fresnel(wi.z));
        (1.0 - p_s) * wo.z * std::f32::consts::FRAC_1_PI
    }

    /// u1 < P_s: the mirror direction (delta, pdf = P_s, weight F_i·k_s/P_s); otherwise a
    /// cosine-weighted direction from u2 (weight f·cos θo/pdf).
    #[inline]
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z.is_nan() || wi.z <= 0.0 {
            return None;
        }
        let f_i = self.fresnel(wi.z);
        let p_s = self.prob_specular(f_i);
        if u1 < p_s {
            let ks = self.specular_reflectance.at(ctx);
            return Some(BsdfSample { wo: reflect(wi), pdf: p_s, weight: ks * (f_i / p_s), delta: true, eta: 1.0 });
        }
        let p_d = 1.0 - p_s;
        let wo = cosine_hemisphere(u2);
        let pdf = p_d * wo.z * std::f32::consts::FRAC_1_PI;
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let rho = internal_scattering(self.diffuse_albedo(ctx), self.fdr_int, self.nonlinear);
        let f_o = self.fresnel(wo.z);
        let weight = rho * (self.inv_eta_2 * (1.0 - f_i) * (1.0 - f_o) / p_d);
        Some(BsdfSample { wo, pdf, weight, delta: false, eta: 1.0 })
    }
}

surface_bsdf!(Plastic);

/// The `plastic` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Plastic>> {
    let diffuse_reflectance = props.spectrum(cx, "diffuse_reflectance", SpectrumParam::uniform(0.5))?;
    let specular_reflectance = props.spectrum(cx, "specular_reflectance", SpectrumParam::uniform(1.0))?;
    let nonlinear = props.bool("nonlinear", false)?;
    let int_ior = ior(props, "int_ior", "polypropylene")?;
    let ext_ior = ior(props, "ext_ior", "air")?;
    let cx = &*cx;
    Ok((|| {
        Ok(Plastic::new(
            color(cx, &diffuse_reflectance, SpectrumRole::Reflectance, "diffuse_reflectance", false)?,
            color(cx, &specular_reflectance, SpectrumRole::Reflectance, "specular_reflectance", false)?,
            int_ior / ext_ior,
            nonlinear,
            cx.textures(),
        ))
    })())
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;
    use std::sync::Arc;

    use glam::{DVec2, DVec3, Mat3};

    use super::*;
    use crate::image::Image;
    use crate::mc::chi2::{sidak_alpha, test_sphere_sampler};
    use crate::mc::rng::Pcg32;
    use crate::scene::texture::ConstantTexture;
    use crate::scene::textures::bitmap::{BitmapTexture, FilterType, WrapMode};
    use crate::scene::textures::checkerboard::Checkerboard;

    const CTX: SurfaceContext<'static> = SurfaceContext::new(Vec2::new(0.3, 0.7), &[]);

    fn grey(v: f32) -> Color {
        Color::Constant(Vec3::splat(v))
    }

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    const ANGLES: [f32; 4] = [0.0, 30.0, 60.0, 85.0];

    #[test]
    fn render_bsdf_plastic_chi2_and_delta_fraction() {
        // Delta samples are mapped off the sphere (the harness's overflow cell, expected
        // N·(1 − ∫pdf) = N·P_s), so one test checks the diffuse lobe against pdf and the
        // delta fraction against P_s; the delta fraction gets its own binomial check too.
        let alpha = sidak_alpha(0.01, 2 * ANGLES.len());
        let m = Plastic::new(Color::Constant(Vec3::new(0.2, 0.5, 0.8)), grey(1.0), 1.7, false, &[]);
        let mut min_p = 1.0f64;
        for (k, &theta) in ANGLES.iter().enumerate() {
            let wi = dir(theta, 20.0);
            let rng = RefCell::new(Pcg32::new(11, k as u64));
            let n = 200_000;
            let result = test_sphere_sampler(
                |u: DVec2| {
                    let u1 = rng.borrow_mut().next_f32();
                    match m.sample(&CTX, wi, u1, u.as_vec2()) {
                        Some(s) if !s.delta => s.wo.as_dvec3(),
                        _ => DVec3::ZERO,
                    }
                },
                |w: DVec3| m.pdf(&CTX, wi, w.as_vec3()) as f64,
                (20, 40),
                n,
                5 + k as u64,
            );
            assert!(result.passes(alpha), "θi = {theta}°: {result}");
            min_p = min_p.min(result.p_value);

            let p_s = m.prob_specular(m.fresnel(wi.z)) as f64;
            let mut rng = Pcg32::new(99, k as u64);
            let trials = 100_000;
            let hits = (0..trials)
                .filter(|_| {
                    let u1 = rng.next_f32();
                    let s = m.sample(&CTX, wi, u1, Vec2::splat(0.5)).unwrap();
                    s.delta
                })
                .count() as f64;
            let sigma = (p_s * (1.0 - p_s) / trials as f64).sqrt();
            assert!((hits / trials as f64 - p_s).abs() <= 4.5 * sigma.max(1e-9), "θi = {theta}°: {hits} vs P_s {p_s}");
        }
        eprintln!("plastic chi2: min p = {min_p:.4}");
    }

    #[test]
    fn render_bsdf_plastic_eval_pdf_sample_consistent() {
        let spec = Color::Constant(Vec3::new(0.9, 0.6, 0.3));
        for &nonlinear in &[false, true] {
            let m = Plastic::new(Color::Constant(Vec3::new(0.2, 0.5, 0.8)), spec, 1.5, nonlinear, &[]);
            let mut rng = Pcg32::new(3, 4);
            for &theta in &ANGLES {
                let wi = dir(theta, 200.0);
                let f_i = m.fresnel(wi.z);
                for _ in 0..2000 {
                    let s = m.sample(&CTX, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())).unwrap();
                    assert_eq!(s.eta, 1.0);
                    if s.delta {
                        assert!((s.wo - Vec3::new(-wi.x, -wi.y, wi.z)).length() < 1e-6);
                        assert!((s.pdf - m.prob_specular(f_i)).abs() < 1e-6);
                        let w = Vec3::new(0.9, 0.6, 0.3) * f_i / s.pdf;
                        assert!((s.weight - w).abs().max_element() < 1e-5 * w.max_element());
                    } else {
                        let pdf = m.pdf(&CTX, wi, s.wo);
                        assert!((s.pdf - pdf).abs() <= 1e-5 * pdf, "{} vs {pdf}", s.pdf);
                        let w = m.eval(&CTX, wi, s.wo) / s.pdf;
                        assert!((w - s.weight).abs().max_element() <= 1e-5 * w.max_element().max(1e-3));
                    }
                }
            }
            // below the surface: nothing
            assert!(m.sample(&CTX, Vec3::new(0.3, 0.0, -0.95).normalize(), 0.1, Vec2::splat(0.3)).is_none());
            assert_eq!(m.eval(&CTX, -Vec3::Z, Vec3::Z), Vec3::ZERO);
            assert_eq!(m.eval(&CTX, Vec3::Z, -Vec3::Z), Vec3::ZERO);
            assert_eq!(m.pdf(&CTX, Vec3::Z, Vec3::new(0.6, 0.0, -0.8)), 0.0);
            assert!(m.is_smooth());
        }
    }

    /// Albedo by Monte Carlo: mean and standard error of the sample weight (delta lobe
    /// included, misses count 0).
    fn mc_albedo(m: &Plastic, wi: Vec3, n: usize, seed: u64) -> (f64, f64) {
        let mut rng = Pcg32::new(seed, 1);
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let w = m.sample(&CTX, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())).map_or(0.0, |s| s.weight.x as f64);
            s1 += w;
            s2 += w * w;
        }
        let mean = s1 / n as f64;
        (mean, ((s2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt())
    }

    /// The model's exact albedo for a white base and k_s = 1:
    /// F_i + (1 − F_i)/(η²(1 − F_dr,int)) · ∫₀¹ (1 − F(μ)) 2μ dμ, by Gauss–Legendre.
    fn exact_white_albedo(m: &Plastic, cos_i: f32) -> f64 {
        let (x, w) = crate::mc::quadrature::gauss_legendre(256);
        let t_ext: f64 = x
            .iter()
            .zip(&w)
            .map(|(&x, &w)| {
                let mu = 0.5 * (x + 1.0);
                0.5 * w * (1.0 - m.fresnel(mu as f32) as f64) * 2.0 * mu
            })
            .sum();
        let f_i = m.fresnel(cos_i) as f64;
        f_i + (1.0 - f_i) * m.inv_eta_2 as f64 / (1.0 - m.fdr_int as f64) * t_ext
    }

    #[test]
    fn render_bsdf_plastic_white_furnace() {
        // Energy balance would make the albedo exactly 1 (η²(1 − F_dr,int) = 1 − F_dr,ext);
        // Mitsuba's F_dr fits leave it up to ~0.15 % above 1 (the exact value is computed
        // here), so the bound is 1 + 4σ plus that known excess, and the MC mean must match
        // the exact value within 4σ.
        for &eta in &[DEFAULT_INT_IOR / DEFAULT_EXT_IOR, 1.33, 1.9] {
            for &nonlinear in &[false, true] {
                let m = Plastic::new(grey(1.0), grey(1.0), eta, nonlinear, &[]);
                for &theta in &ANGLES {
                    let wi = dir(theta, 45.0);
                    let (a, sigma) = mc_albedo(&m, wi, 100_000, 17);
                    let exact = exact_white_albedo(&m, wi.z);
                    eprintln!("plastic furnace η = {eta:.4} nonlinear = {nonlinear} θi = {theta}°: {a:.5} ± {sigma:.5} (exact {exact:.5})");
                    let excess = (exact - 1.0).max(0.0);
                    assert!(excess < 2e-3, "η = {eta}, θi = {theta}°: exact albedo {exact}");
                    assert!(a <= 1.0 + 4.0 * sigma + excess, "η = {eta}, θi = {theta}°: albedo {a} ± {sigma}");
                    assert!((a - exact).abs() <= 4.0 * sigma, "η = {eta}, θi = {theta}°: albedo {a} ± {sigma} vs {exact}");
                }
            }
        }
    }

    #[test]
    fn render_bsdf_plastic_linear_vs_nonlinear() {
        let rho = Vec3::new(0.2, 0.5, 0.8);
        let lin = Plastic::new(Color::Constant(rho), grey(1.0), 1.5, false, &[]);
        let nl = Plastic::new(Color::Constant(rho), grey(1.0), 1.5, true, &[]);
        let (wi, wo) = (dir(30.0, 10.0), dir(50.0, 120.0));
        let (a, b) = (lin.eval(&CTX, wi, wo), nl.eval(&CTX, wi, wo));
        // ratio per channel: (1 − F_dr,int)/(1 − ρ F_dr,int) < 1, the more so the darker ρ
        // (the nonlinear model saturates colours)
        let expect = (Vec3::ONE - Vec3::splat(lin.fdr_int)) / (Vec3::ONE - rho * lin.fdr_int);
        assert!(((b / a) - expect).abs().max_element() < 1e-5, "{} vs {expect}", b / a);
        assert!(expect.x < expect.y && expect.y < expect.z && expect.z < 1.0);
        // linear keeps the hue of ρ
        let hue = a / a.x;
        assert!((hue - rho / rho.x).abs().max_element() < 1e-5);
        // pdfs do not depend on `nonlinear`; for a white base the two agree
        assert_eq!(lin.pdf(&CTX, wi, wo), nl.pdf(&CTX, wi, wo));
        let w_lin = Plastic::new(grey(1.0), grey(1.0), 1.5, false, &[]);
        let w_nl = Plastic::new(grey(1.0), grey(1.0), 1.5, true, &[]);
        assert!((w_lin.eval(&CTX, wi, wo) - w_nl.eval(&CTX, wi, wo)).abs().max_element() < 1e-6);
    }

    #[test]
    fn render_bsdf_plastic_sampling_weight_from_texture_means() {
        // checkerboard: Mitsuba takes ½(mean(c0) + mean(c1)) with channel means
        let tex: Vec<RenderTexture> = vec![
            Arc::new(Checkerboard { color0: Vec3::new(0.1, 0.2, 0.3), color1: Vec3::new(0.7, 0.8, 0.9), to_uv: Mat3::IDENTITY }),
            ConstantTexture::shared(Vec3::new(0.9, 0.6, 0.3)),
            Arc::new(BitmapTexture {
                image: Arc::new(Image::rgb(2, 1, vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0]).unwrap()),
                filter: FilterType::Nearest,
                wrap: WrapMode::Repeat,
                to_uv: Mat3::IDENTITY,
            }),
        ];
        let m = Plastic::new(Color::Texture(0), Color::Texture(1), 1.5, false, &tex);
        assert!((m.specular_sampling_weight - 0.6 / (0.5 + 0.6)).abs() < 1e-6);
        // a bitmap's mean is its mean luminance (Mitsuba, RGB variants)
        let lum = 0.5 * (0.212671 + 0.715160);
        let m = Plastic::new(Color::Texture(2), grey(1.0), 1.5, false, &tex);
        assert!((m.specular_sampling_weight - 1.0 / (1.0 + lum)).abs() < 1e-6);
        // the reflectances themselves are looked up at the point
        let ctx = SurfaceContext::new(Vec2::new(0.25, 0.25), &tex);
        let m = Plastic::new(Color::Texture(0), Color::Texture(1), 1.5, false, &tex);
        let wi = dir(30.0, 0.0);
        let s = m.sample(&ctx, wi, 0.0, Vec2::splat(0.5)).unwrap();
        assert!(s.delta && (s.weight / s.weight.x - Vec3::new(1.0, 2.0 / 3.0, 1.0 / 3.0)).abs().max_element() < 1e-5);
        let e = m.eval(&ctx, wi, dir(40.0, 90.0));
        assert!((e / e.x - Vec3::new(1.0, 2.0, 3.0)).abs().max_element() < 1e-4);
    }

    /// (wi, wo, eval, pdf) and (wi, u1, u2, wo, pdf, weight, delta) from Mitsuba 3.9.1
    /// scalar_rgb `plastic`.
    type EvalCase = ([f32; 3], [f32; 3], [f32; 3], f32);
    type SampleCase = ([f32; 3], f32, [f32; 2], [f32; 3], f32, [f32; 3], bool);
    struct Case {
        plastic: Plastic,
        evals: &'static [EvalCase],
        samples: &'static [SampleCase],
    }

    // Generated with /tmp/mienv (Mitsuba 3.9.1, scalar_rgb):
    //   b = mi.load_dict({'type': 'plastic', ...}); si.wi = wi; si.sh_frame = mi.Frame3f([0,0,1])
    //   b.eval(mi.BSDFContext(), si, wo), b.pdf(...), b.sample(ctx, si, u1, u2)
    //   configs: default; {rgb diffuse [0.2,0.5,0.8], nonlinear, int_ior 1.9};
    //            {rgb diffuse [0.2,0.5,0.8], rgb specular [0.9,0.6,0.3], int_ior 1.5, ext_ior 1.2}
    #[rustfmt::skip]
    fn mitsuba_cases() -> Vec<Case> {
        vec![
            Case {
                plastic: Plastic::new(grey(0.5), grey(1.0), DEFAULT_INT_IOR / DEFAULT_EXT_IOR, false, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.14744404, 0.14744404, 0.14744404], 0.2684654),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.023601301, 0.023601301, 0.023601301], 0.061107125),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.16182703, 0.16182703, 0.16182703], 0.2944718),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.10851615, 0.10851615, 0.10851615], 0.15879956),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.01737013, 0.01737013, 0.01737013], 0.03614538),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.11910176, 0.11910176, 0.11910176], 0.17418256),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.1474791, 0.1474791, 0.1474791], 0.26858836),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.023606915, 0.023606915, 0.023606915], 0.061135113),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.16186552, 0.16186552, 0.16186552], 0.29460666),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.054668933, 0.054668933, 0.054668933], 0.06291695),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.008750832, 0.008750832, 0.008750832], 0.01432093),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.060001824, 0.060001824, 0.060001824], 0.069011755),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], [-0.31448546, -0.104828484, 0.94345635], 0.07488956, [0.51945066, 0.51945066, 0.51945066], true),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.19806375, [0.5417293, 0.5417293, 0.5417293], false),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], [0.57850885, -0.68943995, 0.43588996], 0.1283573, [0.5074603, 0.5074603, 0.5074603], false),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], [-0.91168463, 0.34188172, 0.22792116], 0.4527893, [0.6463244, 0.6463244, 0.6463244], true),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.11715639, [0.6740444, 0.6740444, 0.6740444], false),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], [-0.91168463, 0.34188172, 0.22792116], 0.4527893, [0.6463244, 0.6463244, 0.6463244], true),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], [-0.0, -0.0, 1.0], 0.074465804, [0.51933634, 0.51933634, 0.51933634], true),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.19815446, [0.54161006, 0.54161006, 0.54161006], false),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], [0.57850885, -0.68943995, 0.43588996], 0.12841609, [0.5073487, 0.5073487, 0.5073487], false),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], [0.77849895, -0.62279916, 0.077849895], 0.7831932, [0.8218231, 0.8218231, 0.8218231], true),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], [0.77849895, -0.62279916, 0.077849895], 0.7831932, [0.8218231, 0.8218231, 0.8218231], true),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], [0.77849895, -0.62279916, 0.077849895], 0.7831932, [0.8218231, 0.8218231, 0.8218231], true),
                ],
            },
            Case {
                plastic: Plastic::new(Color::Constant(Vec3::new(0.2, 0.5, 0.8)), grey(1.0), 1.9 / DEFAULT_EXT_IOR, true, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.015489344, 0.053071342, 0.13489686], 0.23910473),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.0024678032, 0.0084554665, 0.021492124], 0.054424156),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.01700399, 0.058260996, 0.14808793], 0.26226693),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.011329652, 0.038818937, 0.09867006], 0.14320563),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.00180507, 0.0061847353, 0.015720375], 0.03259595),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.012437535, 0.042614896, 0.108318634], 0.15707804),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.015494376, 0.05308859, 0.1349407], 0.23924644),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.0024686048, 0.008458214, 0.021499107], 0.054456413),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.017009513, 0.058279924, 0.14813605], 0.26242238),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.005826765, 0.019964324, 0.050745364], 0.059410058),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.00092833553, 0.0031807683, 0.008084884], 0.013522702),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.006396543, 0.021916559, 0.05570756], 0.06516515),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], [-0.31448546, -0.104828484, 0.94345635], 0.17606412, [0.5482648, 0.5482648, 0.5482648], true),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.17640252, [0.06370501, 0.21827334, 0.55480766], false),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], [0.57850885, -0.68943995, 0.43588996], 0.11431952, [0.05936343, 0.2033977, 0.51699674], false),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], [-0.91168463, 0.34188172, 0.22792116], 0.50652474, [0.66957915, 0.66957915, 0.66957915], true),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.105651766, [0.07780101, 0.26657063, 0.67756987], false),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], [-0.91168463, 0.34188172, 0.22792116], 0.50652474, [0.66957915, 0.66957915, 0.66957915], true),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], [-0.0, -0.0, 1.0], 0.17557576, [0.54811805, 0.54811805, 0.54811805], true),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.17650709, [0.063687965, 0.21821491, 0.5546592], false),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], [0.57850885, -0.68943995, 0.43588996], 0.11438728, [0.059347536, 0.20334326, 0.51685834], false),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], [0.77849895, -0.62279916, 0.077849895], 0.79527766, [0.83006674, 0.83006674, 0.83006674], true),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], [0.77849895, -0.62279916, 0.077849895], 0.79527766, [0.83006674, 0.83006674, 0.83006674], true),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], [0.77849895, -0.62279916, 0.077849895], 0.79527766, [0.83006674, 0.83006674, 0.83006674], true),
                ],
            },
            Case {
                plastic: Plastic::new(Color::Constant(Vec3::new(0.2, 0.5, 0.8)), Color::Constant(Vec3::new(0.9, 0.6, 0.3)), 1.5 / 1.2, false, &[]),
                evals: &[
                    ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.059765544, 0.14941385, 0.23906218], 0.2858706),
                    ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.010300758, 0.025751894, 0.041203033], 0.06506883),
                    ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.06557473, 0.16393681, 0.2622989], 0.31356305),
                    ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.04712349, 0.11780873, 0.18849397], 0.21638344),
                    ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.008121865, 0.020304663, 0.03248746], 0.049252417),
                    ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.051703867, 0.12925966, 0.20681547], 0.23734462),
                    ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.059772357, 0.14943089, 0.23908943], 0.28590956),
                    ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.010301931, 0.025754828, 0.041207723], 0.0650777),
                    ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.06558219, 0.16395546, 0.26232877], 0.3136058),
                    ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.024745252, 0.061863128, 0.09898101], 0.10611149),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.004264913, 0.010662282, 0.017059652], 0.024152715),
                    ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.027150476, 0.06787619, 0.108601905], 0.11639057),
                ],
                samples: &[
                    ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], [-0.14142135, 0.14142142, 0.9797959], 0.30722782, [0.2091249, 0.52281225, 0.8364996], false),
                    ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.21090466, [0.20748957, 0.5187239, 0.82995826], false),
                    ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], [0.57850885, -0.68943995, 0.43588996], 0.136679, [0.19859973, 0.4964993, 0.7943989], false),
                    ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], [-0.91168463, 0.34188172, 0.22792116], 0.25435987, [0.7832024, 0.522135, 0.2610675], true),
                    ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.15963961, [0.21613662, 0.54034156, 0.8645465], false),
                    ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], [0.57850885, -0.68943995, 0.43588996], 0.10345614, [0.2068763, 0.5171907, 0.8275052], false),
                    ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], [-0.14142135, 0.14142142, 0.9797959], 0.30726966, [0.20912021, 0.5228005, 0.83648086], false),
                    ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.2109334, [0.20748492, 0.5187123, 0.82993966], false),
                    ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], [0.57850885, -0.68943995, 0.43588996], 0.13669762, [0.19859529, 0.49648818, 0.79438114], false),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], [0.77849895, -0.62279916, 0.077849895], 0.6343482, [0.8386678, 0.55911195, 0.27955598], true),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], [-0.5854841, 0.45255762, 0.6726068], 0.0782851, [0.23144315, 0.57860786, 0.9257726], false),
                    ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], [0.77849895, -0.62279916, 0.077849895], 0.6343482, [0.8386678, 0.55911195, 0.27955598], true),
                ],
            },
        ]
    }

    #[test]
    fn render_bsdf_plastic_matches_mitsuba() {
        // relative to max(|Mitsuba|, 10⁻³); the largest deviation is reported
        let worst = std::cell::Cell::new(0.0f32);
        let close = |a: f32, b: f32| {
            let rel = (a - b).abs() / b.abs().max(1e-3);
            worst.set(worst.get().max(rel));
            rel <= 2e-5
        };
        for case in mitsuba_cases() {
            let m = &case.plastic;
            for &(wi, wo, e, p) in case.evals {
                let (wi, wo) = (Vec3::from(wi), Vec3::from(wo));
                let ours = m.eval(&CTX, wi, wo);
                let pdf = m.pdf(&CTX, wi, wo);
                assert!((0..3).all(|c| close(ours[c], e[c])), "eval {wi} {wo}: {ours} vs Mitsuba {e:?}");
                assert!(close(pdf, p), "pdf {wi} {wo}: {pdf} vs Mitsuba {p}");
            }
            for &(wi, u1, u2, wo, p, w, delta) in case.samples {
                let s = m.sample(&CTX, Vec3::from(wi), u1, Vec2::from(u2)).unwrap();
                assert_eq!(s.delta, delta);
                assert!((s.wo - Vec3::from(wo)).abs().max_element() < 2e-6, "{} vs {wo:?}", s.wo);
                assert!(close(s.pdf, p), "pdf {} vs Mitsuba {p}", s.pdf);
                assert!((0..3).all(|c| close(s.weight[c], w[c])), "weight {} vs Mitsuba {w:?}", s.weight);
            }
        }
        eprintln!("largest relative deviation from Mitsuba: {:.2e}", worst.get());
    }
}
