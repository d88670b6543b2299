//! Microfacet normal distributions (Beckmann, GGX/Trowbridge–Reitz), anisotropic with
//! roughness α_u along the tangent (x) and α_v along the bitangent (y), as Mitsuba 3's
//! `MicrofacetDistribution` defines them (z = macro-normal, m a unit micro-normal).
//!
//!   Beckmann: D(m) = exp(−(m_x²/α_u² + m_y²/α_v²)/cos²θ) / (π α_u α_v cos⁴θ)
//!   GGX:      D(m) = 1 / (π α_u α_v (m_x²/α_u² + m_y²/α_v² + m_z²)²)
//!
//! both normalised so that ∫ D(m) cos θ_m dω_m = 1, and 0 when D·cos θ ≤ 1e-20 (so on the
//! lower hemisphere). Shadowing–masking is Smith's separable G(wi, wo, m) = G₁(wi, m)·G₁(wo, m)
//! with, for a = 1/(tan θ_v·α_v), α_v² = (α_u² v_x² + α_v² v_y²)/sin²θ_v the projected
//! roughness,
//!
//!   GGX:      G₁ = 2 / (1 + √(1 + 1/a²))
//!   Beckmann: G₁ = (3.535a + 2.181a²)/(1 + 2.276a + 2.577a²) for a < 1.6, else 1
//!             (Walter et al.'s rational fit, < 0.35 % off the exact erf form),
//!
//! G₁ = 1 at normal incidence and 0 when v sees the back of the facet ((v·m)·v_z ≤ 0).
//!
//! Sampling. With `sample_visible` (the default), m follows the distribution of normals
//! visible from wi, D_wi(m) = G₁(wi, m)·|wi·m|·D(m)/cos θ_i (Heitz & d'Eon 2014): wi is
//! stretched to the α = 1 configuration, a slope is drawn there (GGX: Heitz 2018's exact
//! hemisphere-projection routine; Beckmann: Jakob's Newton inversion of the slope CDF in
//! the erf domain), then rotated back to wi's azimuth and unstretched. Otherwise m is drawn
//! from D(m) cos θ_m: φ uniform (or, anisotropic, tan φ = (α_v/α_u) tan 2πu₂), and
//! tan²θ = −α² ln(1 − u₁) (Beckmann) or α² u₁/(1 − u₁) (GGX) with
//! 1/α² = cos²φ/α_u² + sin²φ/α_v². `pdf` is the matching solid-angle density of m — for
//! Beckmann visible normals up to the constant G₁_fit(wi)/G₁_exact(wi) (within 0.35 %), since
//! the sampler inverts the exact slope CDF while `pdf` uses the fit, exactly as Mitsuba does.
//!
//! α is clamped to ≥ 1e-4, as Mitsuba does (smaller is a smooth surface: use the smooth
//! model).
//!
//! Roughness parameters (read by the microfacet plugins through [`RoughnessParams`]):
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `distribution` | string | `beckmann` | `beckmann` or `ggx` |
//! | `alpha` | float or texture | 0.1 | isotropic roughness α |
//! | `alpha_u`, `alpha_v` | float or texture | — | anisotropic α along the tangents (both, instead of `alpha`; not for roughplastic) |
//! | `sample_visible` | boolean | true | sample the visible normals (Heitz and d'Eon 2014) |

use std::f32::consts::PI;

use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::properties::{scalar, BuildContext, Built, Properties};
use crate::scene::spectrum::FloatParam;
use crate::scene::texture::Scalar;
use glam::{Vec2, Vec3};
use statrs::function::erf::{erf, erf_inv};

/// The smallest roughness a distribution keeps (Mitsuba clamps to this too).
pub const MIN_ALPHA: f32 = 1e-4;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MicrofacetType {
    Beckmann,
    Ggx,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microfacet {
    pub kind: MicrofacetType,
    pub alpha_u: f32,
    pub alpha_v: f32,
    pub sample_visible: bool,
}

#[inline]
fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

/// Shirley–Chiu concentric map of [0,1]² onto the unit disk (Mitsuba's branch choice).
#[inline]
fn concentric_disk(u: Vec2) -> Vec2 {
    let (x, y) = (2.0 * u.x - 1.0, 2.0 * u.y - 1.0);
    if x == 0.0 && y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, phi) = if x.abs() < y.abs() { (y, 0.5 * PI - 0.25 * PI * (x / y)) } else { (x, 0.25 * PI * (y / x)) };
    let (s, c) = phi.sin_cos();
    Vec2::new(r * c, r * s)
}

