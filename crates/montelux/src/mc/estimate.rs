//! The estimator and its error. For samples x₁…x_N (Welford's recurrences, in f64):
//!   mean  x̄_N = x̄_{N−1} + (x_N − x̄_{N−1}) / N
//!   M2_N      = M2_{N−1} + (x_N − x̄_{N−1})(x_N − x̄_N),   s² = M2 / (N − 1)  (unbiased)
//! The error of the mean is σ/√N, estimated by the standard error s/√N.
//! Two partial estimates (A, B) merge exactly (Chan, Golub, LeVeque 1979):
//!   δ = x̄_B − x̄_A,  N = N_A + N_B,  x̄ = x̄_A + δ N_B / N,  M2 = M2_A + M2_B + δ² N_A N_B / N
//! so threads and machines can accumulate separately and combine.

use super::stats::{normal_quantile, student_t_quantile};
use std::fmt;

/// Running estimate of a scalar mean: count, mean and the sum of squared deviations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Estimate {
    n: u64,
    mean: f64,
    m2: f64,
}

impl Estimate {
    pub const fn new() -> Self {
        Estimate { n: 0, mean: 0.0, m2: 0.0 }
    }

    /// An estimate built from its sufficient statistics (count, mean, M2 = Σ(x − x̄)²).
    pub fn from_parts(n: u64, mean: f64, m2: f64) -> Self {
        if n == 0 {
            Estimate::new()
        } else {
            Estimate { n, mean, m2: m2.max(0.0) }
        }
    }

    /// An estimate of the given samples.
    pub fn of(samples: &[f64]) -> Self {
        let mut e = Estimate::new();
        e.add_all(samples);
        e
    }

    /// Add one sample.
    #[inline]
    pub fn add(&mut self, x: f64) {
        self.n += 1;
        let delta = x - self.mean;
        self.mean += delta / self.n as f64;
        self.m2 += delta * (x - self.mean);
    }

    /// Add many samples: the slice is summarised in two passes of pairwise summation
    /// (rounding error O(ε log N) rather than O(ε N)), then merged — more accurate and
    /// faster than one Welford step per sample.
    pub fn add_all(&mut self, xs: &[f64]) {
        if xs.is_empty() {
            return;
        }
        let n = xs.len() as f64;
        let mean = pairwise_sum(xs, |x| x) / n;
        let m2 = pairwise_sum(xs, |x| (x - mean) * (x - mean));
        self.merge(&Estimate { n: xs.len() as u64, mean, m2 });
    }

    /// The estimate of yᵢ = scale · xs[i·stride] (i = 0, 1, … while in range) in one pass,
    /// or None when a sum is not finite (some yᵢ is NaN or infinite, or squares overflowed).
    /// About `shift` K, a guess of the mean (the running mean, or any one yᵢ): the sums
    /// S₁ = Σ(yᵢ − K) and S₂ = Σ(yᵢ − K)², pairwise over blocks of eight independent lanes,
    /// give x̄ = K + S₁/n and M2 = S₂ − S₁²/n. With K within a few standard deviations of
    /// the mean, the subtraction costs only a few ulps of M2 (relative error
    /// ~ ε·log n·(1 + (x̄ − K)²/s²)), like the two-pass formula of `add_all` at half the reads.
    pub fn of_scaled(xs: &[f64], stride: usize, scale: f64, shift: f64) -> Option<Estimate> {
        let stride = stride.max(1);
        let n = xs.len().div_ceil(stride);
        if n == 0 {
            return Some(Estimate::new());
        }
        let (s1, s2) = shifted_sums(xs, stride, scale, shift);
        if !(s1.is_finite() && s2.is_finite()) {
            return None;
        }
        let nf = n as f64;
        let mean = shift + s1 / nf;
        let m2 = s2 - s1 * (s1 / nf);
        if !mean.is_finite() {
            return None;
        }
        Some(Estimate::from_parts(n as u64, mean, m2))
    }

    /// Merge another estimate of the same quantity into this one (exact).
    pub fn merge(&mut self, other: &Estimate) {
        if other.n == 0 {
            return;
        }
        if self.n == 0 {
            *self = *other;
            return;
        }
        let n = self.n + other.n;
        let delta = other.mean - self.mean;
        let (na, nb, nf) = (self.n as f64, other.n as f64, n as f64);
        self.mean += delta * nb / nf;
        self.m2 += other.m2 + delta * delta * na * nb / nf;
        self.n = n;
    }

