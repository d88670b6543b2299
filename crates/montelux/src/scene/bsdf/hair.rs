//! `hair`: Mitsuba 3's fibre scattering model of Chiang et al. 2016 ("A Practical and
//! Controllable Hair and Fur Model for Production Path Tracing"), the whole walk inside the
//! fibre folded into one interaction (entry and exit at the same point).
//!
//! Frame (Mitsuba's): in the local shading frame the fibre tangent is the **y** axis and z the
//! surface normal. For a direction w: sin θ = w.y (longitudinal angle, from the normal
//! plane), φ = atan2(w.z, w.x) (azimuth), and the offset across the fibre h = sin γᵢ with
//! γ(w) = ∓acos(w.z / √(w.x² + w.z²)) (+ for w.x < 0). So h comes from wi and the shading
//! frame, not from the uv: on Mitsuba 3.9.1's curves the shading frame is `coordinate_system(n)`
//! of the normal (their dp_du is 0), and this BSDF sees the frame it is given.
//!
//!   eval = Σ_{p<3} M_p(θᵢ′, θo) · 2π · A_p · N_p(Δφ) + M_3(θᵢ, θo) · A_3       (= f·cos θo)
//!
//! - M_p: d'Eon et al.'s longitudinal lobe as Mitsuba's `square_to_rough_fiber_pdf`, a
//!   density on the sphere, κ = 1/v_p: e^{−κ sin θᵢ sin θo} I₀(κ cos θᵢ cos θo) κ/(2 sinh κ)/(2π)
//!   (log-domain form for κ > 10; Mitsuba's 10-term series for I₀ and its asymptotic log I₀
//!   above 12, reproduced as written). v₀ = (0.726β_m + 0.812β_m² + 3.7β_m²⁰)², v₁ = v₀/4,
//!   v₂ = v₃ = 4v₀. θᵢ′: θᵢ tilted by the cuticle scales, −2α (R), +α (TT), +4α (TRT).
//! - N_p: a logistic of scale s = √(π/8)(0.265β_n + 1.194β_n² + 5.372β_n²²), trimmed to
//!   [−π, π], centred on Φ_p = 2pγ_t − 2γᵢ + pπ; γ_t = asin(h/η′), η′ = √(η² − sin²θᵢ)/cos θᵢ.
//! - A_p: A₀ = F, A₁ = (1 − F)²T, A₂ = A₁TF, A₃ = A₂FT/(1 − TF), with F the dielectric Fresnel
//!   term at cos θᵢ cos γᵢ and T = exp(−σ_a · 2cos γ_t / cos θ_t), sin θ_t = sin θᵢ/η.
//!   Σ A_p = 1 when σ_a = 0: the model conserves energy (tested in a white furnace).
//!
//! Sampling (Mitsuba's): p with probability A_p's luminance share (0.212671, 0.715160, 0.072169),
//! the number reused; cos θ = 1 + v ln(u + (1 − u)e^{−2/v}) and the cone about −θᵢ′ (d'Eon's
//! exact M_p sampling), Δφ = Φ_p + trimmed-logistic sample (p < 3) or 2πu (p = 3).
//! pdf = the same sum with A_p replaced by its luminance share; weight = eval/pdf.
//! One difference from Mitsuba 3.9.1's `sample`: for the p = 3 term it leaves the tilted
//! angle at sin θ = cos θ = 0 (all such samples in the normal plane, which its pdf does not
//! describe); here p = 3 samples about θᵢ, the density its pdf states (chi-square tested).
//! eval and pdf are Mitsuba's.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `eumelanin`, `pheomelanin` | float | 1.3, 0.2 | pigment concentrations: σ_a = e·(0.419, 0.697, 1.37) + p·(0.187, 0.4, 1.05) |
//! | `sigma_a` | spectrum or texture | — | absorption (per unit of the fibre radius) instead of the pigments; giving both is an error |
//! | `scale` | float | 1 | factor on `sigma_a` (not on the pigments) |
//! | `int_ior`, `ext_ior` | float or name | amber (1.55), air | η = int_ior/ext_ior; both > 0 and different |
//! | `longitudinal_roughness` | float | 0.3 | β_m ∈ [0, 1] |
//! | `azimuthal_roughness` | float | 0.3 | β_n ∈ [0, 1] |
//! | `scale_tilt` | float | 2 | cuticle scale angle α in degrees |
//!
//! Mitsuba documents `eta` and `use_pigmentation` too but its constructor reads neither (an
//! "unreferenced property" there): refused here as unknown parameters, the same.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use super::ior::ior;
use super::types::{Bsdf, BsdfSample, MaterialContext};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, BuildContext, Built, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::{Color, SurfaceContext};

