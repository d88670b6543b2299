//! Opacity masks (Mitsuba 3's `mask`, v3.9.1): the nested BSDF weighted by the opacity
//! a ∈ [0, 1] (the texture value clamped), mixed with a null interface that lets light
//! through unchanged:
//!
//!   f(wi, wo) = a · f_nested(wi, wo)  +  (1 − a) · δ(wo + wi)
//!   eval = a · eval_nested,  pdf = a · pdf_nested   (the null lobe is a Dirac: never evaluated)
//!   sample: u₁ < a → the nested BSDF with u₁/a, its pdf times a and its weight unchanged
//!           (a·f / (a·pdf)); otherwise the null lobe: wo = −wi, probability 1 − a, weight 1,
//!           η = 1, a Dirac sample (Mitsuba's `BSDFFlags::Null`).
//!   null transmission (what a shadow ray would see through it): 1 − a (1 − T_nested).
//!
//! In Mitsuba's `path` integrator a null sample is an ordinary bounce of the path: it counts
//! towards max_depth and Russian roulette (depth += 1), the throughput is multiplied by its
//! weight 1, and since Null ⊂ Delta the next emitter hit takes no MIS (prev_bsdf_delta, pdf
//! 1 − a); only `valid_ray` (the pixel's alpha) ignores it. Emitter sampling happens at the
//! mask when the nested BSDF is smooth, with bsdf_pdf = a · pdf_nested. Shadow rays treat the
//! masked surface as opaque (scene.ray_test has no alpha test).
//! The sample is seen from either side: Mitsuba's null component is FrontSide | BackSide.
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `opacity` | float or texture | 0.5 | α: the fraction of light that meets the nested BSDF |
//! | (nested) | bsdf | — | the BSDF masked |

use glam::{Vec2, Vec3};

use super::nested::{nested_bsdfs, BsdfContext, InContext, NestedBsdf};
use super::types::{Bsdf, BsdfSample, MaterialContext};
use crate::scene::error::SceneResult;
use crate::scene::properties::{scalar, Built, Properties};
use crate::scene::texture::Scalar;

/// The opacity Mitsuba uses: the texture value clamped to [0, 1] (NaN → 0).
#[inline]
pub fn opacity(value: f32) -> f32 {
    if value >= 1.0 {
        1.0
    } else if value > 0.0 {
        value
    } else {
        0.0
    }
}

/// a · eval_nested (`opacity` already clamped).
#[inline]
pub fn eval<B: NestedBsdf + ?Sized>(opacity: f32, nested: &B, wi: Vec3, wo: Vec3) -> Vec3 {
    nested.eval(wi, wo) * opacity
}

/// a · pdf_nested.
#[inline]
pub fn pdf<B: NestedBsdf + ?Sized>(opacity: f32, nested: &B, wi: Vec3, wo: Vec3) -> f32 {
    nested.pdf(wi, wo) * opacity
}

/// The null lobe's sample: straight through.
#[inline]
pub fn null_sample(opacity: f32, wi: Vec3) -> BsdfSample {
    BsdfSample { wo: -wi, pdf: 1.0 - opacity, weight: Vec3::ONE, delta: true, eta: 1.0 }
}

/// A direction: the nested BSDF's with probability a, straight through otherwise.
#[inline]
pub fn sample<B: NestedBsdf + ?Sized>(opacity: f32, nested: &B, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
    if u1 < opacity {
        let s = nested.sample(wi, u1 / opacity, u2)?;
        Some(BsdfSample { pdf: s.pdf * opacity, ..s })
    } else {
        Some(null_sample(opacity, wi))
    }
}

/// Transmission through the surface along a straight line (Mitsuba's
/// `eval_null_transmission`), given the nested BSDF's own (0 for ordinary BSDFs).
#[inline]
pub fn null_transmission(opacity: f32, nested_null_transmission: Vec3) -> Vec3 {
    Vec3::ONE - opacity * (Vec3::ONE - nested_null_transmission)
}

/// Opacity-weighted mix of `nested` and a pass-through (null) interface.
#[derive(Clone, Debug, PartialEq)]
pub struct Mask<B> {
    pub opacity: Scalar,
    pub nested: Box<B>,
}

