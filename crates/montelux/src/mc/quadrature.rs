//! Deterministic quadrature, the yardstick for Monte Carlo: ∫_a^b f ≈ Σ_i w_i f(x_i).
//!
//! - Midpoint (composite, n cells of width h = (b−a)/n): x_i = a + (i + ½)h, w_i = h; error O(h²).
//! - Trapezoid (n nodes, h = (b−a)/(n−1)): w = h·(½, 1, …, 1, ½); error O(h²).
//! - Simpson (n odd nodes): w = h/3·(1, 4, 2, 4, …, 2, 4, 1); error O(h⁴).
//! - Gauss–Legendre (n nodes): x_i the roots of P_n, w_i = 2 / ((1 − x_i²) P_n'(x_i)²) on
//!   [−1, 1], exact for polynomials of degree ≤ 2n − 1. P_n by the three-term recurrence
//!   (k+1)P_{k+1} = (2k+1)x P_k − k P_{k−1}, roots by Newton from Tricomi's asymptotic guess.
//! - Tensor products on [a₁,b₁]×…×[a_d,b_d]: Σ_{i₁…i_d} w_{i₁}…w_{i_d} f(x_{i₁}, …, x_{i_d}),
//!   n^d evaluations, error of each 1D rule per axis.

use std::str::FromStr;

use super::error::{McError, McResult};
use super::integrand::{check_domain, check_finite, Integrand};

/// Most evaluations of one tensor-product quadrature (2^40).
pub const MAX_EVALUATIONS: u64 = 1 << 40;
/// Points per `eval_batch` call.
const BATCH: usize = 65536;

/// A one-dimensional rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rule {
    Midpoint,
    Trapezoid,
    Simpson,
    GaussLegendre,
}

impl Rule {
    /// Canonical name (parses back with `FromStr`).
    pub fn name(&self) -> &'static str {
        match self {
            Rule::Midpoint => "midpoint",
            Rule::Trapezoid => "trapezoid",
            Rule::Simpson => "simpson",
            Rule::GaussLegendre => "gauss-legendre",
        }
    }
}

impl std::fmt::Display for Rule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Rule {
    type Err = McError;
    fn from_str(s: &str) -> McResult<Rule> {
        match s.trim().to_ascii_lowercase().as_str() {
            "midpoint" => Ok(Rule::Midpoint),
            "trapezoid" | "trapezoidal" => Ok(Rule::Trapezoid),
            "simpson" => Ok(Rule::Simpson),
            "gauss-legendre" | "gauss" | "gl" => Ok(Rule::GaussLegendre),
            _ => {
                Err(McError::param("rule", format!("unknown quadrature rule `{s}`; expected one of midpoint, trapezoid, simpson, gauss-legendre (gauss, gl)")))
            }
        }
    }
}

fn check_nodes(rule: Rule, n: usize) -> McResult<()> {
    let ok = match rule {
        Rule::Midpoint | Rule::GaussLegendre => n >= 1,
        Rule::Trapezoid => n >= 2,
        Rule::Simpson => n >= 3 && n % 2 == 1,
    };
    if ok {
        return Ok(());
    }
    let need = match rule {
        Rule::Midpoint | Rule::GaussLegendre => "at least 1",
        Rule::Trapezoid => "at least 2",
        Rule::Simpson => "odd and at least 3",
    };
    Err(McError::param("n", format!("the {} rule needs n {need} nodes, got {n}", rule.name())))
}

