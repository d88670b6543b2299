//! `principledthin`: Mitsuba 3's thin-surface variant of the principled BSDF, symmetric in
//! the two sides (wi is mirrored to z > 0, and wo with it). With t = spec_trans,
//! d = diff_trans/2, η = `eta` (a texture allowed), wo_r = wo with |z|,
//! h = normalize(wi + wo_r), F = F_dielectric(wi·h, η), D, G the GGX terms of
//! (α_x, α_y) = `dist_params(anisotropic, roughness)`, and D', G' those of the roughness
//! scaled by 0.65η − 0.35 (the transmission lobe), f·cos θo is the sum of
//!
//!   specular reflection: t·F_t·D·G/(4 cos θi), F_t = lerp(F, F_s(c_tint·R₀(η), wi·h), spec_tint);
//!   specular transmission (wo below): t·base·(1 − F)·D'·G'/(4 cos θi), the lobe of the
//!       reflection about h mirrored through the surface;
//!   diffuse reflection (t < 1, d < 1): (1 − t)(1 − d)·cos θo·base/π·(f_diff + f_retro)
//!       (lerped to the fake subsurface term by `flatness`), and the sheen
//!       sheen·(1 − t)(1 − d)·w(|h·wo|)·lerp(1, c_tint, sheen_tint)·|cos θo|;
//!   diffuse transmission (wo below, d > 0): (1 − t)·d·base/π·|cos θo|.
//!
//! Sampling picks a lobe with probabilities ∝ t·r_sr/2, t·r_st/2, r_dr(1 − t)(1 − d) and
//! r_dt(1 − t)d (the `*_sampling_rate`s): reflection about a visible GGX normal of D (or of
//! D', mirrored through the surface), cosine-weighted above or below. `pdf` is the mixture
//! (dω_h/dω_o = 1/(4|wo_r·h|)); the weight is eval/pdf.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `base_color` | spectrum or texture | 0.5 | |
//! | `roughness` | float or texture | 0.5 | |
//! | `eta` | float or texture | 1.5 | of the thin sheet |
//! | `spec_tint`, `anisotropic`, `sheen`, `sheen_tint`, `spec_trans`, `flatness` | float or texture | 0 | |
//! | `diff_trans` | float or texture | 0 | diffuse transmission, in [0, 2] |
//! | `specular_reflectance_sampling_rate`, `specular_transmittance_sampling_rate`, `diffuse_reflectance_sampling_rate`, `diffuse_transmittance_sampling_rate` | float | 1 | lobe sampling weights |
//! | `main_specular_sampling_rate`, `clearcoat_sampling_rate` | float | | accepted (Mitsuba ignores them here) |

use glam::{Vec2, Vec3};

use super::cosine::cosine_hemisphere;
use super::fresnel::{fresnel_dielectric, reflect_about};
use super::microfacet::{Microfacet, MicrofacetType};
use super::principledhelpers::{
    at_or_zero, calc_schlick3, diffuse_factor, dist_params, luminance, mac_mic_compatible, mulsign, opt_scalar, schlick_r0_eta, schlick_weight, sheen_colour,
    tint,
};
use super::types::{surface_bsdf, BsdfSample};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, scalar, BuildContext, Built, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::{Color, Scalar, SurfaceContext};

const INV_PI: f32 = std::f32::consts::FRAC_1_PI;

/// The `principledthin` BSDF (see the module comment); `None`: the parameter is off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipledThin {
    pub base_color: Color,
    pub roughness: Scalar,
    pub anisotropic: Option<Scalar>,
    pub spec_trans: Option<Scalar>,
    pub sheen: Option<Scalar>,
    pub sheen_tint: Option<Scalar>,
    pub flatness: Option<Scalar>,
    pub spec_tint: Option<Scalar>,
    pub eta: Scalar,
    pub diff_trans: Option<Scalar>,
    pub spec_refl_srate: f32,
    pub spec_trans_srate: f32,
    pub diff_trans_srate: f32,
    pub diff_refl_srate: f32,
}