/// (sin φ, cos φ) of a direction; (0, 1) along the pole.
#[inline]
fn sincos_phi(v: Vec3) -> (f32, f32) {
    let sin2 = v.x * v.x + v.y * v.y;
    if sin2 <= 4.0 * f32::EPSILON / 2.0 {
        return (0.0, 1.0);
    }
    let inv = 1.0 / sin2.sqrt();
    ((v.y * inv).clamp(-1.0, 1.0), (v.x * inv).clamp(-1.0, 1.0))
}

impl Microfacet {
    /// A distribution with α clamped to ≥ [`MIN_ALPHA`] (a NaN α becomes the minimum).
    pub fn new(kind: MicrofacetType, alpha_u: f32, alpha_v: f32, sample_visible: bool) -> Self {
        Microfacet { kind, alpha_u: alpha_u.max(MIN_ALPHA), alpha_v: alpha_v.max(MIN_ALPHA), sample_visible }
    }

    #[inline]
    pub fn is_isotropic(&self) -> bool {
        self.alpha_u == self.alpha_v
    }

    /// The normal distribution D(m) (per solid angle of m, not projected).
    #[inline]
    pub fn d(&self, m: Vec3) -> f32 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        let cos2 = m.z * m.z;
        let (sx, sy) = (m.x / au, m.y / av);
        let r = match self.kind {
            MicrofacetType::Beckmann => (-(sx * sx + sy * sy) / cos2).exp() / (PI * au * av * cos2 * cos2),
            MicrofacetType::Ggx => {
                let t = sx * sx + sy * sy + cos2;
                1.0 / (PI * au * av * t * t)
            }
        };
        if r * m.z > 1e-20 {
            r
        } else {
            0.0
        }
    }

    /// Smith's masking of the facet m seen from direction v.
    #[inline]
    pub fn smith_g1(&self, v: Vec3, m: Vec3) -> f32 {
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let (ax, ay) = (self.alpha_u * v.x, self.alpha_v * v.y);
        let xy_alpha_2 = ax * ax + ay * ay;
        if xy_alpha_2 == 0.0 {
            return 1.0;
        }
        let tan_theta_alpha_2 = xy_alpha_2 / (v.z * v.z);
        match self.kind {
            MicrofacetType::Beckmann => {
                let a = 1.0 / tan_theta_alpha_2.sqrt();
                if a >= 1.6 {
                    1.0
                } else {
                    let a2 = a * a;
                    (3.535 * a + 2.181 * a2) / (1.0 + 2.276 * a + 2.577 * a2)
                }
            }
            MicrofacetType::Ggx => 2.0 / (1.0 + (1.0 + tan_theta_alpha_2).sqrt()),
        }
    }

    /// Separable Smith shadowing–masking G₁(wi, m)·G₁(wo, m).
    #[inline]
    pub fn g(&self, wi: Vec3, wo: Vec3, m: Vec3) -> f32 {
        self.smith_g1(wi, m) * self.smith_g1(wo, m)
    }

    /// Solid-angle density of m under [`Microfacet::sample`] for `wi` (wi.z > 0 when
    /// sampling visible normals).
    #[inline]
    pub fn pdf(&self, wi: Vec3, m: Vec3) -> f32 {
        let d = self.d(m);
        if self.sample_visible {
            d * self.smith_g1(wi, m) * wi.dot(m).abs() / wi.z
        } else {
            d * m.z
        }
    }

    /// A micro-normal m and its solid-angle density, from u ∈ [0,1)².
    pub fn sample(&self, wi: Vec3, u: Vec2) -> (Vec3, f32) {
        if !self.sample_visible {
            return self.sample_all(u);
        }
        let (au, av) = (self.alpha_u, self.alpha_v);
        // 1. stretch wi to the α = 1 configuration
        let wi_p = Vec3::new(au * wi.x, av * wi.y, wi.z).normalize();
        let (sin_phi, cos_phi) = sincos_phi(wi_p);
        // 2. a slope of the visible α = 1 distribution
        let s = self.sample_visible_11(wi_p.z, u);
        // 3. rotate to wi's azimuth and unstretch
        let slope = Vec2::new((cos_phi * s.x - sin_phi * s.y) * au, (sin_phi * s.x + cos_phi * s.y) * av);
        // 4. normal of the slope
        let m = Vec3::new(-slope.x, -slope.y, 1.0).normalize();
        let pdf = self.d(m) * self.smith_g1(wi, m) * wi.dot(m).abs() / wi.z;
        (m, pdf)
    }

    /// m drawn from D(m) cos θ_m.
    fn sample_all(&self, u: Vec2) -> (Vec3, f32) {
        let (au, av) = (self.alpha_u, self.alpha_v);
        let (sin_phi, cos_phi, alpha_2) = if self.is_isotropic() {
            let (s, c) = (2.0 * PI * u.y).sin_cos();
            (s, c, au * au)
        } else {
            let tmp = (av / au) * (2.0 * PI * u.y).tan();
            let c = (1.0 / (tmp * tmp + 1.0).sqrt()).copysign((u.y - 0.5).abs() - 0.25);
            let s = c * tmp;
            (s, c, 1.0 / ((c / au) * (c / au) + (s / av) * (s / av)))
        };
        let (cos_theta, pdf) = match self.kind {
            MicrofacetType::Beckmann => {
                let cos_theta = 1.0 / (1.0 - alpha_2 * (1.0 - u.x).ln()).sqrt();
                let cos3 = (cos_theta * cos_theta * cos_theta).max(1e-20);
                (cos_theta, (1.0 - u.x) / (PI * au * av * cos3))
            }
            MicrofacetType::Ggx => {
                let tan2 = alpha_2 * u.x / (1.0 - u.x);
                let cos_theta = 1.0 / (1.0 + tan2).sqrt();
                let temp = 1.0 + tan2 / alpha_2;
                let cos3 = (cos_theta * cos_theta * cos_theta).max(1e-20);
                (cos_theta, 1.0 / (PI * au * av * cos3 * temp * temp))
            }
        };
        let sin_theta = safe_sqrt(1.0 - cos_theta * cos_theta);
        (Vec3::new(cos_phi * sin_theta, sin_phi * sin_theta, cos_theta), pdf)
    }

    /// A slope (x̃, ỹ) of the α = 1 distribution of normals visible from a direction at
    /// cos θ_i in the xz-plane (φ = 0).
    fn sample_visible_11(&self, cos_theta_i: f32, u: Vec2) -> Vec2 {
        match self.kind {
            MicrofacetType::Ggx => {
                // project a disk point onto the visible hemisphere of the α = 1 ellipsoid
                let mut p = concentric_disk(u);
                let s = 0.5 * (1.0 + cos_theta_i);
                p.y = (1.0 - s) * safe_sqrt(1.0 - p.x * p.x) + s * p.y;
                let (x, y) = (p.x, p.y);
                let z = safe_sqrt(1.0 - x * x - y * y);
                let sin_theta_i = safe_sqrt(1.0 - cos_theta_i * cos_theta_i);
                let norm = 1.0 / (sin_theta_i * y + cos_theta_i * z);
                Vec2::new((cos_theta_i * y - sin_theta_i * z) * norm, x * norm)
            }
            MicrofacetType::Beckmann => beckmann_visible_11(cos_theta_i as f64, u.as_dvec2()),
        }
    }
}

