//! Sampling from tabulated and analytic distributions.
//!
//! * [`Discrete`]: weights wᵢ ≥ 0, pmf pᵢ = wᵢ/Σw, cumulative Pᵢ = Σ_{j≤i} pⱼ (P_{n−1} = 1);
//!   inverse-CDF sampling picks i with P_{i−1} < u ≤ Pᵢ by binary search, O(log n).
//! * [`Alias`]: Walker's alias method built by Vose's algorithm: n columns of height 1/n,
//!   column i keeps i with probability qᵢ and gives aliasᵢ otherwise; from one u,
//!   i = ⌊u n⌋ and the coin is the fraction u n − i. O(1) per sample.
//! * [`Analytic1D`]: densities with closed-form inverse CDF, x = F⁻¹(u):
//!   Power p(x) = (k+1)x^k on [0,1] (F = x^{k+1});
//!   Exponential p(x) = λe^{−λx}/(1 − e^{−λm}) on [0,m] (F = (1 − e^{−λx})/(1 − e^{−λm}));
//!   Linear p(x) = 2((1−x)a + xb)/(a+b) on [0,1] (F = (2ax + (b−a)x²)/(a+b)).
//! * [`Piecewise1D`]: step function f on [min,max] with n equal bins of width Δ,
//!   p(x) = f(x)/∫f, ∫f = Σfᵢ Δ; the bin is found by inverse CDF, x is linear within it.
//! * [`Piecewise2D`]: step function on a grid over a box: marginal p(y) = ∫f(x,y)dx/∫∫f over
//!   rows and conditional p(x|y) per row, so p(x,y) = f(x,y)/∫∫f (area measure).
//!
//! Zero-weight entries, bins and rows are never returned, for any u ∈ [0,1] (u is clamped
//! to [0, 1) first; NaN counts as 0).

use glam::DVec2;

use super::error::{McError, McResult};

/// The largest f64 below 1.
const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;

#[inline]
fn clamp_u(u: f64) -> f64 {
    if u > 0.0 {
        u.min(ONE_MINUS_EPSILON)
    } else {
        0.0
    }
}

/// Check weights: non-empty, finite, ≥ 0, positive finite sum. Returns the sum.
fn validate_weights(name: &str, weights: &[f64]) -> McResult<f64> {
    if weights.is_empty() {
        return Err(McError::param(name, "is empty: give at least one weight"));
    }
    if let Some(i) = weights.iter().position(|w| !w.is_finite()) {
        return Err(McError::param(name, format!("entry {i} is not finite ({})", weights[i])));
    }
    if let Some(i) = weights.iter().position(|&w| w < 0.0) {
        return Err(McError::param(name, format!("entry {i} is negative ({})", weights[i])));
    }
    let total: f64 = weights.iter().sum();
    if !(total > 0.0) {
        return Err(McError::param(name, "are all zero: need at least one positive weight"));
    }
    if !total.is_finite() {
        return Err(McError::param(name, "sum overflows to infinity: rescale the weights"));
    }
    Ok(total)
}

// ---- Discrete --------------------------------------------------------------------------

/// A discrete distribution sampled by inverse CDF (binary search).
#[derive(Clone, Debug, PartialEq)]
pub struct Discrete {
    pmf: Vec<f64>,
    cdf: Vec<f64>,
    total: f64,
    first: usize,
    last: usize,
}

impl Discrete {
    /// From non-negative weights (not all zero).
    pub fn new(weights: &[f64]) -> McResult<Discrete> {
        let total = validate_weights("weights", weights)?;
        let pmf: Vec<f64> = weights.iter().map(|w| w / total).collect();
        let mut cdf = Vec::with_capacity(weights.len());
        let mut s = 0.0;
        for &w in weights {
            s += w;
            cdf.push((s / total).min(1.0));
        }
        let first = weights.iter().position(|&w| w > 0.0).unwrap_or(0);
        let last = weights.iter().rposition(|&w| w > 0.0).unwrap_or(0);
        for c in &mut cdf[last..] {
            *c = 1.0;
        }
        Ok(Discrete { pmf, cdf, total, first, last })
    }

    /// Index i with P_{i−1} < u ≤ Pᵢ (u ≤ 0 gives the first positive-weight index).
    pub fn sample(&self, u: f64) -> usize {
        if !(u > 0.0) {
            return self.first;
        }
        // First i with Pᵢ ≥ u: then P_{i−1} < u ≤ Pᵢ, so Pᵢ > P_{i−1} and wᵢ > 0.
        let i = self.cdf.partition_point(|&c| c < u);
        if i >= self.cdf.len() {
            self.last
        } else {
            i
        }
    }

    /// The sampled index and u re-stretched over its interval to [0, 1), for reuse as a
    /// fresh uniform.
    pub fn sample_remapped(&self, u: f64) -> (usize, f64) {
        let i = self.sample(u);
        let (lo, hi) = self.invert(i);
        let r = if hi > lo { (u - lo) / (hi - lo) } else { 0.0 };
        (i, clamp_u(r))
    }

    /// The u-interval (P_{i−1}, Pᵢ] that selects i (empty, (1, 1), for i out of range).
    pub fn invert(&self, i: usize) -> (f64, f64) {
        if i >= self.cdf.len() {
            return (1.0, 1.0);
        }
        let lo = if i == 0 { 0.0 } else { self.cdf[i - 1] };
        (lo, self.cdf[i])
    }

