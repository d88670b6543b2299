//! The ratio estimator R = Σ wᵢxᵢ / Σ wᵢ of K channels, with its standard error by the
//! delta method: for i.i.d. pairs (wᵢ, xᵢ), R → E[wx]/E[w] and
//!   Var R ≈ Σ wᵢ²(xᵢ − R)² / (Σ wᵢ)² · n/(n − 1),   n = (Σ wᵢ)² / Σ wᵢ² (effective count),
//! which for equal weights is s²/n exactly (the plain mean's). It is the estimator of a
//! splatted pixel (Σ filter weight · L / Σ filter weight) and of self-normalised importance
//! sampling; its bias is O(1/n), below its O(1/√n) error.
//!
//! Sums are kept about a shift K (the first value added): S₁ = Σw(x − K), S₂ = Σw²(x − K),
//! S₃ = Σw²(x − K)², so R = K + D with D = S₁/W and Σw²(x − R)² = S₃ − 2D·S₂ + D²·W₂: no
//! cancellation between large sums, and a constant x has exactly zero variance. Two sums
//! merge exactly as if one had seen both samples (up to rounding).

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RatioEstimate<const K: usize> {
    w: f64,
    w2: f64,
    shift: [f64; K],
    s1: [f64; K],
    s2: [f64; K],
    s3: [f64; K],
}

impl<const K: usize> Default for RatioEstimate<K> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const K: usize> RatioEstimate<K> {
    pub const fn new() -> Self {
        RatioEstimate { w: 0.0, w2: 0.0, shift: [0.0; K], s1: [0.0; K], s2: [0.0; K], s3: [0.0; K] }
    }

    /// Add the value x with weight w > 0 (w ≤ 0 or non-finite is ignored).
    #[inline]
    pub fn add(&mut self, w: f64, x: [f64; K]) {
        // 0 < w < ∞ (false for NaN).
        if !((w > 0.0) & (w < f64::INFINITY)) {
            return;
        }
        if self.w == 0.0 {
            self.shift = x;
        }
        let w2 = w * w;
        self.w += w;
        self.w2 += w2;
        // Channel by channel in separate loops, which the compiler turns into vector
        // operations (one loop with three sums did not vectorise).
        let d: [f64; K] = std::array::from_fn(|c| x[c] - self.shift[c]);
        let t: [f64; K] = std::array::from_fn(|c| w2 * d[c]);
        for c in 0..K {
            self.s1[c] += w * d[c];
        }
        for c in 0..K {
            self.s2[c] += t[c];
        }
        for c in 0..K {
            self.s3[c] += t[c] * d[c];
        }
    }

    /// Fold in another estimate's samples.
    pub fn merge(&mut self, other: &Self) {
        if other.w == 0.0 {
            return;
        }
        if self.w == 0.0 {
            *self = *other;
            return;
        }
        for c in 0..K {
            // other's sums about self's shift: x − K = (x − K') + δ with δ = K' − K
            let delta = other.shift[c] - self.shift[c];
            self.s1[c] += other.s1[c] + other.w * delta;
            self.s3[c] += other.s3[c] + delta * (2.0 * other.s2[c] + delta * other.w2);
            self.s2[c] += other.s2[c] + other.w2 * delta;
        }
        self.w += other.w;
        self.w2 += other.w2;
    }

    /// Σ wᵢ.
    pub fn weight_sum(&self) -> f64 {
        self.w
    }

    /// (Σ wᵢ)² / Σ wᵢ² (0 when empty).
    pub fn effective_count(&self) -> f64 {
        if self.w2 > 0.0 {
            self.w * self.w / self.w2
        } else {
            0.0
        }
    }

    /// Σ wᵢ².
    pub fn weight_square_sum(&self) -> f64 {
        self.w2
    }

    /// Σ wᵢxᵢ per channel (K·W + S₁).
    pub fn weighted_sum(&self) -> [f64; K] {
        std::array::from_fn(|c| self.shift[c] * self.w + self.s1[c])
    }

    /// The second moments about R per channel: (Σ wᵢ²(xᵢ − R), Σ wᵢ²(xᵢ − R)²) =
    /// (S₂ − D·W₂, S₃ − 2D·S₂ + D²·W₂), D = S₁/W (zeros when empty).
    pub fn centred_second_moments(&self) -> ([f64; K], [f64; K]) {
        if !(self.w > 0.0) {
            return ([0.0; K], [0.0; K]);
        }
        let d: [f64; K] = std::array::from_fn(|c| self.s1[c] / self.w);
        let linear = std::array::from_fn(|c| self.s2[c] - d[c] * self.w2);
        let square = std::array::from_fn(|c| (self.s3[c] - 2.0 * d[c] * self.s2[c] + d[c] * d[c] * self.w2).max(0.0));
        (linear, square)
    }

    /// R per channel (0 when empty).
    pub fn mean(&self) -> [f64; K] {
        std::array::from_fn(|c| if self.w > 0.0 { self.shift[c] + self.s1[c] / self.w } else { 0.0 })
    }