/// The values that `pdf` and `sample` need at a point.
struct Lobes {
    anisotropic: f32,
    roughness: f32,
    spec_trans: f32,
    eta: f32,
    /// diff_trans/2.
    diff_trans: f32,
}

impl PrincipledThin {
    /// A thin principled BSDF with Mitsuba's defaults (base 0.5, roughness 0.5, η 1.5).
    pub fn new() -> PrincipledThin {
        PrincipledThin {
            base_color: Color::Constant(Vec3::splat(0.5)),
            roughness: Scalar::Constant(0.5),
            anisotropic: None,
            spec_trans: None,
            sheen: None,
            sheen_tint: None,
            flatness: None,
            spec_tint: None,
            eta: Scalar::Constant(1.5),
            diff_trans: None,
            spec_refl_srate: 1.0,
            spec_trans_srate: 1.0,
            diff_trans_srate: 1.0,
            diff_refl_srate: 1.0,
        }
    }

    pub fn is_smooth(&self) -> bool {
        true
    }

    fn lobes(&self, ctx: &SurfaceContext) -> Lobes {
        Lobes {
            anisotropic: at_or_zero(&self.anisotropic, ctx),
            roughness: self.roughness.at(ctx),
            spec_trans: at_or_zero(&self.spec_trans, ctx),
            eta: self.eta.at(ctx),
            diff_trans: at_or_zero(&self.diff_trans, ctx) / 2.0,
        }
    }

    /// GGX of the reflection lobe (`scaled`: of the transmission lobe).
    fn distr(&self, l: &Lobes, scaled: bool) -> Microfacet {
        let roughness = if scaled { (0.65 * l.eta - 0.35) * l.roughness } else { l.roughness };
        let (ax, ay) = dist_params(l.anisotropic, roughness, self.anisotropic.is_some());
        Microfacet::new(MicrofacetType::Ggx, ax, ay, true)
    }

    /// (specular reflection, specular transmission, diffuse reflection, diffuse
    /// transmission) probabilities.
    fn probabilities(&self, l: &Lobes) -> [f32; 4] {
        let has_st = self.spec_trans.is_some();
        let p_sr = if has_st { l.spec_trans * self.spec_refl_srate / 2.0 } else { 0.0 };
        let p_st = if has_st { l.spec_trans * self.spec_trans_srate / 2.0 } else { 0.0 };
        let p_dr = self.diff_refl_srate * (1.0 - l.spec_trans) * (1.0 - l.diff_trans);
        let p_dt = if self.diff_trans.is_some() { self.diff_trans_srate * (1.0 - l.spec_trans) * l.diff_trans } else { 0.0 };
        let rcp = 1.0 / (p_sr + p_st + p_dr + p_dt);
        [p_sr * rcp, p_st * rcp, p_dr * rcp, p_dt * rcp]
    }