/// Jakob's Beckmann visible-slope sampler (in double precision): the x slope solves
/// CDF(erfinv x) = u₁ by three Newton steps in the erf domain from the θ_i = π/2 solution;
/// the y slope is erfinv(2u₂ − 1).
fn beckmann_visible_11(cos_theta_i: f64, u: glam::DVec2) -> Vec2 {
    const INV_SQRT_PI: f64 = 0.564_189_583_547_756_3;
    let tan_theta_i = (1.0 - cos_theta_i * cos_theta_i).max(0.0).sqrt() / cos_theta_i;
    let cot_theta_i = 1.0 / tan_theta_i;
    let maxval = erf(cot_theta_i);
    let u = u.clamp(glam::DVec2::splat(1e-6), glam::DVec2::splat(1.0 - 1e-6));
    let mut x = maxval - (maxval + 1.0) * erf((-u.x.ln()).sqrt());
    // the CDF's normalisation (0 · e^(−∞) at normal incidence is 0)
    let tail = if tan_theta_i == 0.0 { 0.0 } else { INV_SQRT_PI * tan_theta_i * (-cot_theta_i * cot_theta_i).exp() };
    let target = u.x * (1.0 + maxval + tail);
    for _ in 0..3 {
        let slope = erf_inv(x);
        let value = 1.0 + x + INV_SQRT_PI * tan_theta_i * (-slope * slope).exp() - target;
        let derivative = 1.0 - slope * tan_theta_i;
        x -= value / derivative;
    }
    Vec2::new(erf_inv(x) as f32, erf_inv(2.0 * u.y - 1.0) as f32)
}

