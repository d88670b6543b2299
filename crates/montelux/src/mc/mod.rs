//! Monte Carlo integration, usable without any rendering: random numbers, point sets,
//! estimators with their errors, distributions, warps, quadrature and `integrate`.

pub mod error;
pub mod rng;
pub mod stats;
pub mod estimate;
pub mod ratio;
pub mod sequence;
mod joe_kuo;
pub(crate) mod sobol_owen;
pub mod sobol_lms;
#[cfg(target_arch = "x86_64")]
mod sobol_avx512;
pub mod quadrature;
pub mod distribution;
pub mod warp;
pub mod rejection;
pub mod chi2;
pub mod integrand;
pub mod integrate;
pub mod densities;
pub mod convergence;

pub use error::{McError, McResult};
pub use estimate::{Estimate, EstimateN};
pub use rng::Pcg32;