/// n nodes and weights on [a, b] (composite rules over n nodes; Simpson needs odd n ≥ 3 —
/// error otherwise, naming "n"; Trapezoid n ≥ 2; Midpoint, GL n ≥ 1).
pub fn rule_1d(rule: Rule, n: usize, a: f64, b: f64) -> McResult<(Vec<f64>, Vec<f64>)> {
    check_nodes(rule, n)?;
    if !a.is_finite() {
        return Err(McError::param("a", format!("must be finite, got {a}")));
    }
    if !b.is_finite() {
        return Err(McError::param("b", format!("must be finite, got {b}")));
    }
    if a >= b {
        return Err(McError::param("b", format!("need a < b, got a = {a}, b = {b}")));
    }
    let len = b - a;
    let (x, w) = match rule {
        Rule::Midpoint => {
            let h = len / n as f64;
            ((0..n).map(|i| a + (i as f64 + 0.5) * h).collect(), vec![h; n])
        }
        Rule::Trapezoid | Rule::Simpson => {
            let m = (n - 1) as f64;
            let h = len / m;
            let x: Vec<f64> = (0..n).map(|i| if i + 1 == n { b } else { a + len * (i as f64 / m) }).collect();
            let w = (0..n)
                .map(|i| {
                    let end = i == 0 || i + 1 == n;
                    match rule {
                        Rule::Trapezoid if end => 0.5 * h,
                        Rule::Trapezoid => h,
                        _ if end => h / 3.0,
                        _ if i % 2 == 1 => 4.0 * h / 3.0,
                        _ => 2.0 * h / 3.0,
                    }
                })
                .collect();
            (x, w)
        }
        Rule::GaussLegendre => {
            let (t, w) = gauss_legendre(n);
            let (mid, half) = (0.5 * (a + b), 0.5 * len);
            (t.iter().map(|&t| mid + half * t).collect(), w.iter().map(|&w| half * w).collect())
        }
    };
    Ok((x, w))
}

/// P_n(x) and P_n'(x) by the three-term recurrence (n ≥ 1).
#[inline]
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 1..n {
        let kf = k as f64;
        let p2 = ((2.0 * kf + 1.0) * x * p1 - kf * p0) / (kf + 1.0);
        p0 = p1;
        p1 = p2;
    }
    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

/// Gauss–Legendre nodes (ascending) and weights on [−1, 1] for any order n (empty for
/// n = 0). Exactly symmetric: x_{n−1−i} = −x_i, equal weights.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    if n == 0 {
        return (x, w);
    }
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // i-th largest root; Tricomi: x ≈ (1 − (n−1)/(8n³)) cos(π(4i+3)/(4n+2)).
        let theta = std::f64::consts::PI * (4 * i + 3) as f64 / (4.0 * nf + 2.0);
        let mut r = (1.0 - (nf - 1.0) / (8.0 * nf * nf * nf)) * theta.cos();
        let dp;
        if 2 * i + 1 == n {
            r = 0.0;
            dp = legendre(n, 0.0).1;
        } else {
            for _ in 0..100 {
                let (p, d) = legendre(n, r);
                let dx = p / d;
                r -= dx;
                if dx.abs() <= 1e-16 * r.abs().max(1.0) {
                    break;
                }
            }
            // One more step at the converged root for the derivative used in the weight.
            let (p, d) = legendre(n, r);
            r -= p / d;
            dp = legendre(n, r).1;
        }
        let wi = 2.0 / ((1.0 - r * r) * dp * dp);
        x[n - 1 - i] = r;
        x[i] = -r;
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

/// Result of a tensor-product quadrature.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadratureResult {
    /// One value per output of the integrand.
    pub value: Vec<f64>,
    pub evaluations: u64,
    pub rule: Rule,
    pub nodes_per_axis: usize,
}

