//! A pixel of the film's store in 64 bytes: the ratio estimator R = Σ wᵢLᵢ / Σ wᵢ of film.rs
//! with its delta-method standard error (mc/ratio.rs), kept as
//! * first moments (f64, always, 32 B): S_c = Σ wᵢL_c,i (c = R, G, B) and W = Σ wᵢ; plain
//!   sums, so films rendered apart merge by adding them;
//! * second moments (f32, only when error bars are asked, 32 B): W₂ = Σ wᵢ² and, about the
//!   pixel's own mean R, B_c = Σ wᵢ²(L_c,i − R_c) (c = R, G, B) and Q_c = Σ wᵢ²(L_c,i − R_c)²
//!   (c = R, G, B, Y).
//!
//! Var R_c ≈ Q_c / W² · n/(n − 1), n = W²/W₂ (mc/ratio.rs). Luminance Y = ℓ·L is linear, so
//! R_Y = ℓ·R and B_Y = ℓ·B follow from the RGB ones; Q_Y holds the channels' covariances
//! (ℓᵀ C ℓ) and is kept.
//!
//! A tile accumulates its samples in f64 (a RatioEstimate per window pixel, centred on its
//! first value) and then folds every window pixel into the store. With the part's
//! (W', W₂', R', B', Q') the union has R = (S + S')/(W + W') and, with δ = R_old − R and
//! δ' = R' − R (Σ w²(L − R)² = Σ w²(L − R_old)² + 2δ Σ w²(L − R_old) + δ² Σ w²),
//!   Q ← Q + 2δB + δ²W₂ + Q' + 2δ'B' + δ'²W₂',   B ← B + δW₂ + B' + δ'W₂',   W₂ ← W₂ + W₂'.
//! Every term is of the size of the spread, never of the mean, so storing them in f32 costs
//! a relative 6·10⁻⁸ a fold (a random walk over the folds), where E[L²] − E[L]² in f32 would
//! lose everything to cancellation once the mean is 10⁴ times the spread. The arithmetic is
//! f64; only the stored values are f32.

use crate::mc::ratio::RatioEstimate;

/// Luminance weights of linear sRGB (Rec. 709 Y).
pub const LUMINANCE: [f64; 3] = [0.212671, 0.715160, 0.072169];

/// A pixel's f64 sums while its tile renders (R, G, B, Y), before they are folded here.
pub type PixelSums = RatioEstimate<4>;

/// Σ wL (R, G, B) and Σ w of one pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FirstMoments {
    pub weighted: [f64; 3],
    pub weight: f64,
}

/// W₂ = Σ w², B = Σ w²(L − R) (R, G, B) and Q = Σ w²(L − R)² (R, G, B, Y) of one pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SecondMoments {
    weight_square: f32,
    linear: [f32; 3],
    square: [f32; 4],
}

#[inline]
fn luminance(c: [f64; 3]) -> f64 {
    LUMINANCE[0] * c[0] + LUMINANCE[1] * c[1] + LUMINANCE[2] * c[2]
}

impl FirstMoments {
    /// R, G, B, Y (0 when empty).
    #[inline]
    pub fn mean(&self) -> [f64; 4] {
        if !(self.weight > 0.0) {
            return [0.0; 4];
        }
        let rgb = self.weighted.map(|s| s / self.weight);
        [rgb[0], rgb[1], rgb[2], luminance(rgb)]
    }
}

impl SecondMoments {
    /// The second moments of a plain mean of `n` samples of weight 1 about its own mean,
    /// Q = Σ (L − R)² (R, G, B, Y): W₂ = n, B = 0 (the particle tracer's pixels, ptracer.rs).
    pub fn of_plain_mean(n: f64, square: [f64; 4]) -> SecondMoments {
        SecondMoments { weight_square: n as f32, linear: [0.0; 3], square: square.map(|q| q as f32) }
    }

    /// The delta-method variance of R, G, B, Y; NaN while the effective count is ≤ 1.
    pub fn variance_of_mean(&self, first: &FirstMoments) -> [f64; 4] {
        let (w, w2) = (first.weight, self.weight_square as f64);
        let n = if w2 > 0.0 { w * w / w2 } else { 0.0 };
        if !(n > 1.0 + 1e-9) {
            return [f64::NAN; 4];
        }
        let correction = n / (n - 1.0) / (w * w);
        self.square.map(|q| (q as f64).max(0.0) * correction)
    }
}

