//! Thin dielectric sheet (Mitsuba 3's `thindielectric`): two parallel interfaces of relative
//! index η = int_ior / ext_ior, infinitesimally close, so a ray either mirrors or passes
//! straight through (wo = −wi: the two refractions cancel).
//!
//! With R = F(|cos θi|, η) for one interface, summing the internal bounces (each pass
//! through the second face transmits T = 1 − R, each internal reflection R):
//!   R' = R + T R T + T R³ T + … = R + T²R/(1 − R²) = 2R/(1 + R),  T' = 1 − R'.
//! Reflection is chosen with probability R' and transmission with T', so each carries its
//! colour as weight. Both lobes are Dirac (`delta`); no solid-angle compression (the ray
//! leaves into the medium it came from), so `eta` is 1. Symmetric in wi.z: the sheet has no
//! inside.
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `int_ior` | float or string | `bk7` (1.5046) | interior IOR: a number or a name (ior.rs) |
//! | `ext_ior` | float or string | `air` (1.000277) | exterior IOR |
//! | `specular_reflectance` | spectrum or texture | 1 | a factor on the reflected part (not physical) |
//! | `specular_transmittance` | spectrum or texture | 1 | a factor on the transmitted part (not physical) |

use glam::{Vec2, Vec3};

use super::fresnel::{fresnel_dielectric, reflect};
use super::ior::smooth_dielectric;
use super::types::{surface_bsdf, BsdfSample};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Built, Properties};
use crate::scene::texture::Color;
use crate::scene::texture::SurfaceContext;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinDielectric {
    /// Relative index of refraction int_ior / ext_ior.
    pub eta: f32,
    pub specular_reflectance: Color,
    pub specular_transmittance: Color,
}

impl ThinDielectric {
    /// Dirac lobes only: light sampling cannot help.
    pub fn is_smooth(&self) -> bool {
        false
    }

    /// R' = 2R/(1 + R), the sheet's total reflectance at `cos_theta_i`.
    #[inline]
    pub fn reflectance(&self, cos_theta_i: f32) -> f32 {
        let r = fresnel_dielectric(cos_theta_i.abs(), self.eta).0;
        r * (2.0 / (1.0 + r))
    }

    #[inline]
    pub fn eval(&self, _ctx: &SurfaceContext, _wi: Vec3, _wo: Vec3) -> Vec3 {
        Vec3::ZERO
    }

    #[inline]
    pub fn pdf(&self, _ctx: &SurfaceContext, _wi: Vec3, _wo: Vec3) -> f32 {
        0.0
    }

    /// Reflection if `u1 ≤ R'`, straight through otherwise (`u2` unused).
    #[inline]
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, u1: f32, _u2: Vec2) -> Option<BsdfSample> {
        let r = self.reflectance(wi.z);
        let sample = if u1 <= r {
            BsdfSample { wo: reflect(wi), pdf: r, weight: self.specular_reflectance.at(ctx), delta: true, eta: 1.0 }
        } else {
            BsdfSample { wo: -wi, pdf: 1.0 - r, weight: self.specular_transmittance.at(ctx), delta: true, eta: 1.0 }
        };
        (sample.pdf > 0.0).then_some(sample)
    }
}

surface_bsdf!(ThinDielectric);

