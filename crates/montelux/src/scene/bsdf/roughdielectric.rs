//! Rough dielectric interface (Mitsuba 3's `roughdielectric`): Walter et al. 2007's
//! microfacet model of reflection and refraction, with η = int_ior / ext_ior and the
//! normal pointing outside (wi.z < 0: the ray arrives from inside).
//!
//! Let η' = η if wi.z > 0 else 1/η (the index across the interface relative to wi's side).
//! The half vector is m = ±normalise(wi + wo) for reflection (wi.z·wo.z > 0) and
//! m = ±normalise(wi + η' wo) for refraction, oriented to m.z > 0. With F = F(wi·m, η),
//! D the microfacet distribution and G = G₁(wi, m) G₁(wo, m), `eval` (= f·|cos θo|) is
//!   reflection:  F D G / (4 |cos θi|)
//!   refraction:  (1/η')² · |(1 − F) D G η'² (wi·m)(wo·m) / (cos θi (wi·m + η' wo·m)²)|
//! where the (1/η')² is the radiance compression across the interface (Mitsuba's
//! `TransportMode::Radiance`; it cancels η'² here).
//!
//! Sampling: m from the microfacet sampler for wi mirrored to the upper side (visible
//! normals D_wi, or D(m) cos θ_m with α scaled by 1.2 − 0.2 √|cos θi|, Walter's trick,
//! when `sample_visible` is off), then reflection about m with probability F, refraction
//! through m with 1 − F. The densities convert by the half-vector Jacobians
//!   |∂m/∂wo| = 1/(4 |wo·m|) (reflection),  η'² |wo·m| / (wi·m + η' wo·m)² (refraction),
//! so the weights are G₁(wo, m) (visible normals) or G |wi·m| / (|cos θi| cos θ_m),
//! times the colour, times (1/η')² on refraction. The latter is Mitsuba's choice, kept for
//! identical renders: it is the weight for m drawn from D itself, while m comes from the
//! widened D_s, so it is eval/pdf · D_s(m)/D(m) (biased at grazing incidence; the default,
//! visible normals, is exact). `pdf` is zero where micro and macro surface disagree on
//! the side ((v·m)·v_z ≤ 0 for wi or wo), exactly where `sample`'s weight vanishes; such
//! samples are returned as `None`.
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `int_ior` | float or string | `bk7` (1.5046) | interior IOR: a number or a name (ior.rs) |
//! | `ext_ior` | float or string | `air` (1.000277) | exterior IOR |
//! | `specular_reflectance` | spectrum or texture | 1 | a factor on the reflected part (not physical) |
//! | `specular_transmittance` | spectrum or texture | 1 | a factor on the transmitted part (not physical) |
//! | `distribution`, `alpha`, `alpha_u`, `alpha_v`, `sample_visible` | | beckmann, 0.1 | roughness (microfacet.rs) |

use glam::{Vec2, Vec3};

use super::fresnel::{fresnel_dielectric, reflect_about, refract_about};
use super::ior::ior;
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
pub struct RoughDielectric {
    /// Relative index of refraction int_ior / ext_ior (≠ 1).
    pub eta: f32,
    pub specular_reflectance: Color,
    pub specular_transmittance: Color,
    pub kind: MicrofacetType,
    pub alpha_u: Scalar,
    pub alpha_v: Scalar,
    pub sample_visible: bool,
}

/// wi mirrored to the upper hemisphere (Mitsuba's `mulsign(wi, cos θi)`).
#[inline]
fn upper(wi: Vec3) -> Vec3 {
    if wi.z.is_sign_negative() {
        -wi
    } else {
        wi
    }
}

impl RoughDielectric {
    /// Glossy lobes: light sampling helps.
    pub fn is_smooth(&self) -> bool {
        true
    }

    /// The microfacet distribution at this surface point.
    #[inline]
    fn distribution(&self, ctx: &SurfaceContext) -> Microfacet {
        Microfacet::new(self.kind, self.alpha_u.at(ctx), self.alpha_v.at(ctx), self.sample_visible)
    }

    /// The distribution m is drawn from: Walter's widened one without visible normals.
    #[inline]
    fn sampling_distribution(&self, d: Microfacet, cos_theta_i: f32) -> Microfacet {
        if d.sample_visible {
            d
        } else {
            let s = 1.2 - 0.2 * cos_theta_i.abs().sqrt();
            Microfacet { alpha_u: d.alpha_u * s, alpha_v: d.alpha_v * s, ..d }
        }
    }

    /// (is reflection, η', half vector with m.z ≥ 0) of the pair; `None` if degenerate.
    #[inline]
    fn half_vector(&self, wi: Vec3, wo: Vec3) -> Option<(bool, f32, Vec3)> {
        let reflect = wi.z * wo.z > 0.0;
        let eta = if wi.z > 0.0 { self.eta } else { 1.0 / self.eta };
        let m = (wi + wo * if reflect { 1.0 } else { eta }).normalize();
        let m = if m.z.is_sign_negative() { -m } else { m };
        m.is_finite().then_some((reflect, eta, m))
    }

    /// f(wi, wo)·|cos θo|.
    #[inline]
    pub fn eval(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        let cos_theta_i = wi.z;
        if cos_theta_i == 0.0 {
            return Vec3::ZERO;
        }
        let Some((reflect, eta, m)) = self.half_vector(wi, wo) else {
            return Vec3::ZERO;
        };
        let d = self.distribution(ctx);
        let dd = d.d(m);
        let g = d.g(wi, wo, m);
        if dd == 0.0 || g == 0.0 {
            return Vec3::ZERO;
        }
        let (wi_m, wo_m) = (wi.dot(m), wo.dot(m));
        let f = fresnel_dielectric(wi_m, self.eta).0;
        if reflect {
            self.specular_reflectance.at(ctx) * (f * dd * g / (4.0 * cos_theta_i.abs()))
        } else {
            let inv_eta = 1.0 / eta;
            let scale = inv_eta * inv_eta;
            let denom = wi_m + eta * wo_m;
            let value = (scale * (1.0 - f) * dd * g * eta * eta * wi_m * wo_m / (cos_theta_i * denom * denom)).abs();
            self.specular_transmittance.at(ctx) * value
        }
    }

    /// Solid-angle density of `sample`'s wo.
    #[inline]
    pub fn pdf(&self, ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> f32 {
        let cos_theta_i = wi.z;
        if cos_theta_i == 0.0 {
            return 0.0;
        }
        let Some((reflect, eta, m)) = self.half_vector(wi, wo) else {
            return 0.0;
        };
        let (wi_m, wo_m) = (wi.dot(m), wo.dot(m));
        // micro and macro surface must agree on the side (as G₁ demands in eval/sample)
        if !(wi_m * cos_theta_i > 0.0 && wo_m * wo.z > 0.0) {
            return 0.0;
        }
        let dwh_dwo = if reflect {
            1.0 / (4.0 * wo_m)
        } else {
            let denom = wi_m + eta * wo_m;
            eta * eta * wo_m / (denom * denom)
        };
        let sd = self.sampling_distribution(self.distribution(ctx), cos_theta_i);
        let f = fresnel_dielectric(wi_m, self.eta).0;
        let p = sd.pdf(upper(wi), m) * if reflect { f } else { 1.0 - f } * dwh_dwo.abs();
        if p.is_finite() {
            p
        } else {
            0.0
        }
    }

    /// A micro-normal from `u2`, then reflection if `u1 ≤ F(wi·m)`, else refraction.
    #[inline]
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        let cos_theta_i = wi.z;
        if cos_theta_i == 0.0 {
            return None;
        }
        let d = self.distribution(ctx);
        let (m, pdf_m) = self.sampling_distribution(d, cos_theta_i).sample(upper(wi), u2);
        if pdf_m.is_nan() || pdf_m <= 0.0 {
            return None;
        }
        let wi_m = wi.dot(m);
        let (f, cos_theta_t, eta_it, eta_ti) = fresnel_dielectric(wi_m, self.eta);
        let (wo, mut pdf, colour, eta, dwh_dwo) = if u1 <= f {
            let wo = reflect_about(wi, m);
            let c = self.specular_reflectance.at(ctx);
            (wo, pdf_m * f, c, 1.0, 1.0 / (4.0 * wo.dot(m)))
        } else {
            let wo = refract_about(wi, m, cos_theta_t, eta_ti);
            let c = self.specular_transmittance.at(ctx) * (eta_ti * eta_ti);
            let wo_m = wo.dot(m);
            let denom = wi_m + eta_it * wo_m;
            (wo, pdf_m * (1.0 - f), c, eta_it, eta_it * eta_it * wo_m / (denom * denom))
        };
        // shadowing-masking over the sampling density's share of it
        let shadow = if d.sample_visible { d.smith_g1(wo, m) } else { d.g(wi, wo, m) * wi_m / (cos_theta_i * m.z) };
        pdf *= dwh_dwo.abs();
        if !(shadow > 0.0 && shadow.is_finite() && pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BsdfSample { wo, pdf, weight: colour * shadow, delta: false, eta })
    }
}

surface_bsdf!(RoughDielectric);

