//! The rejection method: to sample p ∝ f on a box B with 0 ≤ f ≤ M, propose x ~ U(B) and
//! ξ ~ U[0,1), accept x when ξ·M < f(x). Accepted points have density f/∫_B f; each
//! proposal is accepted with probability r = ∫_B f / (M·|B|), so
//!   r̂ = accepted/proposed,  SE(r̂) = √(r̂(1 − r̂)/proposed),  ∫_B f ≈ r̂·M·|B|.
//! The expected number of proposals per accepted point is 1/r: a tight bound M matters.
//!
//! Proposals are drawn in batches of [`BATCH`] from `Pcg32::for_sample(seed, 0, batch)` and
//! f is evaluated once per batch, so the result depends only on the seed and a vectorised
//! (e.g. numpy) integrand is called once per batch.

use super::error::{McError, McResult};
use super::integrand::{check_domain, check_finite, Integrand};
use super::rng::Pcg32;

/// Proposals per call of `Integrand::eval_batch`.
pub const BATCH: usize = 4096;

/// Accepted points and the acceptance statistics of a rejection-sampling run.
#[derive(Clone, Debug, PartialEq)]
pub struct RejectionResult {
    /// Accepted points, row-major accepted × dim.
    pub samples: Vec<f64>,
    pub dim: usize,
    pub accepted: u64,
    pub proposed: u64,
}

impl RejectionResult {
    /// r̂ = accepted/proposed (0 before any proposal).
    pub fn acceptance_rate(&self) -> f64 {
        if self.proposed == 0 {
            0.0
        } else {
            self.accepted as f64 / self.proposed as f64
        }
    }

    /// Binomial standard error √(r̂(1 − r̂)/proposed).
    pub fn acceptance_stderr(&self) -> f64 {
        if self.proposed == 0 {
            return 0.0;
        }
        let r = self.acceptance_rate();
        (r * (1.0 - r) / self.proposed as f64).sqrt()
    }

    /// Estimate of ∫_B f: r̂·M·|B|.
    pub fn area_estimate(&self, box_volume: f64, bound: f64) -> f64 {
        self.acceptance_rate() * bound * box_volume
    }

    /// Standard error of [`area_estimate`](Self::area_estimate): SE(r̂)·M·|B|.
    pub fn area_stderr(&self, box_volume: f64, bound: f64) -> f64 {
        self.acceptance_stderr() * bound * box_volume
    }