    /// Probability of index i (0 out of range).
    pub fn pmf(&self, i: usize) -> f64 {
        self.pmf.get(i).copied().unwrap_or(0.0)
    }
    pub fn len(&self) -> usize {
        self.pmf.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pmf.is_empty()
    }
    /// P₀ … P_{n−1}, with P_{n−1} = 1.
    pub fn cdf(&self) -> &[f64] {
        &self.cdf
    }
    /// Σ wᵢ.
    pub fn total(&self) -> f64 {
        self.total
    }
}

// ---- Alias -----------------------------------------------------------------------------

/// Walker/Vose alias table: O(1) sampling of a discrete distribution from one uniform.
#[derive(Clone, Debug, PartialEq)]
pub struct Alias {
    threshold: Vec<f64>,
    alias: Vec<usize>,
    pmf: Vec<f64>,
}

impl Alias {
    /// From non-negative weights (not all zero).
    pub fn new(weights: &[f64]) -> McResult<Alias> {
        let total = validate_weights("weights", weights)?;
        let n = weights.len();
        let pmf: Vec<f64> = weights.iter().map(|w| w / total).collect();
        let mut p: Vec<f64> = pmf.iter().map(|q| q * n as f64).collect();
        let mut threshold = vec![0.0; n];
        let mut alias: Vec<usize> = (0..n).collect();
        let (mut small, mut large): (Vec<usize>, Vec<usize>) = (0..n).partition(|&i| p[i] < 1.0);
        // A donor l always has p_l ≥ 1 > 0 when chosen, hence a positive weight.
        while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
            small.pop();
            threshold[s] = p[s].clamp(0.0, 1.0);
            alias[s] = l;
            p[l] = (p[l] + p[s]) - 1.0;
            if p[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        // Leftovers are full columns up to rounding; a zero-weight leftover must never be
        // returned, so it gives its (empty) column to the heaviest entry.
        let heaviest = (0..n).max_by(|&a, &b| weights[a].total_cmp(&weights[b])).unwrap_or(0);
        for i in large.into_iter().chain(small) {
            if weights[i] > 0.0 {
                threshold[i] = 1.0;
                alias[i] = i;
            } else {
                threshold[i] = 0.0;
                alias[i] = heaviest;
            }
        }
        Ok(Alias { threshold, alias, pmf })
    }

    /// One index from one uniform: column ⌊u n⌋, then the fraction decides i or its alias.
    pub fn sample(&self, u: f64) -> usize {
        let n = self.threshold.len();
        let x = clamp_u(u) * n as f64;
        let i = (x as usize).min(n - 1);
        if x - (i as f64) < self.threshold[i] {
            i
        } else {
            self.alias[i]
        }
    }

    /// Probability of index i (0 out of range).
    pub fn pmf(&self, i: usize) -> f64 {
        self.pmf.get(i).copied().unwrap_or(0.0)
    }
    pub fn len(&self) -> usize {
        self.pmf.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pmf.is_empty()
    }
}

// ---- Analytic1D ------------------------------------------------------------------------

/// Continuous 1D densities sampled by their analytic inverse CDF. Build them with the
/// validating constructors; methods on an invalid variant return NaN-free but meaningless
/// values (check with [`Analytic1D::validate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Analytic1D {
    /// p(x) = (k+1) x^k on [0, 1], k > −1 (Power { exponent: 4.0 } is 5x⁴).
    Power { exponent: f64 },
    /// p(x) = λ e^{−λx} / (1 − e^{−λ·max}) on [0, max]; max may be +∞.
    Exponential { rate: f64, max: f64 },
    /// p(x) ∝ (1 − x) a + x b on [0, 1]; a, b ≥ 0, not both 0.
    Linear { a: f64, b: f64 },
}

impl Analytic1D {
    /// (k+1) x^k on [0, 1]; `exponent` k must be finite and > −1.
    pub fn power(exponent: f64) -> McResult<Self> {
        let d = Analytic1D::Power { exponent };
        d.validate()?;
        Ok(d)
    }
    /// Truncated exponential on [0, max] with `rate` λ > 0; `max` > 0, may be +∞.
    pub fn exponential(rate: f64, max: f64) -> McResult<Self> {
        let d = Analytic1D::Exponential { rate, max };
        d.validate()?;
        Ok(d)
    }
    /// Linear ramp from a at x = 0 to b at x = 1 (unnormalised), a, b ≥ 0 finite, a + b > 0.
    pub fn linear(a: f64, b: f64) -> McResult<Self> {
        let d = Analytic1D::Linear { a, b };
        d.validate()?;
        Ok(d)
    }

    /// Check the parameters, naming the one at fault.
    pub fn validate(&self) -> McResult<()> {
        match *self {
            Analytic1D::Power { exponent } => {
                if !(exponent > -1.0 && exponent.is_finite()) {
                    return Err(McError::param("exponent", format!("must be finite and > -1, got {exponent}")));
                }
            }
            Analytic1D::Exponential { rate, max } => {
                if !(rate > 0.0 && rate.is_finite()) {
                    return Err(McError::param("rate", format!("must be finite and > 0, got {rate}")));
                }
                if !(max > 0.0) {
                    return Err(McError::param("max", format!("must be > 0 (or +inf), got {max}")));
                }
                if !(Self::exp_norm(rate, max) >= f64::MIN_POSITIVE) {
                    return Err(McError::param("rate", format!("rate·max = {} is too small to normalise", rate * max)));
                }
            }
            Analytic1D::Linear { a, b } => {
                if !(a >= 0.0 && a.is_finite()) {
                    return Err(McError::param("a", format!("must be finite and ≥ 0, got {a}")));
                }
                if !(b >= 0.0 && b.is_finite()) {
                    return Err(McError::param("b", format!("must be finite and ≥ 0, got {b}")));
                }
                if !(a + b > 0.0 && (a + b).is_finite()) {
                    return Err(McError::param("a, b", format!("need 0 < a + b < ∞, got a = {a}, b = {b}")));
                }
            }
        }
        Ok(())
    }

