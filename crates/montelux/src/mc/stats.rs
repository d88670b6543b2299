//! Quantiles and tail probabilities used for confidence intervals and goodness-of-fit:
//! the standard normal Φ⁻¹(p), Student's t quantile with ν degrees of freedom, and the
//! chi-square survival function P(χ²_k > x). Thin wrappers over `statrs`.

use statrs::distribution::{ChiSquared, ContinuousCDF, Normal, StudentsT};

/// Φ⁻¹(p), the standard normal quantile; p in (0, 1).
pub fn normal_quantile(p: f64) -> f64 {
    Normal::new(0.0, 1.0).map(|n| n.inverse_cdf(p)).unwrap_or(f64::NAN)
}

/// Quantile of Student's t distribution with `dof` degrees of freedom; p in (0, 1).
pub fn student_t_quantile(p: f64, dof: f64) -> f64 {
    if !(dof > 0.0) {
        return f64::NAN;
    }
    if dof > 1e7 {
        return normal_quantile(p);
    }
    StudentsT::new(0.0, 1.0, dof).map(|t| t.inverse_cdf(p)).unwrap_or(f64::NAN)
}

/// P(X > x) for X ~ χ² with `dof` degrees of freedom.
pub fn chi_square_survival(x: f64, dof: f64) -> f64 {
    ChiSquared::new(dof).map(|c| c.sf(x)).unwrap_or(f64::NAN)
}

/// Two-sided p-value of a standard normal score z: P(|Z| > |z|).
pub fn normal_two_sided_p(z: f64) -> f64 {
    Normal::new(0.0, 1.0).map(|n| 2.0 * n.sf(z.abs())).unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        assert!((normal_quantile(0.975) - 1.959963984540054).abs() < 1e-9);
        assert!((student_t_quantile(0.975, 4.0) - 2.776445105197799).abs() < 1e-7);
        assert!((chi_square_survival(3.841458820694124, 1.0) - 0.05).abs() < 1e-9);
        assert!((normal_two_sided_p(1.959963984540054) - 0.05).abs() < 1e-9);
    }
}
