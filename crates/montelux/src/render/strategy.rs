//! The direct-lighting strategies and the MIS heuristics, by name: shared by the estimators
//! (direct.rs, path.rs) and their dispatch (method.rs), below all three.
//!
//! Veach's heuristics for two techniques a and b with n samples and densities p:
//! power w_a = (n_a p_a)² / ((n_a p_a)² + (n_b p_b)²), balance w_a = n_a p_a / (n_a p_a + n_b p_b).

use super::error::RenderError;
use crate::mc::lane::Lane;

/// How the direct-lighting integral is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// Directions uniform on the hemisphere, pdf 1/2π (hemisphere form).
    HemisphereUniform,
    /// Cosine-weighted directions, pdf cos θ/π.
    HemisphereCosine,
    /// Directions from the BSDF's own sampling routine.
    Bsdf,
    /// Points on the emitters (area form: V·G and the area → solid angle Jacobian).
    Light,
    /// Light and BSDF samples combined by multiple importance sampling.
    Mis,
}

impl Strategy {
    pub const ALL: [Strategy; 5] = [Strategy::HemisphereUniform, Strategy::HemisphereCosine, Strategy::Bsdf, Strategy::Light, Strategy::Mis];

    pub fn name(&self) -> &'static str {
        match self {
            Strategy::HemisphereUniform => "hemisphere-uniform",
            Strategy::HemisphereCosine => "hemisphere-cosine",
            Strategy::Bsdf => "bsdf",
            Strategy::Light => "light",
            Strategy::Mis => "mis",
        }
    }

    pub fn parse(name: &str) -> Result<Strategy, RenderError> {
        Strategy::ALL.into_iter().find(|s| s.name() == name).ok_or_else(|| {
            RenderError::InvalidArgument(format!("unknown strategy \"{name}\" (expected one of: {})", Strategy::ALL.map(|s| s.name()).join(", ")))
        })
    }
}

/// Veach's weighting of the two techniques of `mis`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Heuristic {
    /// w_a = (n_a p_a)² / ((n_a p_a)² + (n_b p_b)²)
    Power,
    /// w_a = n_a p_a / (n_a p_a + n_b p_b)
    Balance,
}

impl Heuristic {
    /// On any lane type (the scalar kernel's f32, the lane kernel's lanes).
    #[inline(always)]
    pub fn weight<L: Lane>(&self, a: L, b: L) -> L {
        match self {
            Heuristic::Power => power_heuristic(a, b),
            Heuristic::Balance => mis_ratio(a, b),
        }
    }
}

/// a / (a + b) of the heuristic's terms, 1 where a is infinite, 0 where both vanish; on
/// any lane type (`mc::lane::Lane`: the scalar kernel's f32, the lane kernel's lanes).
#[inline(always)]
pub fn mis_ratio<L: Lane>(a: L, b: L) -> L {
    let s = a + b;
    let ok = s.gt(L::splat(0.0)) & s.is_finite();
    L::select(ok, a / s, L::select(a.eq(L::splat(f32::INFINITY)), L::splat(1.0), L::splat(0.0)))
}

/// The power heuristic pa² / (pa² + pb²) (`mis_ratio` of the squares), on any lane type.
#[inline(always)]
pub fn power_heuristic<L: Lane>(a: L, b: L) -> L {
    mis_ratio(a * a, b * b)
}