    /// f·cos θo.
    pub fn eval(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        let cos_i = wi.z;
        if cos_i == 0.0 || cos_i.is_nan() {
            return Vec3::ZERO;
        }
        let l = self.lobes(ctx);
        let base = self.base_color.at(ctx);
        let wi = mulsign(wi, cos_i);
        let wo_t = mulsign(wo, cos_i);
        let cos_i = cos_i.abs();
        let cos_o = wo_t.z;
        let (reflect, refract) = (cos_o > 0.0, cos_o < 0.0);
        let wo_r = Vec3::new(wo_t.x, wo_t.y, wo_t.z.abs());
        let wh = (wi + wo_r).normalize();
        let st = l.spec_trans;
        let dt = l.diff_trans;
        let mut value = Vec3::ZERO;
        if self.spec_trans.is_some() {
            let (f, ..) = fresnel_dielectric(wi.dot(wh), l.eta);
            if st > 0.0 && reflect && mac_mic_compatible(wh, wi, wo_t, wi.z, true) {
                let distr = self.distr(&l, false);
                let spec_tint = at_or_zero(&self.spec_tint, ctx);
                // thin_fresnel: lerp(F, F_schlick, spec_tint)
                let schlick = if self.spec_tint.is_some() {
                    let f0 = tint(base, luminance(base)) * schlick_r0_eta(l.eta);
                    calc_schlick3(f0, wi.dot(wh), l.eta)
                } else {
                    Vec3::ZERO
                };
                let f_thin = Vec3::splat(f * (1.0 - spec_tint)) + schlick * spec_tint;
                value += f_thin * (st * distr.d(wh) * distr.g(wi, wo_t, wh) / (4.0 * cos_i));
            }
            if st > 0.0 && refract && mac_mic_compatible(wh, wi, wo_t, wi.z, false) {
                let distr = self.distr(&l, true);
                value += base * (st * (1.0 - f) * distr.d(wh) * distr.g(wi, wo_t, wh) / (4.0 * cos_i));
            }
        }
        if reflect && st < 1.0 && dt < 1.0 {
            let cos_d = wh.dot(wo_t);
            let flatness = self.flatness.as_ref().map(|s| s.at(ctx));
            let k = diffuse_factor(cos_i, cos_o, cos_d, l.roughness, flatness);
            value += base * ((1.0 - st) * cos_o * INV_PI * (1.0 - dt) * k);
            if self.sheen.is_some() {
                let sheen = at_or_zero(&self.sheen, ctx);
                let fd = schlick_weight(cos_d.abs());
                let c = sheen_colour(base, self.sheen_tint.as_ref().map(|s| s.at(ctx)));
                value += c * (sheen * (1.0 - st) * fd * (1.0 - dt) * cos_o.abs());
            }
        }
        if self.diff_trans.is_some() && refract && st < 1.0 && dt > 0.0 {
            value += base * ((1.0 - st) * dt * INV_PI * cos_o.abs());
        }
        value
    }

    /// Solid-angle density of `sample`.
    pub fn pdf(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> f32 {
        let cos_i = wi.z;
        if cos_i == 0.0 || cos_i.is_nan() {
            return 0.0;
        }
        let l = self.lobes(ctx);
        let wi = mulsign(wi, cos_i);
        let wo_t = mulsign(wo, cos_i);
        let cos_o = wo_t.z;
        let (reflect, refract) = (cos_o > 0.0, cos_o < 0.0);
        let [p_sr, p_st, p_dr, p_dt] = self.probabilities(&l);
        let mut pdf = 0.0;
        if self.spec_trans.is_some() {
            let wo_r = Vec3::new(wo_t.x, wo_t.y, wo_t.z.abs());
            let wh = (wi + wo_r).normalize();
            let dwh_dwo = (1.0 / (4.0 * wo_r.dot(wh))).abs();
            if reflect && mac_mic_compatible(wh, wi, wo_t, wi.z, true) {
                pdf += p_sr * self.distr(&l, false).pdf(wi, wh) * dwh_dwo;
            }
            if refract && mac_mic_compatible(wh, wi, wo_t, wi.z, false) {
                pdf += p_st * self.distr(&l, true).pdf(wi, wh) * dwh_dwo;
            }
        }
        if reflect {
            pdf += p_dr * cos_o * INV_PI;
        }
        if self.diff_trans.is_some() && refract {
            pdf += p_dt * -cos_o * INV_PI;
        }
        pdf
    }

    /// A lobe by u1 (specular reflection, transmission, diffuse reflection, transmission),
    /// a direction by u2.
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        let cos_i = wi.z;
        if cos_i == 0.0 || cos_i.is_nan() {
            return None;
        }
        let l = self.lobes(ctx);
        let wi_up = mulsign(wi, cos_i);
        let [p_sr, p_st, p_dr, _] = self.probabilities(&l);
        let has_st = self.spec_trans.is_some();
        let wo = if has_st && u1 < p_sr {
            let m = self.distr(&l, false).sample(wi_up, u2).0;
            let wo = reflect_about(wi_up, m);
            if !(wo.z > 0.0 && mac_mic_compatible(m, wi_up, wo, wi_up.z, true)) {
                return None;
            }
            wo
        } else if has_st && u1 >= p_sr && u1 < p_sr + p_st {
            let m = self.distr(&l, true).sample(wi_up, u2).0;
            let mut wo = reflect_about(wi_up, m);
            wo.z = -wo.z;
            if !(wo.z < 0.0 && mac_mic_compatible(m, wi_up, wo, wi_up.z, false)) {
                return None;
            }
            wo
        } else if u1 >= p_sr + p_st && u1 < p_sr + p_st + p_dr {
            cosine_hemisphere(u2)
        } else if self.diff_trans.is_some() && u1 >= p_sr + p_st + p_dr {
            -cosine_hemisphere(u2)
        } else {
            return None;
        };
        let wo = mulsign(wo, cos_i);
        let pdf = self.pdf(ctx, wi, wo);
        if !(pdf > 0.0) {
            return None;
        }
        let weight = self.eval(ctx, wi, wo) / pdf;
        Some(BsdfSample { wo, pdf, weight, delta: false, eta: 1.0 })
    }
}

