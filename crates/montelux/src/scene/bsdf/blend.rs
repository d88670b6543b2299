//! Blended BSDFs (Mitsuba 3's `blendbsdf`, v3.9.1): with the weight w ∈ [0, 1] (the
//! texture value clamped),
//!
//!   eval = (1 − w) eval₀ + w eval₁,   pdf = (1 − w) pdf₀ + w pdf₁.
//!
//! Sampling picks BSDF 1 when u₁ ≤ w (reusing u₁/w), BSDF 0 otherwise (with
//! (u₁ − w)/(1 − w)), and — as Mitsuba does — returns the direction with the mixture's
//! density and weight: for a direction wo drawn by BSDF k with pdf p_k and weight r_k,
//!
//!   pdf = (1 − w) p₀ + w p₁,   weight = ((1 − w) e₀ + w e₁) / pdf,
//!
//! where the drawing BSDF contributes e_k = r_k p_k (its eval, recovered from its weight)
//! and the other one its eval and pdf at wo (weight 0 when pdf ≤ 0). The sample keeps the
//! drawing BSDF's other fields (Dirac, η). For a Dirac sample p_k is a probability and the
//! other BSDF's density and value are added to it unchanged — Mitsuba's formula, kept.
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `weight` | float or texture | required | w: the weight of the second BSDF |
//! | (nested) | two bsdfs | — | f₀ and f₁ |

use glam::{Vec2, Vec3};

use super::nested::{nested_bsdfs, BsdfContext, InContext, NestedBsdf};
use super::types::{Bsdf, BsdfSample, MaterialContext};
use crate::scene::error::SceneResult;
use crate::scene::properties::{scalar, Built, Properties};
use crate::scene::texture::Scalar;

/// The weight Mitsuba uses: the texture value clamped to [0, 1] (NaN → 0).
#[inline]
pub fn weight(value: f32) -> f32 {
    super::mask::opacity(value)
}

#[inline]
pub fn eval<B0: NestedBsdf + ?Sized, B1: NestedBsdf + ?Sized>(weight: f32, b0: &B0, b1: &B1, wi: Vec3, wo: Vec3) -> Vec3 {
    b0.eval(wi, wo) * (1.0 - weight) + b1.eval(wi, wo) * weight
}

#[inline]
pub fn pdf<B0: NestedBsdf + ?Sized, B1: NestedBsdf + ?Sized>(weight: f32, b0: &B0, b1: &B1, wi: Vec3, wo: Vec3) -> f32 {
    b0.pdf(wi, wo) * (1.0 - weight) + b1.pdf(wi, wo) * weight
}

pub fn sample<B0: NestedBsdf + ?Sized, B1: NestedBsdf + ?Sized>(weight: f32, b0: &B0, b1: &B1, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
    let w = weight;
    // (w = 0 and u₁ = 0 would pick BSDF 1 with 0/0 in Mitsuba; BSDF 0 here)
    let first = u1 > w || w <= 0.0;
    let (s, other_eval, other_pdf, own_w) = if first {
        let s = b0.sample(wi, (u1 - w) / (1.0 - w), u2)?;
        (s, b1.eval(wi, s.wo), b1.pdf(wi, s.wo), 1.0 - w)
    } else {
        let s = b1.sample(wi, u1 / w, u2)?;
        (s, b0.eval(wi, s.wo), b0.pdf(wi, s.wo), w)
    };
    let pdf = own_w * s.pdf + (1.0 - own_w) * other_pdf;
    let value = own_w * s.weight * s.pdf + (1.0 - own_w) * other_eval;
    let weight = if pdf > 0.0 { value / pdf } else { Vec3::ZERO };
    Some(BsdfSample { pdf, weight, ..s })
}

/// (1 − w)·f₀ + w·f₁.
#[derive(Clone, Debug, PartialEq)]
pub struct Blend<B> {
    pub weight: Scalar,
    pub bsdfs: Box<[B; 2]>,
}

impl<B: Bsdf> Blend<B> {
    fn parts<'a, 'b>(&'a self, mc: &'a MaterialContext<'b>) -> (f32, InContext<'a, 'b, B>, InContext<'a, 'b, B>) {
        (weight(mc.scalar(&self.weight)), InContext(&self.bsdfs[0], mc), InContext(&self.bsdfs[1], mc))
    }
}

