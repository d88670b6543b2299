//! What the wrapping BSDFs (mask, blendbsdf, normalmap, bumpmap) need of the BSDFs they
//! nest: the three queries of `render::material`, in the nested BSDF's local frame (z = its
//! shading normal, wi towards the viewer, wo towards the light, both unit), with the same
//! conventions: `eval` = f(wi, wo)·cos θo, `pdf` the solid-angle density of `sample` (a
//! probability for Dirac lobes), `sample` → (wo, pdf, weight = f·cos θo/pdf, …).
//!
//! [`InContext`] makes any [`Bsdf`] at a surface point a `NestedBsdf`; `FnBsdf` turns three
//! closures into one. [`BsdfContext`] is what a wrapper asks of the scene reader: the
//! materials of the BSDFs it nests.

use glam::{Vec2, Vec3};

use super::types::{Bsdf, BsdfSample, MaterialContext};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Built, Object, Properties, Tag};

/// What a wrapping BSDF's constructor asks besides [`BuildContext`]: the materials (of type
/// `M`, the registry's `Material`) of the BSDFs built so far.
pub trait BsdfContext<M>: BuildContext {
    /// Scene BSDF `i`'s material (a clone), or why the renderer cannot evaluate it.
    fn material(&self, i: usize) -> Built<M>;
}

/// A BSDF as a wrapper sees it.
pub trait NestedBsdf {
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3;
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32;
    /// A direction for `wi` from u1 (lobe choice) and u2.
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample>;
}

impl<T: NestedBsdf + ?Sized> NestedBsdf for &T {
    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        (**self).eval(wi, wo)
    }
    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        (**self).pdf(wi, wo)
    }
    #[inline]
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        (**self).sample(wi, u1, u2)
    }
}

/// A BSDF at a surface point, as a wrapper's nested BSDF.
pub struct InContext<'a, 'b, B: ?Sized>(pub &'a B, pub &'a MaterialContext<'b>);

impl<B: Bsdf + ?Sized> NestedBsdf for InContext<'_, '_, B> {
    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        self.0.eval(self.1, wi, wo)
    }
    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        self.0.pdf(self.1, wi, wo)
    }
    #[inline]
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        self.0.sample(self.1, wi, u1, u2)
    }
}

/// A `NestedBsdf` made of three closures (eval, pdf, sample).
pub struct FnBsdf<E, P, S>(pub E, pub P, pub S);

impl<E, P, S> NestedBsdf for FnBsdf<E, P, S>
where
    E: Fn(Vec3, Vec3) -> Vec3,
    P: Fn(Vec3, Vec3) -> f32,
    S: Fn(Vec3, f32, Vec2) -> Option<BsdfSample>,
{
    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        (self.0)(wi, wo)
    }
    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        (self.1)(wi, wo)
    }
    #[inline]
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        (self.2)(wi, u1, u2)
    }
}

/// Test BSDFs shared by the wrappers' tests.
/// The BSDFs nested in (or referenced by) a wrapper, in order: exactly `want` of them
/// (`twosided` also takes one, used on both sides).
pub fn nested_bsdfs(props: &Properties, cx: &mut dyn BuildContext, want: usize) -> SceneResult<Vec<usize>> {
    let mut v = Vec::new();
    for prop in props.objects() {
        let (tag, _, element) = cx.describe(prop)?;
        if tag != Tag::Bsdf {
            return Err(prop.loc.err(format!("<bsdf type=\"{}\"> expects nested bsdfs here, not {element}", props.plugin)));
        }
        if let Object::Bsdf(b) = cx.build(prop)? {
            v.push(b);
        }
    }
    if v.len() != want && !(want == 2 && v.len() == 1 && props.plugin == "twosided") {
        return Err(props.loc.err(format!("<bsdf type=\"{}\"> needs {want} nested bsdf(s), got {}", props.plugin, v.len())));
    }
    Ok(v)
}

/// The one BSDF a normal map wraps.
pub fn nested_one_bsdf(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<usize> {
    let mut out = None;
    for prop in props.objects() {
        let (tag, _, element) = cx.describe(prop)?;
        if tag != Tag::Bsdf || out.is_some() {
            return Err(prop.loc.err(format!("<bsdf type=\"{}\"> takes one nested bsdf, not {element}", props.plugin)));
        }
        if let Object::Bsdf(b) = cx.build(prop)? {
            out = Some(b);
        }
    }
    out.ok_or_else(|| props.loc.err(format!("<bsdf type=\"{}\"> needs a nested bsdf", props.plugin)))
}

#[cfg(test)]
pub(crate) mod testing {
    use super::*;
    use crate::scene::bsdf::cosine::cosine_hemisphere;

    /// Lambertian ρ/π, one-sided, cosine-sampled.
    pub struct Lambert(pub Vec3);
    impl NestedBsdf for Lambert {
        fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
            if wi.z <= 0.0 || wo.z <= 0.0 {
                Vec3::ZERO
            } else {
                self.0 * (wo.z * std::f32::consts::FRAC_1_PI)
            }
        }
        fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
            if wi.z <= 0.0 || wo.z <= 0.0 {
                0.0
            } else {
                wo.z * std::f32::consts::FRAC_1_PI
            }
        }
        fn sample(&self, wi: Vec3, _u1: f32, u2: Vec2) -> Option<BsdfSample> {
            if wi.z <= 0.0 {
                return None;
            }
            let wo = cosine_hemisphere(u2);
            let pdf = wo.z * std::f32::consts::FRAC_1_PI;
            (pdf > 0.0).then_some(BsdfSample { wo, pdf, weight: self.0, delta: false, eta: 1.0 })
        }
    }

    /// A perfect mirror of reflectance r (Dirac: eval and pdf 0).
    pub struct Mirror(pub Vec3);
    impl NestedBsdf for Mirror {
        fn eval(&self, _wi: Vec3, _wo: Vec3) -> Vec3 {
            Vec3::ZERO
        }
        fn pdf(&self, _wi: Vec3, _wo: Vec3) -> f32 {
            0.0
        }
        fn sample(&self, wi: Vec3, _u1: f32, _u2: Vec2) -> Option<BsdfSample> {
            (wi.z > 0.0).then_some(BsdfSample { wo: Vec3::new(-wi.x, -wi.y, wi.z), pdf: 1.0, weight: self.0, delta: true, eta: 1.0 })
        }
    }

    /// Two-sided z-test: |k − n p| / √(n p (1 − p)) for k successes of n with probability p.
    pub fn binomial_z(k: u64, n: u64, p: f64) -> f64 {
        (k as f64 - n as f64 * p).abs() / (n as f64 * p * (1.0 - p)).sqrt()
    }
}
