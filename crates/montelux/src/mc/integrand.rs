//! The integrand: a vectorised function f: ℝ^d → ℝ^k evaluated on batches of points, so a
//! Python/numpy function is called once per batch and a Rust closure once per point.

use super::error::{McError, McResult};

/// What `Integrand::eval_in_place` lends a batch's points and values to.
pub type TakeBatch<'a> = dyn FnMut(&[f64], &[f64]) -> McResult<()> + 'a;

/// A function of `dim()` variables with `outputs()` components, evaluated in batches.
pub trait Integrand {
    fn dim(&self) -> usize;
    fn outputs(&self) -> usize {
        1
    }
    /// Evaluate at `points` (row-major, count × dim) and write count × outputs values
    /// (row-major) into `out`.
    fn eval_batch(&mut self, points: &[f64], out: &mut [f64]) -> McResult<()>;

    /// Evaluate at `count` points that `fill` writes (row-major, count × dim) into a buffer
    /// of the integrand's own, then lend those points and the count × outputs values to
    /// `take`. For integrands that hand their points to foreign code (the numpy array a
    /// Python function is called with): the engine writes each batch's points straight into
    /// that array and reads the values where the function left them, copying neither.
    /// Returns `take`'s result. `None` (the default): not supported, and neither closure
    /// was called; the engine then uses `eval_batch`.
    fn eval_in_place(&mut self, _count: usize, _fill: &mut dyn FnMut(&mut [f64]), _take: &mut TakeBatch<'_>) -> Option<McResult<()>> {
        None
    }
}

/// A scalar Rust closure of one point, as an [`Integrand`].
pub struct FnIntegrand<F> {
    dim: usize,
    f: F,
}

impl<F: FnMut(&[f64]) -> f64> FnIntegrand<F> {
    pub fn new(dim: usize, f: F) -> Self {
        FnIntegrand { dim, f }
    }
}

impl<F: FnMut(&[f64]) -> f64> Integrand for FnIntegrand<F> {
    fn dim(&self) -> usize {
        self.dim
    }
    fn eval_batch(&mut self, points: &[f64], out: &mut [f64]) -> McResult<()> {
        for (x, y) in points.chunks_exact(self.dim).zip(out.iter_mut()) {
            *y = (self.f)(x);
        }
        Ok(())
    }
}

/// Check that every value is finite; otherwise name the first offending point.
pub fn check_finite(what: &str, points: &[f64], dim: usize, values: &[f64], outputs: usize) -> McResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => {
            let p = i / outputs.max(1);
            Err(McError::NonFinite {
                what: what.to_string(),
                value: values[i],
                point: points.get(p * dim..(p + 1) * dim).map(<[f64]>::to_vec).unwrap_or_default(),
            })
        }
    }
}

/// Validate an integration box [a₁,b₁]×…×[a_d,b_d]: non-empty, finite, a < b on every axis,
/// and a volume Π(bᵢ − aᵢ) that a double can hold.
pub fn check_domain(domain: &[(f64, f64)]) -> McResult<()> {
    if domain.is_empty() {
        return Err(McError::param("domain", "is empty: give at least one interval (a, b)"));
    }
    for (i, &(a, b)) in domain.iter().enumerate() {
        if !a.is_finite() || !b.is_finite() {
            return Err(McError::param("domain", format!("axis {i} has a non-finite bound ({a}, {b})")));
        }
        if !(a < b) {
            return Err(McError::param("domain", format!("axis {i}: need a < b, got ({a}, {b})")));
        }
        if !(b - a).is_finite() {
            return Err(McError::param("domain", format!("axis {i}: the width b − a of ({a}, {b}) overflows a double")));
        }
    }
    let volume: f64 = domain.iter().map(|&(a, b)| b - a).product();
    if !volume.is_finite() || volume == 0.0 {
        let what = if volume == 0.0 { "underflows" } else { "overflows" };
        return Err(McError::param("domain", format!("the volume of the box (the product of its {} widths) {what} a double", domain.len())));
    }
    Ok(())
}
