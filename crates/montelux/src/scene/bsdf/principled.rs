//! `principled`: Mitsuba 3's Disney-style BSDF (after Burley 2012/2015), two-sided only
//! through its transmission lobe. Helpers (Schlick, GTR1, compatibility) in
//! principledhelpers.rs. With m = metallic, t = spec_trans, brdf = (1 − m)(1 − t),
//! bsdf = (1 − m)·t, η from `eta` or η = 2/(1 − √(0.08·specular)) − 1, cos θi ≠ 0, and the
//! generalised half vector h = normalize(wi + η_p·wo) (η_p = 1 for reflection, η outside,
//! 1/η inside), oriented to z > 0, F = F_dielectric(wi·h, η), D, G the GGX terms of
//! (α_x, α_y) (`dist_params`), f·cos θo is the sum of
//!
//!   specular reflection: F_p·D·G/(4|cos θi|), F_p = (1 − m)(1 − spec_tint)·F
//!       + m·F_s(base, wi·h) + (1 − m)·spec_tint·F_s(c_tint·R₀(η_it), wi·h) in front, bsdf·F behind;
//!   specular transmission: √base·bsdf·|F'·(1 − F) D G η_p² (wi·h)(wo·h) / (cos θi (wi·h + η_p wo·h)²)|,
//!       F' = 1/η_p² (radiance);
//!   clearcoat (front): 0.25·clearcoat·F_s(0.04, wi·h)·D_GTR1(h)·G₁(wi)G₁(wo)·|cos θo|, GTR1
//!       α = lerp(0.1, 0.001, clearcoat_gloss), G₁ the separable GGX masking at α = 0.25
//!       (Mitsuba's formula, without 1/(4 cos θi cos θo));
//!   diffuse (front, brdf > 0): brdf·|cos θo|·base/π·(f_diff + f_retro) (lerped to the fake
//!       subsurface term by `flatness`), and with it the sheen
//!       sheen·(1 − m)·w(|h·wo|)·lerp(1, c_tint, sheen_tint)·|cos θo|.
//!
//! Sampling picks a lobe with probabilities ∝ (front) diffuse brdf·r_d, clearcoat
//! 0.25·clearcoat·r_c, specular transmission r_s·bsdf·(1 − F), specular reflection
//! r_s·(1 − bsdf·(1 − F)) (F at the sampled visible GGX normal; behind: F and 1 − F), the r
//! the `*_sampling_rate`s; reflection/refraction about a visible GGX normal, GTR1 normals
//! for the clearcoat, cosine-weighted for the diffuse lobe. `pdf` is the mixture of the lobes'
//! densities (dω_h/dω_o = 1/(4|wo·h|) or η_p²|wo·h|/(wi·h + η_p wo·h)²); the weight is eval/pdf.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `base_color` | spectrum or texture | 0.5 | |
//! | `roughness` | float or texture | 0.5 | |
//! | `metallic` | float or texture | 0 | |
//! | `specular` | float | 0.5 | sets η when `eta` is absent |
//! | `eta` | float | from `specular` | not with `specular` |
//! | `spec_tint`, `anisotropic`, `sheen`, `sheen_tint`, `spec_trans`, `flatness` | float or texture | 0 | |
//! | `clearcoat`, `clearcoat_gloss` | float or texture | 0 | |
//! | `main_specular_sampling_rate`, `clearcoat_sampling_rate`, `diffuse_reflectance_sampling_rate` | float | 1 | lobe sampling weights |
//! | `specular_reflectance_sampling_rate`, `specular_transmittance_sampling_rate`, `diffuse_transmittance_sampling_rate` | float | | accepted (Mitsuba ignores them here) |

use glam::{Vec2, Vec3};

