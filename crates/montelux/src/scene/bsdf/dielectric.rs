//! Smooth dielectric interface (Mitsuba 3's `dielectric`): a Dirac mirror lobe and a Dirac
//! Snell lobe, with η = int_ior / ext_ior and the normal pointing outside (wi.z < 0: the ray
//! arrives from inside and η_it = 1/η).
//!
//! With F = F(cos θi, η) (see `fresnel`), reflection is chosen with probability F and
//! refraction with 1 − F, so each carries weight 1 (times its colour): the Fresnel factor
//! and the lobe probability cancel. Refracted radiance is compressed by the change of solid
//! angle, L_t = (η_ti)² L_i along the direction of travel (radiance transport; Mitsuba's
//! `TransportMode::Radiance`), so the refraction weight is specular_transmittance · η_ti².
//! `eval` and `pdf` are zero (the lobes are Dirac); `sample` reports `delta` and the lobe
//! probability as its pdf, and `eta` = η_it on refraction (1 on reflection).
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `int_ior` | float or string | `bk7` (1.5046) | interior IOR: a number or a name (ior.rs) |
//! | `ext_ior` | float or string | `air` (1.000277) | exterior IOR |
//! | `specular_reflectance` | spectrum or texture | 1 | a factor on the reflected part (not physical) |
//! | `specular_transmittance` | spectrum or texture | 1 | a factor on the transmitted part (not physical) |

use glam::{Vec2, Vec3};

use super::fresnel::{fresnel_dielectric, reflect, refract};
use super::ior::smooth_dielectric;
use super::types::{surface_bsdf, BsdfSample};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Built, Properties};
use crate::scene::texture::Color;
use crate::scene::texture::SurfaceContext;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dielectric {
    /// Relative index of refraction int_ior / ext_ior.
    pub eta: f32,
    pub specular_reflectance: Color,
    pub specular_transmittance: Color,
}

impl Dielectric {
    /// Dirac lobes only: light sampling cannot help.
    pub fn is_smooth(&self) -> bool {
        false
    }

    #[inline]
    pub fn eval(&self, _ctx: &SurfaceContext, _wi: Vec3, _wo: Vec3) -> Vec3 {
        Vec3::ZERO
    }

    #[inline]
    pub fn pdf(&self, _ctx: &SurfaceContext, _wi: Vec3, _wo: Vec3) -> f32 {
        0.0
    }

    /// Reflection if `u1 ≤ F`, refraction otherwise (`u2` unused).
    #[inline]
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, u1: f32, _u2: Vec2) -> Option<BsdfSample> {
        let (r, cos_theta_t, eta_it, eta_ti) = fresnel_dielectric(wi.z, self.eta);
        let sample = if u1 <= r {
            BsdfSample { wo: reflect(wi), pdf: r, weight: self.specular_reflectance.at(ctx), delta: true, eta: 1.0 }
        } else {
            BsdfSample {
                wo: refract(wi, cos_theta_t, eta_ti),
                pdf: 1.0 - r,
                weight: self.specular_transmittance.at(ctx) * (eta_ti * eta_ti),
                delta: true,
                eta: eta_it,
            }
        };
        (sample.pdf > 0.0).then_some(sample)
    }
}

surface_bsdf!(Dielectric);