    /// 1 − e^{−λm}, the normalisation of the truncated exponential.
    #[inline]
    fn exp_norm(rate: f64, max: f64) -> f64 {
        -(-rate * max).exp_m1()
    }

    /// The support [lo, hi].
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Analytic1D::Exponential { max, .. } => (0.0, max),
            _ => (0.0, 1.0),
        }
    }

    /// x = F⁻¹(u).
    pub fn sample(&self, u: f64) -> f64 {
        let u = clamp_u(u);
        match *self {
            Analytic1D::Power { exponent } => u.powf(1.0 / (exponent + 1.0)),
            Analytic1D::Exponential { rate, max } => {
                let z = Self::exp_norm(rate, max);
                (-(-u * z).ln_1p() / rate).clamp(0.0, max)
            }
            Analytic1D::Linear { a, b } => {
                if u == 0.0 {
                    return 0.0;
                }
                let s = a + b;
                let (a, b) = (a / s, b / s);
                // Root of (b−a)x² + 2ax − u(a+b) = 0 in the cancellation-free form.
                let x = u / (a + ((1.0 - u) * a * a + u * b * b).sqrt());
                x.clamp(0.0, 1.0)
            }
        }
    }

    /// The density at x (0 outside the support).
    pub fn pdf(&self, x: f64) -> f64 {
        let (lo, hi) = self.support();
        if !(x >= lo && x <= hi) {
            return 0.0;
        }
        match *self {
            Analytic1D::Power { exponent } => (exponent + 1.0) * x.powf(exponent),
            Analytic1D::Exponential { rate, max } => rate * (-rate * x).exp() / Self::exp_norm(rate, max),
            Analytic1D::Linear { a, b } => {
                let s = a + b;
                2.0 * ((1.0 - x) * (a / s) + x * (b / s))
            }
        }
    }

    /// F(x) = P(X ≤ x).
    pub fn cdf(&self, x: f64) -> f64 {
        let (lo, hi) = self.support();
        if x.is_nan() || x <= lo {
            return 0.0;
        }
        if x >= hi {
            return 1.0;
        }
        let f = match *self {
            Analytic1D::Power { exponent } => x.powf(exponent + 1.0),
            Analytic1D::Exponential { rate, max } => -(-rate * x).exp_m1() / Self::exp_norm(rate, max),
            Analytic1D::Linear { a, b } => {
                let s = a + b;
                let (a, b) = (a / s, b / s);
                x * (2.0 * a + (b - a) * x)
            }
        };
        f.clamp(0.0, 1.0)
    }

    /// The u with sample(u) = x: the cdf.
    pub fn invert(&self, x: f64) -> f64 {
        self.cdf(x)
    }
}

// ---- Piecewise1D -----------------------------------------------------------------------

/// Piecewise-constant density on [min, max] with equal bins (pbrt-v4's PiecewiseConstant1D).
#[derive(Clone, Debug, PartialEq)]
pub struct Piecewise1D {
    func: Vec<f64>,
    /// n + 1 normalised cumulative values, cdf[0] = 0, cdf[n] = 1.
    cdf: Vec<f64>,
    min: f64,
    max: f64,
    integral: f64,
}

impl Piecewise1D {
    /// From bin weights (non-negative, not all zero) over [min, max] (finite, min < max).
    pub fn new(weights: &[f64], min: f64, max: f64) -> McResult<Piecewise1D> {
        validate_weights("weights", weights)?;
        check_interval("min", "max", min, max)?;
        let d = Self::build(weights, min, max);
        if !(d.integral > 0.0 && d.integral.is_finite()) {
            return Err(McError::param("weights", format!("integral over [min, max] is {}", d.integral)));
        }
        Ok(d)
    }

    /// Unchecked build; an all-zero function gets a uniform cdf (it is never sampled by
    /// [`Piecewise2D`], which is the only caller that allows it).
    fn build(weights: &[f64], min: f64, max: f64) -> Piecewise1D {
        let n = weights.len();
        let delta = (max - min) / n as f64;
        let mut cdf = Vec::with_capacity(n + 1);
        cdf.push(0.0);
        let mut s = 0.0;
        for &w in weights {
            s += w * delta;
            cdf.push(s);
        }
        let integral = s;
        if integral > 0.0 {
            for c in &mut cdf {
                *c /= integral;
            }
        } else {
            for (i, c) in cdf.iter_mut().enumerate() {
                *c = i as f64 / n as f64;
            }
        }
        cdf[n] = 1.0;
        Piecewise1D { func: weights.to_vec(), cdf, min, max, integral }
    }

    fn edge(&self, i: usize) -> f64 {
        let n = self.func.len();
        if i >= n {
            self.max
        } else {
            self.min + (self.max - self.min) * (i as f64 / n as f64)
        }
    }