use super::cosine::cosine_hemisphere;
use super::fresnel::{fresnel_dielectric, reflect_about, refract_about};
use super::microfacet::{Microfacet, MicrofacetType};
use super::principledhelpers::{
    at_or_zero, calc_schlick, calc_schlick3, diffuse_factor, dist_params, lerp, luminance, mac_mic_compatible, mulsign, opt_scalar, schlick_r0_eta,
    schlick_weight, sheen_colour, smith_ggx1, tint, Gtr1,
};
use super::types::{surface_bsdf, BsdfSample};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, scalar, BuildContext, Built, Properties, Unevaluable};
use crate::scene::spectrum::{FloatParam, SpectrumParam};
use crate::scene::texture::{Color, Scalar, SurfaceContext};

const INV_PI: f32 = std::f32::consts::FRAC_1_PI;

/// The `principled` BSDF (see the module comment); `None`: the parameter is off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Principled {
    pub base_color: Color,
    pub roughness: Scalar,
    pub anisotropic: Option<Scalar>,
    pub spec_trans: Option<Scalar>,
    pub sheen: Option<Scalar>,
    pub sheen_tint: Option<Scalar>,
    pub flatness: Option<Scalar>,
    pub spec_tint: Option<Scalar>,
    pub metallic: Option<Scalar>,
    pub clearcoat: Option<Scalar>,
    pub clearcoat_gloss: Scalar,
    /// Relative index of refraction (inside over outside).
    pub eta: f32,
    pub spec_srate: f32,
    pub clearcoat_srate: f32,
    pub diff_refl_srate: f32,
}

/// The values that `pdf` and `sample` need at a point.
struct Lobes {
    distr: Microfacet,
    brdf: f32,
    bsdf: f32,
    clearcoat: f32,
}

impl Principled {
    /// A principled BSDF with Mitsuba's defaults (base 0.5, roughness 0.5, specular 0.5).
    pub fn new() -> Principled {
        Principled {
            base_color: Color::Constant(Vec3::splat(0.5)),
            roughness: Scalar::Constant(0.5),
            anisotropic: None,
            spec_trans: None,
            sheen: None,
            sheen_tint: None,
            flatness: None,
            spec_tint: None,
            metallic: None,
            clearcoat: None,
            clearcoat_gloss: Scalar::Constant(0.0),
            eta: eta_of_specular(0.5),
            spec_srate: 1.0,
            clearcoat_srate: 1.0,
            diff_refl_srate: 1.0,
        }
    }

    pub fn is_smooth(&self) -> bool {
        true
    }

    fn lobes(&self, ctx: &SurfaceContext) -> Lobes {
        let anisotropic = at_or_zero(&self.anisotropic, ctx);
        let roughness = self.roughness.at(ctx);
        let spec_trans = at_or_zero(&self.spec_trans, ctx);
        let metallic = at_or_zero(&self.metallic, ctx);
        let (ax, ay) = dist_params(anisotropic, roughness, self.anisotropic.is_some());
        Lobes {
            distr: Microfacet::new(MicrofacetType::Ggx, ax, ay, true),
            brdf: (1.0 - metallic) * (1.0 - spec_trans),
            bsdf: if self.spec_trans.is_some() { (1.0 - metallic) * spec_trans } else { 0.0 },
            clearcoat: at_or_zero(&self.clearcoat, ctx),
        }
    }

    /// (diffuse, clearcoat, specular transmission, specular reflection) probabilities.
    fn probabilities(&self, l: &Lobes, front: bool, f: f32) -> [f32; 4] {
        let has_st = self.spec_trans.is_some();
        let p_sr = if front { self.spec_srate * (1.0 - l.bsdf * (1.0 - f)) } else { f };
        let p_st = if !has_st {
            0.0
        } else if front {
            self.spec_srate * l.bsdf * (1.0 - f)
        } else {
            1.0 - f
        };
        let p_cc = if self.clearcoat.is_some() && front { 0.25 * l.clearcoat * self.clearcoat_srate } else { 0.0 };
        let p_d = if front { l.brdf * self.diff_refl_srate } else { 0.0 };
        let rcp = 1.0 / (p_sr + p_st + p_cc + p_d);
        [p_d * rcp, p_cc * rcp, p_st * rcp, p_sr * rcp]
    }

    fn gtr1(&self, ctx: &SurfaceContext) -> Gtr1 {
        Gtr1 { alpha: lerp(0.1, 0.001, self.clearcoat_gloss.at(ctx)) }
    }

