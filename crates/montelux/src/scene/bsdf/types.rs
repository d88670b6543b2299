//! What every BSDF file shares with the material dispatch (scene/registry.rs), kept below
//! both so that neither imports the other: the sample a BSDF draws, the surface point it is
//! evaluated at, and the [`Bsdf`] trait each plugin implements.
//!
//! Conventions (Mitsuba 3's), in the local shading frame (z = shading normal), wi towards the
//! viewer and wo towards the light, both unit: `eval` returns f(wi, wo)·cos θo, `pdf` the
//! solid-angle density of `sample` (a probability for a Dirac lobe), and `sample` returns a
//! direction with its weight f·cos θo / pdf. One-sided: seen from behind (wi.z ≤ 0) a BSDF
//! reflects nothing unless wrapped by `twosided`.

use glam::{Vec2, Vec3};

use crate::geometry::frame::Frame;
use crate::scene::texture::{Color, Scalar, SurfaceContext};

/// A direction drawn by a BSDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    pub wo: Vec3,
    pub pdf: f32,
    /// f·cos θo / pdf.
    pub weight: Vec3,
    /// Drawn from a Dirac lobe (pdf is then a probability, not a density).
    pub delta: bool,
    /// Relative index of refraction along the sampled direction (1 for reflection).
    pub eta: f32,
}

/// The surface point as a BSDF sees it: the textures' context plus the geometry a normal or
/// bump map perturbs (world space).
#[derive(Clone, Copy, Debug)]
pub struct MaterialContext<'a> {
    pub surface: SurfaceContext<'a>,
    /// The unperturbed shading frame on the shape's front side.
    pub front: Frame,
    pub n_geo: Vec3,
    pub dp_du: Vec3,
    pub dp_dv: Vec3,
}

impl<'a> MaterialContext<'a> {
    /// A context with no surface geometry (virtual surfaces of probes).
    pub fn flat(surface: SurfaceContext<'a>, frame: Frame) -> Self {
        MaterialContext { surface, front: frame, n_geo: frame.n, dp_du: frame.s, dp_dv: frame.t }
    }

    #[inline]
    pub fn color(&self, c: &Color) -> Vec3 {
        c.at(&self.surface)
    }

    #[inline]
    pub fn scalar(&self, s: &Scalar) -> f32 {
        s.at(&self.surface)
    }
}

/// A BSDF as the renderer evaluates it (conventions in the header).
pub trait Bsdf {
    /// Whether it has a non-Dirac component (light sampling can help).
    fn is_smooth(&self) -> bool;
    fn eval(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3;
    fn pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32;
    /// A direction for `wi` from two uniform numbers (u1 picks a lobe in layered BSDFs).
    fn sample(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample>;
    /// `eval`, with the `pdf` where it comes at no extra cost; None: call `pdf` if needed.
    #[inline]
    fn eval_and_pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> (Vec3, Option<f32>) {
        (self.eval(mc, wi, wo), None)
    }
    /// Whether some light can pass straight through it (a `null` part: `null`, `mask`, a
    /// blend of them); the volumetric path tracers' shadow rays go on through such surfaces.
    #[inline]
    fn may_pass(&self) -> bool {
        false
    }
    /// The fraction passing straight through (Mitsuba's `eval_null_transmission`): 1 for
    /// `null`, 1 − a for a mask of opacity a, 0 for the surfaces that scatter (the default).
    #[inline]
    fn null_transmission(&self, _mc: &MaterialContext) -> Vec3 {
        Vec3::ZERO
    }
}

/// A boxed BSDF (large ones in the material enum).
impl<B: Bsdf + ?Sized> Bsdf for Box<B> {
    #[inline]
    fn is_smooth(&self) -> bool {
        (**self).is_smooth()
    }
    #[inline]
    fn eval(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3 {
        (**self).eval(mc, wi, wo)
    }
    #[inline]
    fn pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32 {
        (**self).pdf(mc, wi, wo)
    }
    #[inline]
    fn sample(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        (**self).sample(mc, wi, u1, u2)
    }
    #[inline]
    fn eval_and_pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> (Vec3, Option<f32>) {
        (**self).eval_and_pdf(mc, wi, wo)
    }
    #[inline]
    fn may_pass(&self) -> bool {
        (**self).may_pass()
    }
    #[inline]
    fn null_transmission(&self, mc: &MaterialContext) -> Vec3 {
        (**self).null_transmission(mc)
    }
}

/// `impl Bsdf` for a BSDF whose inherent `is_smooth`, `eval`, `pdf` and `sample` read only
/// the textures' [`SurfaceContext`] (every BSDF but the wrappers).
macro_rules! surface_bsdf {
    ($ty:ty) => {
        impl $crate::scene::bsdf::types::Bsdf for $ty {
            #[inline]
            fn is_smooth(&self) -> bool {
                <$ty>::is_smooth(self)
            }
            #[inline]
            fn eval(&self, mc: &$crate::scene::bsdf::types::MaterialContext, wi: glam::Vec3, wo: glam::Vec3) -> glam::Vec3 {
                <$ty>::eval(self, &mc.surface, wi, wo)
            }
            #[inline]
            fn pdf(&self, mc: &$crate::scene::bsdf::types::MaterialContext, wi: glam::Vec3, wo: glam::Vec3) -> f32 {
                <$ty>::pdf(self, &mc.surface, wi, wo)
            }
            #[inline]
            fn sample(
                &self,
                mc: &$crate::scene::bsdf::types::MaterialContext,
                wi: glam::Vec3,
                u1: f32,
                u2: glam::Vec2,
            ) -> Option<$crate::scene::bsdf::types::BsdfSample> {
                <$ty>::sample(self, &mc.surface, wi, u1, u2)
            }
        }
    };
}
pub(crate) use surface_bsdf;
