//! Flights through a medium along x(t) = o + t·d (d a unit vector, t in scene units):
//! where the next scattering happens, and how much light gets through.
//!
//! Radiative transfer along the segment t ∈ [0, t_end) to a surface (or the sky):
//!
//!   L(o) = ∫₀^{t_end} T(t) σ_s(t) L_s(t) dt + T(t_end) L_surface,   T(t) = exp(−∫₀ᵗ σ_t).
//!
//! With a majorant σ̄ ≥ σ_t and σ_n = σ̄ − σ_t (null collisions, which change nothing),
//! T̄(t) = exp(−∫ σ̄) gives the same L as ∫ T̄ (σ_s L_s + σ_n L) dt + T̄(t_end) L_surface.
//! Delta tracking samples tentative collisions with density σ̄ T̄ and at each one chooses
//! real with P_r = mean_k(σ_t,k/σ̄) or null with 1 − P_r; the weights σ_s/(σ̄ P_r) and
//! σ_n/(σ̄ P_n) per channel make it unbiased for every colour channel at once (for grey
//! media they are the albedo and 1: Mitsuba's choice of P is the same).
//!
//! Homogeneous media have σ̄ = σ_t, but σ_t may differ per channel: the path's hero channel
//! c (drawn once per path, as Mitsuba's volpath does) samples t with density σ_t,c T_c(t),
//! and each channel's weight is T_k σ_s,k / (T_c σ_t,c) at a scattering point, T_k / T_c
//! on passing. `ratio` (p_k / p_c per channel) records what each other channel's sampling
//! would have given, for the spectral MIS of `volpathmis`. Heterogeneous media sample
//! against a grey majorant (a grid of cells, scene/media/majorant.rs), so `ratio` stays 1.
//!
//! Transmittance along shadow rays: exp(−σ_t d) for homogeneous media; ratio tracking for
//! heterogeneous ones, T ≈ Π σ_n(t_i)/σ̄ over tentative collisions t_i (unbiased, in [0, 1]).

use glam::Vec3;

use super::sampler::Sampler;
use crate::geometry::Bounds3;
use crate::scene::media::Medium;

/// A path's weight per channel for the hero channel's sampling, f / p_hero, and what the
/// other channels' sampling would have given, p_k / p_hero (spectral MIS).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    pub weight: Vec3,
    pub ratio: Vec3,
}

impl Weights {
    pub const ONE: Weights = Weights { weight: Vec3::ONE, ratio: Vec3::ONE };

    /// The path's throughput: f / p_hero, or with spectral MIS f / mean_k(p_k).
    #[inline]
    pub fn throughput(&self, spectral_mis: bool) -> Vec3 {
        if spectral_mis {
            self.weight * (3.0 / self.ratio.element_sum())
        } else {
            self.weight
        }
    }
}

/// What a flight met before `t_end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Flight {
    /// A real collision (the path scatters) at distance t.
    Scatter { t: f32 },
    /// No real collision before t_end: the path reaches the surface or escapes.
    Pass,
}

/// exp(−σ·t) with 0·∞ read as 0 (no extinction over an infinite distance lets all through).
#[inline]
fn decay(sigma: f32, t: f32) -> f32 {
    if sigma == 0.0 {
        1.0
    } else {
        (-sigma * t).exp()
    }
}

#[inline]
fn decay3(sigma: Vec3, t: f32) -> Vec3 {
    Vec3::new(decay(sigma.x, t), decay(sigma.y, t), decay(sigma.z, t))
}

/// The part [t0, t1) of [0, t_end) inside `bounds` (slab test); None if empty.
#[inline]
pub fn clip(bounds: &Bounds3, o: Vec3, d: Vec3, t_end: f32) -> Option<(f32, f32)> {
    let inv = d.recip();
    let a = (bounds.min - o) * inv;
    let b = (bounds.max - o) * inv;
    let near = a.min(b);
    let far = a.max(b);
    // NaN (0·∞ on an axis the ray runs along, on a slab face) counts as no constraint
    let lo = [near.x, near.y, near.z].into_iter().filter(|v| !v.is_nan()).fold(0.0f32, f32::max);
    let hi = [far.x, far.y, far.z].into_iter().filter(|v| !v.is_nan()).fold(t_end, f32::min);
    (lo < hi).then_some((lo, hi))
}