/// The `dielectric` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Dielectric>> {
    Ok(smooth_dielectric(props, cx)?.map(|(eta, specular_reflectance, specular_transmittance)| Dielectric {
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

    fn glass(eta: f32) -> Dielectric {
        Dielectric { eta, specular_reflectance: Color::Constant(Vec3::ONE), specular_transmittance: Color::Constant(Vec3::ONE) }
    }

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    /// Reflection is drawn with probability F (binomial z-test), the directions obey the
    /// mirror law and Snell's law, and the weights are the colours (η_ti² on refraction), so
    /// that the furnace mean with η_ti² undone is exactly 1.
    #[test]
    fn render_bsdf_dielectric_lobe_probabilities_weights_and_furnace() {
        let n = 20_000;
        for &eta in &[1.5f32, 1.0 / 1.33] {
            let b = glass(eta);
            for &theta in &[0.0f32, 30.0, 60.0, 85.0, 95.0, 120.0, 150.0, 180.0] {
                let wi = dir(theta, 40.0);
                let (f, _, eta_it, _) = fresnel_dielectric(wi.z, eta);
                let mut rng = Pcg32::new(11, theta as u64);
                let (mut reflected, mut sum, mut sum2) = (0usize, 0.0f64, 0.0f64);
                for _ in 0..n {
                    let s = b.sample(&ctx(), wi, rng.next_f32(), Vec2::ZERO).unwrap();
                    assert!(s.delta && (s.wo.length() - 1.0).abs() < 1e-5);
                    let is_r = s.wo.z * wi.z > 0.0;
                    if is_r {
                        reflected += 1;
                        assert!((s.wo - Vec3::new(-wi.x, -wi.y, wi.z)).length() < 1e-6);
                        assert_eq!((s.pdf, s.eta, s.weight), (f, 1.0, Vec3::ONE));
                    } else {
                        // Snell: n_i sin θi = n_t sin θt, in the plane of incidence
                        let (si, so) = (wi.truncate(), s.wo.truncate());
                        assert!((si.length() - eta_it * so.length()).abs() < 1e-5);
                        assert!(si.dot(so) <= 0.0);
                        assert!((s.pdf - (1.0 - f)).abs() < 1e-7 && s.eta == eta_it);
                        assert!((s.weight - Vec3::splat(1.0 / (eta_it * eta_it))).abs().max_element() < 1e-6);
                    }
                    let w = if is_r { s.weight.x } else { s.weight.x * s.eta * s.eta } as f64;
                    sum += w;
                    sum2 += w * w;
                    assert_eq!(b.eval(&ctx(), wi, s.wo), Vec3::ZERO);
                    assert_eq!(b.pdf(&ctx(), wi, s.wo), 0.0);
                }
                let z = (reflected as f64 - n as f64 * f as f64) / (n as f64 * f as f64 * (1.0 - f as f64)).sqrt().max(1e-12);
                assert!(z.abs() < 4.0 || (f == 1.0 && reflected == n), "eta {eta} θ {theta}: {reflected}/{n} reflected, F = {f}, z = {z}");
                let mean = sum / n as f64;
                let sigma = ((sum2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
                assert!((mean - 1.0).abs() <= 4.0 * sigma + 1e-6, "furnace {mean} ± {sigma}");
            }
        }
        assert!(!glass(1.5).is_smooth());
    }

    #[test]
    fn render_bsdf_dielectric_colours_and_index_matched() {
        let b = Dielectric {
            eta: 1.5,
            specular_reflectance: Color::Constant(Vec3::new(0.9, 0.8, 0.7)),
            specular_transmittance: Color::Constant(Vec3::new(0.6, 0.5, 0.4)),
        };
        let wi = dir(30.0, 0.0);
        let r = b.sample(&ctx(), wi, 0.0, Vec2::ZERO).unwrap();
        assert_eq!(r.weight, Vec3::new(0.9, 0.8, 0.7));
        let t = b.sample(&ctx(), wi, 0.99, Vec2::ZERO).unwrap();
        assert!((t.weight - Vec3::new(0.6, 0.5, 0.4) / 2.25).abs().max_element() < 1e-6);
        // η = 1: always straight through, weight 1.
        let s = glass(1.0).sample(&ctx(), wi, 0.5, Vec2::ZERO).unwrap();
        assert!((s.wo + wi).length() < 1e-6 && s.weight == Vec3::ONE && s.pdf == 1.0);
    }

    /// `mi.load_dict({'type': 'dielectric', 'int_ior': 1.5, 'ext_ior': 1.0,
    /// 'specular_reflectance': [0.9, 0.8, 0.7], 'specular_transmittance': [0.6, 0.5, 0.4]})`,
    /// `b.sample(mi.BSDFContext(), si, u1, [0.5, 0.5])` in Mitsuba 3.9.1 scalar_rgb:
    /// (wi, u1, eta) → (wo, pdf, weight, bs.eta).
    #[test]
    fn render_bsdf_dielectric_matches_mitsuba() {
        for &(wi, u1, eta, wo, pdf, weight, beta) in MITSUBA {
            let b = Dielectric {
                eta,
                specular_reflectance: Color::Constant(Vec3::new(0.9, 0.8, 0.7)),
                specular_transmittance: Color::Constant(Vec3::new(0.6, 0.5, 0.4)),
            };
            let wi = Vec3::from(wi);
            let s = b.sample(&ctx(), wi, u1, Vec2::splat(0.5)).unwrap();
            let ok = (s.wo - Vec3::from(wo)).abs().max_element() < 2e-6
                && (s.pdf - pdf).abs() < 2e-6
                && (s.weight - Vec3::from(weight)).abs().max_element() < 2e-6
                && (s.eta - beta).abs() < 2e-6;
            assert!(ok, "wi {wi} u1 {u1} eta {eta}: ours {s:?}, Mitsuba wo {wo:?} pdf {pdf} weight {weight:?} eta {beta}");
        }
        assert!(!MITSUBA.is_empty());
    }

    #[allow(clippy::type_complexity)]
    const MITSUBA: &[([f32; 3], f32, f32, [f32; 3], f32, [f32; 3], f32)] = &[
        ([0.3094264, 0.20628427, 0.92827916], 0.02, 1.5, [-0.3094264, -0.20628427, 0.92827916], 0.040385075, [0.9, 0.8, 0.7], 1.0),
        ([0.3094264, 0.20628427, 0.92827916], 0.5, 1.5, [-0.20628427, -0.13752285, -0.9687798], 0.95961493, [0.2666667, 0.22222224, 0.1777778], 1.5),
        ([0.3094264, 0.20628427, 0.92827916], 0.97, 1.5, [-0.20628427, -0.13752285, -0.9687798], 0.95961493, [0.2666667, 0.22222224, 0.1777778], 1.5),
        ([0.9299812, -0.11624765, 0.34874293], 0.02, 1.5, [-0.9299812, 0.11624765, 0.34874293], 0.16591887, [0.9, 0.8, 0.7], 1.0),
        ([0.9299812, -0.11624765, 0.34874293], 0.5, 1.5, [-0.6199875, 0.077498436, -0.780775], 0.8340811, [0.2666667, 0.22222224, 0.1777778], 1.5),
        ([0.9299812, -0.11624765, 0.34874293], 0.97, 1.5, [-0.6199875, 0.077498436, -0.780775], 0.8340811, [0.2666667, 0.22222224, 0.1777778], 1.5),
        ([0.71713716, 0.35856858, -0.5976143], 0.02, 1.5, [-0.71713716, -0.35856858, -0.5976143], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.5, 1.5, [-0.71713716, -0.35856858, -0.5976143], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.97, 1.5, [-0.71713716, -0.35856858, -0.5976143], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.09950372, 0.0, -0.9950372], 0.02, 1.5, [-0.09950372, -0.0, -0.9950372], 0.040008344, [0.9, 0.8, 0.7], 1.0),
        ([0.09950372, 0.0, -0.9950372], 0.5, 1.5, [-0.14925557, -0.0, 0.9887987], 0.95999163, [1.35, 1.125, 0.90000004], 0.6666667),
        ([0.09950372, 0.0, -0.9950372], 0.97, 1.5, [-0.14925557, -0.0, 0.9887987], 0.95999163, [1.35, 1.125, 0.90000004], 0.6666667),
        ([0.89553344, 0.39801487, -0.19900744], 0.02, 1.5, [-0.89553344, -0.39801487, -0.19900744], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.89553344, 0.39801487, -0.19900744], 0.5, 1.5, [-0.89553344, -0.39801487, -0.19900744], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.89553344, 0.39801487, -0.19900744], 0.97, 1.5, [-0.89553344, -0.39801487, -0.19900744], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.3094264, 0.20628427, 0.92827916], 0.02, 0.7518797, [-0.3094264, -0.20628427, 0.92827916], 0.021057172, [0.9, 0.8, 0.7], 1.0),
        ([0.3094264, 0.20628427, 0.92827916], 0.5, 0.7518797, [-0.4115371, -0.2743581, -0.8691174], 0.9789428, [1.0613401, 0.8844501, 0.70756006], 0.7518797),
        ([0.3094264, 0.20628427, 0.92827916], 0.97, 0.7518797, [-0.4115371, -0.2743581, -0.8691174], 0.9789428, [1.0613401, 0.8844501, 0.70756006], 0.7518797),
        ([0.9299812, -0.11624765, 0.34874293], 0.02, 0.7518797, [-0.9299812, 0.11624765, 0.34874293], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.9299812, -0.11624765, 0.34874293], 0.5, 0.7518797, [-0.9299812, 0.11624765, 0.34874293], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.9299812, -0.11624765, 0.34874293], 0.97, 0.7518797, [-0.9299812, 0.11624765, 0.34874293], 1.0, [0.9, 0.8, 0.7], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.02, 0.7518797, [-0.71713716, -0.35856858, -0.5976143], 0.03904717, [0.9, 0.8, 0.7], 1.0),
        ([0.71713716, 0.35856858, -0.5976143], 0.5, 0.7518797, [-0.53920084, -0.26960042, 0.7978584], 0.9609528, [0.33919385, 0.28266153, 0.22612922], 1.33),
        ([0.71713716, 0.35856858, -0.5976143], 0.97, 0.7518797, [-0.53920084, -0.26960042, 0.7978584], 0.9609528, [0.33919385, 0.28266153, 0.22612922], 1.33),
        ([0.09950372, 0.0, -0.9950372], 0.02, 0.7518797, [-0.09950372, -0.0, -0.9950372], 0.0200604, [0.9, 0.8, 0.7], 1.0),
        ([0.09950372, 0.0, -0.9950372], 0.5, 0.7518797, [-0.074814826, -0.0, 0.99719745], 0.9799396, [0.33919385, 0.28266153, 0.22612922], 1.33),
        ([0.09950372, 0.0, -0.9950372], 0.97, 0.7518797, [-0.074814826, -0.0, 0.99719745], 0.9799396, [0.33919385, 0.28266153, 0.22612922], 1.33),
        ([0.89553344, 0.39801487, -0.19900744], 0.02, 0.7518797, [-0.89553344, -0.39801487, -0.19900744], 0.29886082, [0.9, 0.8, 0.7], 1.0),
        ([0.89553344, 0.39801487, -0.19900744], 0.5, 0.7518797, [-0.6733334, -0.2992593, 0.6760665], 0.7011392, [0.33919385, 0.28266153, 0.22612922], 1.33),
        ([0.89553344, 0.39801487, -0.19900744], 0.97, 0.7518797, [-0.6733334, -0.2992593, 0.6760665], 0.7011392, [0.33919385, 0.28266153, 0.22612922], 1.33),
    ];
}