    /// The merge of two estimates.
    pub fn merged(mut self, other: &Estimate) -> Estimate {
        self.merge(other);
        self
    }

    pub fn count(&self) -> u64 {
        self.n
    }
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            self.mean
        }
    }
    /// Σ (x − x̄)².
    pub fn m2(&self) -> f64 {
        self.m2
    }
    /// Unbiased sample variance s² = M2 / (N − 1); NaN for fewer than two samples.
    pub fn variance(&self) -> f64 {
        if self.n < 2 {
            f64::NAN
        } else {
            self.m2 / (self.n - 1) as f64
        }
    }
    /// Sample standard deviation s.
    pub fn std_dev(&self) -> f64 {
        self.variance().sqrt()
    }
    /// Standard error of the mean, s / √N.
    pub fn std_error(&self) -> f64 {
        (self.variance() / self.n as f64).sqrt()
    }
    /// Standard error relative to |mean|.
    pub fn relative_error(&self) -> f64 {
        self.std_error() / self.mean().abs()
    }
    /// Normal-theory confidence interval x̄ ± z_{(1+level)/2} s/√N.
    pub fn ci_normal(&self, level: f64) -> (f64, f64) {
        let z = normal_quantile(0.5 + 0.5 * level);
        let h = z * self.std_error();
        (self.mean() - h, self.mean() + h)
    }
    /// Student-t confidence interval x̄ ± t_{N−1,(1+level)/2} s/√N (exact for normal data).
    pub fn ci_student(&self, level: f64) -> (f64, f64) {
        let t = student_t_quantile(0.5 + 0.5 * level, self.n as f64 - 1.0);
        let h = t * self.std_error();
        (self.mean() - h, self.mean() + h)
    }
    /// The default confidence interval: Student-t (which tends to the normal one as N grows).
    pub fn ci(&self, level: f64) -> (f64, f64) {
        self.ci_student(level)
    }
}

impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (lo, hi) = self.ci(0.95);
        write!(f, "{} ± {} (95% CI [{}, {}], n={})", fmt_sig(self.mean(), 5), fmt_sig(self.std_error(), 2), fmt_sig(lo, 5), fmt_sig(hi, 5), self.n)
    }
}

/// Σ g(xᵢ) by pairwise (cascade) summation.
fn pairwise_sum(xs: &[f64], g: impl Fn(f64) -> f64 + Copy) -> f64 {
    if xs.len() <= 256 {
        xs.iter().map(|&x| g(x)).sum()
    } else {
        let (a, b) = xs.split_at(xs.len() / 2);
        pairwise_sum(a, g) + pairwise_sum(b, g)
    }
}

/// (Σ(yᵢ − K), Σ(yᵢ − K)²) for yᵢ = scale·xs[i·stride]: pairwise over halves down to
/// blocks of 256 values, each summed in eight lanes (so the compiler vectorises it).
fn shifted_sums(xs: &[f64], stride: usize, scale: f64, shift: f64) -> (f64, f64) {
    let n = xs.len().div_ceil(stride);
    if n > 256 {
        let (a, b) = xs.split_at((n / 2) * stride);
        let (a1, a2) = shifted_sums(a, stride, scale, shift);
        let (b1, b2) = shifted_sums(b, stride, scale, shift);
        return (a1 + b1, a2 + b2);
    }
    let (mut s1, mut s2) = ([0.0f64; 8], [0.0f64; 8]);
    if stride == 1 {
        let mut chunks = xs.chunks_exact(8);
        for c in &mut chunks {
            for j in 0..8 {
                let d = c[j] * scale - shift;
                s1[j] += d;
                s2[j] += d * d;
            }
        }
        for (j, &x) in chunks.remainder().iter().enumerate() {
            let d = x * scale - shift;
            s1[j] += d;
            s2[j] += d * d;
        }
    } else {
        for (i, &x) in xs.iter().step_by(stride).enumerate() {
            let d = x * scale - shift;
            s1[i % 8] += d;
            s2[i % 8] += d * d;
        }
    }
    let lanes = |s: [f64; 8]| ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
    (lanes(s1), lanes(s2))
}