/// What a fold adds to a pixel: a part's W, Σ wL (R, G, B), mean (R, G, B, Y), W₂ and its
/// second moments about its own mean (B: R, G, B; Q: R, G, B, Y).
struct Part {
    weight: f64,
    weighted: [f64; 3],
    mean: [f64; 4],
    weight_square: f64,
    /// B of R, G, B and Y.
    linear: [f64; 4],
    square: [f64; 4],
}

/// Fold a tile's f64 sums of one pixel into the pixel's store (module header); `second`
/// None: first moments only.
#[inline]
pub fn fold(first: &mut FirstMoments, second: Option<&mut SecondMoments>, part: &RatioEstimate<4>) {
    let weight = part.weight_sum();
    if !(weight > 0.0) {
        return;
    }
    let w = part.weighted_sum();
    let needs_second = second.is_some();
    let (linear, square) = if needs_second { part.centred_second_moments() } else { ([0.0; 4], [0.0; 4]) };
    let part = Part {
        weight,
        weighted: [w[0], w[1], w[2]],
        mean: if needs_second { part.mean() } else { [0.0; 4] },
        weight_square: part.weight_square_sum(),
        linear,
        square,
    };
    fold_part(first, second, &part);
}

/// Fold another store's pixel (a film rendered apart: a merge, film_state.rs) into this one,
/// by the same rule; `second` and `part_second` are both given or both None.
pub fn fold_stored(first: &mut FirstMoments, second: Option<&mut SecondMoments>, part_first: &FirstMoments, part_second: Option<&SecondMoments>) {
    if !(part_first.weight > 0.0) {
        return;
    }
    let s = part_second.copied().unwrap_or_default();
    let part = Part {
        weight: part_first.weight,
        weighted: part_first.weighted,
        mean: part_first.mean(),
        weight_square: s.weight_square as f64,
        linear: {
            let b = s.linear.map(|b| b as f64);
            [b[0], b[1], b[2], luminance(b)]
        },
        square: s.square.map(|q| q as f64),
    };
    fold_part(first, second.filter(|_| part_second.is_some()), &part);
}

#[inline]
fn fold_part(first: &mut FirstMoments, second: Option<&mut SecondMoments>, part: &Part) {
    let old = *first;
    for (sum, add) in first.weighted.iter_mut().zip(part.weighted) {
        *sum += add;
    }
    first.weight += part.weight;
    let Some(second) = second else { return };
    let (part_linear, part_square, part_w2) = (part.linear, part.square, part.weight_square);
    if !(old.weight > 0.0) {
        *second = SecondMoments {
            weight_square: part_w2 as f32,
            linear: [part_linear[0] as f32, part_linear[1] as f32, part_linear[2] as f32],
            square: part_square.map(|q| q as f32),
        };
        return;
    }
    let (old_mean, new_mean, part_mean) = (old.mean(), first.mean(), part.mean);
    let old_w2 = second.weight_square as f64;
    let old_linear: [f64; 3] = second.linear.map(|b| b as f64);
    let old_linear_y = luminance(old_linear);
    let mut delta_old = [0.0; 4];
    let mut delta_part = [0.0; 4];
    for c in 0..3 {
        delta_old[c] = old_mean[c] - new_mean[c];
        delta_part[c] = part_mean[c] - new_mean[c];
    }
    delta_old[3] = luminance([delta_old[0], delta_old[1], delta_old[2]]);
    delta_part[3] = luminance([delta_part[0], delta_part[1], delta_part[2]]);
    let linear_of = |c: usize| if c < 3 { old_linear[c] } else { old_linear_y };
    for c in 0..4 {
        let (d, dp) = (delta_old[c], delta_part[c]);
        let q = second.square[c] as f64 + d * (2.0 * linear_of(c) + d * old_w2) + part_square[c] + dp * (2.0 * part_linear[c] + dp * part_w2);
        second.square[c] = q.max(0.0) as f32;
    }
    for c in 0..3 {
        let b = old_linear[c] + delta_old[c] * old_w2 + part_linear[c] + delta_part[c] * part_w2;
        second.linear[c] = b as f32;
    }
    second.weight_square = (old_w2 + part_w2) as f32;
}

impl SecondMoments {
    /// The stored values as bits: W₂, B (R, G, B), Q (R, G, B, Y) (film_state.rs).
    pub fn to_bits(&self) -> [u32; 8] {
        let [b0, b1, b2] = self.linear.map(f32::to_bits);
        let [q0, q1, q2, q3] = self.square.map(f32::to_bits);
        [self.weight_square.to_bits(), b0, b1, b2, q0, q1, q2, q3]
    }