    /// Bin of x ∈ [min, max] (max goes to the last bin).
    fn bin_of(&self, x: f64) -> usize {
        let n = self.func.len();
        let t = (x - self.min) / (self.max - self.min) * n as f64;
        if t > 0.0 {
            (t as usize).min(n - 1)
        } else {
            0
        }
    }

    /// Draw x: returns (x, pdf(x), bin). The bin is the one with cdf[i] ≤ u < cdf[i+1],
    /// never a zero-weight bin.
    pub fn sample(&self, u: f64) -> (f64, f64, usize) {
        let u = clamp_u(u);
        let n = self.func.len();
        // Last i with cdf[i] ≤ u; cdf[n] = 1 > u keeps i ≤ n − 1 and cdf[i+1] > u ≥ cdf[i].
        let i = (self.cdf.partition_point(|&c| c <= u).max(1) - 1).min(n - 1);
        let (c0, c1) = (self.cdf[i], self.cdf[i + 1]);
        let du = if c1 > c0 { ((u - c0) / (c1 - c0)).clamp(0.0, 1.0) } else { 0.0 };
        let (lo, hi) = (self.edge(i), self.edge(i + 1));
        let mut x = (lo + du * (hi - lo)).clamp(lo, hi);
        // Keep x inside bin i as pdf() sees it (rounding at the right edge).
        for _ in 0..4 {
            let b = self.bin_of(x);
            if b > i && x > lo {
                x = x.next_down();
            } else if b < i && x < hi {
                x = x.next_up();
            } else {
                break;
            }
        }
        (x, self.func[i] / self.integral, i)
    }

    /// p(x) = f(x)/∫f; 0 outside [min, max] and in zero-weight bins.
    pub fn pdf(&self, x: f64) -> f64 {
        if !(x >= self.min && x <= self.max) {
            return 0.0;
        }
        self.func[self.bin_of(x)] / self.integral
    }

    /// The u with sample(u) = x; None outside [min, max] or in a zero-weight bin.
    pub fn invert(&self, x: f64) -> Option<f64> {
        if !(x >= self.min && x <= self.max) {
            return None;
        }
        let i = self.bin_of(x);
        if !(self.func[i] > 0.0) {
            return None;
        }
        let (lo, hi) = (self.edge(i), self.edge(i + 1));
        let du = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
        let (c0, c1) = (self.cdf[i], self.cdf[i + 1]);
        Some(clamp_u(c0 + du * (c1 - c0)))
    }

    /// ∫ f over [min, max] = Σ fᵢ Δ.
    pub fn integral(&self) -> f64 {
        self.integral
    }
    pub fn len(&self) -> usize {
        self.func.len()
    }
    pub fn is_empty(&self) -> bool {
        self.func.is_empty()
    }
    pub fn min(&self) -> f64 {
        self.min
    }
    pub fn max(&self) -> f64 {
        self.max
    }
    /// The normalised cumulative values at the n + 1 bin edges.
    pub fn cdf(&self) -> &[f64] {
        &self.cdf
    }
    /// The bin weights as given.
    pub fn func(&self) -> &[f64] {
        &self.func
    }
}

fn check_interval(lo_name: &str, hi_name: &str, lo: f64, hi: f64) -> McResult<()> {
    if !lo.is_finite() {
        return Err(McError::param(lo_name, format!("must be finite, got {lo}")));
    }
    if !hi.is_finite() {
        return Err(McError::param(hi_name, format!("must be finite, got {hi}")));
    }
    if !(lo < hi) {
        return Err(McError::param(hi_name, format!("need {lo_name} < {hi_name}, got [{lo}, {hi}]")));
    }
    Ok(())
}

// ---- Piecewise2D -----------------------------------------------------------------------

/// Piecewise-constant density over a box from a row-major image (`height` rows of `width`).
#[derive(Clone, Debug, PartialEq)]
pub struct Piecewise2D {
    conditional: Vec<Piecewise1D>,
    marginal: Piecewise1D,
    values: Vec<f64>,
    width: usize,
    height: usize,
    domain: [(f64, f64); 2],
    integral: f64,
}