/// A number with `digits` significant digits, in plain or scientific notation as fits.
pub fn fmt_sig(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let exponent = x.abs().log10().floor() as i32;
    if (-4..6).contains(&exponent) {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.prec$e}", prec = digits.saturating_sub(1))
    }
}

/// Running estimate of a K-vector (an RGB radiance, several integrals at once): one count,
/// per-component mean and M2, the same recurrences as [`Estimate`] component-wise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateN<const K: usize> {
    n: u64,
    mean: [f64; K],
    m2: [f64; K],
}

impl<const K: usize> Default for EstimateN<K> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const K: usize> EstimateN<K> {
    pub const fn new() -> Self {
        EstimateN { n: 0, mean: [0.0; K], m2: [0.0; K] }
    }

    #[inline]
    pub fn add(&mut self, x: [f64; K]) {
        self.n += 1;
        let inv = 1.0 / self.n as f64;
        for k in 0..K {
            let delta = x[k] - self.mean[k];
            self.mean[k] += delta * inv;
            self.m2[k] += delta * (x[k] - self.mean[k]);
        }
    }

    pub fn merge(&mut self, other: &Self) {
        if other.n == 0 {
            return;
        }
        if self.n == 0 {
            *self = *other;
            return;
        }
        let n = self.n + other.n;
        let (na, nb, nf) = (self.n as f64, other.n as f64, n as f64);
        for k in 0..K {
            let delta = other.mean[k] - self.mean[k];
            self.mean[k] += delta * nb / nf;
            self.m2[k] += other.m2[k] + delta * delta * na * nb / nf;
        }
        self.n = n;
    }

