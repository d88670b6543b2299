//! Convergence study: the true error of `integrate` against N over independent seeds,
//!   RMSE(N) = √( (1/S) Σ_s (⟨I⟩_{N,s} − I)² ),
//! with the least-squares slope of log RMSE on log N (−½ for Monte Carlo whatever the
//! dimension; steeper for randomised QMC on smooth integrands), the mean reported standard
//! error at each N (which should track the RMSE) and the mean time per run.

use super::error::{McError, McResult};
use super::integrand::Integrand;
use super::integrate::{integrate, Options};

#[derive(Clone, Debug)]
pub struct Study {
    pub ns: Vec<u64>,
    pub rmse: Vec<f64>,
    /// Root-mean-square of the reported standard errors at each N.
    pub reported_error: Vec<f64>,
    /// Mean wall time of one run at each N.
    pub seconds: Vec<f64>,
    /// Fitted log–log slope of RMSE against N.
    pub slope: f64,
    /// Estimates, `ns.len()` rows of `seeds` values.
    pub estimates: Vec<Vec<f64>>,
}

/// Least-squares slope of y on x.
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Integrate `f` (first output component) at each N of `ns` with seeds 0..seeds, against
/// the known value `truth`. `base` gives the method and the other options (n and seed are set here).
pub fn study(f: &mut dyn Integrand, domain: &[(f64, f64)], truth: f64, ns: &[u64], seeds: u64, base: &Options) -> McResult<Study> {
    if ns.len() < 2 || ns.contains(&0) {
        return Err(McError::param("ns", "need at least two positive sample counts"));
    }
    if seeds < 2 {
        return Err(McError::param("seeds", "need at least 2 independent runs per N"));
    }
    if !truth.is_finite() {
        return Err(McError::param("truth", format!("must be finite, got {truth}")));
    }
    let mut out = Study { ns: ns.to_vec(), rmse: vec![], reported_error: vec![], seconds: vec![], slope: f64::NAN, estimates: vec![] };
    for &n in ns {
        let (mut se2, mut re2, mut secs, mut row) = (0.0, 0.0, 0.0, Vec::new());
        for seed in 0..seeds {
            let opts = Options { n, seed, max_n: base.max_n.max(n), ..base.clone() };
            let r = integrate(f, domain, None, &opts)?;
            se2 += (r.mean(0) - truth).powi(2);
            re2 += r.std_error(0).powi(2);
            secs += r.seconds;
            row.push(r.mean(0));
        }
        let s = seeds as f64;
        out.rmse.push((se2 / s).sqrt());
        out.reported_error.push((re2 / s).sqrt());
        out.seconds.push(secs / s);
        out.estimates.push(row);
    }
    let lx: Vec<f64> = out.ns.iter().map(|&n| (n as f64).ln()).collect();
    let ly: Vec<f64> = out.rmse.iter().map(|e| e.max(f64::MIN_POSITIVE).ln()).collect();
    out.slope = slope(&lx, &ly);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::integrand::FnIntegrand;
    use crate::mc::sequence::PointSetKind;

    #[test]
    fn monte_carlo_converges_as_one_over_root_n_in_any_dimension() {
        for dim in [1usize, 4] {
            let mut f = FnIntegrand::new(dim, |x: &[f64]| x.iter().map(|v| 2.0 * v).product::<f64>());
            let ns: Vec<u64> = (6..=14).step_by(2).map(|k| 1u64 << k).collect();
            let s = study(&mut f, &vec![(0.0, 1.0); dim], 1.0, &ns, 200, &Options::default()).unwrap();
            assert!((s.slope + 0.5).abs() < 0.05, "dim {dim}: slope {}", s.slope);
            for (r, e) in s.rmse.iter().zip(&s.reported_error) {
                assert!((e / r - 1.0).abs() < 0.2, "reported {e} vs rmse {r}");
            }
        }
    }

    #[test]
    fn sobol_beats_minus_0_8_on_a_smooth_2d_integrand() {
        let mut f = FnIntegrand::new(2, |x: &[f64]| x[0].exp() * x[1].cos());
        let truth = (1f64.exp() - 1.0) * 1f64.sin();
        let ns: Vec<u64> = (8..=16).step_by(2).map(|k| 1u64 << k).collect();
        let opts = Options { method: PointSetKind::Sobol, ..Options::default() };
        let s = study(&mut f, &[(0.0, 1.0); 2], truth, &ns, 32, &opts).unwrap();
        assert!(s.slope < -0.8, "slope {}", s.slope);
    }

    #[test]
    fn bad_arguments() {
        let mut f = FnIntegrand::new(1, |x: &[f64]| x[0]);
        assert!(study(&mut f, &[(0.0, 1.0)], 0.5, &[10], 4, &Options::default()).is_err());
        assert!(study(&mut f, &[(0.0, 1.0)], 0.5, &[10, 20], 1, &Options::default()).is_err());
        assert!(study(&mut f, &[(0.0, 1.0)], f64::NAN, &[10, 20], 4, &Options::default()).is_err());
    }
}
