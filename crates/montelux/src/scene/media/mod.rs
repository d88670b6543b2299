//! Participating media: Mitsuba 3's `<medium>` plugins (`homogeneous`, `heterogeneous`),
//! as the volumetric path tracers (render/volpath.rs) evaluate them.
//!
//! A medium is the radiative transfer equation's coefficients at each point x: extinction
//! σ_t(x) = scale · sigma_t(x) (RGB), scattering σ_s = albedo(x) · σ_t, absorption σ_t − σ_s,
//! and a phase function. Distances are sampled against a majorant σ̄ ≥ σ_t: for a
//! homogeneous medium σ̄ = σ_t everywhere (no null collisions); for a heterogeneous one
//! the cells of a coarse majorant grid (majorant.rs), so thin regions do not pay for the
//! densest. A heterogeneous medium lives in the box of its `sigma_t` volume (outside it,
//! nothing); a homogeneous one fills whatever its boundary shapes enclose.

pub mod heterogeneous;
pub mod homogeneous;
pub mod majorant;

use glam::Vec3;

use self::majorant::MajorantGrid;
use crate::geometry::Bounds3;
use crate::scene::phase::Phase;
use crate::scene::volumes::Volume;

/// A medium as the renderer evaluates it.
#[derive(Clone, Debug, PartialEq)]
pub struct Medium {
    /// σ_t is the same everywhere (`homogeneous`).
    pub homogeneous: bool,
    /// Extinction before `scale`.
    pub sigma_t: Volume,
    /// Single-scattering albedo σ_s / σ_t.
    pub albedo: Volume,
    pub scale: f32,
    pub phase: Phase,
    /// Next-event estimation from scattering points in this medium (`sample_emitters`).
    pub sample_emitters: bool,
    /// Upper bounds of σ_t (scale included) over the medium's box.
    pub majorant: MajorantGrid,
    /// Where the medium is: its σ_t volume's box (heterogeneous), everywhere (homogeneous).
    pub bounds: Option<Bounds3>,
}

impl Medium {
    /// Extinction σ_t at x (RGB, scale included).
    #[inline]
    pub fn sigma_t(&self, x: Vec3) -> Vec3 {
        self.sigma_t.eval(x) * self.scale
    }

    /// (σ_s, σ_t) at x.
    #[inline]
    pub fn coefficients(&self, x: Vec3) -> (Vec3, Vec3) {
        let sigma_t = self.sigma_t(x);
        (sigma_t * self.albedo.eval(x), sigma_t)
    }

    /// The homogeneous medium's constant σ_t (None for a heterogeneous one).
    #[inline]
    pub fn constant_sigma_t(&self) -> Option<Vec3> {
        self.homogeneous.then(|| self.sigma_t(Vec3::ZERO))
    }
}