/// Test support: the factor G₁_exact(wi)/G₁(wi) by which the density of the normals
/// `sample` draws (exact Smith masking) differs from `pdf` (which, as in Mitsuba, uses the
/// rational fit for Beckmann; ≤ 0.35 % off); 1 for GGX, whose G₁ is exact.
/// The roughness parameters as a file gives them (see the table in the header).
#[derive(Clone, Debug, PartialEq)]
pub struct RoughnessParams {
    pub distribution: MicrofacetType,
    pub alpha_u: FloatParam,
    pub alpha_v: FloatParam,
    pub sample_visible: bool,
}

impl RoughnessParams {
    /// Read `distribution`, `alpha` (or, `anisotropic`, `alpha_u` and `alpha_v`) and
    /// `sample_visible`.
    pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, anisotropic: bool) -> SceneResult<RoughnessParams> {
        let distribution = match props.opt_string("distribution")? {
            None => MicrofacetType::Beckmann,
            Some((s, loc)) => match s.as_str() {
                "beckmann" => MicrofacetType::Beckmann,
                "ggx" => MicrofacetType::Ggx,
                _ => return Err(loc.err(format!("unknown microfacet distribution {} (expected beckmann or ggx)", excerpt(&s)))),
            },
        };
        let (alpha_u, alpha_v) = if anisotropic && (props.has("alpha_u") || props.has("alpha_v")) {
            if !props.has("alpha_u") || !props.has("alpha_v") {
                return Err(props.err("give both alpha_u and alpha_v"));
            }
            if props.has("alpha") {
                return Err(props.err("give either alpha or alpha_u/alpha_v, not both"));
            }
            (props.float_param(cx, "alpha_u", None)?, props.float_param(cx, "alpha_v", None)?)
        } else {
            let a = props.float_param(cx, "alpha", Some(0.1))?;
            (a.clone(), a)
        };
        let sample_visible = props.bool("sample_visible", true)?;
        Ok(RoughnessParams { distribution, alpha_u, alpha_v, sample_visible })
    }

    /// (distribution, α_u, α_v, sample_visible) as the renderer reads them.
    pub fn build(&self, cx: &dyn BuildContext) -> Built<(MicrofacetType, Scalar, Scalar, bool)> {
        Ok((self.distribution, scalar(cx, &self.alpha_u, "alpha_u", true)?, scalar(cx, &self.alpha_v, "alpha_v", true)?, self.sample_visible))
    }
}

#[cfg(test)]
pub(crate) fn visible_normalisation(md: &Microfacet, wi: Vec3) -> f64 {
    if md.kind == MicrofacetType::Ggx || !md.sample_visible {
        return 1.0;
    }
    let (ax, ay) = (md.alpha_u as f64 * wi.x as f64, md.alpha_v as f64 * wi.y as f64);
    let xy = (ax * ax + ay * ay).sqrt();
    if xy == 0.0 {
        return 1.0;
    }
    // Λ(a) = (erf a − 1)/2 + e^(−a²)/(2a√π), a = cos θ/(α sin θ), G₁ = 1/(1 + Λ)
    let a = wi.z as f64 / xy;
    let lambda = 0.5 * (erf(a) - 1.0) + (-a * a).exp() / (2.0 * a * std::f64::consts::PI.sqrt());
    let exact = 1.0 / (1.0 + lambda);
    exact / md.smith_g1(wi, Vec3::Z) as f64
}