    pub fn from_bits(b: [u32; 8]) -> SecondMoments {
        let f = f32::from_bits;
        SecondMoments { weight_square: f(b[0]), linear: [f(b[1]), f(b[2]), f(b[3])], square: [f(b[4]), f(b[5]), f(b[6]), f(b[7])] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;

    #[test]
    fn film_pixel_state_is_at_most_64_bytes() {
        assert_eq!(std::mem::size_of::<FirstMoments>(), 32);
        assert_eq!(std::mem::size_of::<SecondMoments>(), 32);
        assert!(std::mem::size_of::<FirstMoments>() + std::mem::size_of::<SecondMoments>() <= 64);
    }

    /// The catastrophic-cancellation case: a large mean (10⁴) and a small spread (10⁻²·…),
    /// 4096 samples with filter-like weights, folded into the f32 store after every sample
    /// (the worst case: one flush a sample) and in tiles of 16: the standard errors agree
    /// with one f64 RatioEstimate over all samples to 10⁻⁴ (relative), the means to 10⁻¹².
    /// The raw second moments in f32 (E[x²] − E[x]²) would be off by far more than 100 %.
    #[test]
    fn film_f32_second_moments_match_f64_standard_errors() {
        for (mean, spread) in [(1e4, 1e-2), (3.0, 1.0), (1e-3, 1e-4)] {
            for batch in [1usize, 16, 4096] {
                let mut rng = Pcg32::new(17, 3);
                let mut exact = RatioEstimate::<4>::new();
                let (mut first, mut second) = (FirstMoments::default(), SecondMoments::default());
                let mut part = RatioEstimate::<4>::new();
                let mut raw = [0.0f32; 3]; // Σ w²x², Σ w·wx, … in f32 as a naive store would
                for k in 0..4096 {
                    let w = 0.05 + rng.next_f64();
                    let rgb = [mean + spread * rng.next_f64(), mean * 0.5 + spread * (rng.next_f64() - 0.5), mean * 2.0 - spread * rng.next_f64().powi(3)];
                    let v = [rgb[0], rgb[1], rgb[2], luminance(rgb)];
                    exact.add(w, v);
                    part.add(w, v);
                    raw[0] += (w * w * v[0] * v[0]) as f32;
                    raw[1] += (w * w * v[0]) as f32;
                    raw[2] += (w * w) as f32;
                    if (k + 1) % batch == 0 {
                        fold(&mut first, Some(&mut second), &part);
                        part = RatioEstimate::new();
                    }
                }
                let (m, se) = (first.mean(), second.variance_of_mean(&first).map(f64::sqrt));
                let (em, ese) = (exact.mean(), exact.std_error());
                for c in 0..4 {
                    assert!((m[c] - em[c]).abs() <= 1e-12 * em[c].abs(), "mean {mean} batch {batch} channel {c}: {} vs {}", m[c], em[c]);
                    let rel = (se[c] - ese[c]).abs() / ese[c];
                    assert!(rel < 1e-4, "mean {mean} spread {spread} batch {batch} channel {c}: stderr {} vs f64 {} (relative {rel:.2e})", se[c], ese[c]);
                }
                if mean == 1e4 {
                    // Σw²(x − R)² from raw f32 sums: Σw²x² − 2R Σw²x + R² Σw²
                    let r = em[0] as f32;
                    let naive = raw[0] - 2.0 * r * raw[1] + r * r * raw[2];
                    let (_, exact_square) = exact.centred_second_moments();
                    assert!((naive as f64 - exact_square[0]).abs() > exact_square[0], "the naive f32 store should fail here: {naive} vs {}", exact_square[0]);
                }
            }
        }
    }

    #[test]
    fn film_fold_of_a_constant_has_zero_error_and_empty_parts_change_nothing() {
        let (mut first, mut second) = (FirstMoments::default(), SecondMoments::default());
        for k in 0..10 {
            let mut part = RatioEstimate::<4>::new();
            part.add(0.5 + k as f64, [0.25, 0.5, 2.0, luminance([0.25, 0.5, 2.0])]);
            part.add(1.0, [0.25, 0.5, 2.0, luminance([0.25, 0.5, 2.0])]);
            fold(&mut first, Some(&mut second), &part);
            fold(&mut first, Some(&mut second), &RatioEstimate::new());
        }
        assert_eq!(&first.mean()[..3], &[0.25, 0.5, 2.0]);
        assert_eq!(second.variance_of_mean(&first), [0.0; 4]);
        let mut one = FirstMoments::default();
        let mut single = RatioEstimate::<4>::new();
        single.add(1.0, [1.0; 4]);
        let mut s = SecondMoments::default();
        fold(&mut one, Some(&mut s), &single);
        assert!(s.variance_of_mean(&one)[0].is_nan(), "one sample: unknown error");
    }
}