/// The `roughdielectric` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<RoughDielectric>> {
    let int_ior = ior(props, "int_ior", "bk7")?;
    let ext_ior = ior(props, "ext_ior", "air")?;
    let specular_reflectance = props.spectrum(cx, "specular_reflectance", SpectrumParam::uniform(1.0))?;
    let specular_transmittance = props.spectrum(cx, "specular_transmittance", SpectrumParam::uniform(1.0))?;
    let roughness = RoughnessParams::from_properties(props, cx, true)?;
    let cx = &*cx;
    Ok((|| {
        let specular_reflectance = color(cx, &specular_reflectance, SpectrumRole::Reflectance, "specular_reflectance", true)?;
        let specular_transmittance = color(cx, &specular_transmittance, SpectrumRole::Reflectance, "specular_transmittance", true)?;
        let (kind, alpha_u, alpha_v, sample_visible) = roughness.build(cx)?;
        Ok(RoughDielectric { eta: int_ior / ext_ior, specular_reflectance, specular_transmittance, kind, alpha_u, alpha_v, sample_visible })
    })())
}

#[cfg(test)]
pub(crate) mod tests {
    use std::cell::RefCell;
    use std::collections::HashMap;

    use glam::{DVec2, DVec3};

    use super::*;
    use crate::mc::chi2::{sidak_alpha, test_sphere_sampler, Chi2Result};
    use crate::mc::rng::Pcg32;

    const KINDS: [MicrofacetType; 2] = [MicrofacetType::Beckmann, MicrofacetType::Ggx];
    const ALPHAS: [f32; 3] = [0.05, 0.2, 0.6];
    /// Incidence from outside and, mirrored below the surface, from inside.
    const THETAS_DEG: [f32; 8] = [0.0, 30.0, 60.0, 85.0, 180.0, 150.0, 120.0, 95.0];
    /// kinds × visible × α × θi.
    const CHI2_TESTS: usize = 2 * 2 * 3 * 8;

