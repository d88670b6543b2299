//! A bilinearly interpolated 2-D density on [0,1]² that depends on up to a few parameters,
//! sampled by inverting continuous marginal and conditional CDFs (Mitsuba 3's
//! `Marginal2D<Float, Dim, Continuous = true>`, which its `measured` BSDF uses).
//!
//! Data: a `w × h` grid of non-negative values f_{x,y} at the nodes (i/(w−1), j/(h−1)) for
//! each combination of parameter values, laid out `[N₀]…[N_{D−1}][h][w]` (last fastest).
//! Between nodes f is bilinear; between parameter values the slices are blended
//! multilinearly (weights clipped to [0, 1], a parameter of resolution 1 ignored).
//!
//! Per slice, with `normalize`, the data are divided by ∫∫f (trapezoidal in both axes, the
//! exact integral of the bilinear interpolant), so that the density integrates to 1. Tables:
//!   conditional cdf C_y(x_i) = Σ_{k<i} (f_{k,y} + f_{k+1,y})/(2(w−1)) for every row y,
//!   marginal cdf M(y_j) = Σ_{k<j} (C_k(1) + C_{k+1}(1))/(2(h−1)),
//! accumulated in f64, stored as f32 (Mitsuba's rounding).
//!
//! `sample(u)`: the row j with M(y_j) < u_y ≤ M(y_{j+1}); inside it the marginal density is
//! linear between r₀ = C_j(1) and r₁ = C_{j+1}(1), inverted in closed form (a quadratic; a
//! linear one when the ends are within 10⁻⁴ relative); then the column from the conditional
//! cdf interpolated at that y, and the position in the column likewise. The returned pdf is
//! the interpolant's value at the sample. `invert` maps a point back to u (its inverse);
//! `eval` the interpolated density (or raw value without `normalize`).
//!
//! Without `normalize` nothing is divided (sampling is still proportional: u_y is scaled by
//! the marginal total). `enable_sampling = false` keeps only `eval`.

/// Relative f32 epsilon of Mitsuba's sample clamping (2⁻²⁴).
const EPSILON: f32 = 5.960_464_5e-8;
/// The largest f32 below 1.
const ONE_MINUS_EPSILON: f32 = 0.999_999_94;

/// The warp (see the module comment).
#[derive(Clone, Debug, PartialEq)]
pub struct Marginal2D {
    /// (w, h)
    size: [usize; 2],
    patch_size: [f32; 2],
    inv_patch_size: [f32; 2],
    params: Vec<Vec<f32>>,
    /// Stride of each parameter in slices (0 for a resolution of 1).
    strides: Vec<usize>,
    slices: usize,
    data: Vec<f32>,
    marg_cdf: Vec<f32>,
    cond_cdf: Vec<f32>,
    normalized: bool,
}

#[inline]
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    // Dr.Jit's lerp: fmadd(b, t, fnmadd(a, t, a))
    b * t + (a - a * t)
}

