//! Chi-square goodness-of-fit harness for samplers (after Mitsuba 3's `chi2` test).
//!
//! Draw N samples, histogram them over a grid of cells C_j, and compare the observed counts
//! O_j with the expected counts E_j = N·∫_{C_j} p dμ, where the pdf p is integrated over each
//! cell numerically (tensor Gauss–Legendre, 2 sub-intervals × 4 nodes per axis, so only
//! interior points are evaluated and a support boundary lying on a cell edge is exact).
//! Cells with E_j < `min_expected` are pooled into one cell (in order of increasing E_j);
//! the Pearson statistic X² = Σ (O_j − E_j)²/E_j over the k remaining cells is χ² with k − 1
//! degrees of freedom under H₀, giving p = P(χ²_{k−1} > X²). A sample in a cell with
//! E_j ≈ 0 (outside the pdf's support) fails outright (p = 0).
//!
//! Charts: squares use the Lebesgue measure dx dy; spheres are histogrammed in
//! (cos θ, φ) ∈ [z₀, z₁] × [0, 2π), whose area element dz dφ is exactly solid angle dω.
//! Samples outside the charted range (or not unit vectors) fall in one overflow cell whose
//! expected count is N·(1 − ∫_chart p), clamped at 0.
//!
//! With m tests in a battery, each is run at Šidák's level α_m = 1 − (1 − α)^{1/m} so that
//! the whole battery has false-alarm rate α.

use glam::{DVec2, DVec3};

use super::rng::Pcg32;
use super::stats::chi_square_survival;

/// Number of chi-square tests in the crate's sampler battery (warp, distribution,
/// rejection); each asserts `p_value > sidak_alpha(0.01, BATTERY)`.
pub const BATTERY: usize = 26;

/// The significance level each battery test is held to: `sidak_alpha(0.01, BATTERY)`.
pub fn battery_alpha() -> f64 {
    sidak_alpha(0.01, BATTERY)
}

/// Outcome of a chi-square test.
#[derive(Clone, Debug, PartialEq)]
pub struct Chi2Result {
    /// Pearson's X² over the (pooled) cells.
    pub statistic: f64,
    /// Degrees of freedom: number of cells after pooling, minus one.
    pub dof: usize,
    /// P(χ²_dof > statistic); 0 when the test failed outright.
    pub p_value: f64,
    /// How many cells were merged into the pooled cell.
    pub pooled_cells: usize,
    /// Why the test failed outright (sample outside the support, bad input), if it did.
    pub reason: Option<String>,
}

impl Chi2Result {
    fn fail(reason: impl Into<String>) -> Self {
        Chi2Result { statistic: f64::INFINITY, dof: 0, p_value: 0.0, pooled_cells: 0, reason: Some(reason.into()) }
    }

    /// Whether the test passes at significance level `alpha`.
    pub fn passes(&self, alpha: f64) -> bool {
        self.reason.is_none() && self.p_value > alpha
    }
}

impl std::fmt::Display for Chi2Result {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "X² = {:.4}, dof = {}, p = {:.4e}, pooled cells = {}", self.statistic, self.dof, self.p_value, self.pooled_cells)?;
        if let Some(r) = &self.reason {
            write!(f, " (failed: {r})")?;
        }
        Ok(())
    }
}

/// Šidák-corrected per-test level: 1 − (1 − α)^{1/m} (m = 0 is treated as 1).
pub fn sidak_alpha(alpha: f64, tests: usize) -> f64 {
    let m = tests.max(1) as f64;
    // 1 − (1−α)^{1/m} = −expm1(ln(1−α)/m), accurate for small α.
    -((-alpha).ln_1p() / m).exp_m1()
}

/// Expected counts at or below this are "zero": a sample there is outside the support.
const ZERO_EXPECTED: f64 = 1e-9;