    /// The generalised half vector (z ≥ 0) and η_p.
    #[inline]
    fn half_vector(&self, wi: Vec3, wo: Vec3) -> (Vec3, f32, bool) {
        let reflect = wi.z * wo.z > 0.0;
        let eta_path = if wi.z > 0.0 { self.eta } else { 1.0 / self.eta };
        let wh = (wi + wo * if reflect { 1.0 } else { eta_path }).normalize();
        (mulsign(wh, wh.z), eta_path, reflect)
    }

    /// f·cos θo.
    pub fn eval(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        let cos_i = wi.z;
        if cos_i == 0.0 || cos_i.is_nan() {
            return Vec3::ZERO;
        }
        let l = self.lobes(ctx);
        let roughness = self.roughness.at(ctx);
        let metallic = at_or_zero(&self.metallic, ctx);
        let sheen = at_or_zero(&self.sheen, ctx);
        let base = self.base_color.at(ctx);
        let cos_o = wo.z;
        let refract = cos_i * cos_o < 0.0;
        let front = cos_i > 0.0;
        let (wh, eta_path, reflect) = self.half_vector(wi, wo);
        let inv_eta_path = 1.0 / eta_path;
        let (f, ..) = fresnel_dielectric(wi.dot(wh), self.eta);
        let refl_ok = mac_mic_compatible(wh, wi, wo, cos_i, true);
        let refr_ok = mac_mic_compatible(wh, wi, wo, cos_i, false);
        let d = l.distr.d(wh);
        let g = l.distr.g(wi, wo, wh);
        let mut value = Vec3::ZERO;
        if reflect && refl_ok && f > 0.0 {
            let has_tint = self.spec_tint.is_some();
            let lum = if has_tint { luminance(base) } else { 1.0 };
            let spec_tint = at_or_zero(&self.spec_tint, ctx);
            let cos_h = wi.dot(wh);
            let f_p = if front {
                let mut schlick = Vec3::ZERO;
                if self.metallic.is_some() {
                    schlick += metallic * calc_schlick3(base, cos_h, self.eta);
                }
                if has_tint {
                    let eta_it = if cos_h >= 0.0 { self.eta } else { 1.0 / self.eta };
                    let f0 = tint(base, lum) * schlick_r0_eta(eta_it);
                    schlick += (1.0 - metallic) * spec_tint * calc_schlick3(f0, cos_h, self.eta);
                }
                (1.0 - metallic) * (1.0 - spec_tint) * f + schlick
            } else {
                Vec3::splat(l.bsdf * f)
            };
            value += f_p * (d * g / (4.0 * cos_i.abs()));
        }
        if self.spec_trans.is_some() && l.bsdf > 0.0 && refract && refr_ok && f < 1.0 {
            let scale = inv_eta_path * inv_eta_path;
            let (wi_h, wo_h) = (wi.dot(wh), wo.dot(wh));
            let denom = wi_h + eta_path * wo_h;
            let t = (scale * (1.0 - f) * d * g * eta_path * eta_path * wi_h * wo_h / (cos_i * denom * denom)).abs();
            value += base.max(Vec3::ZERO).powf(0.5) * (l.bsdf * t);
        }
        if self.clearcoat.is_some() && l.clearcoat > 0.0 && reflect && refl_ok && front {
            let fcc = calc_schlick(0.04, wi.dot(wh), self.eta);
            let dcc = self.gtr1(ctx).d(wh);
            let gcc = smith_ggx1(wi, wh, 0.25) * smith_ggx1(wo, wh, 0.25);
            value += Vec3::splat(l.clearcoat * 0.25 * fcc * dcc * gcc * cos_o.abs());
        }
        if l.brdf > 0.0 && reflect && front {
            let cos_d = wh.dot(wo);
            let flatness = self.flatness.as_ref().map(|s| s.at(ctx));
            let k = diffuse_factor(cos_i, cos_o, cos_d, roughness, flatness);
            value += base * (l.brdf * cos_o.abs() * INV_PI * k);
            if self.sheen.is_some() && sheen > 0.0 && 1.0 - metallic > 0.0 {
                let fd = schlick_weight(cos_d.abs());
                let c = sheen_colour(base, self.sheen_tint.as_ref().map(|s| s.at(ctx)));
                value += c * (sheen * (1.0 - metallic) * fd * cos_o.abs());
            }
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
        let front = cos_i > 0.0;
        let cos_o = wo.z;
        let refract = cos_i * cos_o < 0.0;
        let (wh, eta_path, reflect) = self.half_vector(wi, wo);
        let (f, ..) = fresnel_dielectric(wi.dot(wh), self.eta);
        let [p_d, p_cc, p_st, p_sr] = self.probabilities(&l, front, f);
        let (wi_h, wo_h) = (wi.dot(wh), wo.dot(wh));
        let dwh_dwo = if self.spec_trans.is_some() && !reflect {
            let denom = wi_h + eta_path * wo_h;
            (eta_path * eta_path * wo_h / (denom * denom)).abs()
        } else {
            (1.0 / (4.0 * wo_h)).abs()
        };
        let wi_up = mulsign(wi, cos_i);
        let mut pdf = 0.0;
        let refl_ok = reflect && mac_mic_compatible(wh, wi, wo, cos_i, true);
        if refl_ok {
            pdf += p_sr * l.distr.pdf(wi_up, wh) * dwh_dwo;
        }
        if reflect {
            pdf += p_d * cos_o * INV_PI;
        }
        if self.spec_trans.is_some() && refract && mac_mic_compatible(wh, wi, wo, cos_i, false) {
            pdf += p_st * l.distr.pdf(wi_up, wh) * dwh_dwo;
        }
        if self.clearcoat.is_some() && refl_ok {
            pdf += p_cc * self.gtr1(ctx).pdf(wh) * dwh_dwo;
        }
        pdf
    }

    /// A lobe by u1 (diffuse, clearcoat, transmission, reflection), a direction by u2.
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        let cos_i = wi.z;
        if cos_i == 0.0 || cos_i.is_nan() {
            return None;
        }
        let l = self.lobes(ctx);
        let front = cos_i > 0.0;
        if !(front || l.bsdf > 0.0) {
            return None;
        }
        let m_spec = l.distr.sample(mulsign(wi, cos_i), u2).0;
        let (f, cos_t, eta_it, eta_ti) = fresnel_dielectric(wi.dot(m_spec), self.eta);
        let [p_d, p_cc, p_st, _] = self.probabilities(&l, front, f);
        let mut eta = 1.0;
        let wo = if u1 < p_d {
            let wo = cosine_hemisphere(u2);
            if cos_i * wo.z <= 0.0 {
                return None;
            }
            wo
        } else if self.clearcoat.is_some() && u1 < p_d + p_cc {
            let m = self.gtr1(ctx).sample(u2);
            let wo = reflect_about(wi, m);
            if !(mac_mic_compatible(m, wi, wo, cos_i, true) && cos_i * wo.z > 0.0) {
                return None;
            }
            wo
        } else if self.spec_trans.is_some() && u1 >= p_d + p_cc && u1 < p_d + p_cc + p_st {
            let wo = refract_about(wi, m_spec, cos_t, eta_ti);
            if !(mac_mic_compatible(m_spec, wi, wo, cos_i, false) && cos_i * wo.z < 0.0) {
                return None;
            }
            eta = eta_it;
            wo
        } else {
            let wo = reflect_about(wi, m_spec);
            if !(mac_mic_compatible(m_spec, wi, wo, cos_i, true) && cos_i * wo.z > 0.0) {
                return None;
            }
            wo
        };
        let pdf = self.pdf(ctx, wi, wo);
        if !(pdf > 0.0) {
            return None;
        }
        let weight = self.eval(ctx, wi, wo) / pdf;
        Some(BsdfSample { wo, pdf, weight, delta: false, eta })
    }
}

