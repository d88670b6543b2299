//! `blendphase`: a mixture of two phase functions (Mitsuba 3's `BlendPhaseFunction`) with a
//! weight w(x) = clamp(weight.eval_1(x), 0, 1) that may vary in space (a volume):
//!   p(wi → wo) = (1 − w) p₀(wi → wo) + w p₁(wi → wo),
//! w the probability of the *second* phase function. Sampling picks p₁ when u₁ < w (then
//! reuses u₁/w), else p₀ (with (u₁ − w)/(1 − w)), draws wo from it, and returns the
//! mixture's density pdf = (1 − w) pdf₀ + w pdf₁ and weight p/pdf (1 for normalised
//! components, as Mitsuba's `w_weighted`). Mitsuba takes p₁ when u₁ ≤ w: the same
//! distribution.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `weight` | float, rgb, spectrum or volume | required | w, read as one value (`eval_1`: a grid's luminance, a constant's channel mean), clamped to [0, 1] |
//! | (nested) two `<phase>` | phase | required | p₀ then p₁ |

use glam::{Vec2, Vec3};

use super::PhaseContext;
use super::{Phase, PhaseSample};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;
use crate::scene::volumes::{volume_param, Volume};

/// Largest f32 below 1.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// The mixture (formulas in the header).
#[derive(Clone, Debug, PartialEq)]
pub struct BlendPhase {
    /// Probability of `phases[1]`.
    pub weight: Volume,
    pub phases: [Phase; 2],
}

impl BlendPhase {
    /// w(x) in [0, 1] (0 for NaN).
    #[inline]
    pub fn weight_at(&self, x: Vec3) -> f32 {
        let w = self.weight.eval_1(x);
        if w > 0.0 {
            w.min(1.0)
        } else {
            0.0
        }
    }
    #[inline]
    pub fn eval(&self, x: Vec3, wi: Vec3, wo: Vec3) -> f32 {
        let w = self.weight_at(x);
        (1.0 - w) * self.phases[0].eval(x, wi, wo) + w * self.phases[1].eval(x, wi, wo)
    }
    #[inline]
    pub fn pdf(&self, x: Vec3, wi: Vec3, wo: Vec3) -> f32 {
        let w = self.weight_at(x);
        (1.0 - w) * self.phases[0].pdf(x, wi, wo) + w * self.phases[1].pdf(x, wi, wo)
    }
    pub fn sample(&self, x: Vec3, wi: Vec3, u1: f32, u2: Vec2) -> Option<PhaseSample> {
        let w = self.weight_at(x);
        let (pick, u) = if u1 < w { (1, u1 / w) } else { (0, (u1 - w) / (1.0 - w)) };
        let s = self.phases[pick].sample(x, wi, u.clamp(0.0, ONE_MINUS_EPSILON), u2)?;
        let other = self.phases[1 - pick].pdf(x, wi, s.wo);
        let other_eval = self.phases[1 - pick].eval(x, wi, s.wo);
        let (wp, wq) = if pick == 1 { (w, 1.0 - w) } else { (1.0 - w, w) };
        let pdf = wp * s.pdf + wq * other;
        let eval = wp * s.weight * s.pdf + wq * other_eval;
        (pdf > 0.0 && pdf.is_finite()).then(|| PhaseSample { wo: s.wo, weight: eval / pdf, pdf })
    }
}

/// The `blendphase` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn PhaseContext) -> SceneResult<Phase> {
    // `weight` first: a nested <volume> weight is an object too, and the phases are the rest
    if !props.has("weight") {
        return Err(props.err("blendphase: missing required parameter \"weight\" (the probability of the second phase function)"));
    }
    let weight = volume_param(props, cx, "weight", 0.5)?;
    let mut phases = Vec::new();
    for p in props.objects() {
        let (tag, _, element) = cx.describe(p)?;
        if tag != crate::scene::properties::Tag::Phase {
            return Err(p.loc.err(format!("blendphase takes two nested <phase> elements, not {element}")));
        }
        if phases.len() == 2 {
            return Err(p.loc.err("blendphase takes two nested <phase> elements, not more"));
        }
        phases.push(cx.build_phase(p)?);
    }
    let [p0, p1]: [Phase; 2] =
        phases.try_into().map_err(|v: Vec<Phase>| props.err(format!("blendphase takes two nested <phase> elements, got {}", v.len())))?;
    Ok(Phase::Blend(Box::new(BlendPhase { weight, phases: [p0, p1] })))
}