impl Default for PrincipledThin {
    fn default() -> Self {
        PrincipledThin::new()
    }
}

surface_bsdf!(PrincipledThin);

/// The `principledthin` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Box<PrincipledThin>>> {
    let z = Some(0.0);
    let base_color = props.spectrum(cx, "base_color", SpectrumParam::uniform(0.5))?;
    let roughness = props.float_param(cx, "roughness", Some(0.5))?;
    let mut lobes = Vec::new();
    for name in ["spec_tint", "anisotropic", "sheen", "sheen_tint", "spec_trans", "flatness", "diff_trans"] {
        lobes.push(props.float_param(cx, name, z)?);
    }
    let eta = props.float_param(cx, "eta", Some(1.5))?;
    let rate = |name| props.opt_float(name).map(|r| r.unwrap_or(1.0));
    let spec_refl_srate = rate("specular_reflectance_sampling_rate")?;
    let spec_trans_srate = rate("specular_transmittance_sampling_rate")?;
    let diff_trans_srate = rate("diffuse_transmittance_sampling_rate")?;
    let diff_refl_srate = rate("diffuse_reflectance_sampling_rate")?;
    for unused in ["main_specular_sampling_rate", "clearcoat_sampling_rate"] {
        props.opt_float(unused)?;
    }
    let cx = &*cx;
    Ok((|| {
        let [spec_tint, anisotropic, sheen, sheen_tint, spec_trans, flatness, diff_trans] = &lobes[..] else { unreachable!() };
        Ok(Box::new(PrincipledThin {
            base_color: color(cx, &base_color, SpectrumRole::Reflectance, "base_color", true)?,
            roughness: scalar(cx, &roughness, "roughness", true)?,
            anisotropic: opt_scalar(cx, anisotropic, "anisotropic")?,
            spec_trans: opt_scalar(cx, spec_trans, "spec_trans")?,
            sheen: opt_scalar(cx, sheen, "sheen")?,
            sheen_tint: opt_scalar(cx, sheen_tint, "sheen_tint")?,
            flatness: opt_scalar(cx, flatness, "flatness")?,
            spec_tint: opt_scalar(cx, spec_tint, "spec_tint")?,
            eta: scalar(cx, &eta, "eta", true)?,
            diff_trans: opt_scalar(cx, diff_trans, "diff_trans")?,
            spec_refl_srate,
            spec_trans_srate,
            diff_trans_srate,
            diff_refl_srate,
        }))
    })())
}

#[cfg(test)]
mod tests {
    use super::super::principledhelpers::test_support::{albedo, check_weights, chi2_sphere, dir, Drawn};
    use super::*;
    use crate::mc::chi2::sidak_alpha;

    const CTX: SurfaceContext<'static> = SurfaceContext::new(Vec2::new(0.3, 0.7), &[]);
    /// Chi-square tests in this file: 2 cases × 5 angles.
    const N_CHI2: usize = 2 * 5;

    fn on(v: f32) -> Option<Scalar> {
        Some(Scalar::Constant(v))
    }

