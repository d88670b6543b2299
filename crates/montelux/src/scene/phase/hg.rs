//! `hg`: the Henyey–Greenstein phase function (Mitsuba 3's `HGPhaseFunction`), with mean
//! cosine g ∈ (−1, 1) (g > 0 forward, g < 0 backward, 0 isotropic). With μ = cos θ = −wi·wo
//! the cosine between wo and the forward direction −wi:
//!   p(wi → wo) = (1 − g²) / (4π (1 + g² − 2gμ)^{3/2})
//! (Mitsuba writes it of wi·wo = −μ: 1 + g² + 2g·wi·wo). Sampling inverts the CDF of μ,
//! with x = 2u₁ − 1 (Mitsuba's d = 1 − g + 2gu₁ = 1 + gx):
//!   μ = (1 + g² − ((1 − g²)/(1 + gx))²) / (2g)
//!     = (x + g(3 + x² + 2gx + g²(x² − 1))/2) / (1 + gx)²,
//! the second form (the same number, expanded) having no cancellation as g → 0, where it
//! becomes μ = x (uniform); φ = 2πu₂ about −wi (local (sin θ cos φ, sin θ sin φ, −μ) in
//! the frame of wi, as Mitsuba).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `g` | float | 0.8 | mean cosine, in (−1, 1) |

use glam::{Vec2, Vec3};

use super::PhaseContext;
use super::{around, Phase};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

/// p at wi·wo = `cos_wi_wo`.
#[inline]
pub fn eval(g: f32, cos_wi_wo: f32) -> f32 {
    let t = 1.0 + g * g + 2.0 * g * cos_wi_wo;
    0.25 * std::f32::consts::FRAC_1_PI * (1.0 - g * g) / (t * t.max(0.0).sqrt())
}

/// μ = cos θ (about the forward direction) from u₁.
#[inline]
pub fn sample_mu(g: f32, u1: f32) -> f32 {
    let x = 2.0 * u1 - 1.0;
    let d = 1.0 + g * x;
    ((x + 0.5 * g * (3.0 + x * x + 2.0 * g * x + g * g * (x * x - 1.0))) / (d * d)).clamp(-1.0, 1.0)
}

/// A direction and its density.
#[inline]
pub fn sample(g: f32, wi: Vec3, u: Vec2) -> (Vec3, f32) {
    let mu = sample_mu(g, u.x);
    (around(wi, -mu, u.y), eval(g, -mu))
}

/// The `hg` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn PhaseContext) -> SceneResult<Phase> {
    let g = props.float("g", 0.8)?;
    if !(g > -1.0 && g < 1.0) {
        let loc = props.all().iter().find(|p| p.name == "g").map(|p| &p.loc).unwrap_or(props.loc);
        return Err(loc.err(format!("hg: g (the mean cosine) must lie in (−1, 1), got {g}")));
    }
    Ok(Phase::Hg { g })
}