    pub fn count(&self) -> u64 {
        self.n
    }
    /// The scalar estimate of component `k`.
    pub fn component(&self, k: usize) -> Estimate {
        Estimate::from_parts(self.n, self.mean[k], self.m2[k])
    }
    pub fn mean(&self) -> [f64; K] {
        std::array::from_fn(|k| self.component(k).mean())
    }
    pub fn variance(&self) -> [f64; K] {
        std::array::from_fn(|k| self.component(k).variance())
    }
    pub fn std_error(&self) -> [f64; K] {
        std::array::from_fn(|k| self.component(k).std_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;

    #[test]
    fn average_die_of_the_lecture() {
        // The lecture's die with faces 2,3,3,4,4,5: E = 3.5, Var = 11/12 (population).
        let faces = [2.0, 3.0, 3.0, 4.0, 4.0, 5.0];
        let e = Estimate::of(&faces);
        assert_eq!(e.mean(), 3.5);
        assert!((e.m2() / 6.0 - 11.0 / 12.0).abs() < 1e-15);
        assert!((e.variance() - 11.0 / 10.0).abs() < 1e-15);
    }

    #[test]
    fn one_pass_shifted_sums_match_two_pass() {
        let mut rng = Pcg32::new(5, 1);
        // Offset data (mean 1e6, spread 1): the shift keeps M2 accurate to ~1e-12 relative,
        // whether it is the first value or far off by a few standard deviations.
        let xs: Vec<f64> = (0..30_011).map(|_| 1e6 + rng.next_f64()).collect();
        let exact = Estimate::of(&xs);
        for shift in [xs[0], 1e6 + 0.5, 1e6 - 3.0] {
            let e = Estimate::of_scaled(&xs, 1, 1.0, shift).unwrap();
            assert_eq!(e.count(), exact.count());
            assert!((e.mean() - exact.mean()).abs() <= 4.0 * f64::EPSILON * exact.mean(), "{shift}");
            assert!((e.m2() / exact.m2() - 1.0).abs() < 1e-9, "{shift}: {} vs {}", e.m2(), exact.m2());
        }
        // Strided (component 1 of 3 per row) and scaled: the same as copying them out first.
        let rows: Vec<f64> = (0..3 * 1001).map(|_| rng.next_f64()).collect();
        let col: Vec<f64> = rows.iter().skip(1).step_by(3).map(|v| v * 2.5).collect();
        let e = Estimate::of_scaled(&rows[1..], 3, 2.5, col[0]).unwrap();
        let exact = Estimate::of(&col);
        assert_eq!(e.count(), 1001);
        assert!((e.mean() - exact.mean()).abs() < 1e-14);
        assert!((e.m2() / exact.m2() - 1.0).abs() < 1e-13);
        // Any NaN or infinity (or overflowing squares) is reported, never summed away.
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300] {
            let mut ys = xs.clone();
            ys[777] = bad;
            assert!(Estimate::of_scaled(&ys, 1, 1.0, ys[0]).is_none(), "{bad}");
        }
        assert_eq!(Estimate::of_scaled(&[], 1, 1.0, 0.0), Some(Estimate::new()));
    }

    #[test]
    fn welford_matches_two_pass_and_merge_is_exact() {
        let mut rng = Pcg32::new(3, 0);
        let xs: Vec<f64> = (0..10_001).map(|_| 1e6 + rng.next_f64()).collect();
        let mut w = Estimate::new();
        xs.iter().for_each(|&x| w.add(x));
        let two_pass = Estimate::of(&xs);
        assert!((w.mean() - two_pass.mean()).abs() < 1e-8); // 1e-14 relative at 1e6
        assert!((w.variance() - two_pass.variance()).abs() / two_pass.variance() < 1e-8);
        let (a, b) = xs.split_at(3_333);
        let merged = Estimate::of(a).merged(&Estimate::of(b));
        assert_eq!(merged.count(), 10_001);
        assert!((merged.mean() - two_pass.mean()).abs() < 1e-8); // 1e-14 relative at 1e6
        assert!((merged.variance() - two_pass.variance()).abs() / two_pass.variance() < 1e-9);
        // empty merges are identities
        assert_eq!(Estimate::new().merged(&two_pass), two_pass);
        assert_eq!(two_pass.merged(&Estimate::new()), two_pass);
    }

    #[test]
    fn confidence_intervals() {
        let e = Estimate::of(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        // s = sqrt(2.5), se = sqrt(0.5); t_{4,0.975} = 2.776445
        let (lo, hi) = e.ci_student(0.95);
        assert!((hi - 3.0 - 2.776445105197799 * 0.5f64.sqrt()).abs() < 1e-6);
        assert!((3.0 - lo - (hi - 3.0)).abs() < 1e-12);
        let (lo, hi) = e.ci_normal(0.95);
        assert!((hi - lo - 2.0 * 1.959963984540054 * 0.5f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn std_error_follows_sigma_over_sqrt_n() {
        // Spread of 400 independent means of N uniforms vs the reported error sqrt(1/12/N).
        let n = 1000;
        let mut means = Estimate::new();
        let mut reported = Estimate::new();
        for r in 0..400 {
            let mut rng = Pcg32::for_sample(9, r, 0);
            let xs: Vec<f64> = (0..n).map(|_| rng.next_f64()).collect();
            let e = Estimate::of(&xs);
            means.add(e.mean());
            reported.add(e.std_error());
        }
        let ratio = means.std_dev() / reported.mean();
        assert!((ratio - 1.0).abs() < 0.1, "ratio {ratio}");
        assert!((reported.mean() - (1.0 / 12.0 / n as f64).sqrt()).abs() < 1e-4);
    }

    #[test]
    fn vector_estimate_matches_scalar() {
        let mut v = EstimateN::<3>::new();
        let mut s = Estimate::new();
        for i in 0..100 {
            let x = i as f64 * 0.37;
            v.add([x, 2.0 * x, -x]);
            s.add(x);
        }
        let c = v.component(1);
        assert!((c.mean() - 2.0 * s.mean()).abs() < 1e-12);
        assert!((c.variance() - 4.0 * s.variance()).abs() < 1e-9);
        let mut w = EstimateN::<3>::new();
        w.merge(&v);
        assert_eq!(w, v);
    }

    #[test]
    fn display_is_readable() {
        let e = Estimate::of(&[0.9, 1.0, 1.1]);
        let s = e.to_string();
        assert!(s.starts_with("1.0000 ± 0.058 (95% CI ["), "{s}");
        assert!(s.ends_with("n=3)"), "{s}");
    }
}