/// Sample the flight of o + t·d through `medium` for t ∈ [0, t_end) with hero channel
/// `hero`, updating the path's `weights`.
/// (Out of line: benches/media.py counts the time spent here.)
#[inline(never)]
pub fn sample(medium: &Medium, o: Vec3, d: Vec3, t_end: f32, hero: usize, sampler: &mut Sampler, weights: &mut Weights) -> Flight {
    if let Some(sigma_t) = medium.constant_sigma_t() {
        return homogeneous(medium, sigma_t, o, d, t_end, hero, sampler, weights);
    }
    let mut flight = Flight::Pass;
    tentative_collisions(medium, o, d, t_end, sampler, |t, majorant, sampler| {
        let (sigma_s, sigma_t) = medium.coefficients(o + t * d);
        let sigma_n = (Vec3::splat(majorant) - sigma_t).max(Vec3::ZERO);
        let p_null = (sigma_n.element_sum() / (3.0 * majorant)).clamp(0.0, 1.0);
        if sampler.next_1d() < p_null {
            weights.weight *= sigma_n / (majorant * p_null);
            true
        } else {
            weights.weight *= sigma_s / (majorant * (1.0 - p_null));
            flight = Flight::Scatter { t };
            false
        }
    });
    flight
}

/// Homogeneous: t from the hero channel's exponential; the other channels reweighted.
#[allow(clippy::too_many_arguments)]
fn homogeneous(medium: &Medium, sigma_t: Vec3, o: Vec3, d: Vec3, t_end: f32, hero: usize, sampler: &mut Sampler, weights: &mut Weights) -> Flight {
    let sigma_c = sigma_t[hero];
    let u = sampler.next_1d();
    let t = if sigma_c > 0.0 { -(1.0 - u).ln() / sigma_c } else { f32::INFINITY };
    if t < t_end {
        // T_k / T_c = exp(−(σ_k − σ_c) t), without the underflow of either alone
        let relative = decay3(sigma_t - Vec3::splat(sigma_c), t);
        let albedo = medium.albedo.eval(o + t * d);
        weights.weight *= relative * sigma_t * albedo / sigma_c;
        weights.ratio *= relative * sigma_t / sigma_c;
        Flight::Scatter { t }
    } else {
        let relative = decay3(sigma_t - Vec3::splat(sigma_c), t_end);
        weights.weight *= relative;
        weights.ratio *= relative;
        Flight::Pass
    }
}

/// An unbiased estimate of the transmittance T(t_end) of o + t·d through `medium`.
#[inline(never)]
pub fn transmittance(medium: &Medium, o: Vec3, d: Vec3, t_end: f32, sampler: &mut Sampler) -> Vec3 {
    if let Some(sigma_t) = medium.constant_sigma_t() {
        return decay3(sigma_t, t_end);
    }
    let mut tr = Vec3::ONE;
    tentative_collisions(medium, o, d, t_end, sampler, |t, majorant, _| {
        tr *= (Vec3::splat(majorant) - medium.sigma_t(o + t * d)).max(Vec3::ZERO) / majorant;
        if tr.max_element() > 0.0 {
            true
        } else {
            tr = Vec3::ZERO;
            false
        }
    });
    tr
}

/// The tentative collisions of o + t·d, t ∈ [0, t_end), inside a heterogeneous medium's box:
/// exponential steps at the rate of each majorant cell the ray crosses (memoryless, so a
/// step that leaves a cell starts afresh in the next), in order, `at(t, majorant, sampler)`
/// called at each; it returns false to stop.
#[inline]
fn tentative_collisions(medium: &Medium, o: Vec3, d: Vec3, t_end: f32, sampler: &mut Sampler, mut at: impl FnMut(f32, f32, &mut Sampler) -> bool) {
    let Some((t0, t1)) = medium.bounds.as_ref().map_or(Some((0.0, t_end)), |b| clip(b, o, d, t_end)) else {
        return;
    };
    medium.majorant.walk(o, d, t0, t1, |a, b, majorant| {
        if !(majorant > 0.0) {
            return true;
        }
        let mut t = a;
        loop {
            t -= (1.0 - sampler.next_1d()).ln() / majorant;
            if !(t < b) {
                return true;
            }
            if !at(t, majorant, sampler) {
                return false;
            }
        }
    });
}