/// Test support shared by the BSDF tests.
#[cfg(test)]
pub(crate) mod test_support {
    use std::f64::consts::{PI, TAU};

    use glam::{DVec2, DVec3, Vec2, Vec3};

    use crate::mc::chi2::{test_square_sampler, Chi2Result};

    /// Chi-square of a direction sampler against its solid-angle `pdf` over the window
    /// θ ∈ [θ₀, θ₁] ⊂ [0, π/2], |φ − φ_c| ≤ Δφ of the upper hemisphere. The chart is
    /// (q, φ − φ_c) with q = √(1 − cos θ): since dω = dz dφ = 2q dq dφ the chart density is
    /// 2q·pdf, its cells are nearly even in θ near the pole (so a peaked lobe there is
    /// resolved), and the horizon is the cell edge q = 1. Directions outside the window, and
    /// draws the sampler rejects (`None`), go to the harness's overflow cell, whose expected
    /// count is N·(1 − ∫_window pdf).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn chi2_window(
        sample: impl Fn(Vec2) -> Option<Vec3>,
        pdf: impl Fn(Vec3) -> f64,
        theta: (f64, f64),
        phi_c: f64,
        dphi: f64,
        res: (usize, usize),
        n: usize,
        seed: u64,
    ) -> Chi2Result {
        let q = |t: f64| (1.0 - t.cos()).max(0.0).sqrt();
        let rel = |phi: f64| {
            let d = (phi - phi_c).rem_euclid(TAU);
            if d > PI {
                d - TAU
            } else {
                d
            }
        };
        test_square_sampler(
            |u| match sample(u.as_vec2()) {
                Some(w) => {
                    let w = w.as_dvec3().normalize();
                    DVec2::new((1.0 - w.z).max(0.0).sqrt(), rel(w.y.atan2(w.x)))
                }
                None => DVec2::NAN,
            },
            |p| {
                let z = 1.0 - p.x * p.x;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = p.y + phi_c;
                2.0 * p.x * pdf(DVec3::new(r * phi.cos(), r * phi.sin(), z).as_vec3())
            },
            [(q(theta.0), q(theta.1.min(PI / 2.0))), (-dphi.min(PI), dphi.min(PI))],
            res,
            n,
            seed,
        )
    }
}

#[cfg(test)]
mod tests {
    use glam::{DVec2, DVec3};

    use super::test_support::chi2_window;
    use super::*;
    use crate::mc::chi2::{pdf_integral_square, sidak_alpha};

    const KINDS: [MicrofacetType; 2] = [MicrofacetType::Beckmann, MicrofacetType::Ggx];
    const ALPHAS: [(f32, f32); 4] = [(0.05, 0.05), (0.2, 0.2), (0.6, 0.6), (0.1, 0.4)];
    const THETAS_DEG: [f32; 4] = [0.0, 30.0, 60.0, 85.0];

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    fn zphi(z: f64, phi: f64) -> DVec3 {
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    }

    /// ∫ f dω over the upper hemisphere, as ∫∫ f dz dφ: a fine grid over the cap
    /// θ < atan(12 α) and a coarser one over the rest.
    fn hemisphere_integral(f: impl Fn(DVec3) -> f64, alpha: f32) -> f64 {
        let z0 = 1.0 / (1.0 + 144.0 * (alpha as f64).powi(2)).sqrt();
        let g = |p: DVec2| f(zphi(p.x, p.y));
        let tau = std::f64::consts::TAU;
        let cap = pdf_integral_square(g, [(z0, 1.0), (0.0, tau)], (400, 48));
        cap + pdf_integral_square(g, [(0.0, z0), (0.0, tau)], (100, 48))
    }