/// Tensor product in d = domain.len() dimensions, n nodes per axis (n^d evaluations: error
/// "n" if that exceeds 2^40), f evaluated in batches of ≤ 65536 points via eval_batch (so
/// memory stays bounded); non-finite values are an error.
pub fn quadrature(f: &mut dyn Integrand, domain: &[(f64, f64)], n: usize, rule: Rule) -> McResult<QuadratureResult> {
    check_domain(domain)?;
    let d = domain.len();
    if f.dim() != d {
        return Err(McError::param("domain", format!("has {d} axes but the integrand takes {} variables", f.dim())));
    }
    let k = f.outputs();
    if k == 0 {
        return Err(McError::param("outputs", "the integrand must have at least one output"));
    }
    check_nodes(rule, n)?;
    let mut total: u64 = 1;
    for _ in 0..d {
        total = match total.checked_mul(n as u64) {
            Some(t) if t <= MAX_EVALUATIONS => t,
            _ => return Err(McError::param("n", format!("{n}^{d} evaluations exceed the limit of 2^40; use fewer nodes or Monte Carlo"))),
        };
    }
    let axes: Vec<(Vec<f64>, Vec<f64>)> = domain.iter().map(|&(a, b)| rule_1d(rule, n, a, b)).collect::<McResult<_>>()?;

    let batch = (total as usize).min(BATCH);
    let mut points = vec![0.0; batch * d];
    let mut weights = vec![0.0; batch];
    let mut values = vec![0.0; batch * k];
    // Neumaier-compensated sums of the batch sums.
    let mut sum = vec![0.0f64; k];
    let mut comp = vec![0.0f64; k];
    let mut partial = vec![0.0f64; k];
    let mut idx = vec![0usize; d];
    let mut done: u64 = 0;
    while done < total {
        let count = ((total - done) as usize).min(batch);
        for (row, wt) in points[..count * d].chunks_exact_mut(d).zip(&mut weights[..count]) {
            let mut w = 1.0;
            for ((x, &i), (nodes, ws)) in row.iter_mut().zip(&idx).zip(&axes) {
                *x = nodes[i];
                w *= ws[i];
            }
            *wt = w;
            // Odometer, axis d−1 fastest.
            for i in idx.iter_mut().rev() {
                *i += 1;
                if *i < n {
                    break;
                }
                *i = 0;
            }
        }
        let pts = &points[..count * d];
        let vals = &mut values[..count * k];
        f.eval_batch(pts, vals)?;
        check_finite("integrand", pts, d, vals, k)?;
        partial.iter_mut().for_each(|p| *p = 0.0);
        for (v, &w) in vals.chunks_exact(k).zip(&weights[..count]) {
            for (p, &y) in partial.iter_mut().zip(v) {
                *p += w * y;
            }
        }
        for ((s, c), &p) in sum.iter_mut().zip(comp.iter_mut()).zip(&partial) {
            let t = *s + p;
            if s.abs() >= p.abs() {
                *c += (*s - t) + p;
            } else {
                *c += (p - t) + *s;
            }
            *s = t;
        }
        done += count as u64;
    }
    let value = sum.iter().zip(&comp).map(|(s, c)| s + c).collect();
    Ok(QuadratureResult { value, evaluations: total, rule, nodes_per_axis: n })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::integrand::FnIntegrand;

    fn integrate_1d(rule: Rule, n: usize, a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
        let (x, w) = rule_1d(rule, n, a, b).unwrap();
        x.iter().zip(&w).map(|(&x, &w)| w * f(x)).sum()
    }

    #[test]
    fn names_parse() {
        for (s, r) in [
            ("midpoint", Rule::Midpoint),
            ("trapezoid", Rule::Trapezoid),
            ("trapezoidal", Rule::Trapezoid),
            ("simpson", Rule::Simpson),
            ("gauss-legendre", Rule::GaussLegendre),
            ("gauss", Rule::GaussLegendre),
            ("GL", Rule::GaussLegendre),
        ] {
            assert_eq!(s.parse::<Rule>().unwrap(), r);
            assert_eq!(r.name().parse::<Rule>().unwrap(), r);
        }
        match "romberg".parse::<Rule>() {
            Err(McError::InvalidParameter { name, .. }) => assert_eq!(name, "rule"),
            other => panic!("expected an error naming rule, got {other:?}"),
        }
    }

    #[test]
    fn exactness_degrees() {
        let (a, b) = (-0.7, 1.9);
        let lin = |x: f64| 3.0 * x - 2.0;
        let lin_exact = 1.5 * (b * b - a * a) - 2.0 * (b - a);
        for rule in [Rule::Midpoint, Rule::Trapezoid] {
            let v = integrate_1d(rule, 7, a, b, lin);
            assert!((v - lin_exact).abs() < 1e-13, "{rule}: {v} vs {lin_exact}");
        }
        let cubic = |x: f64| x * x * x - 2.0 * x * x + x - 5.0;
        let prim = |x: f64| x.powi(4) / 4.0 - 2.0 * x.powi(3) / 3.0 + x * x / 2.0 - 5.0 * x;
        let v = integrate_1d(Rule::Simpson, 3, a, b, cubic);
        assert!((v - (prim(b) - prim(a))).abs() < 1e-13);
        // n-point GL integrates x^k, k ≤ 2n−1, exactly on [0, 1] (∫ = 1/(k+1)).
        for n in 1..=20 {
            for k in 0..2 * n {
                let v = integrate_1d(Rule::GaussLegendre, n, 0.0, 1.0, |x| x.powi(k as i32));
                assert!((v - 1.0 / (k as f64 + 1.0)).abs() < 1e-13, "n={n} k={k}: {v}");
            }
            // …and not degree 2n (visible while the error is above rounding).
            if n > 6 {
                continue;
            }
            let v = integrate_1d(Rule::GaussLegendre, n, 0.0, 1.0, |x| x.powi(2 * n as i32));
            assert!((v - 1.0 / (2.0 * n as f64 + 1.0)).abs() > 1e-15);
        }
    }

    #[test]
    fn gauss_legendre_five_points_known_values() {
        let (x, w) = gauss_legendre(5);
        let s = (10.0f64 / 7.0).sqrt();
        let x_exact = [-(5.0 + 2.0 * s).sqrt() / 3.0, -(5.0 - 2.0 * s).sqrt() / 3.0, 0.0];
        let w_exact = [(322.0 - 13.0 * 70f64.sqrt()) / 900.0, (322.0 + 13.0 * 70f64.sqrt()) / 900.0, 128.0 / 225.0];
        for i in 0..3 {
            assert!((x[i] - x_exact[i]).abs() < 1e-15, "x{i}");
            assert!((x[4 - i] + x_exact[i]).abs() < 1e-15);
            assert!((w[i] - w_exact[i]).abs() < 1e-15, "w{i}");
            assert_eq!(w[i], w[4 - i]);
        }
    }

    #[test]
    fn gauss_legendre_high_order_is_accurate_and_symmetric() {
        for n in [100usize, 1000, 1001] {
            let (x, w) = gauss_legendre(n);
            let sum: f64 = w.iter().sum();
            assert!((sum - 2.0).abs() < 1e-13, "n={n}: Σw = {sum}");
            for i in 0..n {
                assert_eq!(x[i], -x[n - 1 - i]);
                assert_eq!(w[i], w[n - 1 - i]);
                if i > 0 {
                    assert!(x[i] > x[i - 1]);
                }
                // Every node a root: |P_n(x)| tiny relative to the derivative scale.
                let (p, dp) = legendre(n, x[i]);
                assert!((p / dp).abs() < 1e-15, "n={n} i={i}: residual {}", p / dp);
            }
            // ∫_{-1}^{1} cos(x) dx = 2 sin 1.
            let v: f64 = x.iter().zip(&w).map(|(&x, &w)| w * x.cos()).sum();
            assert!((v - 2.0 * 1f64.sin()).abs() < 1e-13);
        }
    }

    #[test]
    fn weights_sum_to_length() {
        for rule in [Rule::Midpoint, Rule::Trapezoid, Rule::Simpson, Rule::GaussLegendre] {
            for n in [3usize, 5, 9, 33, 101] {
                let (x, w) = rule_1d(rule, n, -1.25, 2.5).unwrap();
                assert_eq!(x.len(), n);
                let s: f64 = w.iter().sum();
                assert!((s - 3.75).abs() < 1e-13, "{rule} n={n}: {s}");
                assert!(x.iter().all(|&x| (-1.25..=2.5).contains(&x)));
            }
        }
    }

    fn slope(rule: Rule, ns: &[usize]) -> f64 {
        // ∫_0^2 e^x sin(3x) dx, closed form.
        let f = |x: f64| x.exp() * (3.0 * x).sin();
        let prim = |x: f64| x.exp() * ((3.0 * x).sin() - 3.0 * (3.0 * x).cos()) / 10.0;
        let exact = prim(2.0) - prim(0.0);
        let errs: Vec<(f64, f64)> = ns
            .iter()
            .map(|&n| {
                let h = match rule {
                    Rule::Midpoint => 2.0 / n as f64,
                    _ => 2.0 / (n - 1) as f64,
                };
                (h, (integrate_1d(rule, n, 0.0, 2.0, f) - exact).abs())
            })
            .collect();
        // Least-squares slope of log err against log h.
        let m = errs.len() as f64;
        let (sx, sy) = errs.iter().fold((0.0, 0.0), |(a, b), &(h, e)| (a + h.ln(), b + e.ln()));
        let (mx, my) = (sx / m, sy / m);
        let (num, den) = errs.iter().fold((0.0, 0.0), |(a, b), &(h, e)| (a + (h.ln() - mx) * (e.ln() - my), b + (h.ln() - mx).powi(2)));
        num / den
    }

    #[test]
    fn convergence_orders() {
        let s = slope(Rule::Midpoint, &[16, 32, 64, 128, 256]);
        assert!((s - 2.0).abs() < 0.3, "midpoint slope {s}");
        let s = slope(Rule::Trapezoid, &[17, 33, 65, 129, 257]);
        assert!((s - 2.0).abs() < 0.3, "trapezoid slope {s}");
        let s = slope(Rule::Simpson, &[17, 33, 65, 129, 257]);
        assert!((s - 4.0).abs() < 0.3, "simpson slope {s}");
    }

    #[test]
    fn tensor_product_2d_and_6d() {
        let mut f = FnIntegrand::new(2, |x: &[f64]| x[0] * x[1]);
        let r = quadrature(&mut f, &[(0.0, 1.0), (0.0, 1.0)], 2, Rule::GaussLegendre).unwrap();
        assert!((r.value[0] - 0.25).abs() < 1e-15);
        assert_eq!(r.evaluations, 4);
        let mut f = FnIntegrand::new(2, |x: &[f64]| x[0] * x[1]);
        let r = quadrature(&mut f, &[(0.0, 2.0), (1.0, 3.0)], 5, Rule::Simpson).unwrap();
        assert!((r.value[0] - 8.0).abs() < 1e-13, "{:?}", r.value);

        // ∏(1 + ½ cos 2πx_i) over [0,1]^6 = 1; 12 nodes per axis: 12^6 ≈ 3M points, 46 batches.
        let mut f = FnIntegrand::new(6, |x: &[f64]| x.iter().map(|&t| 1.0 + 0.5 * (2.0 * std::f64::consts::PI * t).cos()).product());
        let dom = [(0.0, 1.0); 6];
        let r = quadrature(&mut f, &dom, 12, Rule::GaussLegendre).unwrap();
        assert_eq!(r.evaluations, 12u64.pow(6));
        assert_eq!(r.nodes_per_axis, 12);
        assert_eq!(r.rule, Rule::GaussLegendre);
        assert!((r.value[0] - 1.0).abs() < 1e-12, "{:?}", r.value);
        // Midpoint on a periodic integrand is spectrally accurate too.
        let r = quadrature(&mut f, &dom, 4, Rule::Midpoint).unwrap();
        assert!((r.value[0] - 1.0).abs() < 1e-13, "{:?}", r.value);
    }

    struct TwoOutputs;
    impl Integrand for TwoOutputs {
        fn dim(&self) -> usize {
            2
        }
        fn outputs(&self) -> usize {
            2
        }
        fn eval_batch(&mut self, points: &[f64], out: &mut [f64]) -> McResult<()> {
            for (x, y) in points.chunks_exact(2).zip(out.chunks_exact_mut(2)) {
                y[0] = x[0] + x[1];
                y[1] = x[0] * x[0] * x[1];
            }
            Ok(())
        }
    }

    #[test]
    fn vector_valued_integrand() {
        let r = quadrature(&mut TwoOutputs, &[(0.0, 1.0), (0.0, 2.0)], 3, Rule::GaussLegendre).unwrap();
        // ∫∫ x+y = 1·2/2... = ∫0^1∫0^2 (x + y) = 1 + 2 = 3; ∫∫ x² y = (1/3)(2) = 2/3.
        assert!((r.value[0] - 3.0).abs() < 1e-14, "{:?}", r.value);
        assert!((r.value[1] - 2.0 / 3.0).abs() < 1e-14, "{:?}", r.value);
    }

    fn param_name<T: std::fmt::Debug>(r: McResult<T>) -> String {
        match r {
            Err(McError::InvalidParameter { name, .. }) => name,
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert_eq!(param_name(rule_1d(Rule::Midpoint, 0, 0.0, 1.0)), "n");
        assert_eq!(param_name(rule_1d(Rule::GaussLegendre, 0, 0.0, 1.0)), "n");
        assert_eq!(param_name(rule_1d(Rule::Simpson, 4, 0.0, 1.0)), "n");
        assert_eq!(param_name(rule_1d(Rule::Simpson, 1, 0.0, 1.0)), "n");
        assert_eq!(param_name(rule_1d(Rule::Trapezoid, 1, 0.0, 1.0)), "n");
        assert_eq!(param_name(rule_1d(Rule::Midpoint, 4, 1.0, 0.0)), "b");
        assert_eq!(param_name(rule_1d(Rule::Midpoint, 4, 0.0, f64::NAN)), "b");
        assert_eq!(param_name(rule_1d(Rule::Midpoint, 4, f64::NEG_INFINITY, 0.0)), "a");
        let mut f = FnIntegrand::new(1, |x: &[f64]| x[0]);
        assert_eq!(param_name(quadrature(&mut f, &[], 4, Rule::Midpoint)), "domain");
        assert_eq!(param_name(quadrature(&mut f, &[(1.0, 0.0)], 4, Rule::Midpoint)), "domain");
        assert_eq!(param_name(quadrature(&mut f, &[(0.0, 1.0)], 0, Rule::Midpoint)), "n");
        assert_eq!(param_name(quadrature(&mut f, &[(0.0, 1.0)], 6, Rule::Simpson)), "n");
        assert_eq!(param_name(quadrature(&mut f, &[(0.0, 1.0), (0.0, 1.0)], 4, Rule::Midpoint)), "domain");
        let mut g = FnIntegrand::new(4, |_: &[f64]| 1.0);
        assert_eq!(param_name(quadrature(&mut g, &[(0.0, 1.0); 4], 1025, Rule::Midpoint)), "n");
        assert!(gauss_legendre(0).0.is_empty());
        // Non-finite values name the point.
        let mut h = FnIntegrand::new(1, |x: &[f64]| 1.0 / (x[0] - 0.5));
        match quadrature(&mut h, &[(0.0, 1.0)], 3, Rule::Trapezoid) {
            Err(McError::NonFinite { point, .. }) => assert_eq!(point, vec![0.5]),
            other => panic!("expected NonFinite, got {other:?}"),
        }
    }
}