/// First index in [start, end] where `pred` is false (`end` if none): Dr.Jit's binary_search.
#[inline]
fn binary_search(start: usize, end: usize, pred: impl Fn(usize) -> bool) -> usize {
    let (mut lo, mut hi) = (start, end);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if pred(mid) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

impl Marginal2D {
    /// `data` of `slices × size[1] × size[0]` values; `params[d]` the (strictly increasing)
    /// values of parameter d, N_d = their count. Errors say what is wrong.
    pub fn new(data: &[f32], size: [usize; 2], params: Vec<Vec<f32>>, normalize: bool, enable_sampling: bool) -> Result<Marginal2D, String> {
        let [w, h] = size;
        if w < 2 || h < 2 {
            return Err(format!("the resolution must be ≥ 2 in both axes, got {w}×{h}"));
        }
        let mut slices = 1usize;
        let mut strides = vec![0; params.len()];
        for d in (0..params.len()).rev() {
            let p = &params[d];
            if p.is_empty() {
                return Err(format!("parameter {d} has no values"));
            }
            if p.iter().any(|v| !v.is_finite()) || p.windows(2).any(|v| v[0] >= v[1]) {
                return Err(format!("the values of parameter {d} must be finite and strictly increasing"));
            }
            strides[d] = if p.len() > 1 { slices } else { 0 };
            slices = slices.checked_mul(p.len()).ok_or("too many slices")?;
        }
        let n_data = w.checked_mul(h).ok_or("size overflows")?;
        if slices.checked_mul(n_data) != Some(data.len()) {
            return Err(format!("{} values given, {slices} slices of {w}×{h} expected", data.len()));
        }
        if data.iter().any(|v| !v.is_finite()) {
            return Err("a value is not finite".into());
        }
        if enable_sampling && data.iter().any(|&v| v < 0.0) {
            return Err("a density value is negative".into());
        }
        let (n_marg, n_cond) = (h - 1, (w - 1) * h);
        let (scale_x, scale_y) = (0.5 / (w - 1) as f64, 0.5 / (h - 1) as f64);
        let mut out = Vec::with_capacity(data.len());
        let (mut marg_cdf, mut cond_cdf) = (Vec::new(), Vec::new());
        if enable_sampling {
            marg_cdf.reserve(slices * n_marg);
            cond_cdf.reserve(slices * n_cond);
        }
        let mut cond_sum = vec![0.0f64; h];
        for (slice, d) in data.chunks_exact(n_data).enumerate() {
            let mut norm = 1.0f32;
            let (c0, m0) = (cond_cdf.len(), marg_cdf.len());
            if enable_sampling {
                for y in 0..h {
                    let mut accum = 0.0f64;
                    for x in 0..w - 1 {
                        let i = y * w + x;
                        accum += scale_x * (d[i] as f64 + d[i + 1] as f64);
                        cond_cdf.push(accum as f32);
                    }
                    cond_sum[y] = accum;
                }
                let mut accum = 0.0f64;
                for y in 0..h - 1 {
                    accum += scale_y * (cond_sum[y] + cond_sum[y + 1]);
                    marg_cdf.push(accum as f32);
                }
                if normalize {
                    if !(accum > 0.0) {
                        return Err(format!("slice {slice} integrates to 0"));
                    }
                    norm = (1.0 / accum) as f32;
                }
            } else if normalize {
                let mut sum = 0.0f64;
                for y in 0..h - 1 {
                    for x in 0..w - 1 {
                        let i = y * w + x;
                        sum += d[i] as f64 + d[i + 1] as f64 + d[i + w] as f64 + d[i + w + 1] as f64;
                    }
                }
                if !(sum > 0.0) {
                    return Err(format!("slice {slice} integrates to 0"));
                }
                norm = (1.0 / (scale_x * scale_y * sum)) as f32;
            }
            cond_cdf[c0..].iter_mut().for_each(|v| *v *= norm);
            marg_cdf[m0..].iter_mut().for_each(|v| *v *= norm);
            out.extend(d.iter().map(|v| v * norm));
        }
        let n_patches = [(w - 1) as f32, (h - 1) as f32];
        Ok(Marginal2D {
            size,
            patch_size: [1.0 / n_patches[0], 1.0 / n_patches[1]],
            inv_patch_size: n_patches,
            params,
            strides,
            slices,
            data: out,
            marg_cdf,
            cond_cdf,
            normalized: normalize,
        })
    }

    /// Number of slices (product of the parameters' resolutions).
    pub fn slices(&self) -> usize {
        self.slices
    }

    /// Whether `sample` and `invert` are available (built with `enable_sampling`).
    pub fn can_sample(&self) -> bool {
        !self.marg_cdf.is_empty()
    }

    /// (slice offset, per-parameter (w₀, w₁)) for the parameter values `param`.
    fn interpolate_weights(&self, param: &[f32]) -> (usize, [[f32; 2]; 4]) {
        debug_assert!(param.len() >= self.params.len() && self.params.len() <= 4);
        let mut weights = [[1.0, 0.0]; 4];
        let mut offset = 0;
        for (dim, values) in self.params.iter().enumerate() {
            let n = values.len();
            if n == 1 {
                continue;
            }
            let x = param[dim];
            // Mitsuba's find_interval: binary_search(1, n − 1, v[i] < x) − 1, in [0, n − 2]
            let idx = binary_search(1, n - 1, |i| values[i] < x) - 1;
            let (p0, p1) = (values[idx], values[idx + 1]);
            let w1 = ((x - p0) / (p1 - p0)).clamp(0.0, 1.0);
            let w1 = if w1.is_nan() { 0.0 } else { w1 };
            weights[dim] = [1.0 - w1, w1];
            offset += self.strides[dim] * idx;
        }
        (offset, weights)
    }

    /// The parameters' multilinear blend of `table[i0 + offset + stride·size·corner]`.
    #[inline]
    fn lookup(&self, table: &[f32], offset: usize, i0: usize, size: usize, w: &[[f32; 2]; 4], dim: usize) -> f32 {
        if dim == 0 {
            return table[i0 + offset];
        }
        let i1 = i0 + self.strides[dim - 1] * size;
        let [w0, w1] = w[dim - 1];
        let v0 = self.lookup(table, offset, i0, size, w, dim - 1);
        let v1 = if w1 == 0.0 && self.strides[dim - 1] == 0 { v0 } else { self.lookup(table, offset, i1, size, w, dim - 1) };
        v0 * w0 + v1 * w1
    }

    #[inline]
    fn look(&self, table: &[f32], offset: usize, i0: usize, size: usize, w: &[[f32; 2]; 4]) -> f32 {
        self.lookup(table, offset, i0, size, w, self.params.len())
    }

    /// The interpolated density (values as given without `normalize`) at `pos` ∈ [0,1]²
    /// for the parameter values `param`.
    pub fn eval(&self, pos: [f32; 2], param: &[f32]) -> f32 {
        let (slice, w) = self.interpolate_weights(param);
        let [sw, sh] = self.size;
        let mut p = [0.0f32; 2];
        let mut o = [0usize; 2];
        for k in 0..2 {
            let v = pos[k].clamp(0.0, 1.0) * self.inv_patch_size[k];
            let v = if v.is_nan() { 0.0 } else { v };
            o[k] = (v as usize).min(self.size[k] - 2);
            p[k] = v - o[k] as f32;
        }
        let size = sw * sh;
        let index = o[0] + o[1] * sw + slice * size;
        let v00 = self.look(&self.data, 0, index, size, &w);
        let v10 = self.look(&self.data, 1, index, size, &w);
        let v01 = self.look(&self.data, sw, index, size, &w);
        let v11 = self.look(&self.data, sw + 1, index, size, &w);
        lerp(lerp(v00, v10, p[0]), lerp(v01, v11, p[0]), p[1])
    }

    /// Mitsuba's `sample_segment`: inverts the cdf of a density linear from v0 to v1 over a
    /// segment of width 1/inv_width.
    #[inline]
    fn sample_segment(sample: f32, inv_width: f32, v0: f32, v1: f32) -> f32 {
        let non_const = (v0 - v1).abs() > 1e-4 * (v0 + v1);
        let divisor = if non_const { v0 - v1 } else { v0 + v1 };
        let mut s = sample * (2.0 * inv_width);
        if non_const {
            s = v0 - (v0 * v0 + s * (v1 - v0)).max(0.0).sqrt();
        }
        if divisor != 0.0 {
            s /= divisor;
        }
        s
    }

    #[inline]
    fn invert_segment(sample: f32, width: f32, v0: f32, v1: f32) -> f32 {
        sample * lerp(v0, v1, 0.5 * sample) * width
    }

    /// A point of [0,1]² distributed as the density for `param`, with its density.
    /// Panics if built without `enable_sampling`.
    pub fn sample(&self, u: [f32; 2], param: &[f32]) -> ([f32; 2], f32) {
        assert!(self.can_sample(), "Marginal2D::sample: built without sampling");
        let [sw, sh] = self.size;
        let (n_cond, n_marg, n_data) = (sh * (sw - 1), sh - 1, sw * sh);
        let (slice, w) = self.interpolate_weights(param);
        let clip = |v: f32| if v.is_nan() { EPSILON } else { v.clamp(EPSILON, ONE_MINUS_EPSILON) };
        let (mut sx, mut sy) = (clip(u[0]), clip(u[1]));
        let offset_marg = slice * n_marg;
        let fetch_marginal = |idx: usize| self.look(&self.marg_cdf, 0, offset_marg + idx, n_marg, &w);
        if !self.normalized {
            sy *= fetch_marginal(n_marg - 1);
        }
        let row = binary_search(0, n_marg - 1, |idx| fetch_marginal(idx) < sy);
        if row > 0 {
            sy -= fetch_marginal(row - 1);
        }
        let offset_cond = slice * n_cond + row * (sw - 1);
        let r0 = self.look(&self.cond_cdf, sw - 2, offset_cond, n_cond, &w);
        let r1 = self.look(&self.cond_cdf, 2 * (sw - 1) - 1, offset_cond, n_cond, &w);
        sy = Self::sample_segment(sy, self.inv_patch_size[1], r0, r1);
        sx *= lerp(r0, r1, sy);
        let fetch_conditional = |idx: usize| {
            let v0 = self.look(&self.cond_cdf, 0, offset_cond + idx, n_cond, &w);
            let v1 = self.look(&self.cond_cdf, sw - 1, offset_cond + idx, n_cond, &w);
            lerp(v0, v1, sy)
        };
        let col = binary_search(0, sw - 1, |idx| fetch_conditional(idx) < sx).min(sw - 2);
        if col > 0 {
            sx -= fetch_conditional(col - 1);
        }
        let offset_data = slice * n_data + row * sw + col;
        let v00 = self.look(&self.data, 0, offset_data, n_data, &w);
        let v10 = self.look(&self.data, 1, offset_data, n_data, &w);
        let v01 = self.look(&self.data, sw, offset_data, n_data, &w);
        let v11 = self.look(&self.data, sw + 1, offset_data, n_data, &w);
        let c0 = lerp(v00, v01, sy);
        let c1 = lerp(v10, v11, sy);
        sx = Self::sample_segment(sx, self.inv_patch_size[0], c0, c1);
        ([(col as f32 + sx) * self.patch_size[0], (row as f32 + sy) * self.patch_size[1]], lerp(c0, c1, sx))
    }

    /// The inverse of `sample`: the u that maps to `pos`, with the density at `pos`.
    /// Panics if built without `enable_sampling`.
    pub fn invert(&self, pos: [f32; 2], param: &[f32]) -> ([f32; 2], f32) {
        assert!(self.can_sample(), "Marginal2D::invert: built without sampling");
        let [sw, sh] = self.size;
        let (n_cond, n_marg, n_data) = (sh * (sw - 1), sh - 1, sw * sh);
        let (slice, w) = self.interpolate_weights(param);
        let mut s = [0.0f32; 2];
        let mut p = [0usize; 2];
        for k in 0..2 {
            let v = pos[k].clamp(0.0, 1.0) * self.inv_patch_size[k];
            let v = if v.is_nan() { 0.0 } else { v };
            p[k] = (v as usize).min(self.size[k] - 2);
            s[k] = v - p[k] as f32;
        }
        let offset_data = slice * n_data + p[1] * sw + p[0];
        let v00 = self.look(&self.data, 0, offset_data, n_data, &w);
        let v10 = self.look(&self.data, 1, offset_data, n_data, &w);
        let v01 = self.look(&self.data, sw, offset_data, n_data, &w);
        let v11 = self.look(&self.data, sw + 1, offset_data, n_data, &w);
        let c0 = lerp(v00, v01, s[1]);
        let c1 = lerp(v10, v11, s[1]);
        let pdf = lerp(c0, c1, s[0]);
        s[0] = Self::invert_segment(s[0], self.patch_size[0], c0, c1);
        let offset_cond = slice * n_cond + p[1] * (sw - 1);
        if p[0] > 0 {
            let idx = offset_cond + p[0] - 1;
            let v0 = self.look(&self.cond_cdf, 0, idx, n_cond, &w);
            let v1 = self.look(&self.cond_cdf, sw - 1, idx, n_cond, &w);
            s[0] += lerp(v0, v1, s[1]);
        }
        let r0 = self.look(&self.cond_cdf, sw - 2, offset_cond, n_cond, &w);
        let r1 = self.look(&self.cond_cdf, 2 * (sw - 1) - 1, offset_cond, n_cond, &w);
        s[0] /= lerp(r0, r1, s[1]);
        s[1] = Self::invert_segment(s[1], self.patch_size[1], r0, r1);
        let offset_marg = slice * n_marg;
        if p[1] > 0 {
            s[1] += self.look(&self.marg_cdf, 0, offset_marg + p[1] - 1, n_marg, &w);
        }
        if !self.normalized {
            s[1] /= self.look(&self.marg_cdf, 0, offset_marg + n_marg - 1, n_marg, &w);
        }
        (s, pdf)
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::mc::chi2::{sidak_alpha, test_square_sampler};
    use crate::mc::rng::Pcg32;

    /// Chi-square tests in this module.
    const N_CHI2: usize = 5;

    fn random_data(rng: &mut Pcg32, n: usize) -> Vec<f32> {
        (0..n).map(|_| rng.next_f32() * rng.next_f32() * 4.0).collect()
    }

    /// A 7×5 grid with two parameters (3 and 2 values) and one of resolution 1.
    fn warp(normalize: bool) -> Marginal2D {
        let mut rng = Pcg32::new(9, 1);
        let data = random_data(&mut rng, 3 * 2 * 5 * 7);
        Marginal2D::new(&data, [7, 5], vec![vec![0.0, 0.5, 2.0], vec![-1.0, 1.0], vec![3.0]], normalize, true).unwrap()
    }

    #[test]
    fn marginal2d_chi2() {
        let level = sidak_alpha(0.01, N_CHI2);
        let m = warp(true);
        let mut rng = Pcg32::new(1, 2);
        let flat = Marginal2D::new(&random_data(&mut rng, 12 * 9), [12, 9], vec![], true, true).unwrap();
        let cases: [(&Marginal2D, [f32; 3]); N_CHI2] =
            [(&flat, [0.0; 3]), (&m, [0.0, -1.0, 3.0]), (&m, [0.3, 0.2, 3.0]), (&m, [1.7, 0.9, 0.0]), (&m, [5.0, -4.0, 3.0])];
        for (k, (m, param)) in cases.iter().enumerate() {
            let r = test_square_sampler(
                |u: DVec2| {
                    let (p, _) = m.sample([u.x as f32, u.y as f32], param);
                    DVec2::new(p[0] as f64, p[1] as f64)
                },
                |p: DVec2| m.eval([p.x as f32, p.y as f32], param) as f64,
                [(0.0, 1.0), (0.0, 1.0)],
                (36, 30),
                400_000,
                k as u64 + 7,
            );
            eprintln!("marginal2d chi2 case {k} {param:?}: {r}");
            assert!(r.passes(level), "case {k} {param:?}: {r}");
        }
    }

    #[test]
    fn marginal2d_sample_pdf_invert_consistent() {
        for normalize in [true, false] {
            let m = warp(normalize);
            let mut rng = Pcg32::new(5, 6);
            let mut worst = 0.0f32;
            for _ in 0..2000 {
                let param = [rng.next_f32() * 2.4 - 0.2, rng.next_f32() * 2.4 - 1.2, 3.0];
                let u = [rng.next_f32(), rng.next_f32()];
                let (p, pdf) = m.sample(u, &param);
                assert!((0.0..=1.0).contains(&p[0]) && (0.0..=1.0).contains(&p[1]));
                let e = m.eval(p, &param);
                assert!((pdf - e).abs() <= 1e-4 * e.max(1e-2), "{pdf} vs eval {e}");
                let (back, pdf2) = m.invert(p, &param);
                assert!((pdf2 - e).abs() <= 1e-4 * e.max(1e-2));
                worst = worst.max((back[0] - u[0]).abs()).max((back[1] - u[1]).abs());
            }
            eprintln!("marginal2d normalize = {normalize}: |invert(sample(u)) − u| ≤ {worst:.1e}");
            assert!(worst < 1e-4, "invert(sample(u)) off by {worst}");
        }
        // normalised: the density integrates to 1 (midpoint rule on a fine grid), for any
        // parameter; without it, eval gives the data at the nodes
        let m = warp(true);
        let n = 400;
        let sum: f64 = (0..n * n).map(|i| m.eval([((i % n) as f32 + 0.5) / n as f32, ((i / n) as f32 + 0.5) / n as f32], &[0.8, 0.1, 3.0]) as f64).sum();
        assert!((sum / (n * n) as f64 - 1.0).abs() < 1e-4, "{}", sum / (n * n) as f64);
        let mut rng = Pcg32::new(9, 1);
        let data = random_data(&mut rng, 3 * 2 * 5 * 7);
        let raw = warp(false);
        // parameters (0.5, 1): slice 1·2 + 1 = 3 (strides 2, 1, 0); node (2, 3)
        let v = raw.eval([2.0 / 6.0, 3.0 / 4.0], &[0.5, 1.0, 3.0]);
        assert!((v - data[3 * 35 + 3 * 7 + 2]).abs() < 1e-5 * v.abs().max(1.0), "{v}");
    }

    #[test]
    fn marginal2d_refuses_bad_input() {
        assert!(Marginal2D::new(&[1.0; 4], [1, 4], vec![], true, true).unwrap_err().contains("≥ 2"));
        assert!(Marginal2D::new(&[1.0; 5], [2, 2], vec![], true, true).unwrap_err().contains("expected"));
        assert!(Marginal2D::new(&[1.0; 8], [2, 2], vec![vec![1.0, 0.0]], true, true).unwrap_err().contains("increasing"));
        assert!(Marginal2D::new(&[1.0; 4], [2, 2], vec![vec![]], true, true).unwrap_err().contains("no values"));
        assert!(Marginal2D::new(&[0.0; 4], [2, 2], vec![], true, true).unwrap_err().contains("integrates to 0"));
        assert!(Marginal2D::new(&[1.0, -1.0, 1.0, 1.0], [2, 2], vec![], true, true).unwrap_err().contains("negative"));
        assert!(Marginal2D::new(&[1.0, f32::NAN, 1.0, 1.0], [2, 2], vec![], false, false).unwrap_err().contains("finite"));
        assert!(Marginal2D::new(&[1.0, -1.0, 1.0, 1.0], [2, 2], vec![], false, false).is_ok());
    }
}