const P_MAX: usize = 3;
const EUMELANIN_SIGMA_A: Vec3 = Vec3::new(0.419, 0.697, 1.37);
const PHEOMELANIN_SIGMA_A: Vec3 = Vec3::new(0.187, 0.4, 1.05);
const LUMINANCE: Vec3 = Vec3::new(0.212671, 0.715160, 0.072169);

/// Where the absorption comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Absorption {
    /// σ_a from the pigment concentrations.
    Pigments(Vec3),
    /// `scale · sigma_a` at the surface point.
    Texture { sigma_a: Color, scale: f32 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hair {
    pub absorption: Absorption,
    pub eta: f32,
    /// Longitudinal variances v₀…v₃.
    v: [f32; P_MAX + 1],
    /// Logistic scale of the azimuthal lobes.
    s: f32,
    sin_2k_alpha: [f32; 3],
    cos_2k_alpha: [f32; 3],
    /// M_p with an exact I₀ (the default) or with Mitsuba's approximations (tests).
    exact_bessel: bool,
}

/// Modified Bessel function I₀ by Mitsuba's 10-term series.
fn i0(x: f32) -> f32 {
    let (mut result, x2) = (1.0f32, x * x);
    let (mut xi, mut denom) = (x2, 4.0f32);
    for i in 1..=10 {
        let factor = i as f32 + 1.0;
        result += xi / denom;
        xi *= x2;
        denom *= 4.0 * factor * factor;
    }
    result
}

fn log_i0(x: f32) -> f32 {
    if x > 12.0 {
        x + 0.5 * ((1.0 / (TAU * x)).ln() + 1.0 / (8.0 * x))
    } else {
        i0(x).ln()
    }
}

fn circ(x: f32) -> f32 {
    (1.0 - x * x).max(0.0).sqrt()
}

/// ln I₀(x) to double precision: the power series Σ (x²/4)ᵏ/(k!)² up to x = 30 (its terms
/// peak near k = x/2 and fall below 10⁻¹⁷ of the sum by k = 60), Hankel's asymptotic series
/// x − ½ln(2πx) + ln(1 + 1/(8x) + 9/(128x²) + 225/(3072x³)) above (error < 2·10⁻⁷).
fn log_i0_exact(x: f64) -> f64 {
    if x <= 30.0 {
        let q = 0.25 * x * x;
        let (mut term, mut sum) = (1.0f64, 1.0f64);
        for k in 1..=80 {
            term *= q / (k * k) as f64;
            sum += term;
            if term < 1e-17 * sum {
                break;
            }
        }
        sum.ln()
    } else {
        let r = 1.0 / x;
        x - 0.5 * (std::f64::consts::TAU * x).ln() + (1.0 + r * (1.0 / 8.0 + r * (9.0 / 128.0 + r * 225.0 / 3072.0))).ln()
    }
}

/// d'Eon's longitudinal density on the sphere (Mitsuba's `square_to_rough_fiber_pdf`, tangent =
/// y): e^{−κ sin θᵢ sin θo} I₀(κ cos θᵢ cos θo) κ/(2 sinh κ)/(2π). `exact`: in f64 with
/// [`log_i0_exact`]; else Mitsuba's f32 approximations (its 10-term I₀ series loses up to
/// 0.5% near κ cos θᵢ cos θo ≈ 12, so its lobes do not quite integrate to 1).
fn rough_fiber_pdf(wo: Vec3, wi: Vec3, kappa: f32, exact: bool) -> f32 {
    let (sin_i, sin_o) = (wi.y, wo.y);
    let (cos_i, cos_o) = (circ(sin_i), circ(sin_o));
    if exact {
        let k = kappa as f64;
        let c = cos_i as f64 * cos_o as f64 * k;
        let s = sin_i as f64 * sin_o as f64 * k;
        // κ/(2 sinh κ) = κ e^{−κ}/(1 − e^{−2κ})
        let log_norm = k.ln() - k - (-(-2.0 * k).exp()).ln_1p();
        return ((-s + log_i0_exact(c) + log_norm).exp() / std::f64::consts::TAU) as f32;
    }
    let c = cos_i * cos_o * kappa;
    let s = sin_i * sin_o * kappa;
    if kappa > 10.0 {
        // Mitsuba writes ln 2 as 0.6931
        #[allow(clippy::approx_constant)]
        let ln2 = 0.6931;
        (-s + log_i0(c) - kappa + ln2 + (0.5 * kappa).ln()).exp() / TAU
    } else {
        (-s).exp() * i0(c) * kappa / (2.0 * kappa.sinh()) / TAU
    }
}

fn logistic(x: f32, s: f32) -> f32 {
    let x = x.abs();
    let e = (-x / s).exp();
    e / (s * (1.0 + e) * (1.0 + e))
}

fn logistic_cdf(x: f32, s: f32) -> f32 {
    1.0 / (1.0 + (-x / s).exp())
}

fn trimmed_logistic_sample(u: f32, s: f32) -> f32 {
    let k = logistic_cdf(PI, s) - logistic_cdf(-PI, s);
    let x = -s * (1.0 / (u * k + logistic_cdf(-PI, s)) - 1.0).ln();
    x.clamp(-PI, PI)
}

/// γ of a local direction: the angle to the normal within the fibre's cross-section.
fn gamma(w: Vec3) -> f32 {
    let proj = (w.x * w.x + w.z * w.z).max(0.0).sqrt();
    let g = if proj == 0.0 { 0.0 } else { (w.z / proj).clamp(-1.0, 1.0).acos() };
    if w.x < 0.0 {
        g
    } else {
        -g
    }
}

fn azimuthal_angle(w: Vec3) -> f32 {
    w.z.atan2(w.x)
}

fn safe_asin(x: f32) -> f32 {
    x.clamp(-1.0, 1.0).asin()
}

/// What eval, pdf and sample share at one wi.
struct Incidence {
    sin_theta_i: f32,
    cos_theta_i: f32,
    phi_i: f32,
    gamma_i: f32,
    gamma_t: f32,
    /// A_p and their luminance shares.
    a_p: [Vec3; P_MAX + 1],
    a_pdf: [f32; P_MAX + 1],
}

impl Hair {
    pub fn new(absorption: Absorption, eta: f32, longitudinal_roughness: f32, azimuthal_roughness: f32, scale_tilt_deg: f32) -> Hair {
        let mut sin_2k_alpha = [0.0; 3];
        let mut cos_2k_alpha = [0.0; 3];
        sin_2k_alpha[0] = scale_tilt_deg.to_radians().sin();
        cos_2k_alpha[0] = circ(sin_2k_alpha[0]);
        for i in 1..3 {
            sin_2k_alpha[i] = 2.0 * cos_2k_alpha[i - 1] * sin_2k_alpha[i - 1];
            cos_2k_alpha[i] = cos_2k_alpha[i - 1] * cos_2k_alpha[i - 1] - sin_2k_alpha[i - 1] * sin_2k_alpha[i - 1];
        }
        let bn = azimuthal_roughness;
        let s = (PI / 8.0).sqrt() * (0.265 * bn + 1.194 * bn * bn + 5.372 * bn.powi(22));
        let bm = longitudinal_roughness;
        let v0 = (0.726 * bm + 0.812 * bm * bm + 3.7 * bm.powi(20)).powi(2);
        Hair { absorption, eta, v: [v0, 0.25 * v0, 4.0 * v0, 4.0 * v0], s, sin_2k_alpha, cos_2k_alpha, exact_bessel: true }
    }

    fn sigma_a(&self, ctx: &SurfaceContext) -> Vec3 {
        match &self.absorption {
            Absorption::Pigments(s) => *s,
            Absorption::Texture { sigma_a, scale } => *scale * sigma_a.at(ctx),
        }
    }

    /// (sin, cos) of θᵢ tilted by the scales for lobe p (cos made non-negative).
    fn reframe(&self, sin_i: f32, cos_i: f32, p: usize) -> (f32, f32) {
        let (s, c) = match p {
            0 => (sin_i * self.cos_2k_alpha[1] - cos_i * self.sin_2k_alpha[1], cos_i * self.cos_2k_alpha[1] + sin_i * self.sin_2k_alpha[1]),
            1 => (sin_i * self.cos_2k_alpha[0] + cos_i * self.sin_2k_alpha[0], cos_i * self.cos_2k_alpha[0] - sin_i * self.sin_2k_alpha[0]),
            2 => (sin_i * self.cos_2k_alpha[2] + cos_i * self.sin_2k_alpha[2], cos_i * self.cos_2k_alpha[2] - sin_i * self.sin_2k_alpha[2]),
            _ => (sin_i, cos_i),
        };
        (s, c.abs())
    }

    fn incidence(&self, ctx: &SurfaceContext, wi: Vec3) -> Incidence {
        let gamma_i = gamma(wi);
        let h = gamma_i.sin();
        let sin_theta_i = wi.y;
        let cos_theta_i = circ(sin_theta_i);
        let phi_i = azimuthal_angle(wi);
        let sin_theta_t = sin_theta_i / self.eta;
        let cos_theta_t = circ(sin_theta_t);
        let eta_p = (self.eta * self.eta - sin_theta_i * sin_theta_i).max(0.0).sqrt() / cos_theta_i;
        let sin_gamma_t = h / eta_p;
        let cos_gamma_t = circ(sin_gamma_t);
        let gamma_t = safe_asin(sin_gamma_t);
        let transmittance = (-self.sigma_a(ctx) * (2.0 * cos_gamma_t / cos_theta_t)).exp();
        // attenuation
        let cos_gamma_i = circ(h);
        let f = super::fresnel::fresnel_dielectric(cos_theta_i * cos_gamma_i, self.eta).0;
        let mut a_p = [Vec3::ZERO; P_MAX + 1];
        a_p[0] = Vec3::splat(f);
        a_p[1] = (1.0 - f) * (1.0 - f) * transmittance;
        for p in 2..P_MAX {
            a_p[p] = a_p[p - 1] * transmittance * f;
        }
        a_p[P_MAX] = a_p[P_MAX - 1] * f * transmittance / (Vec3::ONE - transmittance * f);
        let lum = a_p.map(|a| a.dot(LUMINANCE));
        let sum: f32 = lum.iter().sum();
        let a_pdf = lum.map(|l| l / sum);
        Incidence { sin_theta_i, cos_theta_i, phi_i, gamma_i, gamma_t, a_p, a_pdf }
    }

    /// N_p(Δφ): the trimmed logistic about lobe p's specular azimuth.
    fn azimuthal(&self, delta_phi: f32, p: usize, gamma_i: f32, gamma_t: f32) -> f32 {
        let pf = p as f32;
        let perfect = 2.0 * pf * gamma_t - 2.0 * gamma_i + pf * PI;
        let mut phi = (delta_phi - perfect) % TAU;
        // Mitsuba's mapping to [−π, π] (two masked steps, in this order)
        if phi < PI {
            phi += TAU;
        }
        if phi > PI {
            phi -= TAU;
        }
        logistic(phi, self.s) / (logistic_cdf(PI, self.s) - logistic_cdf(-PI, self.s))
    }

    /// (Σ_p M_p 2π A_p N_p + M_3 A_3, the same with the luminance shares) at wo.
    fn lobes(&self, inc: &Incidence, wi: Vec3, wo: Vec3) -> (Vec3, f32) {
        let phi_o = azimuthal_angle(wo);
        let delta_phi = phi_o - inc.phi_i;
        let (sin_phi_i, cos_phi_i) = inc.phi_i.sin_cos();
        let (mut value, mut pdf) = (Vec3::ZERO, 0.0f32);
        for p in 0..P_MAX {
            let (s, c) = self.reframe(inc.sin_theta_i, inc.cos_theta_i, p);
            let wi_p = Vec3::new(c * cos_phi_i, s, c * sin_phi_i);
            let m = rough_fiber_pdf(wo, wi_p, 1.0 / self.v[p], self.exact_bessel);
            let n = self.azimuthal(delta_phi, p, inc.gamma_i, inc.gamma_t);
            value += m * TAU * inc.a_p[p] * n;
            pdf += m * TAU * inc.a_pdf[p] * n;
        }
        let m = rough_fiber_pdf(wo, wi, 1.0 / self.v[P_MAX], self.exact_bessel);
        value += m * inc.a_p[P_MAX];
        pdf += m * inc.a_pdf[P_MAX];
        let value = if value.is_finite() { value } else { Vec3::ZERO };
        let pdf = if pdf.is_finite() { pdf } else { 0.0 };
        (value, pdf)
    }

    pub fn eval(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        self.lobes(&self.incidence(ctx, wi), wi, wo).0
    }

    pub fn pdf(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> f32 {
        self.lobes(&self.incidence(ctx, wi), wi, wo).1
    }

    pub fn eval_and_pdf(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> (Vec3, f32) {
        self.lobes(&self.incidence(ctx, wi), wi, wo)
    }

    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        let inc = self.incidence(ctx, wi);
        if !inc.a_pdf.iter().all(|a| a.is_finite()) {
            return None;
        }
        // the lobe, and u1 rescaled for the azimuth
        let mut u0 = u1;
        let mut p = 0usize;
        let mut u_phi = u0 / inc.a_pdf[0];
        for i in 0..P_MAX {
            if inc.a_pdf[i] < u0 {
                u0 -= inc.a_pdf[i];
                p = i + 1;
                u_phi = u0 / inc.a_pdf[i + 1];
            } else {
                break;
            }
        }
        let u_phi = u_phi.clamp(0.0, 1.0);
        let (sin_ip, cos_ip) = self.reframe(inc.sin_theta_i, inc.cos_theta_i, p);
        // longitudinal
        let v = self.v[p];
        let cos_theta = (1.0 + v * (u2.x + (1.0 - u2.x) * (-2.0 / v).exp()).ln()).clamp(-1.0, 1.0);
        let sin_theta = circ(cos_theta);
        let cos_phi = (TAU * u2.y).cos();
        let sin_theta_o = -cos_theta * sin_ip + sin_theta * cos_phi * cos_ip;
        let cos_theta_o = circ(sin_theta_o);
        // azimuthal
        let delta_phi = if p < P_MAX {
            let pf = p as f32;
            2.0 * pf * inc.gamma_t - 2.0 * inc.gamma_i + pf * PI + trimmed_logistic_sample(u_phi, self.s)
        } else {
            TAU * u_phi
        };
        let phi_o = inc.phi_i + delta_phi;
        let (sin_phi_o, cos_phi_o) = phi_o.sin_cos();
        let wo = Vec3::new(cos_theta_o * cos_phi_o, sin_theta_o, cos_theta_o * sin_phi_o).normalize();
        let (value, pdf) = self.lobes(&inc, wi, wo);
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BsdfSample { wo, pdf, weight: value / pdf, delta: false, eta: 1.0 })
    }
}

impl Bsdf for Hair {
    #[inline]
    fn is_smooth(&self) -> bool {
        true
    }
    #[inline]
    fn eval(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3 {
        Hair::eval(self, &mc.surface, wi, wo)
    }
    #[inline]
    fn pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32 {
        Hair::pdf(self, &mc.surface, wi, wo)
    }
    #[inline]
    fn sample(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        Hair::sample(self, &mc.surface, wi, u1, u2)
    }
    #[inline]
    fn eval_and_pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> (Vec3, Option<f32>) {
        let (f, pdf) = Hair::eval_and_pdf(self, &mc.surface, wi, wo);
        (f, Some(pdf))
    }
}

/// The `hair` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Hair>> {
    let bm = props.float("longitudinal_roughness", 0.3)?;
    let bn = props.float("azimuthal_roughness", 0.3)?;
    let alpha = props.float("scale_tilt", 2.0)?;
    let ext_ior = ior(props, "ext_ior", "air")?;
    let int_ior = ior(props, "int_ior", "amber")?;
    let has_pigment = props.has("eumelanin") || props.has("pheomelanin");
    let eumelanin = props.float("eumelanin", 1.3)?;
    let pheomelanin = props.float("pheomelanin", 0.2)?;
    let sigma_a = if props.has("sigma_a") { Some(props.spectrum(cx, "sigma_a", SpectrumParam::uniform(0.0))?) } else { None };
    let scale = props.float("scale", 1.0)?;
    let range = |name: &str, v: f32| {
        if (0.0..=1.0).contains(&v) {
            Ok(())
        } else {
            Err(props.get(name).map_or_else(|| props.err("?"), |p| p.loc.err(format!("{name} of <bsdf type=\"hair\"> must lie in [0, 1], got {v}"))))
        }
    };
    range("longitudinal_roughness", bm)?;
    range("azimuthal_roughness", bn)?;
    if int_ior == ext_ior {
        return Err(props.err(format!("<bsdf type=\"hair\">: the interior and exterior indices of refraction must differ (both {int_ior})")));
    }
    if sigma_a.is_some() && has_pigment {
        return Err(props.err("<bsdf type=\"hair\">: give either the pigments (eumelanin, pheomelanin) or the absorption sigma_a, not both"));
    }
    for (name, v) in [("scale_tilt", alpha), ("eumelanin", eumelanin), ("pheomelanin", pheomelanin), ("scale", scale)] {
        if !v.is_finite() {
            return Err(props.get(name).map_or_else(|| props.err("?"), |p| p.loc.err(format!("{name} of <bsdf type=\"hair\"> must be finite, got {v}"))));
        }
    }
    let eta = int_ior / ext_ior;
    let cx = &*cx;
    Ok((|| {
        let absorption = match &sigma_a {
            Some(s) => Absorption::Texture { sigma_a: color(cx, s, SpectrumRole::Unbounded, "sigma_a", true)?, scale },
            None => Absorption::Pigments(eumelanin * EUMELANIN_SIGMA_A + pheomelanin * PHEOMELANIN_SIGMA_A),
        };
        Ok(Hair::new(absorption, eta, bm, bn, alpha))
    })())
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;

    use glam::{DVec2, DVec3};

    use super::*;
    use crate::mc::chi2::{sidak_alpha, test_sphere_sampler};
    use crate::mc::estimate::Estimate;
    use crate::mc::rng::Pcg32;

    fn ctx() -> SurfaceContext<'static> {
        SurfaceContext::new(Vec2::ZERO, &[])
    }

    fn pigments(e: f32, p: f32) -> Absorption {
        Absorption::Pigments(e * EUMELANIN_SIGMA_A + p * PHEOMELANIN_SIGMA_A)
    }

    /// A unit direction from local (x, y, z).
    fn d(x: f32, y: f32, z: f32) -> Vec3 {
        Vec3::new(x, y, z).normalize()
    }

    /// Chi-square cases: (β_m, β_n, α, σ_a or pigments, wi).
    fn chi2_cases() -> Vec<(Hair, Vec3)> {
        let default = Hair::new(pigments(1.3, 0.2), 1.55, 0.3, 0.3, 2.0);
        let blonde = Hair::new(pigments(0.05, 0.1), 1.55, 0.3, 0.3, 2.0);
        let clear = Hair::new(Absorption::Pigments(Vec3::ZERO), 1.55, 0.5, 0.6, 3.0);
        let rough = Hair::new(pigments(0.3, 0.3), 1.6, 0.8, 0.9, 2.0);
        let smooth = Hair::new(pigments(0.2, 0.1), 1.55, 0.15, 0.2, 2.0);
        vec![
            (default, d(0.3, 0.2, 0.9)),
            (blonde, d(-0.6, -0.4, 0.5)),
            (blonde, d(0.0, 0.7, 0.2)),
            (clear, d(0.9, 0.1, 0.3)),
            (clear, d(-0.2, -0.8, 0.5)),
            (rough, d(0.5, 0.5, 0.5)),
            (smooth, d(0.1, 0.3, 0.95)),
        ]
    }

    #[test]
    fn hair_chi2_sampler_matches_pdf() {
        // chart z = the fibre tangent (local y), so θ bins are longitudinal angles
        let rot = |w: DVec3| DVec3::new(w.z, w.x, w.y);
        let unrot = |v: DVec3| DVec3::new(v.y, v.z, v.x);
        let cases = chi2_cases();
        let level = sidak_alpha(0.01, cases.len());
        for (k, (hair, wi)) in cases.iter().enumerate() {
            let rng = RefCell::new(Pcg32::new(40 + k as u64, 3));
            let r = test_sphere_sampler(
                |u: DVec2| {
                    let u1 = rng.borrow_mut().next_f32();
                    match hair.sample(&ctx(), *wi, u1, u.as_vec2()) {
                        Some(s) => rot(s.wo.as_dvec3()),
                        None => DVec3::ZERO,
                    }
                },
                |v: DVec3| hair.pdf(&ctx(), *wi, unrot(v).as_vec3()) as f64,
                (64, 128),
                400_000,
                7 + k as u64,
            );
            eprintln!("hair chi-square case {k} wi={wi}: {r}");
            assert!(r.passes(level), "case {k} wi={wi}: {r}");
        }
    }

    #[test]
    fn hair_sample_weight_is_eval_over_pdf() {
        let mut rng = Pcg32::new(5, 9);
        for (hair, wi) in chi2_cases() {
            for _ in 0..2000 {
                let Some(s) = hair.sample(&ctx(), wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())) else { continue };
                let (f, pdf) = hair.eval_and_pdf(&ctx(), wi, s.wo);
                assert!((s.pdf - pdf).abs() <= 1e-4 * pdf.max(1e-3), "{} vs {pdf}", s.pdf);
                assert!((s.weight - f / pdf).abs().max_element() <= 1e-3 * (f / pdf).max_element().max(1e-3));
                assert!((s.wo.length() - 1.0).abs() < 1e-5 && !s.delta && s.eta == 1.0);
            }
        }
    }

    /// ∫ eval dωo by uniform sphere sampling, with its standard error.
    fn albedo(hair: &Hair, wi: Vec3, n: usize, seed: u64) -> [Estimate; 3] {
        let mut rng = Pcg32::new(seed, 1);
        let mut e = [Estimate::new(), Estimate::new(), Estimate::new()];
        for _ in 0..n {
            let z = 1.0 - 2.0 * rng.next_f64();
            let phi = std::f64::consts::TAU * rng.next_f64();
            let r = (1.0 - z * z).max(0.0).sqrt();
            let wo = DVec3::new(r * phi.cos(), r * phi.sin(), z).as_vec3();
            let f = hair.eval(&ctx(), wi, wo) * (4.0 * PI);
            for c in 0..3 {
                e[c].add(f[c] as f64);
            }
        }
        e
    }

    #[test]
    fn hair_white_furnace_conserves_energy_without_absorption() {
        // σ_a = 0: Σ A_p = 1 and each lobe integrates to 1 → ∫ eval dω = 1 for every wi
        for (bm, bn, wi) in [(0.3, 0.3, d(0.3, 0.2, 0.9)), (0.5, 0.3, d(0.3, 0.2, 0.9)), (0.2, 0.8, d(-0.6, -0.5, 0.4)), (1.0, 0.1, d(0.1, 0.9, 0.3))] {
            let hair = Hair::new(Absorption::Pigments(Vec3::ZERO), 1.55, bm, bn, 2.0);
            // σ_a = 0: the three channels are the same number
            let e = &albedo(&hair, wi, 1_200_000, 11)[0];
            let (m, se) = (e.mean(), e.std_error());
            eprintln!("hair furnace β_m={bm} β_n={bn}: {m:.5} ± {se:.5}");
            assert!((m - 1.0).abs() < 4.5 * se, "β_m={bm} β_n={bn} wi={wi}: {m} ± {se}");
        }
        // with absorption the albedo is below 1, blue darkest (σ_a grows towards blue)
        let hair = Hair::new(pigments(1.3, 0.2), 1.55, 0.5, 0.3, 2.0);
        let e = albedo(&hair, d(0.3, 0.2, 0.9), 100_000, 12);
        assert!(e[0].mean() < 0.9 && e[2].mean() < e[1].mean() && e[1].mean() < e[0].mean());
    }

    /// Values from Mitsuba 3.9.1 (scalar_rgb), `scripts/hair_reference_values.py`: `eval_pdf`
    /// at si.wi = wi, wo (local). With Mitsuba's I₀ approximations the values agree to f32
    /// rounding; with the exact I₀ (what renders) to within Mitsuba's approximation error
    /// (< 1%).
    #[test]
    fn hair_eval_and_pdf_match_mitsuba() {
        let mut worst = 0.0f32;
        for (k, (hair, wi, wo, f_ref, pdf_ref)) in mitsuba_cases().into_iter().enumerate() {
            let (wi, wo) = (Vec3::from(wi), Vec3::from(wo));
            let f_ref = Vec3::from(f_ref);
            let approx = Hair { exact_bessel: false, ..hair };
            let (f, pdf) = approx.eval_and_pdf(&ctx(), wi, wo);
            let tol = 2e-4 * f_ref.max_element().max(1e-5);
            assert!((f - f_ref).abs().max_element() <= tol, "case {k}: eval {f} vs Mitsuba {f_ref}");
            assert!((pdf - pdf_ref).abs() <= 2e-4 * pdf_ref.max(1e-5), "case {k}: pdf {pdf} vs Mitsuba {pdf_ref}");
            let (f, pdf) = hair.eval_and_pdf(&ctx(), wi, wo);
            let rel = ((f - f_ref).abs().max_element() / f_ref.max_element().max(1e-5)).max((pdf - pdf_ref).abs() / pdf_ref.max(1e-5));
            assert!(rel < 1e-2, "case {k}: exact I₀ gives eval {f} pdf {pdf}, Mitsuba {f_ref} {pdf_ref}");
            worst = worst.max(rel);
        }
        eprintln!("hair vs Mitsuba 3.9.1: exact-I₀ values within {worst:.2e} (relative)");
    }

    include!("hair_mitsuba_values.rs");
}