impl Default for Principled {
    fn default() -> Self {
        Principled::new()
    }
}

surface_bsdf!(Principled);

/// η = 2/(1 − √(0.08·specular)) − 1.
pub fn eta_of_specular(specular: f32) -> f32 {
    2.0 / (1.0 - (0.08 * specular).sqrt()) - 1.0
}

/// The `principled` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Box<Principled>>> {
    let z = Some(0.0);
    let base_color = props.spectrum(cx, "base_color", SpectrumParam::uniform(0.5))?;
    let roughness = props.float_param(cx, "roughness", Some(0.5))?;
    let metallic = props.float_param(cx, "metallic", z)?;
    let mut lobes = Vec::new();
    for name in ["spec_tint", "anisotropic", "sheen", "sheen_tint", "clearcoat", "clearcoat_gloss", "spec_trans", "flatness"] {
        lobes.push(props.float_param(cx, name, z)?);
    }
    let eta = if props.has("eta") {
        if props.has("specular") {
            return Err(props.loc.err("give either eta or specular, not both"));
        }
        Some(props.float_param(cx, "eta", None)?)
    } else {
        None
    };
    let specular = props.float("specular", 0.5)?;
    let rate = |name| props.opt_float(name).map(|r| r.unwrap_or(1.0));
    let spec_srate = rate("main_specular_sampling_rate")?;
    let clearcoat_srate = rate("clearcoat_sampling_rate")?;
    let diff_refl_srate = rate("diffuse_reflectance_sampling_rate")?;
    for unused in ["specular_reflectance_sampling_rate", "specular_transmittance_sampling_rate", "diffuse_transmittance_sampling_rate"] {
        props.opt_float(unused)?;
    }
    let cx = &*cx;
    Ok((|| {
        let [spec_tint, anisotropic, sheen, sheen_tint, clearcoat, clearcoat_gloss, spec_trans, flatness] = &lobes[..] else { unreachable!() };
        let spec_trans = opt_scalar(cx, spec_trans, "spec_trans")?;
        let has_st = spec_trans.is_some();
        let eta = match eta {
            Some(FloatParam::Value(e)) => {
                if has_st && e == 1.0 {
                    1.001
                } else {
                    e
                }
            }
            Some(FloatParam::Texture(_)) => return Err(Unevaluable::of_plugin("a textured principled eta")),
            None => eta_of_specular(if has_st && specular == 0.0 { 1e-3 } else { specular }),
        };
        Ok(Box::new(Principled {
            base_color: color(cx, &base_color, SpectrumRole::Reflectance, "base_color", true)?,
            roughness: scalar(cx, &roughness, "roughness", true)?,
            anisotropic: opt_scalar(cx, anisotropic, "anisotropic")?,
            spec_trans,
            sheen: opt_scalar(cx, sheen, "sheen")?,
            sheen_tint: opt_scalar(cx, sheen_tint, "sheen_tint")?,
            flatness: opt_scalar(cx, flatness, "flatness")?,
            spec_tint: opt_scalar(cx, spec_tint, "spec_tint")?,
            metallic: opt_scalar(cx, &metallic, "metallic")?,
            clearcoat: opt_scalar(cx, clearcoat, "clearcoat")?,
            clearcoat_gloss: scalar(cx, clearcoat_gloss, "clearcoat_gloss", true)?,
            eta,
            spec_srate,
            clearcoat_srate,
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
    /// Chi-square tests in this file: 4 cases × 3 angles from outside, 2 from inside.
    const N_CHI2: usize = 4 * 3 + 2;

    fn rgb(r: f32, g: f32, b: f32) -> Color {
        Color::Constant(Vec3::new(r, g, b))
    }

    fn on(v: f32) -> Option<Scalar> {
        Some(Scalar::Constant(v))
    }

    /// The parameter sets of the tests (the same as `mitsuba_values`' Mitsuba dictionaries).
    fn case(name: &str) -> Principled {
        let mut p = Principled::new();
        match name {
            "metallic" => {
                p.base_color = rgb(0.2, 0.8, 0.1);
                p.roughness = Scalar::Constant(0.3);
                (p.metallic, p.spec_tint, p.sheen, p.sheen_tint) = (on(0.7), on(0.4), on(0.5), on(0.3));
            }
            "clearcoat" => {
                p.base_color = rgb(0.6, 0.3, 0.2);
                p.roughness = Scalar::Constant(0.5);
                (p.clearcoat, p.clearcoat_gloss, p.flatness) = (on(0.9), Scalar::Constant(0.4), on(0.5));
                p.eta = eta_of_specular(0.7);
            }
            "aniso" => {
                p.base_color = rgb(0.3, 0.5, 0.7);
                p.roughness = Scalar::Constant(0.4);
                (p.anisotropic, p.metallic) = (on(0.8), on(0.3));
            }
            "trans" => {
                p.base_color = rgb(0.8, 0.7, 0.5);
                p.roughness = Scalar::Constant(0.35);
                (p.spec_trans, p.metallic) = (on(0.7), on(0.1));
                p.eta = 1.4;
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
        ("metallic", (30.0, 0.0), (40.0, 180.0), [4.6867737e-01, 1.8025675e+00, 2.4636233e-01], 2.3969128e+00),
        ("metallic", (60.0, 20.0), (20.0, 230.0), [2.6162712e-02, 1.0308988e-01, 1.3341518e-02], 1.1125755e-01),
        ("metallic", (10.0, 0.0), (170.0, 30.0), [0.0, 0.0, 0.0], 0.0),
        ("metallic", (120.0, 0.0), (100.0, 180.0), [0.0, 0.0, 0.0], 8.8696766e-01),
        ("clearcoat", (30.0, 0.0), (40.0, 180.0), [2.3282672e-01, 1.6823523e-01, 1.4670473e-01], 7.9421055e-01),
        ("clearcoat", (60.0, 20.0), (20.0, 230.0), [1.8530577e-01, 1.0157143e-01, 7.3659979e-02], 2.5359240e-01),
        ("clearcoat", (120.0, 0.0), (100.0, 180.0), [0.0, 0.0, 0.0], 1.1554875e+00),
        ("aniso", (30.0, 0.0), (40.0, 180.0), [4.1558218e-01, 6.3159806e-01, 8.4761387e-01], 1.9121152e+00),
        ("aniso", (60.0, 20.0), (20.0, 230.0), [1.7593327e-01, 2.7359125e-01, 3.7124926e-01], 6.7128527e-01),
        ("aniso", (120.0, 0.0), (100.0, 180.0), [0.0, 0.0, 0.0], 3.4578986e+00),
        ("trans", (30.0, 0.0), (40.0, 180.0), [3.4415552e-01, 3.1041721e-01, 2.4294056e-01], 8.8620502e-01),
        ("trans", (60.0, 20.0), (20.0, 230.0), [7.4659467e-02, 6.5665245e-02, 4.7676791e-02], 9.2411943e-02),
        ("trans", (10.0, 0.0), (170.0, 30.0), [1.3955293e-02, 1.3053981e-02, 1.1032627e-02], 2.4082245e-02),
        ("trans", (45.0, 0.0), (150.0, 170.0), [1.5373957e+00, 1.4381019e+00, 1.2154179e+00], 2.6560431e+00),
        ("trans", (120.0, 0.0), (100.0, 180.0), [6.7143559e-01, 6.7143559e-01, 6.7143559e-01], 1.1817493e+00),
        ("trans", (130.0, 10.0), (60.0, 200.0), [2.2571267e-01, 2.1113485e-01, 1.7844152e-01], 2.0664343e-01),
    ];

    #[test]
    fn render_bsdf_principled_matches_mitsuba_values() {
        for &(name, (ti, pi), (to, po), f, p) in MITSUBA {
            let b = case(name);
            let (wi, wo) = (dir(ti, pi), dir(to, po));
            let (v, q) = (b.eval(&CTX, wi, wo), b.pdf(&CTX, wi, wo));
            let f = Vec3::from(f);
            assert!((v - f).abs().max_element() <= 2e-4 * f.max_element() + 1e-7, "{name} {ti},{to}: eval {v:?} vs Mitsuba {f:?}");
            assert!((q - p).abs() <= 2e-4 * p + 1e-7, "{name} {ti},{to}: pdf {q} vs Mitsuba {p}");
        }
    }

    fn chi2_block(name: &str, thetas: &[f32]) {
        let level = sidak_alpha(0.01, N_CHI2);
        let b = case(name);
        for (k, &theta) in thetas.iter().enumerate() {
            let wi = dir(theta, 0.0);
            let r = chi2_sphere(
                |u1, u2| b.sample(&CTX, wi, u1, u2).map(|s| s.wo),
                |wo| b.pdf(&CTX, wi, wo),
                (48, 144),
                300_000,
                7000 + 10 * k as u64 + name.len() as u64,
            );
            assert!(r.passes(level), "principled {name} θi={theta}: {r}");
            eprintln!("principled {name} θi={theta}: p = {:.4} (level {level:.2e})", r.p_value);
        }
    }

    #[test]
    fn render_bsdf_principled_chi2_metallic() {
        chi2_block("metallic", &[10.0, 45.0, 80.0]);
    }

    #[test]
    fn render_bsdf_principled_chi2_clearcoat() {
        chi2_block("clearcoat", &[10.0, 45.0, 80.0]);
    }

    #[test]
    fn render_bsdf_principled_chi2_anisotropic() {
        chi2_block("aniso", &[10.0, 45.0, 80.0]);
    }

    #[test]
    fn render_bsdf_principled_chi2_transmissive() {
        chi2_block("trans", &[10.0, 45.0, 80.0, 110.0, 160.0]);
    }

    #[test]
    fn render_bsdf_principled_sample_weight_is_eval_over_pdf() {
        for name in ["metallic", "clearcoat", "aniso", "trans"] {
            let b = case(name);
            for theta in [5.0, 40.0, 75.0, 89.0, 100.0, 150.0] {
                let wi = dir(theta, 25.0);
                let n = check_weights(
                    |u1, u2| b.sample(&CTX, wi, u1, u2).map(|s| Drawn { wo: s.wo, pdf: s.pdf, weight: s.weight }),
                    |wo| b.eval(&CTX, wi, wo),
                    |wo| b.pdf(&CTX, wi, wo),
                    20_000,
                    11,
                );
                // from inside, only the transmissive case scatters
                assert_eq!(n == 0, theta > 90.0 && name != "trans", "{name} θi={theta}: {n} draws");
            }
        }
    }

    /// White furnace, no gain: a white metal (F = 1, single-scattering GGX) and a white
    /// clear dielectric (its energy F + (1 − F): the transmitted weight times η_it², which
    /// undoes the radiance's 1/η_it², from either side) return at most 1 within 5 standard
    /// errors (and not much less: single scattering loses little at roughness 0.5).
    #[test]
    fn render_bsdf_principled_white_furnace_no_gain() {
        let mut metal = Principled::new();
        (metal.base_color, metal.metallic) = (Color::Constant(Vec3::ONE), on(1.0));
        let mut glass = Principled::new();
        (glass.base_color, glass.spec_trans, glass.eta) = (Color::Constant(Vec3::ONE), on(1.0), 1.5);
        for (what, b, thetas) in [("metal", metal, &[0.0, 45.0, 80.0][..]), ("glass", glass, &[0.0, 45.0, 80.0, 100.0, 135.0, 180.0][..])] {
            for &theta in thetas {
                let wi = dir(theta, 0.0);
                let e = albedo(|u1, u2| b.sample(&CTX, wi, u1, u2).map(|s| s.weight * s.eta * s.eta), 200_000, 13);
                eprintln!("principled {what} θi={theta}: albedo {:.5} ± {:.5}", e.mean(), e.std_error());
                assert!(e.mean() - 5.0 * e.std_error() <= 1.0, "{what} θi={theta}: albedo {} ± {}", e.mean(), e.std_error());
                assert!(e.mean() > 0.5, "{what} θi={theta}: albedo {}", e.mean());
            }
        }
    }
}