impl<B: Bsdf> Bsdf for Mask<B> {
    fn is_smooth(&self) -> bool {
        self.nested.is_smooth()
    }
    fn eval(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3 {
        eval(opacity(mc.scalar(&self.opacity)), &InContext(&*self.nested, mc), wi, wo)
    }
    fn pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32 {
        pdf(opacity(mc.scalar(&self.opacity)), &InContext(&*self.nested, mc), wi, wo)
    }
    fn sample(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        sample(opacity(mc.scalar(&self.opacity)), &InContext(&*self.nested, mc), wi, u1, u2)
    }
    fn may_pass(&self) -> bool {
        true
    }
    fn null_transmission(&self, mc: &MaterialContext) -> Vec3 {
        null_transmission(opacity(mc.scalar(&self.opacity)), self.nested.null_transmission(mc))
    }
}

/// The `mask` plugin (parameters in the header).
pub fn from_properties<M>(props: &Properties, cx: &mut dyn BsdfContext<M>) -> SceneResult<Built<Mask<M>>> {
    let opacity = props.float_param(cx, "opacity", Some(0.5))?;
    let nested = nested_bsdfs(props, cx, 1)?[0];
    let opacity = scalar(cx, &opacity, "mask opacity", true);
    Ok((|| Ok(Mask { opacity: opacity?, nested: Box::new(cx.material(nested)?) }))())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;
    use crate::scene::bsdf::nested::testing::{binomial_z, Lambert};

    #[test]
    fn render_bsdf_mask_sampling_probability_and_mixing() {
        let lambert = Lambert(Vec3::new(0.2, 0.5, 0.8));
        let wi = Vec3::new(0.3, -0.2, 0.9).normalize();
        for a in [0.0f32, 0.3, 0.75, 1.0] {
            let mut rng = Pcg32::new(11, (a * 100.0) as u64);
            let n = 40_000u64;
            let (mut null, mut failed) = (0u64, 0u64);
            for _ in 0..n {
                // None: the nested sampler's own failure (a direction on the horizon)
                let Some(s) = sample(a, &lambert, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())) else {
                    failed += 1;
                    continue;
                };
                if s.delta {
                    null += 1;
                    assert_eq!((s.wo, s.weight, s.eta), (-wi, Vec3::ONE, 1.0));
                    assert!((s.pdf - (1.0 - a)).abs() < 1e-7);
                } else {
                    // the nested sample: pdf scaled by a, weight = eval / pdf unchanged
                    assert!((s.pdf - pdf(a, &lambert, wi, s.wo)).abs() < 1e-5);
                    assert!((eval(a, &lambert, wi, s.wo) / s.pdf - s.weight).abs().max_element() < 1e-4);
                    assert!((s.weight - lambert.0).abs().max_element() < 1e-6);
                }
            }
            assert!(failed * 1000 < n, "opacity {a}: {failed} failed nested samples");
            let p = 1.0 - a as f64;
            if p == 0.0 || p == 1.0 {
                assert_eq!(null, (p * n as f64) as u64, "opacity {a}");
            } else {
                let z = binomial_z(null, n, p);
                assert!(z < 4.0, "opacity {a}: {null}/{n} null samples, z = {z}");
            }
        }
        let wo = Vec3::new(-0.4, 0.1, 0.8).normalize();
        assert!((eval(0.3, &lambert, wi, wo) - 0.3 * lambert.eval(wi, wo)).length() < 1e-7);
        assert!((pdf(0.3, &lambert, wi, wo) - 0.3 * lambert.pdf(wi, wo)).abs() < 1e-7);
        // from behind: the one-sided nested BSDF gives nothing, the null lobe still passes
        let s = sample(0.4, &lambert, -wi, 0.9, Vec2::splat(0.5)).unwrap();
        assert!(s.delta && s.wo == wi);
        assert!(sample(0.4, &lambert, -wi, 0.1, Vec2::splat(0.5)).is_none());
        assert_eq!(null_transmission(0.25, Vec3::ZERO), Vec3::splat(0.75));
        assert_eq!((opacity(1.5), opacity(-0.1), opacity(f32::NAN), opacity(0.4)), (1.0, 0.0, 0.0, 0.4));
    }
}