    /// The parameter sets of the tests (the same as the Mitsuba dictionaries of `MITSUBA`).
    fn case(name: &str) -> PrincipledThin {
        let mut p = PrincipledThin::new();
        match name {
            "thin" => {
                p.base_color = Color::Constant(Vec3::new(0.7, 0.1, 0.1));
                p.roughness = Scalar::Constant(0.4);
                p.eta = Scalar::Constant(1.33);
                (p.spec_trans, p.diff_trans, p.sheen, p.spec_tint, p.flatness, p.anisotropic) = (on(0.5), on(0.6), on(0.4), on(0.3), on(0.2), on(0.3));
            }
            "thin2" => {
                p.base_color = Color::Constant(Vec3::new(0.3, 0.6, 0.9));
                p.roughness = Scalar::Constant(0.5);
                (p.spec_trans, p.anisotropic, p.sheen, p.sheen_tint) = (on(0.8), on(0.5), on(0.3), on(0.6));
            }
            _ => unreachable!("{name}"),
        }
        p
    }

    /// (case, (θi, φi), (θo, φo), f·cos θo, pdf).
    type Reference = (&'static str, (f32, f32), (f32, f32), [f32; 3], f32);

    /// f·cos θo and pdf from Mitsuba 3.9.1 (scalar_rgb, `bsdf.eval` / `bsdf.pdf`) for
    /// (case, (θi, φi), (θo, φo)) in degrees.
    #[rustfmt::skip]
    #[allow(clippy::excessive_precision)] // Mitsuba's values as printed
    const MITSUBA: &[Reference] = &[
        ("thin", (30.0, 0.0), (40.0, 180.0), [9.8463483e-02, 3.0355299e-02, 3.0355299e-02], 6.9746107e-01),
        ("thin", (60.0, 20.0), (20.0, 230.0), [7.5533457e-02, 1.2566521e-02, 1.2566521e-02], 1.6477390e-01),
        ("thin", (10.0, 0.0), (170.0, 30.0), [1.2269863e-01, 1.7528376e-02, 1.7528376e-02], 1.1246631e-01),
        ("thin", (45.0, 0.0), (150.0, 170.0), [2.1704675e-01, 3.1006683e-02, 3.1006683e-02], 1.7889643e-01),
        ("thin", (120.0, 0.0), (100.0, 180.0), [1.2333354e-01, 1.0215517e-01, 1.0215517e-01], 4.7199854e-01),
        ("thin", (130.0, 10.0), (60.0, 200.0), [9.4085038e-02, 1.3440720e-02, 1.3440720e-02], 8.1672929e-02),
        ("thin2", (30.0, 0.0), (40.0, 180.0), [5.8495086e-02, 7.3130183e-02, 8.7765284e-02], 5.6803089e-01),
        ("thin2", (60.0, 20.0), (20.0, 230.0), [3.6506470e-02, 5.4522716e-02, 7.2538950e-02], 2.6568004e-01),
        ("thin2", (10.0, 0.0), (170.0, 30.0), [2.4049720e-01, 4.8099440e-01, 7.2149152e-01], 4.1757640e-01),
        ("thin2", (45.0, 0.0), (150.0, 170.0), [3.9858741e-01, 7.9717481e-01, 1.1957622e+00], 6.9596606e-01),
        ("thin2", (120.0, 0.0), (100.0, 180.0), [1.3779013e-01, 1.4099787e-01, 1.4420561e-01], 6.2979716e-01),
        ("thin2", (130.0, 10.0), (60.0, 200.0), [1.1731844e-01, 2.3463689e-01, 3.5195532e-01], 2.1245754e-01),
    ];

    #[test]
    fn render_bsdf_principledthin_matches_mitsuba_values() {
        for &(name, (ti, pi), (to, po), f, p) in MITSUBA {
            let b = case(name);
            let (wi, wo) = (dir(ti, pi), dir(to, po));
            let (v, q) = (b.eval(&CTX, wi, wo), b.pdf(&CTX, wi, wo));
            let f = Vec3::from(f);
            assert!((v - f).abs().max_element() <= 2e-4 * f.max_element() + 1e-7, "{name} {ti},{to}: eval {v:?} vs Mitsuba {f:?}");
            assert!((q - p).abs() <= 2e-4 * p + 1e-7, "{name} {ti},{to}: pdf {q} vs Mitsuba {p}");
        }
    }

    fn chi2_block(name: &str) {
        let level = sidak_alpha(0.01, N_CHI2);
        let b = case(name);
        for (k, theta) in [10.0, 45.0, 80.0, 120.0, 170.0].into_iter().enumerate() {
            let wi = dir(theta, 0.0);
            let r = chi2_sphere(
                |u1, u2| b.sample(&CTX, wi, u1, u2).map(|s| s.wo),
                |wo| b.pdf(&CTX, wi, wo),
                (48, 144),
                300_000,
                8000 + 10 * k as u64 + name.len() as u64,
            );
            assert!(r.passes(level), "principledthin {name} θi={theta}: {r}");
            eprintln!("principledthin {name} θi={theta}: p = {:.4} (level {level:.2e})", r.p_value);
        }
    }

    /// Specular and diffuse transmission, sheen, tint, flatness, anisotropy.
    #[test]
    fn render_bsdf_principledthin_chi2_diff_trans() {
        chi2_block("thin");
    }

    /// Mostly specular (spec_trans 0.8), anisotropic, no diffuse transmission.
    #[test]
    fn render_bsdf_principledthin_chi2_spec_trans() {
        chi2_block("thin2");
    }

    #[test]
    fn render_bsdf_principledthin_sample_weight_is_eval_over_pdf() {
        for name in ["thin", "thin2"] {
            let b = case(name);
            for theta in [5.0, 40.0, 75.0, 89.0, 100.0, 150.0] {
                let wi = dir(theta, 25.0);
                let n = check_weights(
                    |u1, u2| b.sample(&CTX, wi, u1, u2).map(|s| Drawn { wo: s.wo, pdf: s.pdf, weight: s.weight }),
                    |wo| b.eval(&CTX, wi, wo),
                    |wo| b.pdf(&CTX, wi, wo),
                    20_000,
                    17,
                );
                assert!(n > 10_000, "{name} θi={theta}: {n} draws");
            }
        }
    }

    /// White furnace, no gain, from both sides: a white sheet that transmits half diffusely
    /// (diff_trans = 1, roughness 0: (1 − d)·∫(1 − Fi/2)(1 − Fo/2) cos/π + d ≤ 1), and a
    /// white rough specular sheet whose transmission lobe has the reflection's roughness
    /// (η = 1.35/0.65: ∫(F + (1 − F)) D G/(4 cos θi) ≤ 1).
    #[test]
    fn render_bsdf_principledthin_white_furnace_no_gain() {
        let mut diffuse = PrincipledThin::new();
        (diffuse.base_color, diffuse.roughness, diffuse.diff_trans) = (Color::Constant(Vec3::ONE), Scalar::Constant(0.0), on(1.0));
        let mut sheet = PrincipledThin::new();
        (sheet.base_color, sheet.spec_trans, sheet.eta) = (Color::Constant(Vec3::ONE), on(1.0), Scalar::Constant(1.35 / 0.65));
        for (what, b) in [("diffuse", diffuse), ("specular", sheet)] {
            for theta in [0.0, 45.0, 80.0, 135.0] {
                let wi = dir(theta, 0.0);
                let e = albedo(|u1, u2| b.sample(&CTX, wi, u1, u2).map(|s| s.weight), 200_000, 19);
                eprintln!("principledthin {what} θi={theta}: albedo {:.5} ± {:.5}", e.mean(), e.std_error());
                assert!(e.mean() - 5.0 * e.std_error() <= 1.0, "{what} θi={theta}: albedo {} ± {}", e.mean(), e.std_error());
                assert!(e.mean() > 0.5, "{what} θi={theta}: albedo {}", e.mean());
            }
        }
    }
}
