//! `tabphase`: a phase function tabulated in the cosine of the scattering angle (Mitsuba 3's
//! `TabulatedPhaseFunction`). `values` are n ≥ 2 samples vₖ ≥ 0 (not all zero) of a
//! function of μ = cos θ = −wi·wo (μ = 1 forward), at μₖ = −1 + 2k/(n − 1); the function is
//! linear between them, v(μ), and normalised by its integral I = ∫₋₁¹ v dμ (trapezoids):
//!   p(wi → wo) = v(μ) / (2π I).
//! Sampling inverts the piecewise-quadratic CDF: the interval [μₖ, μₖ₊₁] (width h) holding
//! the target mass m = u₁I, then within it the root t ∈ [0, 1] of
//! h(vₖ t + (vₖ₊₁ − vₖ) t²/2) = m − C(μₖ), written t = 2δ / (vₖ + √(vₖ² + 2δ(vₖ₊₁ − vₖ)))
//! with δ = (m − C(μₖ))/h (no cancellation; Mitsuba's `ContinuousDistribution` solves the
//! same equation); wo = −(sin θ cos φ, sin θ sin φ, μ) in the frame of wi, φ = 2πu₂ (Mitsuba's
//! physics-convention sample, turned around).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `values` | string | required | v₀, …, vₙ₋₁, separated by commas or spaces |

use glam::{Vec2, Vec3};

use super::PhaseContext;
use super::{around, Phase};
use crate::scene::error::SceneResult;
use crate::scene::properties::{parse_floats, Properties};

/// The table and its running integral (formulas in the header).
#[derive(Clone, Debug, PartialEq)]
pub struct TabPhase {
    values: Vec<f32>,
    /// C(μₖ) (k = 0..n), C(μ₀) = 0, in f64.
    cdf: Vec<f64>,
    /// 1/(2π I).
    norm: f32,
}

impl TabPhase {
    /// The table of `values` (≥ 2, finite, ≥ 0, not all 0).
    pub fn new(values: Vec<f32>) -> Result<TabPhase, String> {
        if values.len() < 2 {
            return Err(format!("tabphase needs at least two values, got {}", values.len()));
        }
        if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(format!("tabphase values must be finite and ≥ 0, got {v}"));
        }
        let h = 2.0 / (values.len() - 1) as f64;
        let mut cdf = Vec::with_capacity(values.len());
        cdf.push(0.0f64);
        for w in values.windows(2) {
            let last = *cdf.last().unwrap_or(&0.0);
            cdf.push(last + 0.5 * h * (w[0] as f64 + w[1] as f64));
        }
        let integral = *cdf.last().unwrap_or(&0.0);
        if !(integral > 0.0 && integral.is_finite()) {
            return Err("tabphase values hold no probability mass (all zero)".into());
        }
        Ok(TabPhase { values, cdf, norm: (1.0 / (std::f64::consts::TAU * integral)) as f32 })
    }

    /// p at μ = cos θ = −wi·wo.
    #[inline]
    pub fn eval(&self, mu: f32) -> f32 {
        if !(-1.0..=1.0).contains(&mu) {
            return 0.0;
        }
        let n = self.values.len();
        let x = (mu + 1.0) * 0.5 * (n - 1) as f32;
        let i = (x as usize).min(n - 2);
        let t = x - i as f32;
        ((1.0 - t) * self.values[i] + t * self.values[i + 1]) * self.norm
    }

    /// μ from u₁.
    pub fn sample_mu(&self, u1: f32) -> f32 {
        let n = self.values.len();
        let h = 2.0 / (n - 1) as f64;
        let m = u1 as f64 * self.cdf[n - 1];
        // the interval k with C(μₖ) ≤ m < C(μₖ₊₁): intervals of zero mass are never chosen
        let k = self.cdf.partition_point(|&c| c <= m).clamp(1, n - 1) - 1;
        let (y0, y1) = (self.values[k] as f64, self.values[k + 1] as f64);
        let d = ((m - self.cdf[k]) / h).max(0.0);
        let den = y0 + (y0 * y0 + 2.0 * d * (y1 - y0)).max(0.0).sqrt();
        let t = if den > 0.0 { (2.0 * d / den).clamp(0.0, 1.0) } else { 0.0 };
        ((-1.0 + (k as f64 + t) * h) as f32).clamp(-1.0, 1.0)
    }

    /// A direction and its density.
    #[inline]
    pub fn sample(&self, wi: Vec3, u: Vec2) -> (Vec3, f32) {
        let mu = self.sample_mu(u.x);
        // Mitsuba: wo = −(local (sin θ cos φ, sin θ sin φ, μ) in the frame of wi)
        (-around(wi, mu, u.y), self.eval(mu))
    }
}

/// The `tabphase` plugin (parameters in the header).
pub fn from_properties(props: &Properties, _cx: &mut dyn PhaseContext) -> SceneResult<Phase> {
    let Some((s, loc)) = props.opt_string("values")? else {
        return Err(props.err("tabphase: missing required parameter \"values\""));
    };
    let values = parse_floats(&s).map_err(|e| loc.err(format!("tabphase \"values\": {e}")))?;
    let t = TabPhase::new(values.iter().map(|&v| v as f32).collect()).map_err(|e| loc.err(format!("\"values\": {e}")))?;
    Ok(Phase::Tabulated(std::sync::Arc::new(t)))
}