    /// Number of accepted points.
    pub fn len(&self) -> usize {
        self.samples.len().checked_div(self.dim).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The i-th accepted point (None out of range).
    pub fn point(&self, i: usize) -> Option<&[f64]> {
        self.samples.get(i * self.dim..(i + 1) * self.dim)
    }

    /// The accepted points, one slice each.
    pub fn points(&self) -> impl Iterator<Item = &[f64]> {
        self.samples.chunks_exact(self.dim.max(1))
    }
}

/// Draw `n` points from the density ∝ f on the box `domain` by rejection against the
/// bound M = `bound` (f must satisfy 0 ≤ f ≤ M; a violation is an error naming the point).
/// Gives up after `max_proposals` proposals (default 1000·n + 1 000 000).
pub fn rejection_sample(
    f: &mut dyn Integrand,
    bound: f64,
    domain: &[(f64, f64)],
    n: usize,
    seed: u64,
    max_proposals: Option<u64>,
) -> McResult<RejectionResult> {
    if !(bound > 0.0 && bound.is_finite()) {
        return Err(McError::param("bound", format!("must be finite and > 0, got {bound}")));
    }
    if n == 0 {
        return Err(McError::param("n", "must be at least 1"));
    }
    check_domain(domain)?;
    let dim = domain.len();
    if f.dim() != dim {
        return Err(McError::param("domain", format!("has {dim} axes but the integrand takes {} variables", f.dim())));
    }
    let outputs = f.outputs();
    if outputs != 1 {
        return Err(McError::param("f", format!("must be scalar (1 output), has {outputs}")));
    }
    let max_prop = match max_proposals {
        Some(0) => return Err(McError::param("max_proposals", "must be at least 1")),
        Some(m) => m,
        None => (n as u64).saturating_mul(1000).saturating_add(1_000_000),
    };

    let mut samples = Vec::with_capacity(n.saturating_mul(dim).min(1 << 24));
    let (mut accepted, mut proposed) = (0u64, 0u64);
    let mut points = vec![0.0; BATCH * dim];
    let mut xi = vec![0.0; BATCH];
    let mut values = vec![0.0; BATCH];
    let mut batch = 0u64;
    while (accepted as usize) < n {
        if proposed >= max_prop {
            return Err(McError::param(
                "max_proposals",
                format!(
                    "acceptance rate too low: {accepted} of {n} points accepted after {proposed} proposals \
                     (rate {:.3e}); tighten the bound M = {bound} towards max f, or raise max_proposals",
                    accepted as f64 / proposed as f64
                ),
            ));
        }
        let count = BATCH.min((max_prop - proposed).min(BATCH as u64) as usize);
        let mut rng = Pcg32::for_sample(seed, 0, batch);
        batch += 1;
        for j in 0..count {
            for (k, &(a, b)) in domain.iter().enumerate() {
                points[j * dim + k] = a + (b - a) * rng.next_f64();
            }
            xi[j] = rng.next_f64();
        }
        let pts = &points[..count * dim];
        f.eval_batch(pts, &mut values[..count])?;
        check_finite("f", pts, dim, &values[..count], 1)?;
        for j in 0..count {
            let v = values[j];
            let x = &pts[j * dim..(j + 1) * dim];
            if v < 0.0 {
                return Err(McError::param("f", format!("is negative at {x:?}: f = {v}; rejection needs f ≥ 0")));
            }
            if v > bound {
                return Err(McError::param("bound", format!("f exceeds the bound M at {x:?}: f = {v} > M = {bound}")));
            }
            proposed += 1;
            if xi[j] * bound < v {
                samples.extend_from_slice(x);
                accepted += 1;
                if accepted as usize == n {
                    break;
                }
            }
        }
    }
    Ok(RejectionResult { samples, dim, accepted, proposed })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::chi2::{battery_alpha, chi_square, Chi2Result};
    use crate::mc::integrand::FnIntegrand;

    fn assert_pass(name: &str, r: &Chi2Result) {
        eprintln!("chi2 {name}: {r}");
        assert!(r.passes(battery_alpha()), "{name}: {r}");
    }

    fn param_name(r: McResult<RejectionResult>) -> String {
        match r {
            Err(McError::InvalidParameter { name, .. }) => name,
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    }

    /// Chi-square of accepted points against exact cell masses `mass(cell edges)`.
    fn chi2_1d(xs: impl Iterator<Item = f64>, cdf: impl Fn(f64) -> f64, bins: usize) -> Chi2Result {
        let mut counts = vec![0.0; bins];
        let mut n = 0.0;
        for x in xs {
            counts[((x * bins as f64) as usize).min(bins - 1)] += 1.0;
            n += 1.0;
        }
        let exp: Vec<f64> = (0..bins).map(|i| n * (cdf((i + 1) as f64 / bins as f64) - cdf(i as f64 / bins as f64))).collect();
        chi_square(&counts, &exp, 5.0)
    }

    #[test]
    fn x_squared_rate_and_distribution() {
        let mut f = FnIntegrand::new(1, |x: &[f64]| x[0] * x[0]);
        let r = rejection_sample(&mut f, 1.0, &[(0.0, 1.0)], 100_000, 301, None).unwrap();
        assert_eq!(r.accepted, 100_000);
        assert_eq!(r.len(), 100_000);
        let (rate, se) = (r.acceptance_rate(), r.acceptance_stderr());
        assert!((rate - 1.0 / 3.0).abs() < 4.0 * se, "rate {rate} ± {se}");
        assert!((r.area_estimate(1.0, 1.0) - 1.0 / 3.0).abs() < 4.0 * r.area_stderr(1.0, 1.0));
        // Accepted points have density 3x² (cdf x³).
        assert_pass("rejection x²", &chi2_1d(r.points().map(|p| p[0]), |x| x * x * x, 50));
    }

    #[test]
    fn disk_indicator_rate_and_uniformity() {
        let mut f = FnIntegrand::new(2, |p: &[f64]| if p[0] * p[0] + p[1] * p[1] <= 1.0 { 1.0 } else { 0.0 });
        let r = rejection_sample(&mut f, 1.0, &[(-1.0, 1.0), (-1.0, 1.0)], 200_000, 302, None).unwrap();
        let (rate, se) = (r.acceptance_rate(), r.acceptance_stderr());
        let pi4 = std::f64::consts::FRAC_PI_4;
        assert!((rate - pi4).abs() < 4.0 * se, "rate {rate} ± {se}");
        assert!((r.area_estimate(4.0, 1.0) - std::f64::consts::PI).abs() < 4.0 * r.area_stderr(4.0, 1.0));
        // Uniform on the disk ⇔ (r², φ/2π) uniform on the unit square.
        let (nr, nphi) = (10, 16);
        let mut counts = vec![0.0; nr * nphi];
        for p in r.points() {
            assert!(p[0] * p[0] + p[1] * p[1] <= 1.0);
            let r2 = p[0] * p[0] + p[1] * p[1];
            let t = (p[1].atan2(p[0]) / std::f64::consts::TAU).rem_euclid(1.0);
            let i = ((r2 * nr as f64) as usize).min(nr - 1);
            let j = ((t * nphi as f64) as usize).min(nphi - 1);
            counts[j * nr + i] += 1.0;
        }
        let expected = vec![r.len() as f64 / (nr * nphi) as f64; nr * nphi];
        assert_pass("rejection disk", &chi_square(&counts, &expected, 5.0));
    }

    #[test]
    fn product_density_2d() {
        // f = x·y on [0,1]², M = 1: density 4xy, cell mass (x₁² − x₀²)(y₁² − y₀²); rate 1/4.
        let mut f = FnIntegrand::new(2, |p: &[f64]| p[0] * p[1]);
        let r = rejection_sample(&mut f, 1.0, &[(0.0, 1.0), (0.0, 1.0)], 100_000, 303, None).unwrap();
        assert!((r.acceptance_rate() - 0.25).abs() < 4.0 * r.acceptance_stderr());
        let k = 12;
        let mut counts = vec![0.0; k * k];
        for p in r.points() {
            let i = ((p[0] * k as f64) as usize).min(k - 1);
            let j = ((p[1] * k as f64) as usize).min(k - 1);
            counts[j * k + i] += 1.0;
        }
        let n = r.len() as f64;
        let m = |i: usize| (((i + 1) * (i + 1)) as f64 - (i * i) as f64) / (k * k) as f64;
        let expected: Vec<f64> = (0..k * k).map(|c| n * m(c % k) * m(c / k)).collect();
        assert_pass("rejection xy", &chi_square(&counts, &expected, 5.0));
        // The harness sees a wrong density: uniform claimed for the xy samples.
        let wrong = vec![n / (k * k) as f64; k * k];
        assert!(chi_square(&counts, &wrong, 5.0).p_value < 1e-6);
    }

    #[test]
    fn deterministic_and_batched() {
        struct Counting {
            calls: usize,
            largest: usize,
        }
        impl Integrand for Counting {
            fn dim(&self) -> usize {
                1
            }
            fn eval_batch(&mut self, points: &[f64], out: &mut [f64]) -> McResult<()> {
                self.calls += 1;
                self.largest = self.largest.max(points.len());
                for (x, y) in points.iter().zip(out.iter_mut()) {
                    *y = 0.5 * x;
                }
                Ok(())
            }
        }
        let mut f = Counting { calls: 0, largest: 0 };
        let a = rejection_sample(&mut f, 1.0, &[(0.0, 2.0)], 10_000, 7, None).unwrap();
        assert!(f.largest <= BATCH && f.calls <= (a.proposed as usize).div_ceil(BATCH));
        let mut g = FnIntegrand::new(1, |x: &[f64]| 0.5 * x[0]);
        let b = rejection_sample(&mut g, 1.0, &[(0.0, 2.0)], 10_000, 7, None).unwrap();
        assert_eq!(a, b);
        let c = rejection_sample(&mut g, 1.0, &[(0.0, 2.0)], 10_000, 8, None).unwrap();
        assert_ne!(a.samples, c.samples);
    }

    #[test]
    fn violations_and_bad_input_are_errors() {
        let mut f = FnIntegrand::new(1, |x: &[f64]| 2.0 * x[0]);
        let e = rejection_sample(&mut f, 1.0, &[(0.0, 1.0)], 100, 1, None).unwrap_err();
        assert!(e.to_string().contains("f exceeds the bound M at"), "{e}");
        let mut neg = FnIntegrand::new(1, |x: &[f64]| x[0] - 0.5);
        assert_eq!(param_name(rejection_sample(&mut neg, 1.0, &[(0.0, 1.0)], 100, 1, None)), "f");
        let mut nan = FnIntegrand::new(1, |x: &[f64]| if x[0] > 0.5 { f64::NAN } else { 0.1 });
        assert!(matches!(rejection_sample(&mut nan, 1.0, &[(0.0, 1.0)], 100, 1, None), Err(McError::NonFinite { .. })));
        let mut tiny = FnIntegrand::new(1, |x: &[f64]| if x[0] < 1e-4 { 1.0 } else { 0.0 });
        let e = rejection_sample(&mut tiny, 1.0, &[(0.0, 1.0)], 1000, 1, Some(50_000)).unwrap_err();
        assert!(e.to_string().contains("acceptance rate too low"), "{e}");
        let mut ok = FnIntegrand::new(1, |x: &[f64]| x[0]);
        for b in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(param_name(rejection_sample(&mut ok, b, &[(0.0, 1.0)], 10, 1, None)), "bound");
        }
        assert_eq!(param_name(rejection_sample(&mut ok, 1.0, &[(0.0, 1.0)], 0, 1, None)), "n");
        assert_eq!(param_name(rejection_sample(&mut ok, 1.0, &[(1.0, 0.0)], 10, 1, None)), "domain");
        assert_eq!(param_name(rejection_sample(&mut ok, 1.0, &[], 10, 1, None)), "domain");
        assert_eq!(param_name(rejection_sample(&mut ok, 1.0, &[(0.0, 1.0), (0.0, 1.0)], 10, 1, None)), "domain");
        assert_eq!(param_name(rejection_sample(&mut ok, 1.0, &[(0.0, 1.0)], 10, 1, Some(0))), "max_proposals");
        let empty = RejectionResult { samples: vec![], dim: 1, accepted: 0, proposed: 0 };
        assert_eq!((empty.acceptance_rate(), empty.acceptance_stderr(), empty.len()), (0.0, 0.0, 0));
    }
}