impl<B: Bsdf> Bsdf for Blend<B> {
    fn is_smooth(&self) -> bool {
        self.bsdfs[0].is_smooth() || self.bsdfs[1].is_smooth()
    }
    fn eval(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3 {
        let (w, b0, b1) = self.parts(mc);
        eval(w, &b0, &b1, wi, wo)
    }
    fn pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32 {
        let (w, b0, b1) = self.parts(mc);
        pdf(w, &b0, &b1, wi, wo)
    }
    fn sample(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        let (w, b0, b1) = self.parts(mc);
        sample(w, &b0, &b1, wi, u1, u2)
    }
    fn may_pass(&self) -> bool {
        self.bsdfs[0].may_pass() || self.bsdfs[1].may_pass()
    }
    fn null_transmission(&self, mc: &MaterialContext) -> Vec3 {
        let w = weight(mc.scalar(&self.weight));
        self.bsdfs[0].null_transmission(mc) * (1.0 - w) + self.bsdfs[1].null_transmission(mc) * w
    }
}

/// The `blendbsdf` plugin (parameters in the header).
pub fn from_properties<M>(props: &Properties, cx: &mut dyn BsdfContext<M>) -> SceneResult<Built<Blend<M>>> {
    let weight = props.float_param(cx, "weight", None)?;
    let v = nested_bsdfs(props, cx, 2)?;
    let weight = scalar(cx, &weight, "blendbsdf weight", true);
    Ok((|| Ok(Blend { weight: weight?, bsdfs: Box::new([cx.material(v[0])?, cx.material(v[1])?]) }))())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;
    use crate::scene::bsdf::nested::testing::{binomial_z, Lambert, Mirror};
    use crate::scene::bsdf::nested::FnBsdf;

    /// A glossy-ish lobe with a pdf ≠ the Lambert one: f = k (n + 1)/(2π) cosⁿ θo, sampled
    /// by its own cosⁿ distribution (tags its samples with η = 2 to tell them apart).
    fn phong(n: f32, k: f32) -> impl NestedBsdf {
        let pdf = move |wi: Vec3, wo: Vec3| if wi.z > 0.0 && wo.z > 0.0 { (n + 1.0) / std::f32::consts::TAU * wo.z.powf(n) } else { 0.0 };
        FnBsdf(
            move |wi: Vec3, wo: Vec3| Vec3::splat(k * pdf(wi, wo)),
            pdf,
            move |wi: Vec3, _u1: f32, u2: Vec2| {
                if wi.z <= 0.0 {
                    return None;
                }
                let cos = u2.x.powf(1.0 / (n + 1.0));
                let sin = (1.0 - cos * cos).max(0.0).sqrt();
                let phi = std::f32::consts::TAU * u2.y;
                let wo = Vec3::new(sin * phi.cos(), sin * phi.sin(), cos);
                let p = pdf(wi, wo);
                (p > 0.0).then_some(BsdfSample { wo, pdf: p, weight: Vec3::splat(k), delta: false, eta: 2.0 })
            },
        )
    }

    #[test]
    fn render_bsdf_blend_sampling_probability_and_mixing() {
        let b0 = Lambert(Vec3::new(0.2, 0.5, 0.8));
        let b1 = phong(8.0, 0.9);
        let wi = Vec3::new(0.2, 0.1, 0.95).normalize();
        for w in [0.0f32, 0.25, 0.6, 1.0] {
            let mut rng = Pcg32::new(17, (w * 100.0) as u64);
            let n = 40_000u64;
            let mut from1 = 0u64;
            for _ in 0..n {
                let s = sample(w, &b0, &b1, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())).unwrap();
                if s.eta == 2.0 {
                    from1 += 1;
                }
                // one-sample mixture: pdf and weight of the blend at the sampled direction
                let p = pdf(w, &b0, &b1, wi, s.wo);
                assert!((s.pdf - p).abs() <= 1e-4 * p.max(1.0), "w {w}: {} vs {p}", s.pdf);
                let e = eval(w, &b0, &b1, wi, s.wo) / p;
                assert!((e - s.weight).abs().max_element() <= 1e-3 * e.max_element().max(1.0), "w {w}: {e} vs {}", s.weight);
            }
            let z = if w == 0.0 || w == 1.0 {
                assert_eq!(from1, (w as f64 * n as f64) as u64);
                0.0
            } else {
                binomial_z(from1, n, w as f64)
            };
            assert!(z < 4.0, "w {w}: {from1}/{n} from BSDF 1, z = {z}");
        }
        let wo = Vec3::new(-0.3, 0.4, 0.8).normalize();
        assert!((eval(0.25, &b0, &b1, wi, wo) - (0.75 * b0.eval(wi, wo) + 0.25 * b1.eval(wi, wo))).length() < 1e-6);
        assert!((pdf(0.25, &b0, &b1, wi, wo) - (0.75 * b0.pdf(wi, wo) + 0.25 * b1.pdf(wi, wo))).abs() < 1e-6);
        // a Dirac partner keeps its flags; with a smooth partner Mitsuba's mixed weight
        let m = Mirror(Vec3::splat(0.8));
        let s = sample(0.5, &b0, &m, wi, 0.2, Vec2::splat(0.5)).unwrap();
        assert!(s.delta && s.wo == Vec3::new(-wi.x, -wi.y, wi.z));
        let expect = (0.5 * Vec3::splat(0.8) * 1.0 + 0.5 * b0.eval(wi, s.wo)) / (0.5 * 1.0 + 0.5 * b0.pdf(wi, s.wo));
        assert!((s.weight - expect).length() < 1e-6 && (s.pdf - (0.5 + 0.5 * b0.pdf(wi, s.wo))).abs() < 1e-6);
        assert_eq!(weight(2.0), 1.0);
    }
}