    /// The delta-method variance of R per channel; NaN while the effective count is ≤ 1.
    pub fn variance_of_mean(&self) -> [f64; K] {
        let n = self.effective_count();
        if !(n > 1.0 + 1e-9) {
            return [f64::NAN; K];
        }
        let correction = n / (n - 1.0) / (self.w * self.w);
        std::array::from_fn(|c| {
            let d = self.s1[c] / self.w;
            (self.s3[c] - 2.0 * d * self.s2[c] + d * d * self.w2).max(0.0) * correction
        })
    }

    pub fn std_error(&self) -> [f64; K] {
        self.variance_of_mean().map(f64::sqrt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::estimate::EstimateN;
    use crate::mc::rng::Pcg32;

    #[test]
    fn mc_ratio_equal_weights_is_the_plain_mean() {
        let mut rng = Pcg32::new(5, 1);
        let (mut r, mut e) = (RatioEstimate::<2>::new(), EstimateN::<2>::new());
        for _ in 0..1000 {
            let x = [1e3 + rng.next_f64(), -(rng.next_f64().powi(3))];
            r.add(1.0, x);
            e.add(x);
        }
        let (m, s, em, es) = (r.mean(), r.std_error(), e.mean(), e.std_error());
        for c in 0..2 {
            assert!((m[c] - em[c]).abs() <= 1e-12 * em[c].abs(), "{m:?} vs {em:?}");
            assert!((s[c] - es[c]).abs() <= 1e-9 * es[c], "{s:?} vs {es:?}");
        }
        let mut constant = RatioEstimate::<1>::new();
        for k in 0..50 {
            constant.add(0.1 + k as f64, [0.3]);
        }
        assert_eq!(constant.mean(), [0.3]);
        assert_eq!(constant.std_error(), [0.0]);
        let mut one = RatioEstimate::<1>::new();
        assert_eq!(one.mean(), [0.0]);
        one.add(2.0, [1.0]);
        assert!(one.std_error()[0].is_nan(), "one sample: unknown error");
        one.add(0.0, [5.0]);
        one.add(f64::NAN, [5.0]);
        assert_eq!(one.mean(), [1.0]);
    }

    #[test]
    fn mc_ratio_merge_equals_one_pass() {
        let mut rng = Pcg32::new(6, 2);
        let samples: Vec<(f64, [f64; 1])> = (0..999).map(|_| (rng.next_f64() + 0.01, [10.0 + rng.next_f64().ln()])).collect();
        let mut all = RatioEstimate::<1>::new();
        samples.iter().for_each(|(w, x)| all.add(*w, *x));
        let mut parts = [RatioEstimate::<1>::new(); 3];
        for (k, (w, x)) in samples.iter().enumerate() {
            parts[k * 7 % 3].add(*w, *x);
        }
        let mut merged = RatioEstimate::<1>::new();
        parts.iter().for_each(|p| merged.merge(p));
        assert!((merged.mean()[0] - all.mean()[0]).abs() < 1e-13 * all.mean()[0].abs());
        assert!((merged.std_error()[0] - all.std_error()[0]).abs() < 1e-10 * all.std_error()[0]);
        assert!((merged.effective_count() - all.effective_count()).abs() < 1e-9 * all.effective_count());
    }

    /// Weights w(u) = 1 + 3u (filter-like) on u uniform, values x = eᵘ: R → ∫(1 + 3u)eᵘ du /
    /// ∫(1 + 3u) du = (e + 2)/(5/2). Over 4000 repetitions of n = 24 samples the z-scores
    /// (R − exact)/se must have mean ≈ 0 and the 95% interval must cover ≈ 95%.
    #[test]
    fn mc_ratio_error_bars_cover() {
        // ∫₀¹ (1 + 3u) eᵘ du = (e − 1) + 3·1 = e + 2; ∫₀¹ (1 + 3u) du = 5/2.
        let exact = (std::f64::consts::E + 2.0) / 2.5;
        let (reps, n) = (4000, 24);
        let mut rng = Pcg32::new(7, 3);
        let (mut covered, mut zsum) = (0u32, 0.0);
        for _ in 0..reps {
            let mut r = RatioEstimate::<1>::new();
            for _ in 0..n {
                let u = rng.next_f64();
                r.add(1.0 + 3.0 * u, [u.exp()]);
            }
            let z = (r.mean()[0] - exact) / r.std_error()[0];
            zsum += z;
            covered += u32::from(z.abs() < 1.96);
        }
        let coverage = covered as f64 / reps as f64;
        // binomial standard error of the coverage ≈ 0.0034: allow 4 of them, and the O(1/n)
        // small-sample effects of a delta-method interval at n = 24
        assert!((coverage - 0.95).abs() < 0.02, "coverage {coverage}");
        let zmean = zsum / reps as f64;
        assert!(zmean.abs() < 4.0 / (reps as f64).sqrt() + 0.05, "mean z {zmean}");
    }
}