impl Piecewise2D {
    /// `values[row * width + col]`, x (columns) along axis 0 over domain[0], y (rows) along
    /// axis 1 over domain[1].
    pub fn new(values: &[f64], width: usize, height: usize, domain: [(f64, f64); 2]) -> McResult<Piecewise2D> {
        if width == 0 {
            return Err(McError::param("width", "must be at least 1"));
        }
        if height == 0 {
            return Err(McError::param("height", "must be at least 1"));
        }
        match width.checked_mul(height) {
            Some(n) if n == values.len() => {}
            _ => return Err(McError::param("values", format!("has {} entries, expected width·height = {width}·{height}", values.len()))),
        }
        validate_weights("values", values)?;
        for (k, &(a, b)) in domain.iter().enumerate() {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(McError::param("domain", format!("axis {k} is ({a}, {b}): need finite a < b")));
            }
        }
        let [(x0, x1), (y0, y1)] = domain;
        let conditional: Vec<Piecewise1D> = values.chunks_exact(width).map(|row| Piecewise1D::build(row, x0, x1)).collect();
        let row_integrals: Vec<f64> = conditional.iter().map(|c| c.integral).collect();
        let marginal = Piecewise1D::build(&row_integrals, y0, y1);
        let integral = marginal.integral;
        if !(integral > 0.0 && integral.is_finite()) {
            return Err(McError::param("values", format!("integral over the domain is {integral}")));
        }
        Ok(Piecewise2D { conditional, marginal, values: values.to_vec(), width, height, domain, integral })
    }

    /// Draw a point: row from the marginal with u.y, column from that row with u.x.
    /// Returns (point, pdf) with pdf = f/∫∫f (area measure).
    pub fn sample(&self, u: DVec2) -> (DVec2, f64) {
        let (y, _, row) = self.marginal.sample(u.y);
        let (x, _, col) = self.conditional[row].sample(u.x);
        (DVec2::new(x, y), self.values[row * self.width + col] / self.integral)
    }

    fn inside(&self, p: DVec2) -> bool {
        let [(x0, x1), (y0, y1)] = self.domain;
        p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1
    }

    /// f(p)/∫∫f; 0 outside the domain and in zero cells.
    pub fn pdf(&self, p: DVec2) -> f64 {
        if !self.inside(p) {
            return 0.0;
        }
        let row = self.marginal.bin_of(p.y);
        let col = self.conditional[row].bin_of(p.x);
        self.values[row * self.width + col] / self.integral
    }

    /// The u with sample(u) = p; None outside the domain or in a zero cell.
    pub fn invert(&self, p: DVec2) -> Option<DVec2> {
        if !self.inside(p) {
            return None;
        }
        let uy = self.marginal.invert(p.y)?;
        let row = self.marginal.bin_of(p.y);
        let ux = self.conditional[row].invert(p.x)?;
        Some(DVec2::new(ux, uy))
    }

    /// ∫∫ f over the domain.
    pub fn integral(&self) -> f64 {
        self.integral
    }
    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn domain(&self) -> [(f64, f64); 2] {
        self.domain
    }
    /// The values it was made from, `values[row * width + col]`.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::chi2::{battery_alpha, chi_square, pdf_integral_1d, test_1d_sampler, test_1d_sampler_cdf, test_square_sampler, Chi2Result};
    use crate::mc::rng::Pcg32;

    const N: usize = 1_000_000;
    const WEIGHTS: [f64; 10] = [0.0, 3.0, 1.0, 0.0, 0.0, 0.5, 6.0, 2.0, 1e-3, 0.0];
    const EDGE_U: [f64; 6] = [0.0, 1e-300, -0.5, ONE_MINUS_EPSILON, 1.0, f64::NAN];

    fn assert_pass(name: &str, r: &Chi2Result) {
        eprintln!("chi2 {name}: {r}");
        assert!(r.passes(battery_alpha()), "{name}: {r}");
    }

    fn param_name<T: std::fmt::Debug>(r: McResult<T>) -> String {
        match r {
            Err(McError::InvalidParameter { name, .. }) => name,
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    }

    fn uniforms(n: usize, seed: u64) -> impl Iterator<Item = f64> {
        let mut rng = Pcg32::new(seed, 3);
        (0..n).map(move |_| rng.next_f64())
    }

    fn counts_test(sample: impl Fn(f64) -> usize, pmf: impl Fn(usize) -> f64, n_entries: usize, seed: u64) -> Chi2Result {
        let mut counts = vec![0.0; n_entries];
        for u in uniforms(N, seed) {
            counts[sample(u)] += 1.0;
        }
        let expected: Vec<f64> = (0..n_entries).map(|i| pmf(i) * N as f64).collect();
        chi_square(&counts, &expected, 5.0)
    }

    // ---- Discrete

    #[test]
    fn discrete_chi2_and_cdf() {
        let d = Discrete::new(&WEIGHTS).unwrap();
        assert_eq!(d.len(), WEIGHTS.len());
        assert_eq!(*d.cdf().last().unwrap(), 1.0);
        assert!((d.total() - WEIGHTS.iter().sum::<f64>()).abs() < 1e-12);
        assert!(((0..d.len()).map(|i| d.pmf(i)).sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(d.pmf(99), 0.0);
        assert_pass("discrete", &counts_test(|u| d.sample(u), |i| d.pmf(i), d.len(), 201));
        // The lecture's rule: i with P_{i−1} < u ≤ P_i.
        let (lo, hi) = d.invert(6);
        assert_eq!(d.sample(hi), 6);
        assert_ne!(d.sample(lo), 6);
        assert!(((hi - lo) - d.pmf(6)).abs() < 1e-12);
    }

    #[test]
    fn discrete_never_returns_zero_weight() {
        let d = Discrete::new(&WEIGHTS).unwrap();
        let mut us: Vec<f64> = uniforms(100_000, 5).collect();
        us.extend(EDGE_U);
        us.extend(d.cdf().iter().copied());
        for u in us {
            let i = d.sample(u);
            assert!(WEIGHTS[i] > 0.0, "u = {u} gave zero-weight index {i}");
            let (j, r) = d.sample_remapped(u);
            assert_eq!(i, j);
            assert!((0.0..1.0).contains(&r), "remapped {r}");
        }
        assert_eq!(d.sample(0.0), 1);
        assert_eq!(d.sample(1.0), 8);
    }

    #[test]
    fn discrete_remap_and_invert_round_trip() {
        let d = Discrete::new(&WEIGHTS).unwrap();
        for u in uniforms(20_000, 6) {
            let (i, r) = d.sample_remapped(u);
            let (lo, hi) = d.invert(i);
            assert!(lo < u && u <= hi || (u == 0.0 && lo == 0.0));
            assert!((lo + r * (hi - lo) - u).abs() < 1e-12);
        }
        // The remapped uniform is itself uniform.
        let mut counts = vec![0.0; 20];
        for u in uniforms(N, 8) {
            counts[(d.sample_remapped(u).1 * 20.0) as usize] += 1.0;
        }
        assert!(chi_square(&counts, &[N as f64 / 20.0; 20], 5.0).p_value > 1e-4);
    }

    // ---- Alias

    #[test]
    fn alias_chi2_and_table() {
        let a = Alias::new(&WEIGHTS).unwrap();
        let n = a.len();
        // Column masses reproduce the pmf.
        let mut mass = vec![0.0; n];
        for i in 0..n {
            mass[i] += a.threshold[i] / n as f64;
            mass[a.alias[i]] += (1.0 - a.threshold[i]) / n as f64;
        }
        for (i, &m) in mass.iter().enumerate().take(n) {
            assert!((m - a.pmf(i)).abs() < 1e-12, "{i}: {m} vs {}", a.pmf(i));
        }
        assert_pass("alias", &counts_test(|u| a.sample(u), |i| a.pmf(i), n, 202));
    }

    #[test]
    fn alias_never_returns_zero_weight() {
        // Includes awkward sizes and weights whose p·n do not sum to n exactly.
        let mut tables = vec![WEIGHTS.to_vec(), vec![0.0, 1.0], vec![1.0, 0.0, 0.0], vec![0.1; 7]];
        let mut rng = Pcg32::new(77, 1);
        for len in [3usize, 13, 100, 1000] {
            tables.push((0..len).map(|_| if rng.next_f64() < 0.4 { 0.0 } else { rng.next_f64() * 1e-3 + 1e-9 }).collect());
        }
        for w in tables {
            if w.iter().all(|&x| x == 0.0) {
                continue;
            }
            let a = Alias::new(&w).unwrap();
            for i in 0..w.len() {
                if w[i] == 0.0 {
                    assert_eq!(a.threshold[i], 0.0);
                    assert!(w[a.alias[i]] > 0.0);
                }
                if a.threshold[i] < 1.0 {
                    assert!(w[a.alias[i]] > 0.0);
                }
            }
            let mut us: Vec<f64> = uniforms(20_000, 9).collect();
            us.extend(EDGE_U);
            us.extend((0..=w.len()).map(|i| i as f64 / w.len() as f64));
            for u in us {
                let i = a.sample(u);
                assert!(w[i] > 0.0, "u = {u} gave zero-weight {i}");
            }
        }
    }

    // ---- Analytic1D

    #[test]
    fn analytic_chi2() {
        let cases: [(Analytic1D, (f64, f64), bool); 6] = [
            (Analytic1D::power(4.0).unwrap(), (0.0, 1.0), false),
            (Analytic1D::power(-0.5).unwrap(), (0.0, 1.0), true),
            (Analytic1D::exponential(2.0, 1.5).unwrap(), (0.0, 1.5), false),
            (Analytic1D::exponential(0.7, f64::INFINITY).unwrap(), (0.0, 5.0), false),
            (Analytic1D::linear(1.0, 3.0).unwrap(), (0.0, 1.0), false),
            (Analytic1D::linear(2.0, 0.0).unwrap(), (0.0, 1.0), false),
        ];
        for (k, (d, dom, singular)) in cases.into_iter().enumerate() {
            let seed = 210 + k as u64;
            let r = if singular {
                // x^{−1/2} is not smooth at 0: use exact bin masses from the cdf.
                test_1d_sampler_cdf(|u| d.sample(u), |x| d.cdf(x), dom, 50, N, seed)
            } else {
                test_1d_sampler(|u| d.sample(u), |x| d.pdf(x), dom, 50, N, seed)
            };
            assert_pass(&format!("{d:?}"), &r);
        }
    }

    #[test]
    fn analytic_pdf_integrates_and_matches_cdf() {
        let ds = [
            Analytic1D::power(0.0).unwrap(),
            Analytic1D::power(4.0).unwrap(),
            Analytic1D::power(-0.5).unwrap(),
            Analytic1D::exponential(2.0, 1.5).unwrap(),
            Analytic1D::exponential(0.7, f64::INFINITY).unwrap(),
            Analytic1D::linear(1.0, 3.0).unwrap(),
            Analytic1D::linear(0.0, 2.0).unwrap(),
            Analytic1D::linear(2.0, 2.0).unwrap(),
        ];
        for d in ds {
            let (lo, hi) = d.support();
            let hi_q = if hi.is_finite() { hi } else { 60.0 };
            if !matches!(d, Analytic1D::Power { exponent } if exponent < 0.0) {
                let s = pdf_integral_1d(|x| d.pdf(x), (lo, hi_q), 200);
                assert!((s - 1.0).abs() < 1e-9, "{d:?}: ∫pdf = {s}");
            }
            for x in [0.1, 0.37, 0.5, 0.93] {
                let h = 1e-6;
                let deriv = (d.cdf(x + h) - d.cdf(x - h)) / (2.0 * h);
                assert!((deriv - d.pdf(x)).abs() < 1e-6 * (1.0 + d.pdf(x)), "{d:?} at {x}");
            }
            assert_eq!(d.pdf(-0.1), 0.0);
            assert_eq!(d.cdf(hi), 1.0);
            assert_eq!(d.cdf(lo), 0.0);
            for u in uniforms(5_000, 12).chain([0.0, ONE_MINUS_EPSILON]) {
                let x = d.sample(u);
                assert!(x >= lo && x <= hi);
                assert!((d.invert(x) - u).abs() < 1e-9, "{d:?}: u = {u}, x = {x}, F(x) = {}", d.invert(x));
            }
        }
        // The lecture's 5x⁴.
        let five = Analytic1D::Power { exponent: 4.0 };
        assert!((five.pdf(0.5) - 5.0 * 0.5f64.powi(4)).abs() < 1e-15);
    }

    #[test]
    fn analytic_rejects_bad_parameters() {
        assert_eq!(param_name(Analytic1D::power(-1.0)), "exponent");
        assert_eq!(param_name(Analytic1D::power(f64::NAN)), "exponent");
        assert_eq!(param_name(Analytic1D::power(f64::INFINITY)), "exponent");
        assert_eq!(param_name(Analytic1D::exponential(0.0, 1.0)), "rate");
        assert_eq!(param_name(Analytic1D::exponential(f64::INFINITY, 1.0)), "rate");
        assert_eq!(param_name(Analytic1D::exponential(1.0, -1.0)), "max");
        assert_eq!(param_name(Analytic1D::exponential(1.0, f64::NAN)), "max");
        assert_eq!(param_name(Analytic1D::exponential(1e-200, 1e-200)), "rate");
        assert_eq!(param_name(Analytic1D::linear(-1.0, 1.0)), "a");
        assert_eq!(param_name(Analytic1D::linear(1.0, f64::NAN)), "b");
        assert_eq!(param_name(Analytic1D::linear(0.0, 0.0)), "a, b");
        assert_eq!(param_name(Analytic1D::linear(f64::MAX, f64::MAX)), "a, b");
    }

    // ---- Piecewise1D

    const PW: [f64; 8] = [0.0, 1.0, 3.0, 0.0, 2.0, 0.5, 0.0, 4.0];

    #[test]
    fn piecewise1d_chi2_and_integral() {
        let d = Piecewise1D::new(&PW, -2.0, 3.0).unwrap();
        assert_eq!((d.len(), d.min(), d.max()), (8, -2.0, 3.0));
        assert!((d.integral() - PW.iter().sum::<f64>() * 5.0 / 8.0).abs() < 1e-12);
        // Histogram bins aligned with the step function's bins: exact expected counts.
        let r = test_1d_sampler(|u| d.sample(u).0, |x| d.pdf(x), (-2.0, 3.0), 32, N, 220);
        assert_pass("piecewise1d", &r);
        // pdf integrates to 1 exactly (bin-wise midpoint sum).
        let delta = 5.0 / 8.0;
        let s: f64 = (0..8).map(|i| d.pdf(-2.0 + (i as f64 + 0.5) * delta) * delta).sum();
        assert!((s - 1.0).abs() < 1e-12, "{s}");
        assert_eq!(d.pdf(-2.1), 0.0);
        assert_eq!(d.pdf(3.1), 0.0);
        assert_eq!(d.pdf(-2.0 + 0.5 * delta), 0.0);
    }

    #[test]
    fn piecewise1d_zero_bins_never_sampled_and_invert() {
        let d = Piecewise1D::new(&PW, -2.0, 3.0).unwrap();
        let mut us: Vec<f64> = uniforms(100_000, 14).collect();
        us.extend(EDGE_U);
        us.extend(d.cdf().iter().copied());
        for u in us {
            let (x, pdf, bin) = d.sample(u);
            assert!(PW[bin] > 0.0, "u = {u} → zero bin {bin}");
            assert!(pdf > 0.0 && d.pdf(x) == pdf, "u = {u}: x = {x}, {pdf} vs {}", d.pdf(x));
            if (0.0..1.0).contains(&u) {
                let v = d.invert(x).unwrap();
                assert!((v - u).abs() < 1e-9, "u = {u}, x = {x}, v = {v}");
            }
        }
        assert_eq!(d.invert(-2.0 + 0.1), None); // zero bin
        assert_eq!(d.invert(3.5), None);
    }

    #[test]
    fn piecewise1d_rejects_bad_input() {
        assert_eq!(param_name(Piecewise1D::new(&[], 0.0, 1.0)), "weights");
        assert_eq!(param_name(Piecewise1D::new(&[0.0, 0.0], 0.0, 1.0)), "weights");
        assert_eq!(param_name(Piecewise1D::new(&[1.0, -1.0], 0.0, 1.0)), "weights");
        assert_eq!(param_name(Piecewise1D::new(&[1.0, f64::NAN], 0.0, 1.0)), "weights");
        assert_eq!(param_name(Piecewise1D::new(&[1.0], f64::NEG_INFINITY, 1.0)), "min");
        assert_eq!(param_name(Piecewise1D::new(&[1.0], 0.0, f64::NAN)), "max");
        assert_eq!(param_name(Piecewise1D::new(&[1.0], 1.0, 1.0)), "max");
        assert_eq!(param_name(Piecewise1D::new(&[f64::MAX, f64::MAX], 0.0, 1.0)), "weights");
        assert_eq!(param_name(Discrete::new(&[])), "weights");
        assert_eq!(param_name(Discrete::new(&[0.0])), "weights");
        assert_eq!(param_name(Discrete::new(&[1.0, f64::INFINITY])), "weights");
        assert_eq!(param_name(Alias::new(&[0.0, 0.0])), "weights");
        assert_eq!(param_name(Alias::new(&[-0.0, -1.0])), "weights");
    }

    // ---- Piecewise2D

    const W: usize = 5;
    const H: usize = 4;
    #[rustfmt::skip]
    const IMAGE: [f64; W * H] = [
        1.0, 0.0, 3.0, 0.5, 2.0,
        0.0, 0.0, 0.0, 0.0, 0.0,
        4.0, 0.1, 0.0, 0.0, 7.0,
        0.0, 2.0, 2.0, 0.0, 1.0,
    ];
    const DOMAIN: [(f64, f64); 2] = [(-1.0, 2.0), (0.5, 1.5)];

    #[test]
    fn piecewise2d_chi2_and_integral() {
        let d = Piecewise2D::new(&IMAGE, W, H, DOMAIN).unwrap();
        assert_eq!((d.width(), d.height(), d.domain()), (W, H, DOMAIN));
        let (dx, dy) = (3.0 / W as f64, 1.0 / H as f64);
        assert!((d.integral() - IMAGE.iter().sum::<f64>() * dx * dy).abs() < 1e-12);
        let r = test_square_sampler(|u| d.sample(u).0, |p| d.pdf(p), DOMAIN, (3 * W, 3 * H), N, 230);
        assert_pass("piecewise2d", &r);
        let mut s = 0.0;
        for j in 0..H {
            for i in 0..W {
                let p = DVec2::new(-1.0 + (i as f64 + 0.5) * dx, 0.5 + (j as f64 + 0.5) * dy);
                assert_eq!(d.pdf(p), IMAGE[j * W + i] / d.integral());
                s += d.pdf(p) * dx * dy;
            }
        }
        assert!((s - 1.0).abs() < 1e-12, "{s}");
        assert_eq!(d.pdf(DVec2::new(-1.1, 1.0)), 0.0);
        assert_eq!(d.pdf(DVec2::new(0.0, 1.6)), 0.0);
    }

    #[test]
    fn piecewise2d_zero_cells_never_sampled_and_invert() {
        let d = Piecewise2D::new(&IMAGE, W, H, DOMAIN).unwrap();
        let mut us: Vec<DVec2> = {
            let mut rng = Pcg32::new(15, 2);
            (0..50_000).map(|_| DVec2::new(rng.next_f64(), rng.next_f64())).collect()
        };
        for &a in &EDGE_U {
            for &b in &EDGE_U {
                us.push(DVec2::new(a, b));
            }
        }
        for u in us {
            let (p, pdf) = d.sample(u);
            assert!(pdf > 0.0 && d.pdf(p) == pdf, "u = {u:?} → {p:?} pdf {pdf} vs {}", d.pdf(p));
            if (0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y) {
                let v = d.invert(p).unwrap();
                assert!((v - u).abs().max_element() < 1e-9, "{u:?} → {p:?} → {v:?}");
            }
        }
        // Zero row and zero cell have no preimage.
        assert_eq!(d.invert(DVec2::new(0.0, 0.5 + 1.5 / H as f64)), None);
        assert_eq!(d.invert(DVec2::new(-1.0 + 1.5 * 3.0 / W as f64, 0.5 + 0.5 / H as f64)), None);
    }

    #[test]
    fn piecewise2d_rejects_bad_input() {
        assert_eq!(param_name(Piecewise2D::new(&IMAGE, 0, H, DOMAIN)), "width");
        assert_eq!(param_name(Piecewise2D::new(&IMAGE, W, 0, DOMAIN)), "height");
        assert_eq!(param_name(Piecewise2D::new(&IMAGE, W, H + 1, DOMAIN)), "values");
        assert_eq!(param_name(Piecewise2D::new(&IMAGE, usize::MAX, 2, DOMAIN)), "values");
        assert_eq!(param_name(Piecewise2D::new(&[0.0; 4], 2, 2, DOMAIN)), "values");
        assert_eq!(param_name(Piecewise2D::new(&[1.0, -1.0, 0.0, 0.0], 2, 2, DOMAIN)), "values");
        assert_eq!(param_name(Piecewise2D::new(&[1.0; 4], 2, 2, [(0.0, 1.0), (1.0, 0.0)])), "domain");
        assert_eq!(param_name(Piecewise2D::new(&[1.0; 4], 2, 2, [(0.0, f64::NAN), (0.0, 1.0)])), "domain");
    }

    #[test]
    fn harness_rejects_wrong_pmf_and_pdf() {
        let d = Discrete::new(&WEIGHTS).unwrap();
        // Claim a uniform pmf over the positive entries.
        let k = WEIGHTS.iter().filter(|&&w| w > 0.0).count() as f64;
        let r = counts_test(|u| d.sample(u), |i| if WEIGHTS[i] > 0.0 { 1.0 / k } else { 0.0 }, d.len(), 3);
        assert!(r.p_value < 1e-6, "{r}");
        // Linear{1,3} tested against Linear{3,1}.
        let (good, bad) = (Analytic1D::linear(1.0, 3.0).unwrap(), Analytic1D::linear(3.0, 1.0).unwrap());
        let r = test_1d_sampler(|u| good.sample(u), |x| bad.pdf(x), (0.0, 1.0), 20, 100_000, 3);
        assert!(r.p_value < 1e-6, "{r}");
        // A sampler that lands in a zero bin fails outright.
        let pw = Piecewise1D::new(&PW, -2.0, 3.0).unwrap();
        let r = test_1d_sampler(|u| -2.0 + 5.0 * u, |x| pw.pdf(x), (-2.0, 3.0), 32, 10_000, 3);
        assert_eq!(r.p_value, 0.0);
        assert!(r.reason.is_some());
    }
}