/// Pearson chi-square test of `observed` counts against `expected` counts, pooling the cells
/// with expected < `min_expected` (Mitsuba uses 5).
pub fn chi_square(observed: &[f64], expected: &[f64], min_expected: f64) -> Chi2Result {
    if observed.len() != expected.len() {
        return Chi2Result::fail(format!("observed has {} cells but expected has {}", observed.len(), expected.len()));
    }
    if let Some(i) = expected.iter().position(|e| !(e.is_finite() && *e >= 0.0)) {
        return Chi2Result::fail(format!("expected count of cell {i} is {} (need finite, ≥ 0)", expected[i]));
    }
    if let Some(i) = observed.iter().position(|o| !(o.is_finite() && *o >= 0.0)) {
        return Chi2Result::fail(format!("observed count of cell {i} is {} (need finite, ≥ 0)", observed[i]));
    }
    let mut order: Vec<usize> = (0..expected.len()).collect();
    order.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));

    let (mut pool_obs, mut pool_exp, mut pooled) = (0.0, 0.0, 0usize);
    let (mut stat, mut cells) = (0.0, 0usize);
    for &i in &order {
        let (o, e) = (observed[i], expected[i]);
        if e <= ZERO_EXPECTED && o > 0.0 {
            return Chi2Result::fail(format!("{o} samples in cell {i} where the pdf gives expected count {e:e} (outside the support)"));
        }
        if e < min_expected || (pool_exp > 0.0 && pool_exp < min_expected) {
            pool_obs += o;
            pool_exp += e;
            pooled += 1;
        } else {
            stat += (o - e) * (o - e) / e;
            cells += 1;
        }
    }
    if pooled > 0 && pool_exp > 0.0 {
        stat += (pool_obs - pool_exp) * (pool_obs - pool_exp) / pool_exp;
        cells += 1;
    }
    if cells < 2 {
        return Chi2Result {
            statistic: stat,
            dof: 0,
            p_value: 0.0,
            pooled_cells: pooled,
            reason: Some(format!("only {cells} cell(s) after pooling: too few degrees of freedom")),
        };
    }
    let dof = cells - 1;
    Chi2Result { statistic: stat, dof, p_value: chi_square_survival(stat, dof as f64), pooled_cells: pooled, reason: None }
}

// ---- numerical integration over cells -------------------------------------------------

/// 4-point Gauss–Legendre nodes and weights on [−1, 1].
const GL_X: [f64; 4] = [-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526];
const GL_W: [f64; 4] = [0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538];
/// Sub-intervals per cell and axis.
const SUB: usize = 2;

/// Quadrature nodes (x, weight) of [a, b]: SUB sub-intervals × 4 Gauss–Legendre nodes.
fn nodes(a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> {
    let h = (b - a) / SUB as f64;
    (0..SUB).flat_map(move |s| {
        let mid = a + (s as f64 + 0.5) * h;
        (0..4).map(move |k| (mid + 0.5 * h * GL_X[k], 0.5 * h * GL_W[k]))
    })
}

/// ∫_a^b f dx over one cell.
fn cell_integral_1d(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    nodes(a, b).map(|(x, w)| w * f(x)).sum()
}

/// ∫∫ f over [x0,x1]×[y0,y1].
fn cell_integral_2d(f: &impl Fn(f64, f64) -> f64, x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
    let mut s = 0.0;
    for (y, wy) in nodes(y0, y1) {
        for (x, wx) in nodes(x0, x1) {
            s += wx * wy * f(x, y);
        }
    }
    s
}

fn edge(lo: f64, hi: f64, i: usize, n: usize) -> f64 {
    if i == n {
        hi
    } else {
        lo + (hi - lo) * (i as f64 / n as f64)
    }
}

/// Cell of `x` among `n` equal cells of [lo, hi] (hi itself goes to the last cell).
fn cell_of(x: f64, lo: f64, hi: f64, n: usize) -> Option<usize> {
    if !(x >= lo && x <= hi) {
        return None;
    }
    let i = ((x - lo) / (hi - lo) * n as f64) as usize;
    Some(i.min(n - 1))
}

/// Per-cell integrals of f over a res.0 × res.1 grid of the box (row-major, x fastest).
fn grid_integrals(f: &impl Fn(f64, f64) -> f64, domain: [(f64, f64); 2], res: (usize, usize)) -> Vec<f64> {
    let [(x0, x1), (y0, y1)] = domain;
    let mut out = Vec::with_capacity(res.0 * res.1);
    for j in 0..res.1 {
        let (ya, yb) = (edge(y0, y1, j, res.1), edge(y0, y1, j + 1, res.1));
        for i in 0..res.0 {
            let (xa, xb) = (edge(x0, x1, i, res.0), edge(x0, x1, i + 1, res.0));
            out.push(cell_integral_2d(f, xa, xb, ya, yb));
        }
    }
    out
}

fn check_box(domain: [(f64, f64); 2]) -> Option<String> {
    for (k, (a, b)) in domain.iter().enumerate() {
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Some(format!("domain axis {k} is ({a}, {b}): need finite a < b"));
        }
    }
    None
}