/// The `thindielectric` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<ThinDielectric>> {
    Ok(smooth_dielectric(props, cx)?.map(|(eta, specular_reflectance, specular_transmittance)| ThinDielectric {
        eta,
        specular_reflectance,
        specular_transmittance,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;

    fn ctx() -> SurfaceContext<'static> {
        SurfaceContext::new(Vec2::ZERO, &[])
    }

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    /// R' = R + T²R/(1 − R²) by the series; reflection drawn with probability R'
    /// (binomial z-test); transmission straight through; white furnace exactly 1.
    #[test]
    fn render_bsdf_thindielectric_lobe_probabilities_and_furnace() {
        let n = 20_000;
        for &eta in &[1.5f32, 1.33, 2.4] {
            let b = ThinDielectric { eta, specular_reflectance: Color::Constant(Vec3::ONE), specular_transmittance: Color::Constant(Vec3::ONE) };
            for &theta in &[0.0f32, 30.0, 60.0, 85.0, 95.0, 120.0, 150.0, 180.0] {
                let wi = dir(theta, 70.0);
                let r1 = fresnel_dielectric(wi.z.abs(), eta).0 as f64;
                let t1 = 1.0 - r1;
                let series: f64 = r1 + (0..200).map(|k| t1 * t1 * r1.powi(2 * k + 1)).sum::<f64>();
                let rp = b.reflectance(wi.z) as f64;
                assert!((rp - series).abs() < 1e-6, "R' {rp} vs series {series}");
                assert!((rp - (r1 + t1 * t1 * r1 / (1.0 - r1 * r1))).abs() < 1e-6);
                let mut rng = Pcg32::new(5, theta as u64);
                let (mut reflected, mut sum) = (0usize, 0.0f64);
                for _ in 0..n {
                    let s = b.sample(&ctx(), wi, rng.next_f32(), Vec2::ZERO).unwrap();
                    assert!(s.delta && s.eta == 1.0 && s.weight == Vec3::ONE);
                    if s.wo == reflect(wi) {
                        reflected += 1;
                        assert_eq!(s.pdf, rp as f32);
                    } else {
                        assert_eq!(s.wo, -wi);
                        assert!((s.pdf - (1.0 - rp as f32)).abs() < 1e-7);
                    }
                    sum += s.weight.x as f64;
                }
                let z = (reflected as f64 - n as f64 * rp) / (n as f64 * rp * (1.0 - rp)).sqrt();
                assert!(z.abs() < 4.0, "eta {eta} θ {theta}: {reflected}/{n} reflected, R' = {rp}, z = {z}");
                assert_eq!(sum / n as f64, 1.0);
            }
        }
    }

    /// `mi.load_dict({'type': 'thindielectric', 'int_ior': η, 'ext_ior': 1.0,
    /// 'specular_reflectance': [0.9, 0.8, 0.7], 'specular_transmittance': [0.6, 0.5, 0.4]})`,
    /// `b.sample(mi.BSDFContext(), si, u1, [0.5, 0.5])` in Mitsuba 3.9.1 scalar_rgb:
    /// (wi, u1, η) → (wo, pdf, weight, bs.eta).
    #[test]
    fn render_bsdf_thindielectric_matches_mitsuba() {
        for &(wi, u1, eta, wo, pdf, weight, beta) in MITSUBA {
            let b = ThinDielectric {
                eta,
                specular_reflectance: Color::Constant(Vec3::new(0.9, 0.8, 0.7)),
                specular_transmittance: Color::Constant(Vec3::new(0.6, 0.5, 0.4)),
            };
            let s = b.sample(&ctx(), Vec3::from(wi), u1, Vec2::splat(0.5)).unwrap();
            let ok = (s.wo - Vec3::from(wo)).abs().max_element() < 2e-6
                && (s.pdf - pdf).abs() < 2e-6
                && (s.weight - Vec3::from(weight)).abs().max_element() < 2e-6
                && (s.eta - beta).abs() < 2e-6;
            assert!(ok, "wi {wi:?} u1 {u1} eta {eta}: ours {s:?}, Mitsuba wo {wo:?} pdf {pdf} weight {weight:?} eta {beta}");
        }
        assert!(!MITSUBA.is_empty());
    }

    #[allow(clippy::type_complexity)]
    const MITSUBA: &[([f32; 3], f32, f32, [f32; 3], f32, [f32; 3], f32)] = &[
        ([0.3094264, 0.20628427, 0.92827916], 0.02, 1.5, [-0.3094264, -0.20628427, 0.92827916], 0.077634856, [0.9, 0.8, 0.7], 1.0),
        ([0.3094264, 0.20628427, 0.92827916], 0.5, 1.5, [-0.3094264, -0.20628427, -0.92827916], 0.9223651, [0.6, 0.5, 0.4], 1.0),
        ([0.3094264, 0.20628427, 0.92827916], 0.97, 1.5, [-0.3094264, -0.20628427, -0.92827916], 0.9223651, [0.6, 0.5, 0.4], 1.0),
        ([0.9299812, -0.11624765, 0.34874293], 0.02, 1.5, [-0.9299812, 0.11624765, 0.34874293], 0.2846148, [0.9, 0.8, 0.7], 1.0),
        ([0.9299812, -0.11624765, 0.34874293], 0.5, 1.5, [-0.9299812, 0.11624765, -0.34874293], 0.7153852, [0.6, 0.5, 0.4], 1.0),
        ([0.9299812, -0.11624765, 0.34874293], 0.97, 1.5, [-0.9299812, 0.11624765, -0.34874293], 0.7153852, [0.6, 0.5, 0.4], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.02, 1.5, [-0.71713716, -0.35856858, -0.5976143], 0.12199863, [0.9, 0.8, 0.7], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.5, 1.5, [-0.71713716, -0.35856858, 0.5976143], 0.8780014, [0.6, 0.5, 0.4], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.97, 1.5, [-0.71713716, -0.35856858, 0.5976143], 0.8780014, [0.6, 0.5, 0.4], 1.0),
        ([0.09950372, 0.0, -0.9950372], 0.02, 1.5, [-0.09950372, -0.0, -0.9950372], 0.07692607, [0.9, 0.8, 0.7], 1.0),
        ([0.09950372, 0.0, -0.9950372], 0.5, 1.5, [-0.09950372, -0.0, 0.9950372], 0.92307395, [0.6, 0.5, 0.4], 1.0),
        ([0.09950372, 0.0, -0.9950372], 0.97, 1.5, [-0.09950372, -0.0, 0.9950372], 0.92307395, [0.6, 0.5, 0.4], 1.0),
        ([0.89553344, 0.39801487, -0.19900744], 0.02, 1.5, [-0.89553344, -0.39801487, -0.19900744], 0.50813323, [0.9, 0.8, 0.7], 1.0),
        ([0.89553344, 0.39801487, -0.19900744], 0.5, 1.5, [-0.89553344, -0.39801487, -0.19900744], 0.50813323, [0.9, 0.8, 0.7], 1.0),
        ([0.89553344, 0.39801487, -0.19900744], 0.97, 1.5, [-0.89553344, -0.39801487, 0.19900744], 0.49186677, [0.6, 0.5, 0.4], 1.0),
        ([0.3094264, 0.20628427, 0.92827916], 0.02, 0.7518797, [-0.3094264, -0.20628427, 0.92827916], 0.041245826, [0.9, 0.8, 0.7], 1.0),
        ([0.3094264, 0.20628427, 0.92827916], 0.5, 0.7518797, [-0.3094264, -0.20628427, -0.92827916], 0.9587542, [0.6, 0.5, 0.4], 1.0),
        ([0.3094264, 0.20628427, 0.92827916], 0.97, 0.7518797, [-0.3094264, -0.20628427, -0.92827916], 0.9587542, [0.6, 0.5, 0.4], 1.0),
        ([0.9299812, -0.11624765, 0.34874293], 0.02, 0.7518797, [-0.9299812, 0.11624765, 0.34874293], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.9299812, -0.11624765, 0.34874293], 0.5, 0.7518797, [-0.9299812, 0.11624765, 0.34874293], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.9299812, -0.11624765, 0.34874293], 0.97, 0.7518797, [-0.9299812, 0.11624765, 0.34874293], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.02, 0.7518797, [-0.71713716, -0.35856858, -0.5976143], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.5, 0.7518797, [-0.71713716, -0.35856858, -0.5976143], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.97, 0.7518797, [-0.71713716, -0.35856858, -0.5976143], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.09950372, 0.0, -0.9950372], 0.02, 0.7518797, [-0.09950372, -0.0, -0.9950372], 0.039336294, [0.9, 0.8, 0.7], 1.0),
        ([0.09950372, 0.0, -0.9950372], 0.5, 0.7518797, [-0.09950372, -0.0, 0.9950372], 0.9606637, [0.6, 0.5, 0.4], 1.0),
        ([0.09950372, 0.0, -0.9950372], 0.97, 0.7518797, [-0.09950372, -0.0, 0.9950372], 0.9606637, [0.6, 0.5, 0.4], 1.0),
        ([0.89553344, 0.39801487, -0.19900744], 0.02, 0.7518797, [-0.89553344, -0.39801487, -0.19900744], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.89553344, 0.39801487, -0.19900744], 0.5, 0.7518797, [-0.89553344, -0.39801487, -0.19900744], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.89553344, 0.39801487, -0.19900744], 0.97, 0.7518797, [-0.89553344, -0.39801487, -0.19900744], 1.0, [0.9, 0.8, 0.7], 1.0),
    ];
}
