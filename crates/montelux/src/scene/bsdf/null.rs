//! `null`: an invisible interface. Light passes straight through: a Dirac lobe wo = −wi of
//! weight 1, nothing reflected (eval and pdf 0); e.g. to bound media.
//!
//! No parameters.

use glam::{Vec2, Vec3};

use super::types::{Bsdf, BsdfSample, MaterialContext};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Built, Properties};

/// Mitsuba's `null`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Null;

impl Bsdf for Null {
    fn is_smooth(&self) -> bool {
        false
    }
    fn eval(&self, _mc: &MaterialContext, _wi: Vec3, _wo: Vec3) -> Vec3 {
        Vec3::ZERO
    }
    fn pdf(&self, _mc: &MaterialContext, _wi: Vec3, _wo: Vec3) -> f32 {
        0.0
    }
    fn sample(&self, _mc: &MaterialContext, wi: Vec3, _u1: f32, _u2: Vec2) -> Option<BsdfSample> {
        Some(BsdfSample { wo: -wi, pdf: 1.0, weight: Vec3::ONE, delta: true, eta: 1.0 })
    }
    fn may_pass(&self) -> bool {
        true
    }
    fn null_transmission(&self, _mc: &MaterialContext) -> Vec3 {
        Vec3::ONE
    }
}

/// The `null` plugin: reads nothing.
pub fn from_properties(_props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<Built<Null>> {
    Ok(Ok(Null))
}