/// Spherical direction of (z = cos θ, φ).
fn direction(z: f64, phi: f64) -> DVec3 {
    let r = (1.0 - z * z).max(0.0).sqrt();
    DVec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Finish a histogram test: `counts` has one extra overflow cell at the end; `cell_mass`
/// holds ∫_cell p for the regular cells.
fn finish(mut counts: Vec<f64>, cell_mass: Vec<f64>, n_samples: usize) -> Chi2Result {
    let n = n_samples as f64;
    let mut expected: Vec<f64> = cell_mass.iter().map(|m| m * n).collect();
    let inside: f64 = expected.iter().sum();
    let mut outside = (n - inside).max(0.0);
    if outside <= 1e-6 * n.sqrt() {
        // Within the quadrature's error of zero: the chart covers the whole support.
        outside = 0.0;
    }
    expected.push(outside);
    counts.truncate(expected.len());
    chi_square(&counts, &expected, 5.0)
}

// ---- 2D square domains ----------------------------------------------------------------

/// Chi-square test of a sampler of a 2D box: `sample` maps u ∈ [0,1)² to a point, `pdf` is
/// its claimed density w.r.t. area, histogrammed over a `res.0 × res.1` grid of `domain`.
pub fn test_square_sampler(
    sample: impl Fn(DVec2) -> DVec2,
    pdf: impl Fn(DVec2) -> f64,
    domain: [(f64, f64); 2],
    res: (usize, usize),
    n_samples: usize,
    seed: u64,
) -> Chi2Result {
    if let Some(r) = check_box(domain) {
        return Chi2Result::fail(r);
    }
    if res.0 == 0 || res.1 == 0 || n_samples == 0 {
        return Chi2Result::fail("res and n_samples must be positive");
    }
    let cells = res.0 * res.1;
    let mut counts = vec![0.0; cells + 1];
    let mut rng = Pcg32::for_sample(seed, 0x0c_415a, 0);
    let [(x0, x1), (y0, y1)] = domain;
    for _ in 0..n_samples {
        let u = DVec2::new(rng.next_f64(), rng.next_f64());
        let p = sample(u);
        let cell = match (cell_of(p.x, x0, x1, res.0), cell_of(p.y, y0, y1, res.1)) {
            (Some(i), Some(j)) => j * res.0 + i,
            _ => cells,
        };
        counts[cell] += 1.0;
    }
    let mass = grid_integrals(&|x, y| pdf(DVec2::new(x, y)), domain, res);
    finish(counts, mass, n_samples)
}

/// ∫_domain pdf dA by the harness's quadrature on a `res` grid (should be ≈ 1).
pub fn pdf_integral_square(pdf: impl Fn(DVec2) -> f64, domain: [(f64, f64); 2], res: (usize, usize)) -> f64 {
    if check_box(domain).is_some() || res.0 == 0 || res.1 == 0 {
        return f64::NAN;
    }
    grid_integrals(&|x, y| pdf(DVec2::new(x, y)), domain, res).iter().sum()
}

// ---- sphere ---------------------------------------------------------------------------

/// Chi-square test of a direction sampler: histogram in (cos θ ∈ [−1,1], φ ∈ [0,2π)) on a
/// `res.0 × res.1` grid; `pdf` is w.r.t. solid angle.
pub fn test_sphere_sampler(sample: impl Fn(DVec2) -> DVec3, pdf: impl Fn(DVec3) -> f64, res: (usize, usize), n_samples: usize, seed: u64) -> Chi2Result {
    test_sphere_sampler_range(sample, pdf, (-1.0, 1.0), res, n_samples, seed)
}

/// As [`test_sphere_sampler`], with the cos θ axis restricted to `cos_range` = (z₀, z₁)
/// (e.g. a narrow cone); samples outside go to an overflow cell with expected count
/// N·(1 − ∫_{z₀}^{z₁}∫ p dω).
pub fn test_sphere_sampler_range(
    sample: impl Fn(DVec2) -> DVec3,
    pdf: impl Fn(DVec3) -> f64,
    cos_range: (f64, f64),
    res: (usize, usize),
    n_samples: usize,
    seed: u64,
) -> Chi2Result {
    let (z0, z1) = cos_range;
    if !(z0 >= -1.0 && z1 <= 1.0 && z0 < z1) {
        return Chi2Result::fail(format!("cos_range ({z0}, {z1}) must satisfy −1 ≤ z₀ < z₁ ≤ 1"));
    }
    if res.0 == 0 || res.1 == 0 || n_samples == 0 {
        return Chi2Result::fail("res and n_samples must be positive");
    }
    let two_pi = std::f64::consts::TAU;
    let cells = res.0 * res.1;
    let mut counts = vec![0.0; cells + 1];
    let mut rng = Pcg32::for_sample(seed, 0x5be4e, 0);
    for _ in 0..n_samples {
        let u = DVec2::new(rng.next_f64(), rng.next_f64());
        let w = sample(u);
        let len = w.length();
        let cell = if !(len.is_finite() && (len - 1.0).abs() <= 1e-6) {
            cells
        } else {
            let mut phi = w.y.atan2(w.x);
            if phi < 0.0 {
                phi += two_pi;
            }
            match (cell_of(w.z, z0, z1, res.0), cell_of(phi, 0.0, two_pi, res.1)) {
                (Some(i), Some(j)) => j * res.0 + i,
                _ => cells,
            }
        };
        counts[cell] += 1.0;
    }
    let mass = grid_integrals(&|z, phi| pdf(direction(z, phi)), [(z0, z1), (0.0, two_pi)], res);
    finish(counts, mass, n_samples)
}

/// ∫_{S²} pdf dω by the harness's quadrature on a `res` grid in (cos θ, φ) (should be ≈ 1).
pub fn pdf_integral_sphere(pdf: impl Fn(DVec3) -> f64, res: (usize, usize)) -> f64 {
    if res.0 == 0 || res.1 == 0 {
        return f64::NAN;
    }
    grid_integrals(&|z, phi| pdf(direction(z, phi)), [(-1.0, 1.0), (0.0, std::f64::consts::TAU)], res).iter().sum()
}

// ---- 1D -------------------------------------------------------------------------------

fn histogram_1d(sample: impl Fn(f64) -> f64, domain: (f64, f64), bins: usize, n_samples: usize, seed: u64) -> Vec<f64> {
    let mut counts = vec![0.0; bins + 1];
    let mut rng = Pcg32::for_sample(seed, 0x1d, 0);
    for _ in 0..n_samples {
        let x = sample(rng.next_f64());
        counts[cell_of(x, domain.0, domain.1, bins).unwrap_or(bins)] += 1.0;
    }
    counts
}

fn check_1d(domain: (f64, f64), bins: usize, n_samples: usize) -> Option<String> {
    if !(domain.0.is_finite() && domain.1.is_finite() && domain.0 < domain.1) {
        return Some(format!("domain ({}, {}) must be finite with a < b", domain.0, domain.1));
    }
    if bins == 0 || n_samples == 0 {
        return Some("bins and n_samples must be positive".into());
    }
    None
}

/// Chi-square test of a 1D sampler against its pdf, over `bins` equal bins of `domain`
/// (samples outside go to an overflow cell with expected N·(1 − ∫_domain p)).
pub fn test_1d_sampler(sample: impl Fn(f64) -> f64, pdf: impl Fn(f64) -> f64, domain: (f64, f64), bins: usize, n_samples: usize, seed: u64) -> Chi2Result {
    if let Some(r) = check_1d(domain, bins, n_samples) {
        return Chi2Result::fail(r);
    }
    let counts = histogram_1d(sample, domain, bins, n_samples, seed);
    let mass = (0..bins).map(|i| cell_integral_1d(&pdf, edge(domain.0, domain.1, i, bins), edge(domain.0, domain.1, i + 1, bins))).collect();
    finish(counts, mass, n_samples)
}

/// Chi-square test of a 1D sampler against a cdf (exact bin masses F(b) − F(a); use it for
/// densities with integrable singularities, where quadrature of the pdf is inaccurate).
pub fn test_1d_sampler_cdf(sample: impl Fn(f64) -> f64, cdf: impl Fn(f64) -> f64, domain: (f64, f64), bins: usize, n_samples: usize, seed: u64) -> Chi2Result {
    if let Some(r) = check_1d(domain, bins, n_samples) {
        return Chi2Result::fail(r);
    }
    let counts = histogram_1d(sample, domain, bins, n_samples, seed);
    let mass = (0..bins).map(|i| cdf(edge(domain.0, domain.1, i + 1, bins)) - cdf(edge(domain.0, domain.1, i, bins))).collect();
    finish(counts, mass, n_samples)
}

/// ∫_domain pdf dx by the harness's quadrature over `bins` cells (should be ≈ 1).
pub fn pdf_integral_1d(pdf: impl Fn(f64) -> f64, domain: (f64, f64), bins: usize) -> f64 {
    if check_1d(domain, bins, 1).is_some() {
        return f64::NAN;
    }
    (0..bins).map(|i| cell_integral_1d(&pdf, edge(domain.0, domain.1, i, bins), edge(domain.0, domain.1, i + 1, bins))).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidak_matches_formula() {
        let a = sidak_alpha(0.01, 20);
        assert!((a - (1.0 - 0.99f64.powf(1.0 / 20.0))).abs() < 1e-15);
        assert_eq!(sidak_alpha(0.05, 1), 0.05_f64.min(sidak_alpha(0.05, 0)));
        assert!(battery_alpha() > 0.0 && battery_alpha() < 0.01 / BATTERY as f64 * 1.01);
    }

    #[test]
    fn chi_square_pools_and_counts_dof() {
        // 10 cells of 100 plus three tiny cells pooled into one.
        let mut obs = vec![100.0; 10];
        let mut exp = vec![100.0; 10];
        obs.extend([1.0, 3.0, 2.0]);
        exp.extend([2.0, 2.0, 2.0]);
        let r = chi_square(&obs, &exp, 5.0);
        assert_eq!(r.pooled_cells, 3);
        assert_eq!(r.dof, 10);
        assert!(r.statistic.abs() < 1e-12 && (r.p_value - 1.0).abs() < 1e-12, "{r}");
    }

    #[test]
    fn chi_square_fails_outside_support_and_on_bad_input() {
        let r = chi_square(&[50.0, 50.0, 1.0], &[50.5, 50.5, 0.0], 5.0);
        assert_eq!(r.p_value, 0.0);
        assert!(r.reason.as_deref().unwrap().contains("outside the support"));
        assert_eq!(chi_square(&[1.0], &[1.0, 2.0], 5.0).p_value, 0.0);
        assert_eq!(chi_square(&[1.0, 2.0], &[f64::NAN, 2.0], 5.0).p_value, 0.0);
        assert_eq!(test_1d_sampler(|u| u, |_| 1.0, (1.0, 0.0), 10, 10, 1).p_value, 0.0);
        assert_eq!(test_square_sampler(|u| u, |_| 1.0, [(0.0, 1.0), (0.0, 1.0)], (0, 3), 10, 1).p_value, 0.0);
    }

    #[test]
    fn harness_accepts_uniform_and_rejects_skewed() {
        let alpha = battery_alpha();
        let ok = test_square_sampler(|u| u, |_| 1.0, [(0.0, 1.0), (0.0, 1.0)], (16, 16), 100_000, 3);
        assert!(ok.passes(alpha), "{ok}");
        // u² is not uniform.
        let bad = test_square_sampler(|u| u * u, |_| 1.0, [(0.0, 1.0), (0.0, 1.0)], (16, 16), 100_000, 3);
        assert!(bad.p_value < 1e-6, "{bad}");
    }

    #[test]
    fn quadrature_integrates_smooth_pdfs() {
        let s = pdf_integral_sphere(|_| 1.0 / (4.0 * std::f64::consts::PI), (4, 4));
        assert!((s - 1.0).abs() < 1e-12);
        let q = pdf_integral_1d(|x| 5.0 * x.powi(4), (0.0, 1.0), 4);
        assert!((q - 1.0).abs() < 1e-12);
    }
}