    #[test]
    fn render_bsdf_microfacet_projected_area_is_one() {
        for kind in KINDS {
            for (au, av) in ALPHAS {
                let md = Microfacet::new(kind, au, av, false);
                let total = hemisphere_integral(|m| (md.d(m.as_vec3()) * m.z as f32) as f64, au.min(av));
                assert!((total - 1.0).abs() < 1e-3, "{kind:?} α=({au},{av}): ∫D cos = {total}");
                // the visible-normal density integrates to 1 too (Beckmann: up to its G₁ fit)
                for theta in THETAS_DEG {
                    let wi = dir(theta, 40.0);
                    let mv = Microfacet::new(kind, au, av, true);
                    let total = hemisphere_integral(|m| mv.pdf(wi, m.as_vec3()) as f64, au.min(av));
                    // Beckmann's pdf uses the rational G₁ fit: ∫ = G₁_fit/G₁_exact, within 0.35 %
                    let norm = visible_normalisation(&mv, wi);
                    assert!((norm - 1.0).abs() < 3.5e-3, "{kind:?} α=({au},{av}) θi={theta}: G₁ fit off by {norm}");
                    let what = format!("{kind:?} α=({au},{av}) θi={theta}");
                    assert!((total * norm - 1.0).abs() < 1e-3, "{what}: ∫D_wi = {total} ({norm})");
                }
            }
        }
    }

    /// Chi-square of `sample` against `pdf` over the grid α × θi × visible: the micro-normal
    /// is histogrammed over the cap that holds nearly all of it (the rest goes to the
    /// harness's overflow cell). Beckmann's visible-normal pdf is rescaled by
    /// [`visible_normalisation`] (its G₁ fit), or the overflow cell would flag the 0.2 %.
    fn chi2_grid(kind: MicrofacetType) {
        let n_tests = ALPHAS.len() * THETAS_DEG.len() * 2;
        let level = sidak_alpha(0.01, KINDS.len() * n_tests);
        let mut min_p = f64::INFINITY;
        let mut seed = if kind == MicrofacetType::Ggx { 11 } else { 111 };
        for (au, av) in ALPHAS {
            for theta in THETAS_DEG {
                for visible in [true, false] {
                    let md = Microfacet::new(kind, au, av, visible);
                    let wi = dir(theta, 25.0);
                    let theta_max = 1.5 * (4.0 * au.max(av) as f64).atan();
                    let norm = visible_normalisation(&md, wi);
                    seed += 1;
                    let r = chi2_window(
                        |u| Some(md.sample(wi, u).0),
                        |m| md.pdf(wi, m) as f64 * norm,
                        (0.0, theta_max),
                        0.0,
                        std::f64::consts::PI,
                        (24, 40),
                        200_000,
                        seed,
                    );
                    assert!(r.passes(level), "{kind:?} α=({au},{av}) θi={theta} visible={visible}: {r}");
                    min_p = min_p.min(r.p_value);
                }
            }
        }
        eprintln!("microfacet {kind:?} chi-square: {n_tests} tests, min p = {min_p:.4} (level {level:.2e})");
    }

    #[test]
    fn render_bsdf_microfacet_chi2_beckmann() {
        chi2_grid(MicrofacetType::Beckmann);
    }

    #[test]
    fn render_bsdf_microfacet_chi2_ggx() {
        chi2_grid(MicrofacetType::Ggx);
    }

    #[test]
    fn render_bsdf_microfacet_sample_pdf_agree() {
        // the density `sample` returns is `pdf` at the sampled normal
        for kind in KINDS {
            for (au, av) in ALPHAS {
                for visible in [true, false] {
                    let md = Microfacet::new(kind, au, av, visible);
                    let wi = dir(50.0, 100.0);
                    for i in 0..64 {
                        let u = Vec2::new((i % 8) as f32 / 8.0 + 0.06, (i / 8) as f32 / 8.0 + 0.03);
                        let (m, pdf) = md.sample(wi, u);
                        assert!((m.length() - 1.0).abs() < 1e-5);
                        let p = md.pdf(wi, m);
                        assert!((pdf - p).abs() <= 1e-3 * p.max(1e-3), "{kind:?} {au} {av} {visible}: {pdf} vs {p}");
                    }
                }
            }
        }
    }