    fn ctx() -> SurfaceContext<'static> {
        SurfaceContext::new(Vec2::ZERO, &[])
    }

    fn rough(kind: MicrofacetType, alpha: f32, sample_visible: bool) -> RoughDielectric {
        RoughDielectric {
            eta: 1.5,
            specular_reflectance: Color::Constant(Vec3::ONE),
            specular_transmittance: Color::Constant(Vec3::ONE),
            kind,
            alpha_u: Scalar::Constant(alpha),
            alpha_v: Scalar::Constant(alpha),
            sample_visible,
        }
    }

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    /// Smith's exact Beckmann G₁ at a = 1/(α tan θ): 1/(1 + Λ), Λ = (erf a − 1)/2 +
    /// e^(−a²)/(2a√π).
    fn beckmann_g1_exact(alpha: f64, v: DVec3) -> f64 {
        let tan = (1.0 - v.z * v.z).max(0.0).sqrt() / v.z.abs();
        if tan == 0.0 {
            return 1.0;
        }
        let a = 1.0 / (alpha * tan);
        let lambda = 0.5 * (statrs::function::erf::erf(a) - 1.0) + (-a * a).exp() / (2.0 * a * std::f64::consts::PI.sqrt());
        1.0 / (1.0 + lambda)
    }

    /// ∫∫ f over a rectangle where f has a support edge inside: split in four while the 3×3
    /// probe lattice (corners and edge midpoints inset by 10⁻³ of the piece, so that a
    /// support edge lying on the cell's own edge, like the horizon, is not one, and the
    /// centre) is partly zero, down to 1/256 of the cell; fully supported pieces get
    /// Gauss–Legendre (2×4 nodes a side, as the harness, for the two coarsest levels; 4
    /// after), the finest mixed ones the probe mean.
    pub(crate) fn adaptive_integral(f: &impl Fn(f64, f64) -> f64, (z0, z1): (f64, f64), (p0, p1): (f64, f64), depth: u32) -> f64 {
        const GL_X: [f64; 4] = [-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526];
        const GL_W: [f64; 4] = [0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538];
        let gl = |(z0, z1): (f64, f64), (p0, p1): (f64, f64)| {
            let (zm, pm) = (0.5 * (z0 + z1), 0.5 * (p0 + p1));
            let mut sum = 0.0;
            for (x, wx) in GL_X.iter().zip(GL_W) {
                for (y, wy) in GL_X.iter().zip(GL_W) {
                    sum += wx * wy * f(zm + 0.5 * (z1 - z0) * x, pm + 0.5 * (p1 - p0) * y);
                }
            }
            sum * 0.25 * (z1 - z0) * (p1 - p0)
        };
        let (zm, pm) = (0.5 * (z0 + z1), 0.5 * (p0 + p1));
        let inset = |a: f64, b: f64| [a + 1e-3 * (b - a), 0.5 * (a + b), b - 1e-3 * (b - a)];
        let lattice = inset(z0, z1).map(|z| inset(p0, p1).map(|p| f(z, p)));
        let nonzero = lattice.iter().flatten().filter(|v| **v > 0.0).count();
        if nonzero == 0 && depth > 0 {
            0.0
        } else if nonzero == 9 && depth > 0 {
            if depth <= 1 {
                gl((z0, zm), (p0, pm)) + gl((zm, z1), (p0, pm)) + gl((z0, zm), (pm, p1)) + gl((zm, z1), (pm, p1))
            } else {
                gl((z0, z1), (p0, p1))
            }
        } else if depth >= 8 {
            lattice.iter().flatten().sum::<f64>() / 9.0 * (z1 - z0) * (p1 - p0)
        } else {
            adaptive_integral(f, (z0, zm), (p0, pm), depth + 1)
                + adaptive_integral(f, (zm, z1), (p0, pm), depth + 1)
                + adaptive_integral(f, (z0, zm), (pm, p1), depth + 1)
                + adaptive_integral(f, (zm, z1), (pm, p1), depth + 1)
        }
    }

    /// Chi-square of the full sampler (both lobes) against `pdf` over the whole sphere.
    ///
    /// * wi is in the xz-plane, and the sphere is rotated by R(x, y, z) = (x, z, −y) (solid
    ///   angle is preserved) so that the plane of incidence, which holds both lobes' peaks,
    ///   becomes the chart's equator, where the (cos θ, φ) cells are finest and nearly
    ///   square; the horizon z = 0 becomes the cell edges φ = 0, π. u1 comes from a second
    ///   generator. Samples the BSDF rejects (`None`) go to the overflow cell, whose expected
    ///   count is N(1 − ∫pdf).
    /// * The pdf jumps inside some cells (GGX's D stays finite up to m.z = 0, where it is cut
    ///   off; the masking cut-offs), and a cell whose quadrature nodes all miss a thin sliver
    ///   of support would fail outright. So each cell is first probed (a 5×5 lattice and 9
    ///   points along each edge, inset by 10⁻³ of the cell); where the probes are partly zero the cell's nodes all
    ///   return the cell's mean density from an adaptive quadrature that refines along the
    ///   support's edge, which the harness then integrates exactly.
    /// * Beckmann with visible normals: the sampler draws exact visible normals,
    ///   D G₁ |wi·m| / cos θi with Smith's erf-form G₁(wi), but the pdf (Mitsuba's) uses the
    ///   rational G₁ fit, a constant factor ≤ 0.35 % off for a given wi; the test divides it
    ///   out so that the overflow cell's expected count is right.
    fn chi2_case(b: &RoughDielectric, wi: Vec3, res: (usize, usize), n: usize, seed: u64) -> Chi2Result {
        let rot = |w: DVec3| DVec3::new(w.x, w.z, -w.y);
        let unrot = |v: DVec3| DVec3::new(v.x, -v.z, v.y);
        let rng = RefCell::new(Pcg32::new(seed, 77));
        let d = b.distribution(&ctx());
        let norm = if d.kind == MicrofacetType::Beckmann && d.sample_visible {
            let v = upper(wi);
            beckmann_g1_exact(d.alpha_u as f64, v.as_dvec3()) / d.smith_g1(v, Vec3::Z) as f64
        } else {
            1.0
        };
        let pdf = |z: f64, phi: f64| {
            let r = (1.0 - z * z).max(0.0).sqrt();
            let v = DVec3::new(r * phi.cos(), r * phi.sin(), z);
            b.pdf(&ctx(), wi, unrot(v).as_vec3()) as f64 * norm
        };
        let tau = std::f64::consts::TAU;
        let (dz, dphi) = (2.0 / res.0 as f64, tau / res.1 as f64);
        let cells: RefCell<HashMap<(usize, usize), Option<f64>>> = RefCell::new(HashMap::new());
        let cell_value = |i: usize, j: usize| -> Option<f64> {
            let (z0, phi0) = (-1.0 + i as f64 * dz, j as f64 * dphi);
            let mut probes = (0..25).map(|k| (((k % 5) as f64 + 0.5) / 5.0, ((k / 5) as f64 + 0.5) / 5.0)).collect::<Vec<_>>();
            for k in 0..=8 {
                let t = (1e-3 + k as f64 / 8.0).min(1.0 - 1e-3);
                probes.extend([(t, 1e-3), (t, 1.0 - 1e-3), (1e-3, t), (1.0 - 1e-3, t)]);
            }
            let values = probes.iter().map(|&(a, c)| pdf(z0 + a * dz, phi0 + c * dphi));
            let nonzero = values.filter(|p| *p > 0.0).count();
            (nonzero > 0 && nonzero < probes.len()).then(|| adaptive_integral(&pdf, (z0, z0 + dz), (phi0, phi0 + dphi), 0) / (dz * dphi))
        };
        test_sphere_sampler(
            |u: DVec2| {
                let u1 = rng.borrow_mut().next_f32();
                match b.sample(&ctx(), wi, u1, u.as_vec2()) {
                    Some(s) => rot(s.wo.as_dvec3().normalize()),
                    None => DVec3::ZERO,
                }
            },
            |v: DVec3| {
                let mut phi = v.y.atan2(v.x);
                if phi < 0.0 {
                    phi += tau;
                }
                let i = (((v.z + 1.0) / dz) as usize).min(res.0 - 1);
                let j = ((phi / dphi) as usize).min(res.1 - 1);
                let cached = *cells.borrow_mut().entry((i, j)).or_insert_with(|| cell_value(i, j));
                cached.unwrap_or_else(|| pdf(v.z, phi))
            },
            res,
            n,
            seed,
        )
    }

    /// Chart resolution and sample count for a roughness: cells of ~0.8 α (the narrowest
    /// lobe, refraction into glass, is ~α/4 wide, so each sub-cell quadrature node spacing
    /// stays below it).
    fn chi2_plan(alpha: f32) -> ((usize, usize), usize) {
        match alpha {
            a if a <= 0.05 => ((48, 144), 250_000),
            a if a <= 0.2 => ((24, 72), 200_000),
            _ => ((16, 48), 150_000),
        }
    }

    /// One block of the chi-square grid: a kind, visible or all normals, an α, and the four
    /// incidence angles from outside or from inside; each test is held to the Šidák level of
    /// the whole grid (`CHI2_TESTS`), and its smallest p-value is printed.
    fn chi2_block(kind: MicrofacetType, visible: bool, alpha: f32, inside: bool) {
        let level = sidak_alpha(0.01, CHI2_TESTS);
        let b = rough(kind, alpha, visible);
        let (res, n) = chi2_plan(alpha);
        let mut min_p = (f64::INFINITY, 0.0);
        for (it, &theta) in THETAS_DEG.iter().enumerate().skip(if inside { 4 } else { 0 }).take(4) {
            let wi = dir(theta, 0.0);
            let seed = 1000 * (kind as u64) + 100 * visible as u64 + (1000.0 * alpha) as u64 * 10 + it as u64;
            let r = chi2_case(&b, wi, res, n, seed);
            assert!(r.passes(level), "{kind:?} visible={visible} α={alpha} θi={theta}: {r}");
            if r.p_value < min_p.0 {
                min_p = (r.p_value, theta);
            }
        }
        eprintln!(
            "roughdielectric chi-square {kind:?} visible={visible} α={alpha} inside={inside}: min p = {:.4} at θi={} (level {level:.2e})",
            min_p.0, min_p.1
        );
    }

    macro_rules! chi2_tests {
        ($($name:ident: $kind:expr, $visible:expr, $alpha:expr, $inside:expr;)*) => {
            $(
                #[test]
                fn $name() {
                    chi2_block($kind, $visible, $alpha, $inside);
                }
            )*
        };
    }

    chi2_tests! {
        render_bsdf_roughdielectric_chi2_beckmann_vis_a005_out: MicrofacetType::Beckmann, true, 0.05, false;
        render_bsdf_roughdielectric_chi2_beckmann_vis_a005_in: MicrofacetType::Beckmann, true, 0.05, true;
        render_bsdf_roughdielectric_chi2_beckmann_vis_a02_out: MicrofacetType::Beckmann, true, 0.2, false;
        render_bsdf_roughdielectric_chi2_beckmann_vis_a02_in: MicrofacetType::Beckmann, true, 0.2, true;
        render_bsdf_roughdielectric_chi2_beckmann_vis_a06_out: MicrofacetType::Beckmann, true, 0.6, false;
        render_bsdf_roughdielectric_chi2_beckmann_vis_a06_in: MicrofacetType::Beckmann, true, 0.6, true;
        render_bsdf_roughdielectric_chi2_beckmann_all_a005_out: MicrofacetType::Beckmann, false, 0.05, false;
        render_bsdf_roughdielectric_chi2_beckmann_all_a005_in: MicrofacetType::Beckmann, false, 0.05, true;
        render_bsdf_roughdielectric_chi2_beckmann_all_a02_out: MicrofacetType::Beckmann, false, 0.2, false;
        render_bsdf_roughdielectric_chi2_beckmann_all_a02_in: MicrofacetType::Beckmann, false, 0.2, true;
        render_bsdf_roughdielectric_chi2_beckmann_all_a06_out: MicrofacetType::Beckmann, false, 0.6, false;
        render_bsdf_roughdielectric_chi2_beckmann_all_a06_in: MicrofacetType::Beckmann, false, 0.6, true;
        render_bsdf_roughdielectric_chi2_ggx_vis_a005_out: MicrofacetType::Ggx, true, 0.05, false;
        render_bsdf_roughdielectric_chi2_ggx_vis_a005_in: MicrofacetType::Ggx, true, 0.05, true;
        render_bsdf_roughdielectric_chi2_ggx_vis_a02_out: MicrofacetType::Ggx, true, 0.2, false;
        render_bsdf_roughdielectric_chi2_ggx_vis_a02_in: MicrofacetType::Ggx, true, 0.2, true;
        render_bsdf_roughdielectric_chi2_ggx_vis_a06_out: MicrofacetType::Ggx, true, 0.6, false;
        render_bsdf_roughdielectric_chi2_ggx_vis_a06_in: MicrofacetType::Ggx, true, 0.6, true;
        render_bsdf_roughdielectric_chi2_ggx_all_a005_out: MicrofacetType::Ggx, false, 0.05, false;
        render_bsdf_roughdielectric_chi2_ggx_all_a005_in: MicrofacetType::Ggx, false, 0.05, true;
        render_bsdf_roughdielectric_chi2_ggx_all_a02_out: MicrofacetType::Ggx, false, 0.2, false;
        render_bsdf_roughdielectric_chi2_ggx_all_a02_in: MicrofacetType::Ggx, false, 0.2, true;
        render_bsdf_roughdielectric_chi2_ggx_all_a06_out: MicrofacetType::Ggx, false, 0.6, false;
        render_bsdf_roughdielectric_chi2_ggx_all_a06_in: MicrofacetType::Ggx, false, 0.6, true;
    }

    fn all_configs() -> impl Iterator<Item = RoughDielectric> {
        KINDS.into_iter().flat_map(|k| [true, false].into_iter().flat_map(move |v| ALPHAS.map(|a| rough(k, a, v))))
    }

    /// Mitsuba's weight over eval / pdf: 1 with visible normals; D_s(m)/D(m) otherwise (m
    /// is drawn from the widened D_s, but the weight G |wi·m| / (|cos θi| cos θ_m) is the one
    /// for m drawn from D itself).
    fn mitsuba_weight_factor(b: &RoughDielectric, wi: Vec3, wo: Vec3) -> f32 {
        if b.sample_visible {
            return 1.0;
        }
        let (_, _, m) = b.half_vector(wi, wo).unwrap();
        let d = b.distribution(&ctx());
        b.sampling_distribution(d, wi.z).d(m) / d.d(m)
    }

    /// `sample`'s pdf is `pdf` at the sampled direction, and its weight is eval / pdf (times
    /// D_s/D without visible normals, as Mitsuba's; see `mitsuba_weight_factor`).
    #[test]
    fn render_bsdf_roughdielectric_sample_agrees_with_eval_and_pdf() {
        let mut rng = Pcg32::new(21, 3);
        let mut worst: (f32, f32) = (0.0, 0.0);
        for b in all_configs() {
            for theta in THETAS_DEG {
                let wi = dir(theta, 33.0);
                for _ in 0..500 {
                    let u2 = Vec2::new(rng.next_f32(), rng.next_f32());
                    let Some(s) = b.sample(&ctx(), wi, rng.next_f32(), u2) else { continue };
                    assert!(!s.delta && (s.wo.length() - 1.0).abs() < 1e-5);
                    let refracted = s.wo.z * wi.z < 0.0;
                    let eta_it = if wi.z > 0.0 { b.eta } else { 1.0 / b.eta };
                    assert_eq!(s.eta, if refracted { eta_it } else { 1.0 });
                    let p = b.pdf(&ctx(), wi, s.wo);
                    let e = b.eval(&ctx(), wi, s.wo) * mitsuba_weight_factor(&b, wi, s.wo);
                    let ep = (s.pdf - p).abs() / p.max(1e-6);
                    let ew = ((e / s.pdf - s.weight).abs() / s.weight.max(Vec3::splat(1e-6))).max_element();
                    assert!(ep < 2e-3 && ew < 2e-3, "{b:?} wi {wi}: sample {s:?}, pdf {p}, eval {e}");
                    worst = (worst.0.max(ep), worst.1.max(ew));
                }
            }
        }
        eprintln!("roughdielectric sample vs pdf/eval: max rel. error pdf {:.2e}, weight {:.2e}", worst.0, worst.1);
    }

    /// White furnace: without absorption, the expected value of eval / pdf over `sample`
    /// (with the radiance factor 1/η_it² undone on refraction) is the single-scattering
    /// albedo, ≤ 1. With visible normals that is the sample weight; without, the weight is
    /// Mitsuba's (biased by D_s/D), whose mean is printed in parentheses.
    #[test]
    fn render_bsdf_roughdielectric_white_furnace() {
        let n = 20_000;
        let mut table = String::new();
        for b in all_configs() {
            let alpha = match b.alpha_u {
                Scalar::Constant(a) => a,
                Scalar::Texture(_) => unreachable!(),
            };
            let mut rng = Pcg32::new(8, (alpha * 100.0) as u64);
            let mut row = format!("{:?} visible={} α={alpha}:", b.kind, b.sample_visible);
            for theta in THETAS_DEG {
                let wi = dir(theta, 10.0);
                let (mut sum, mut sum2, mut sum_mi) = (0.0f64, 0.0f64, 0.0f64);
                for _ in 0..n {
                    let u2 = Vec2::new(rng.next_f32(), rng.next_f32());
                    if let Some(s) = b.sample(&ctx(), wi, rng.next_f32(), u2) {
                        let w = (s.weight.x / mitsuba_weight_factor(&b, wi, s.wo) * s.eta * s.eta) as f64;
                        sum += w;
                        sum2 += w * w;
                        sum_mi += (s.weight.x * s.eta * s.eta) as f64;
                    }
                }
                let mean = sum / n as f64;
                let sigma = ((sum2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
                assert!(mean <= 1.0 + 4.0 * sigma + 1e-6, "{row} θi={theta}: furnace {mean} ± {sigma}");
                assert!(mean > 0.5, "{row} θi={theta}: furnace {mean} ± {sigma}");
                row += &format!(" {theta}°: {mean:.4}±{sigma:.4}");
                if !b.sample_visible {
                    row += &format!(" (weights {:.4})", sum_mi / n as f64);
                }
            }
            table += &row;
            table.push('\n');
        }
        eprint!("roughdielectric white furnace (mean weight, η² undone):\n{table}");
    }

    /// Reflection is reciprocal, f(wi, wo) = f(wo, wi); refraction with the radiance
    /// compression obeys f(wo, wi) = η'² f(wi, wo), η' the index ratio across the interface
    /// seen from wi (f = eval / |cos θo|).
    #[test]
    fn render_bsdf_roughdielectric_reciprocity() {
        let mut rng = Pcg32::new(4, 4);
        let mut checked = (0, 0);
        for b in all_configs() {
            for _ in 0..400 {
                let u = |r: &mut Pcg32| Vec3::new(2.0 * r.next_f32() - 1.0, 2.0 * r.next_f32() - 1.0, 2.0 * r.next_f32() - 1.0);
                let (wi, wo) = (u(&mut rng).normalize(), u(&mut rng).normalize());
                if wi.z.abs() < 0.05 || wo.z.abs() < 0.05 {
                    continue;
                }
                let f = b.eval(&ctx(), wi, wo).x / wo.z.abs();
                let g = b.eval(&ctx(), wo, wi).x / wi.z.abs();
                if f.max(g) < 1e-4 {
                    continue;
                }
                let expected = if wi.z * wo.z > 0.0 {
                    checked.0 += 1;
                    f
                } else {
                    checked.1 += 1;
                    let eta = if wi.z > 0.0 { b.eta } else { 1.0 / b.eta };
                    eta * eta * f
                };
                assert!((g - expected).abs() <= 1e-3 * expected.max(g), "{b:?} wi {wi} wo {wo}: f(wo,wi) {g}, expected {expected}");
            }
        }
        assert!(checked.0 > 100 && checked.1 > 100, "{checked:?}");
    }

    #[test]
    fn render_bsdf_roughdielectric_edges_and_textures() {
        let b = rough(MicrofacetType::Ggx, 0.3, true);
        // grazing wi: nothing
        let wi = Vec3::new(1.0, 0.0, 0.0);
        assert_eq!(b.eval(&ctx(), wi, Vec3::Z), Vec3::ZERO);
        assert_eq!(b.pdf(&ctx(), wi, Vec3::Z), 0.0);
        assert!(b.sample(&ctx(), wi, 0.5, Vec2::splat(0.5)).is_none());
        assert!(b.is_smooth());
        // roughness from a texture: the same as the constant
        let textures = [crate::scene::texture::ConstantTexture::shared(Vec3::splat(0.3))];
        let tctx = SurfaceContext::new(Vec2::new(0.2, 0.7), &textures);
        let bt = RoughDielectric { alpha_u: Scalar::Texture(0), alpha_v: Scalar::Texture(0), ..b };
        let (wi, wo) = (dir(40.0, 10.0), dir(160.0, 200.0));
        assert_eq!(bt.eval(&tctx, wi, wo), b.eval(&ctx(), wi, wo));
        assert_eq!(bt.pdf(&tctx, wi, wo), b.pdf(&ctx(), wi, wo));
        assert!(b.eval(&ctx(), wi, wo).x > 0.0);
    }

    /// Mitsuba 3.9.1 scalar_rgb, `mi.load_dict({'type': 'roughdielectric', 'distribution': …,
    /// 'alpha' (or 'alpha_u', 'alpha_v'): …, 'sample_visible': …, 'int_ior': …, 'ext_ior': …,
    /// 'specular_reflectance': [0.9, 0.8, 0.7], 'specular_transmittance': [0.6, 0.5, 0.4]})`
    /// with `si.wi = wi`, `si.sh_frame = mi.Frame3f([0, 0, 1])`, `mi.BSDFContext()`:
    /// `b.eval(ctx, si, wo)`, `b.pdf(ctx, si, wo)` and `b.sample(ctx, si, u1, u2)` (a zero
    /// Mitsuba weight is our `None`).
    #[test]
    fn render_bsdf_roughdielectric_matches_mitsuba() {
        let config = |i: usize| {
            let (kind, au, av, visible, eta) = MITSUBA_CONFIGS[i];
            RoughDielectric {
                eta,
                specular_reflectance: Color::Constant(Vec3::new(0.9, 0.8, 0.7)),
                specular_transmittance: Color::Constant(Vec3::new(0.6, 0.5, 0.4)),
                kind,
                alpha_u: Scalar::Constant(au),
                alpha_v: Scalar::Constant(av),
                sample_visible: visible,
            }
        };
        let rel = |a: f32, b: f32| (a - b).abs() / b.abs().max(1e-3);
        let mut worst: (f32, f32) = (0.0, 0.0);
        for &(i, wi, wo, e, p) in MITSUBA_EVAL {
            let b = config(i);
            let (wi, wo) = (Vec3::from(wi), Vec3::from(wo));
            let (oe, op) = (b.eval(&ctx(), wi, wo), b.pdf(&ctx(), wi, wo));
            let err_e = (0..3).map(|c| rel(oe[c], e[c])).fold(0.0, f32::max);
            let err = err_e.max(rel(op, p));
            assert!(err < 1e-4, "config {i} wi {wi} wo {wo}: eval {oe} pdf {op}, Mitsuba {e:?} {p}");
            worst.0 = worst.0.max(err);
        }
        for &(i, wi, u1, u2, wo, p, w, eta) in MITSUBA_SAMPLE {
            let b = config(i);
            let s = b.sample(&ctx(), Vec3::from(wi), u1, Vec2::from(u2));
            if w == [0.0; 3] {
                assert!(s.is_none(), "config {i} wi {wi:?} u {u1} {u2:?}: {s:?}, Mitsuba rejects");
                continue;
            }
            let s = s.unwrap_or_else(|| panic!("config {i} wi {wi:?} u {u1} {u2:?}: None, Mitsuba {wo:?} {p} {w:?}"));
            let err = (s.wo - Vec3::from(wo)).abs().max_element().max(rel(s.pdf, p)).max((0..3).map(|c| rel(s.weight[c], w[c])).fold(0.0, f32::max));
            assert!(err < 1e-4 && s.eta == eta, "config {i} wi {wi:?} u {u1} {u2:?}: {s:?}, Mitsuba wo {wo:?} pdf {p} weight {w:?} eta {eta}");
            worst.1 = worst.1.max(err);
        }
        eprintln!("roughdielectric vs Mitsuba: max rel. error eval/pdf {:.2e}, sample {:.2e}", worst.0, worst.1);
    }

    /// (kind, α_u, α_v, sample_visible, η = int_ior / ext_ior as Mitsuba stores it).
    const MITSUBA_CONFIGS: [(MicrofacetType, f32, f32, bool, f32); 5] = [
        (MicrofacetType::Ggx, 0.3, 0.3, true, 1.5),
        (MicrofacetType::Beckmann, 0.2, 0.5, true, 1.5),
        (MicrofacetType::Ggx, 0.25, 0.25, false, 1.5),
        (MicrofacetType::Beckmann, 0.15, 0.15, false, 0.7518797),
        (MicrofacetType::Ggx, 0.1, 0.4, true, 1.33),
    ];
    /// (config, wi, wo, eval, pdf).
    #[allow(clippy::type_complexity)]
    const MITSUBA_EVAL: &[(usize, [f32; 3], [f32; 3], [f32; 3], f32)] = &[
        (0, [0.3094264, 0.20628427, 0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.030640915, 0.02723637, 0.023831822], 0.03420548),
        (0, [0.3094264, 0.20628427, 0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.16786619, 0.13988848, 0.11191078], 0.6302819),
        (0, [0.3094264, 0.20628427, 0.92827916], [0.5025189, 0.5025189, 0.70352644], [0.0020178354, 0.0017936316, 0.0015694275], 0.0022923844),
        (0, [0.3094264, 0.20628427, 0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.007580234, 0.0063168616, 0.0050534895], 0.028851015),
        (0, [0.3094264, 0.20628427, 0.92827916], [-0.97475463, 0.054153036, 0.21661215], [0.002322443, 0.0020643938, 0.0018063446], 0.0034600573),
        (0, [0.9299812, -0.11624765, 0.34874293], [-0.40406105, -0.10101526, 0.9091373], [0.013970517, 0.0124182375, 0.0108659575], 0.0155957565),
        (0, [0.9299812, -0.11624765, 0.34874293], [-0.20492621, 0.102463104, -0.97339946], [0.0, 0.0, 0.0], 0.0),
        (0, [0.9299812, -0.11624765, 0.34874293], [0.5025189, 0.5025189, 0.70352644], [0.0013296865, 0.0011819437, 0.0010342007], 0.0015106052),
        (0, [0.9299812, -0.11624765, 0.34874293], [-0.60214144, 0.2007138, -0.7727481], [0.71669334, 0.59724444, 0.47779557], 2.7277956),
        (0, [0.9299812, -0.11624765, 0.34874293], [-0.97475463, 0.054153036, 0.21661215], [0.23756121, 0.21116553, 0.18476982], 0.35392737),
        (0, [0.20628427, -0.3094264, -0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.063014835, 0.05251236, 0.042009886], 0.04689705),
        (0, [0.20628427, -0.3094264, -0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.02783523, 0.024742428, 0.021649623], 0.03096654),
        (0, [0.20628427, -0.3094264, -0.92827916], [0.5025189, 0.5025189, 0.70352644], [0.0009868367, 0.00082236395, 0.00065789116], 0.00074740447),
        (0, [0.20628427, -0.3094264, -0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.018136794, 0.016121594, 0.014106395], 0.020453388),
        (0, [0.20628427, -0.3094264, -0.92827916], [-0.97475463, 0.054153036, 0.21661215], [0.0, 0.0, 0.0], 0.0),
        (0, [0.81373346, 0.34874293, -0.4649906], [-0.40406105, -0.10101526, 0.9091373], [0.0, 0.0, 0.0], 0.0),
        (0, [0.81373346, 0.34874293, -0.4649906], [-0.20492621, 0.102463104, -0.97339946], [0.014566254, 0.012947782, 0.011329308], 0.016204879),
        (0, [0.81373346, 0.34874293, -0.4649906], [0.5025189, 0.5025189, 0.70352644], [0.0, 0.0, 0.0], 0.0),
        (0, [0.81373346, 0.34874293, -0.4649906], [-0.60214144, 0.2007138, -0.7727481], [0.19083768, 0.1696335, 0.1484293], 0.21521318),
        (0, [0.81373346, 0.34874293, -0.4649906], [-0.97475463, 0.054153036, 0.21661215], [0.05669469, 0.047245573, 0.03779646], 0.05631049),
        (1, [0.3094264, 0.20628427, 0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.029181462, 0.025939077, 0.022696692], 0.032423846),
        (1, [0.3094264, 0.20628427, 0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.9007267, 0.7506055, 0.60048443], 3.3777246),
        (1, [0.3094264, 0.20628427, 0.92827916], [0.5025189, 0.5025189, 0.70352644], [6.143369e-05, 5.4607728e-05, 4.778176e-05], 6.825966e-05),
        (1, [0.3094264, 0.20628427, 0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.0, 0.0, 0.0], 0.0),
        (1, [0.3094264, 0.20628427, 0.92827916], [-0.97475463, 0.054153036, 0.21661215], [1.3784914e-05, 1.2253257e-05, 1.0721599e-05], 1.5537098e-05),
        (1, [0.9299812, -0.11624765, 0.34874293], [-0.40406105, -0.10101526, 0.9091373], [0.0017361207, 0.0015432184, 0.0013503161], 0.001929023),
        (1, [0.9299812, -0.11624765, 0.34874293], [-0.20492621, 0.102463104, -0.97339946], [0.0, 0.0, 0.0], 0.0),
        (1, [0.9299812, -0.11624765, 0.34874293], [0.5025189, 0.5025189, 0.70352644], [3.2858409e-21, 2.9207477e-21, 2.555654e-21], 3.650935e-21),
        (1, [0.9299812, -0.11624765, 0.34874293], [-0.60214144, 0.2007138, -0.7727481], [1.4942304, 1.2451919, 0.99615353], 5.6033626),
        (1, [0.9299812, -0.11624765, 0.34874293], [-0.97475463, 0.054153036, 0.21661215], [0.3810287, 0.3386922, 0.29635566], 0.42946115),
        (1, [0.20628427, -0.3094264, -0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.025505532, 0.021254608, 0.017003687], 0.018892987),
        (1, [0.20628427, -0.3094264, -0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.030743247, 0.027327333, 0.023911415], 0.034159172),
        (1, [0.20628427, -0.3094264, -0.92827916], [0.5025189, 0.5025189, 0.70352644], [2.0188203e-16, 1.6823502e-16, 1.3458802e-16], 1.4954224e-16),
        (1, [0.20628427, -0.3094264, -0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.011459539, 0.010186258, 0.008912975], 0.0127328215),
        (1, [0.20628427, -0.3094264, -0.92827916], [-0.97475463, 0.054153036, 0.21661215], [0.0, 0.0, 0.0], 0.0),
        (1, [0.81373346, 0.34874293, -0.4649906], [-0.40406105, -0.10101526, 0.9091373], [0.0, 0.0, 0.0], 0.0),
        (1, [0.81373346, 0.34874293, -0.4649906], [-0.20492621, 0.102463104, -0.97339946], [0.0018030942, 0.0016027505, 0.0014024066], 0.002003438),
        (1, [0.81373346, 0.34874293, -0.4649906], [0.5025189, 0.5025189, 0.70352644], [0.0, 0.0, 0.0], 0.0),
        (1, [0.81373346, 0.34874293, -0.4649906], [-0.60214144, 0.2007138, -0.7727481], [0.5071556, 0.450805, 0.39445436], 0.56350625),
        (1, [0.81373346, 0.34874293, -0.4649906], [-0.97475463, 0.054153036, 0.21661215], [0.00013117302, 0.000109310844, 8.744868e-05], 9.856415e-05),
        (2, [0.3094264, 0.20628427, 0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.04192092, 0.03726304, 0.03260516], 0.04649311),
        (2, [0.3094264, 0.20628427, 0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.1294032, 0.10783599, 0.0862688], 0.58033574),
        (2, [0.3094264, 0.20628427, 0.92827916], [0.5025189, 0.5025189, 0.70352644], [0.001572157, 0.0013974729, 0.0012227888], 0.0014244225),
        (2, [0.3094264, 0.20628427, 0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.005318728, 0.004432273, 0.0035458186], 0.014971954),
        (2, [0.3094264, 0.20628427, 0.92827916], [-0.97475463, 0.054153036, 0.21661215], [0.0019440447, 0.0017280398, 0.0015120348], 0.003200724),
        (2, [0.9299812, -0.11624765, 0.34874293], [-0.40406105, -0.10101526, 0.9091373], [0.012246546, 0.010885819, 0.009525091], 0.007498046),
        (2, [0.9299812, -0.11624765, 0.34874293], [-0.20492621, 0.102463104, -0.97339946], [0.0, 0.0, 0.0], 0.0),
        (2, [0.9299812, -0.11624765, 0.34874293], [0.5025189, 0.5025189, 0.70352644], [0.000989184, 0.0008792747, 0.00076936535], 0.00031624065),
        (2, [0.9299812, -0.11624765, 0.34874293], [-0.60214144, 0.2007138, -0.7727481], [0.7937857, 0.66148806, 0.5291905], 3.2932596),
        (2, [0.9299812, -0.11624765, 0.34874293], [-0.97475463, 0.054153036, 0.21661215], [0.32849893, 0.29199907, 0.25549915], 0.5582036),
        (2, [0.20628427, -0.3094264, -0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.04552931, 0.03794109, 0.030352874], 0.025532987),
        (2, [0.20628427, -0.3094264, -0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.036328577, 0.032292068, 0.02825556], 0.038690448),
        (2, [0.20628427, -0.3094264, -0.92827916], [0.5025189, 0.5025189, 0.70352644], [0.00071697426, 0.00059747853, 0.00047798283], 0.00044076034),
        (2, [0.20628427, -0.3094264, -0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.019091466, 0.016970193, 0.014848919], 0.022149082),
        (2, [0.20628427, -0.3094264, -0.92827916], [-0.97475463, 0.054153036, 0.21661215], [0.0, 0.0, 0.0], 0.0),
        (2, [0.81373346, 0.34874293, -0.4649906], [-0.40406105, -0.10101526, 0.9091373], [0.0, 0.0, 0.0], 0.0),
        (2, [0.81373346, 0.34874293, -0.4649906], [-0.20492621, 0.102463104, -0.97339946], [0.012069732, 0.010728652, 0.0093875695], 0.0077206152),
        (2, [0.81373346, 0.34874293, -0.4649906], [0.5025189, 0.5025189, 0.70352644], [0.0, 0.0, 0.0], 0.0),
        (2, [0.81373346, 0.34874293, -0.4649906], [-0.60214144, 0.2007138, -0.7727481], [0.16302258, 0.14490896, 0.12679534], 0.1263981),
        (2, [0.81373346, 0.34874293, -0.4649906], [-0.97475463, 0.054153036, 0.21661215], [0.04435595, 0.03696329, 0.029570634], 0.017400097),
        (3, [0.3094264, 0.20628427, 0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.056778084, 0.05046941, 0.044160735], 0.06269061),
        (3, [0.3094264, 0.20628427, 0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.0, 0.0, 0.0], 0.0),
        (3, [0.3094264, 0.20628427, 0.92827916], [0.5025189, 0.5025189, 0.70352644], [5.4070487e-10, 4.806266e-10, 4.2054824e-10], 6.207309e-10),
        (3, [0.3094264, 0.20628427, 0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.0, 0.0, 0.0], 0.0),
        (3, [0.3094264, 0.20628427, 0.92827916], [-0.97475463, 0.054153036, 0.21661215], [6.2962386e-08, 5.596657e-08, 4.8970747e-08], 1.0338063e-07),
        (3, [0.9299812, -0.11624765, 0.34874293], [-0.40406105, -0.10101526, 0.9091373], [0.00029142102, 0.0002590409, 0.00022666079], 0.00047894483),
        (3, [0.9299812, -0.11624765, 0.34874293], [-0.20492621, 0.102463104, -0.97339946], [0.0, 0.0, 0.0], 0.0),
        (3, [0.9299812, -0.11624765, 0.34874293], [0.5025189, 0.5025189, 0.70352644], [0.0, 0.0, 0.0], 0.0),
        (3, [0.9299812, -0.11624765, 0.34874293], [-0.60214144, 0.2007138, -0.7727481], [0.0, 0.0, 0.0], 0.0),
        (3, [0.9299812, -0.11624765, 0.34874293], [-0.97475463, 0.054153036, 0.21661215], [4.1883307, 3.7229607, 3.2575905], 5.4260426),
        (3, [0.20628427, -0.3094264, -0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.0, 0.0, 0.0], 0.0),
        (3, [0.20628427, -0.3094264, -0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.041787244, 0.037144218, 0.03250119], 0.044487767),
        (3, [0.20628427, -0.3094264, -0.92827916], [0.5025189, 0.5025189, 0.70352644], [0.0, 0.0, 0.0], 0.0),
        (3, [0.20628427, -0.3094264, -0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.006046734, 0.0053748745, 0.004703015], 0.0070894985),
        (3, [0.20628427, -0.3094264, -0.92827916], [-0.97475463, 0.054153036, 0.21661215], [0.0, 0.0, 0.0], 0.0),
        (3, [0.81373346, 0.34874293, -0.4649906], [-0.40406105, -0.10101526, 0.9091373], [2.4254601e-05, 2.0212166e-05, 1.6169733e-05], 0.0014728755),
        (3, [0.81373346, 0.34874293, -0.4649906], [-0.20492621, 0.102463104, -0.97339946], [1.099111e-06, 9.769877e-07, 8.548642e-07], 2.2864035e-06),
        (3, [0.81373346, 0.34874293, -0.4649906], [0.5025189, 0.5025189, 0.70352644], [0.0, 0.0, 0.0], 0.0),
        (3, [0.81373346, 0.34874293, -0.4649906], [-0.60214144, 0.2007138, -0.7727481], [1.2879526e-05, 1.1448468e-05, 1.0017409e-05], 2.4901561e-05),
        (3, [0.81373346, 0.34874293, -0.4649906], [-0.97475463, 0.054153036, 0.21661215], [0.0, 0.0, 0.0], 0.0),
        (4, [0.3094264, 0.20628427, 0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.023980742, 0.021316215, 0.018651688], 0.02667156),
        (4, [0.3094264, 0.20628427, 0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.47658315, 0.3971526, 0.31772208], 1.4058245),
        (4, [0.3094264, 0.20628427, 0.92827916], [0.5025189, 0.5025189, 0.70352644], [0.00010758517, 9.5631265e-05, 8.3677354e-05], 0.00012207724),
        (4, [0.3094264, 0.20628427, 0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.00038908992, 0.00032424158, 0.00025939327], 0.0011519186),
        (4, [0.3094264, 0.20628427, 0.92827916], [-0.97475463, 0.054153036, 0.21661215], [8.6386346e-05, 7.678787e-05, 6.718938e-05], 0.000100838595),
        (4, [0.9299812, -0.11624765, 0.34874293], [-0.40406105, -0.10101526, 0.9091373], [0.0006016554, 0.0005348048, 0.0004679542], 0.0006691657),
        (4, [0.9299812, -0.11624765, 0.34874293], [-0.20492621, 0.102463104, -0.97339946], [0.0, 0.0, 0.0], 0.0),
        (4, [0.9299812, -0.11624765, 0.34874293], [0.5025189, 0.5025189, 0.70352644], [2.5700063e-05, 2.28445e-05, 1.9988938e-05], 2.916194e-05),
        (4, [0.9299812, -0.11624765, 0.34874293], [-0.60214144, 0.2007138, -0.7727481], [0.11347566, 0.094563045, 0.07565044], 0.3359499),
        (4, [0.9299812, -0.11624765, 0.34874293], [-0.97475463, 0.054153036, 0.21661215], [0.3112934, 0.27670524, 0.24211708], 0.3633724),
        (4, [0.20628427, -0.3094264, -0.92827916], [-0.40406105, -0.10101526, 0.9091373], [0.053783257, 0.044819377, 0.035855502], 0.05072485),
        (4, [0.20628427, -0.3094264, -0.92827916], [-0.20492621, 0.102463104, -0.97339946], [0.034704037, 0.030848032, 0.026992029], 0.038581397),
        (4, [0.20628427, -0.3094264, -0.92827916], [0.5025189, 0.5025189, 0.70352644], [0.0, 0.0, 0.0], 0.0),
        (4, [0.20628427, -0.3094264, -0.92827916], [-0.60214144, 0.2007138, -0.7727481], [0.0012489803, 0.0011102048, 0.00097142917], 0.001393583),
        (4, [0.20628427, -0.3094264, -0.92827916], [-0.97475463, 0.054153036, 0.21661215], [0.0, 0.0, 0.0], 0.0),
        (4, [0.81373346, 0.34874293, -0.4649906], [-0.40406105, -0.10101526, 0.9091373], [0.0, 0.0, 0.0], 0.0),
        (4, [0.81373346, 0.34874293, -0.4649906], [-0.20492621, 0.102463104, -0.97339946], [0.0005508501, 0.0004896446, 0.000428439], 0.00061239477),
        (4, [0.81373346, 0.34874293, -0.4649906], [0.5025189, 0.5025189, 0.70352644], [0.0, 0.0, 0.0], 0.0),
        (4, [0.81373346, 0.34874293, -0.4649906], [-0.60214144, 0.2007138, -0.7727481], [0.047225073, 0.041977845, 0.036730614], 0.052692633),
        (4, [0.81373346, 0.34874293, -0.4649906], [-0.97475463, 0.054153036, 0.21661215], [0.10794502, 0.089954175, 0.07196334], 0.1068494),
    ];
    /// (config, wi, u1, u2, wo, pdf, weight, eta).
    #[allow(clippy::type_complexity)]
    const MITSUBA_SAMPLE: &[(usize, [f32; 3], f32, [f32; 2], [f32; 3], f32, [f32; 3], f32)] = &[
        (0, [0.3094264, 0.20628427, 0.92827916], 0.1, [0.3, 0.7], [-0.17230481, -0.15316516, -0.973063], 20.091635, [0.26633078, 0.22194229, 0.17755385], 1.5),
        (0, [0.3094264, 0.20628427, 0.92827916], 0.9, [0.6, 0.2], [-0.2911975, -0.16937374, -0.9415501], 10.5829525, [0.26590303, 0.22158584, 0.17726868], 1.5),
        (
            0,
            [0.3094264, 0.20628427, 0.92827916],
            0.5,
            [0.45, 0.55],
            [-0.20611538, -0.14633115, -0.96752447],
            26.78123,
            [0.2662584, 0.22188197, 0.17750558],
            1.5,
        ),
        (0, [0.3094264, 0.20628427, 0.92827916], 0.02, [0.9, 0.9], [-0.37454304, -0.71663994, 0.5883406], 0.0099681495, [0.8646909, 0.7686142, 0.6725374], 1.0),
        (0, [0.9299812, -0.11624765, 0.34874293], 0.1, [0.3, 0.7], [-0.84249985, 0.18498261, 0.5059404], 0.18932909, [0.84777373, 0.7535767, 0.65937954], 1.0),
        (0, [0.9299812, -0.11624765, 0.34874293], 0.9, [0.6, 0.2], [-0.812286, 0.13672473, -0.56700784], 2.8752213, [0.2550805, 0.21256706, 0.17005365], 1.5),
        (0, [0.9299812, -0.11624765, 0.34874293], 0.5, [0.45, 0.55], [-0.6998375, 0.075786985, -0.7102703], 8.583412, [0.2610203, 0.2175169, 0.17401353], 1.5),
        (
            0,
            [0.9299812, -0.11624765, 0.34874293],
            0.02,
            [0.9, 0.9],
            [-0.9680749, -0.0042988625, 0.25062454],
            0.21874094,
            [0.7112849, 0.6322533, 0.5532216],
            1.0,
        ),
        (
            0,
            [0.20628427, -0.3094264, -0.92827916],
            0.1,
            [0.3, 0.7],
            [-0.28350547, 0.520447, 0.80545616],
            5.8025403,
            [1.3339437, 1.1116198, 0.8892959],
            0.6666667,
        ),
        (
            0,
            [0.20628427, -0.3094264, -0.92827916],
            0.9,
            [0.6, 0.2],
            [-0.26131094, 0.33586565, 0.904937],
            4.566642,
            [1.3433491, 1.1194576, 0.89556605],
            0.6666667,
        ),
        (
            0,
            [0.20628427, -0.3094264, -0.92827916],
            0.5,
            [0.45, 0.55],
            [-0.29534268, 0.46440962, 0.83492315],
            9.0665655,
            [1.3370535, 1.1142112, 0.891369],
            0.6666667,
        ),
        (
            0,
            [0.20628427, -0.3094264, -0.92827916],
            0.02,
            [0.9, 0.9],
            [-0.71663994, 0.37454304, -0.5883406],
            0.025617221,
            [0.8646909, 0.7686142, 0.6725374],
            1.0,
        ),
        (0, [0.81373346, 0.34874293, -0.4649906], 0.1, [0.3, 0.7], [-0.8014455, -0.24476787, -0.5456865], 1.441427, [0.8567271, 0.7615353, 0.66634333], 1.0),
        (
            0,
            [0.81373346, 0.34874293, -0.4649906],
            0.9,
            [0.6, 0.2],
            [-0.8931995, -0.44897404, 0.024837874],
            0.4509506,
            [0.20585638, 0.17154698, 0.1372376],
            0.6666667,
        ),
        (0, [0.81373346, 0.34874293, -0.4649906], 0.5, [0.45, 0.55], [-0.6972678, -0.27063283, -0.6637585], 1.3279608, [0.8756593, 0.7783639, 0.68106836], 1.0),
        (0, [0.81373346, 0.34874293, -0.4649906], 0.02, [0.9, 0.9], [-0.8070562, -0.51909053, -0.2814345], 0.7842266, [0.74059296, 0.65830487, 0.5760168], 1.0),
        (1, [0.3094264, 0.20628427, 0.92827916], 0.1, [0.3, 0.7], [-0.2427168, -0.16803499, -0.95543337], 20.504768, [0.2666667, 0.22222224, 0.1777778], 1.5),
        (1, [0.3094264, 0.20628427, 0.92827916], 0.9, [0.6, 0.2], [-0.16626967, -0.17421037, -0.9705695], 16.338648, [0.2666667, 0.22222224, 0.1777778], 1.5),
        (
            1,
            [0.3094264, 0.20628427, 0.92827916],
            0.5,
            [0.45, 0.55],
            [-0.21698803, -0.15229845, -0.96422064],
            24.744684,
            [0.2666667, 0.22222224, 0.1777778],
            1.5,
        ),
        (1, [0.3094264, 0.20628427, 0.92827916], 0.02, [0.9, 0.9], [-0.22489138, -0.9293669, 0.29274747], 0.017145785, [0.8041955, 0.71484053, 0.6254854], 1.0),
        (1, [0.9299812, -0.11624765, 0.34874293], 0.1, [0.3, 0.7], [-0.8474018, -0.1166257, 0.51798534], 0.17138155, [0.9, 0.8, 0.7], 1.0),
        (1, [0.9299812, -0.11624765, 0.34874293], 0.9, [0.6, 0.2], [-0.6485957, -0.064110406, -0.75842834], 5.7393174, [0.2666667, 0.22222224, 0.1777778], 1.5),
        (1, [0.9299812, -0.11624765, 0.34874293], 0.5, [0.45, 0.55], [-0.6516043, 0.12619363, -0.7479887], 8.801483, [0.2666667, 0.22222224, 0.1777778], 1.5),
        (
            1,
            [0.9299812, -0.11624765, 0.34874293],
            0.02,
            [0.9, 0.9],
            [-0.9971589, -0.029684993, 0.06923243],
            0.29085347,
            [0.63748074, 0.5666496, 0.49581838],
            1.0,
        ),
        (1, [0.20628427, -0.3094264, -0.92827916], 0.1, [0.3, 0.7], [-0.3339826, 0.32821992, 0.88358784], 8.616646, [1.35, 1.125, 0.90000004], 0.6666667),
        (1, [0.20628427, -0.3094264, -0.92827916], 0.9, [0.6, 0.2], [-0.24505612, 0.5348411, 0.80863637], 4.703521, [1.35, 1.125, 0.90000004], 0.6666667),
        (1, [0.20628427, -0.3094264, -0.92827916], 0.5, [0.45, 0.55], [-0.31383428, 0.41280553, 0.85504377], 9.347273, [1.35, 1.125, 0.90000004], 0.6666667),
        (1, [0.20628427, -0.3094264, -0.92827916], 0.02, [0.9, 0.9], [-0.514666, 0.7016602, -0.49273917], 0.10175502, [0.897685, 0.7979423, 0.69819945], 1.0),
        (1, [0.81373346, 0.34874293, -0.4649906], 0.1, [0.3, 0.7], [-0.6530195, -0.23980914, -0.71837103], 1.1001107, [0.9, 0.8, 0.7], 1.0),
        (1, [0.81373346, 0.34874293, -0.4649906], 0.9, [0.6, 0.2], [-0.88350064, -0.13756317, -0.44777566], 1.3397431, [0.9, 0.8, 0.7], 1.0),
        (1, [0.81373346, 0.34874293, -0.4649906], 0.5, [0.45, 0.55], [-0.75135887, -0.2516657, -0.6100196], 1.5580373, [0.9, 0.8, 0.7], 1.0),
        (
            1,
            [0.81373346, 0.34874293, -0.4649906],
            0.02,
            [0.9, 0.9],
            [-0.7874113, -0.61498725, -0.042121246],
            0.86803955,
            [0.31697425, 0.2817549, 0.24653554],
            1.0,
        ),
        (2, [0.3094264, 0.20628427, 0.92827916], 0.1, [0.3, 0.7], [-0.18794562, -0.08108233, -0.9788269], 17.4026, [0.25204402, 0.21003667, 0.16802934], 1.5),
        (2, [0.3094264, 0.20628427, 0.92827916], 0.9, [0.6, 0.2], [-0.23719618, -0.2326599, -0.94319004], 7.5781074, [0.29122743, 0.24268949, 0.1941516], 1.5),
        (2, [0.3094264, 0.20628427, 0.92827916], 0.5, [0.45, 0.55], [-0.1268303, -0.11170667, -0.9856144], 10.267257, [0.2425206, 0.20210047, 0.16168039], 1.5),
        (
            2,
            [0.3094264, 0.20628427, 0.92827916],
            0.02,
            [0.9, 0.9],
            [0.48887095, -0.7862813, 0.37784544],
            0.0013003699,
            [0.9132005, 0.81173384, 0.71026707],
            1.0,
        ),
        (2, [0.9299812, -0.11624765, 0.34874293], 0.1, [0.3, 0.7], [-0.9636629, 0.012585903, 0.26682478], 0.34983173, [0.63316184, 0.56281054, 0.4924592], 1.0),
        (
            2,
            [0.9299812, -0.11624765, 0.34874293],
            0.9,
            [0.6, 0.2],
            [-0.67157626, -0.08127558, -0.73646426],
            1.9577457,
            [0.27890354, 0.23241958, 0.18593568],
            1.5,
        ),
        (
            2,
            [0.9299812, -0.11624765, 0.34874293],
            0.5,
            [0.45, 0.55],
            [-0.470924, 0.12593214, -0.87313896],
            1.3164966,
            [0.09743258, 0.08119381, 0.06495505],
            1.5,
        ),
        (
            2,
            [0.9299812, -0.11624765, 0.34874293],
            0.02,
            [0.9, 0.9],
            [-0.12669666, -0.46737278, 0.8749347],
            0.0013118903,
            [2.3641376, 2.1014557, 1.8387737],
            1.0,
        ),
        (
            2,
            [0.20628427, -0.3094264, -0.92827916],
            0.1,
            [0.3, 0.7],
            [-0.2782419, 0.5601156, 0.7802898],
            4.400866,
            [1.2787869, 1.0656557, 0.85252464],
            0.6666667,
        ),
        (
            2,
            [0.20628427, -0.3094264, -0.92827916],
            0.9,
            [0.6, 0.2],
            [-0.35832718, 0.31363842, 0.8793366],
            2.7421763,
            [1.4431952, 1.2026627, 0.9621302],
            0.6666667,
        ),
        (
            2,
            [0.20628427, -0.3094264, -0.92827916],
            0.5,
            [0.45, 0.55],
            [-0.1904376, 0.5028014, 0.8431633],
            4.090574,
            [1.3712069, 1.1426724, 0.91413796],
            0.6666667,
        ),
        (2, [0.20628427, -0.3094264, -0.92827916], 0.02, [0.9, 0.9], [-0.7236426, 0.68530923, 0.08180962], 0.046570748, [0.0, 0.0, 0.0], 1.0),
        (2, [0.81373346, 0.34874293, -0.4649906], 0.1, [0.3, 0.7], [-0.7545794, -0.16668569, -0.6346856], 1.0333878, [1.0174952, 0.9044401, 0.7913851], 1.0),
        (
            2,
            [0.81373346, 0.34874293, -0.4649906],
            0.9,
            [0.6, 0.2],
            [-0.86379135, -0.5028053, -0.032423962],
            0.80084205,
            [0.11521584, 0.10241409, 0.08961232],
            1.0,
        ),
        (2, [0.81373346, 0.34874293, -0.4649906], 0.5, [0.45, 0.55], [-0.520924, -0.25360328, -0.81506044], 0.56271654, [1.233936, 1.096832, 0.959728], 1.0),
        (2, [0.81373346, 0.34874293, -0.4649906], 0.02, [0.9, 0.9], [-0.8952592, -0.289511, 0.3386655], 0.29157758, [0.0, 0.0, 0.0], 1.0),
        (
            3,
            [0.3094264, 0.20628427, 0.92827916],
            0.1,
            [0.3, 0.7],
            [-0.42218098, -0.30711657, -0.85290253],
            53.35333,
            [1.0312339, 0.85936165, 0.68748933],
            0.7518797,
        ),
        (
            3,
            [0.3094264, 0.20628427, 0.92827916],
            0.9,
            [0.6, 0.2],
            [-0.39612234, -0.22691625, -0.88971686],
            43.11373,
            [1.1095947, 0.92466223, 0.73972976],
            0.7518797,
        ),
        (
            3,
            [0.3094264, 0.20628427, 0.92827916],
            0.5,
            [0.45, 0.55],
            [-0.4551159, -0.2885177, -0.8423937],
            38.028587,
            [1.0135174, 0.8445978, 0.67567825],
            0.7518797,
        ),
        (3, [0.3094264, 0.20628427, 0.92827916], 0.02, [0.9, 0.9], [0.028176734, -0.45156735, 0.8917922], 0.008421656, [0.9286936, 0.82550544, 0.7223173], 1.0),
        (3, [0.9299812, -0.11624765, 0.34874293], 0.1, [0.3, 0.7], [-0.94965917, 0.055685084, 0.3082966], 6.498862, [0.85577375, 0.76068777, 0.6656018], 1.0),
        (3, [0.9299812, -0.11624765, 0.34874293], 0.9, [0.6, 0.2], [-0.89471334, 0.22479086, 0.38594976], 3.3696146, [0.97088647, 0.8630102, 0.7551339], 1.0),
        (3, [0.9299812, -0.11624765, 0.34874293], 0.5, [0.45, 0.55], [-0.986908, 0.09775098, 0.12828647], 7.077379, [0.598473, 0.53197604, 0.46547902], 1.0),
        (3, [0.9299812, -0.11624765, 0.34874293], 0.02, [0.9, 0.9], [-0.7230481, -0.034098044, 0.6899558], 0.61709094, [1.4215593, 1.2636083, 1.1056573], 1.0),
        (3, [0.20628427, -0.3094264, -0.92827916], 0.1, [0.3, 0.7], [-0.16252351, 0.20980716, 0.9641406], 128.25642, [0.33159244, 0.276327, 0.22106162], 1.33),
        (3, [0.20628427, -0.3094264, -0.92827916], 0.9, [0.6, 0.2], [-0.14371417, 0.26769635, 0.95272505], 82.76831, [0.3513775, 0.29281458, 0.23425165], 1.33),
        (
            3,
            [0.20628427, -0.3094264, -0.92827916],
            0.5,
            [0.45, 0.55],
            [-0.18391044, 0.22329065, 0.9572451],
            108.35169,
            [0.34348705, 0.28623918, 0.22899134],
            1.33,
        ),
        (3, [0.20628427, -0.3094264, -0.92827916], 0.02, [0.9, 0.9], [-0.5052734, 0.5266548, -0.6836181], 0.010010189, [0.8224725, 0.7310867, 0.63970083], 1.0),
        (
            3,
            [0.81373346, 0.34874293, -0.4649906],
            0.1,
            [0.3, 0.7],
            [-0.6228564, -0.29614946, 0.72411704],
            45.403942,
            [0.37972438, 0.31643698, 0.25314957],
            1.33,
        ),
        (
            3,
            [0.81373346, 0.34874293, -0.4649906],
            0.9,
            [0.6, 0.2],
            [-0.59145916, -0.19951874, 0.7812608],
            17.250137,
            [0.27423108, 0.22852589, 0.18282071],
            1.33,
        ),
        (3, [0.81373346, 0.34874293, -0.4649906], 0.5, [0.45, 0.55], [-0.6535115, -0.275756, 0.7048981], 41.277065, [0.41853172, 0.34877643, 0.2790211], 1.33),
        (
            3,
            [0.81373346, 0.34874293, -0.4649906],
            0.02,
            [0.9, 0.9],
            [-0.94518286, -0.25323936, -0.20615342],
            0.12853038,
            [0.6866199, 0.61032885, 0.5340377],
            1.0,
        ),
        (
            4,
            [0.3094264, 0.20628427, 0.92827916],
            0.1,
            [0.3, 0.7],
            [-0.22319643, -0.14550701, -0.96385217],
            79.62132,
            [0.33883992, 0.28236657, 0.22589327],
            1.33,
        ),
        (4, [0.3094264, 0.20628427, 0.92827916], 0.9, [0.6, 0.2], [-0.24491167, -0.22778973, -0.9424066], 44.281643, [0.33834812, 0.28195676, 0.2255654], 1.33),
        (
            4,
            [0.3094264, 0.20628427, 0.92827916],
            0.5,
            [0.45, 0.55],
            [-0.23111235, -0.15982726, -0.9597095],
            108.16193,
            [0.33876944, 0.28230786, 0.22584628],
            1.33,
        ),
        (4, [0.3094264, 0.20628427, 0.92827916], 0.02, [0.9, 0.9], [-0.23028181, -0.81258744, 0.5354179], 0.012158629, [0.8292512, 0.7371122, 0.6449732], 1.0),
        (4, [0.9299812, -0.11624765, 0.34874293], 0.1, [0.3, 0.7], [-0.9224886, 0.19148436, 0.33518454], 0.63442105, [0.87291515, 0.7759246, 0.678934], 1.0),
        (4, [0.9299812, -0.11624765, 0.34874293], 0.9, [0.6, 0.2], [-0.7361911, 0.20342551, -0.64547724], 8.276763, [0.33677796, 0.2806483, 0.22451863], 1.33),
        (
            4,
            [0.9299812, -0.11624765, 0.34874293],
            0.5,
            [0.45, 0.55],
            [-0.7085544, 0.09189729, -0.6996468],
            25.002039,
            [0.33809718, 0.28174764, 0.2253981],
            1.33,
        ),
        (4, [0.9299812, -0.11624765, 0.34874293], 0.02, [0.9, 0.9], [-0.9756881, 0.011831427, 0.21884428], 0.31031585, [0.8591486, 0.7636877, 0.6682267], 1.0),
        (
            4,
            [0.20628427, -0.3094264, -0.92827916],
            0.1,
            [0.3, 0.7],
            [-0.26424474, 0.44436732, 0.85598624],
            34.804577,
            [1.049897, 0.87491417, 0.6999313],
            0.7518797,
        ),
        (
            4,
            [0.20628427, -0.3094264, -0.92827916],
            0.9,
            [0.6, 0.2],
            [-0.27621907, 0.28950045, 0.9164566],
            23.966482,
            [1.0569001, 0.8807501, 0.7046001],
            0.7518797,
        ),
        (
            4,
            [0.20628427, -0.3094264, -0.92827916],
            0.5,
            [0.45, 0.55],
            [-0.27147424, 0.4047713, 0.8731907],
            51.956913,
            [1.0521232, 0.87676936, 0.7014155],
            0.7518797,
        ),
        (4, [0.20628427, -0.3094264, -0.92827916], 0.02, [0.9, 0.9], [-0.3566139, 0.66991496, -0.651184], 0.01653015, [0.8642442, 0.7682171, 0.67218995], 1.0),
        (4, [0.81373346, 0.34874293, -0.4649906], 0.1, [0.3, 0.7], [-0.8367524, -0.28880525, -0.4652279], 3.5503173, [0.8797875, 0.7820334, 0.68427914], 1.0),
        (
            4,
            [0.81373346, 0.34874293, -0.4649906],
            0.9,
            [0.6, 0.2],
            [-0.71343845, 0.10415898, -0.6929334],
            0.76426494,
            [0.89682394, 0.79717684, 0.69752973],
            1.0,
        ),
        (4, [0.81373346, 0.34874293, -0.4649906], 0.5, [0.45, 0.55], [-0.80784404, -0.25054562, -0.5334931], 3.743778, [0.8872688, 0.78868335, 0.6900979], 1.0),
        (4, [0.81373346, 0.34874293, -0.4649906], 0.02, [0.9, 0.9], [-0.7839429, -0.5704939, -0.2448884], 1.5748974, [0.7487971, 0.66559744, 0.58239776], 1.0),
    ];
}
