//! Monte Carlo integration, usable without any rendering: random numbers, point sets,
//! estimators with their errors, distributions, warps, quadrature and `integrate`.

pub mod chi2;
pub mod convergence;
pub mod densities;
pub mod distribution;
pub mod error;
pub mod estimate;
pub mod integrand;
pub mod integrate;
mod joe_kuo;
pub mod lane;
pub mod marginal2d;
pub mod quadrature;
pub mod ratio;
pub mod rejection;
pub mod rng;
pub mod sequence;
#[cfg(target_arch = "x86_64")]
mod sobol_avx512;
pub mod sobol_lms;
pub(crate) mod sobol_owen;
pub mod stats;
pub mod warp;

pub use error::{McError, McResult};
pub use estimate::{Estimate, EstimateN};
pub use rng::Pcg32;