    #[test]
    fn render_bsdf_microfacet_clamps_alpha_and_edges() {
        let md = Microfacet::new(MicrofacetType::Ggx, 0.0, -1.0, true);
        assert_eq!((md.alpha_u, md.alpha_v), (MIN_ALPHA, MIN_ALPHA));
        for kind in KINDS {
            let md = Microfacet::new(kind, 0.3, 0.3, true);
            // lower hemisphere: no facets; back-facing: masked
            assert_eq!(md.d(Vec3::new(0.0, 0.6, -0.8)), 0.0);
            assert_eq!(md.d(Vec3::X), 0.0);
            assert_eq!(md.smith_g1(Vec3::new(0.8, 0.0, 0.6), Vec3::new(-0.8, 0.0, 0.6)), 0.0);
            assert_eq!(md.smith_g1(Vec3::Z, Vec3::new(0.6, 0.0, 0.8)), 1.0);
            // normal incidence samples are finite
            let (m, pdf) = md.sample(Vec3::Z, Vec2::new(0.5, 0.5));
            assert!(m.is_finite() && pdf.is_finite() && pdf > 0.0, "{m} {pdf}");
        }
    }

    /// Values from Mitsuba 3.9.1 (`scalar_rgb`), `mi.MicrofacetDistribution(type, α_u, α_v,
    /// sample_visible)`: eval(m), smith_g1(v, m), G(wi, wo, m), pdf(wi, m), sample(wi, u).
    #[test]
    fn render_bsdf_microfacet_matches_mitsuba() {
        let wi = Vec3::new(0.3, 0.2, 0.9).normalize();
        let wo = Vec3::new(-0.5, 0.1, 0.7).normalize();
        let m = (wi + wo).normalize();
        let u = Vec2::new(0.3, 0.7);
        // (kind, α_u, α_v, visible, D(m), G1(wi,m), G(wi,wo,m), pdf(wi,m), sample(wi,u) = (m, pdf))
        #[allow(clippy::type_complexity)]
        let cases: [(MicrofacetType, f32, f32, bool, f32, f32, f32, f32, [f32; 3], f32); 4] = MITSUBA;
        for (kind, au, av, vis, d, g1, g, pdf, sm, spdf) in cases {
            let md = Microfacet::new(kind, au, av, vis);
            let close = |a: f32, b: f32, what: &str| {
                let ok = (a - b).abs() <= 2e-5 * b.abs().max(1.0);
                assert!(ok, "{kind:?} ({au},{av}) {vis} {what}: {a} vs Mitsuba {b}")
            };
            close(md.d(m), d, "D");
            close(md.smith_g1(wi, m), g1, "G1");
            close(md.g(wi, wo, m), g, "G");
            close(md.pdf(wi, m), pdf, "pdf");
            let (m2, p2) = md.sample(wi, u);
            for c in 0..3 {
                close(m2[c], sm[c], "sampled m");
            }
            close(p2, spdf, "sampled pdf");
        }
    }

    #[allow(clippy::type_complexity)]
    const MITSUBA: [(MicrofacetType, f32, f32, bool, f32, f32, f32, f32, [f32; 3], f32); 4] = [
        (MicrofacetType::Ggx, 0.3, 0.1, true, 0.5383844, 0.9973902, 0.98614746, 0.51666754, [-0.078423634, 0.024903301, 0.9966091], 8.1815195),
        (MicrofacetType::Beckmann, 0.3, 0.1, true, 0.29447275, 1.0, 1.0, 0.28333405, [0.14579408, -0.02676607, 0.98895276], 8.353176),
        (MicrofacetType::Ggx, 0.25, 0.25, false, 1.5306671, 0.9975048, 0.98936886, 1.4880265, [-0.04991074, -0.1536094, 0.98687035], 2.5964856),
        (MicrofacetType::Beckmann, 0.2, 0.5, false, 1.7133753, 1.0, 1.0, 1.665645, [-0.03548395, -0.2730208, 0.9613535], 2.5078342),
    ];
}
