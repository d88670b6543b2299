//! Filter importance sampling: every pixel becomes a plain average of independent samples.
//!
//! Mitsuba 3 estimates pixel c (centre i + ½ per axis) as Σ w(xₛ − c) L(xₛ) / Σ w(xₛ − c)
//! over samples xₛ uniform on the film [0, W] × [0, H] (no sample border), w(d) separable
//! w(dx)·w(dy); its expectation is ∫_film w(x − c) L(x) dx / ∫_film w(x − c) dx. Here, per
//! axis, the offset d is drawn from a density q on the film-restricted support
//! [a, b] = [max(−r, −c), min(r, W − c)] and carries the weight w(d) / (q(d)·Z) with
//! Z = ∫_a^b w, so E[weight_x·weight_y·L(c + d)] = ∫ w L / ∫ w exactly: Mitsuba's pixel
//! value with no bias, border pixels included, and every pixel an honest mean of samples.
//!
//! * Box (w = 1 on |d| ≤ ½, never clipped since c ≥ ½): d uniform, weight 1.
//! * Tent (w = 1 − |d|/R): exact inversion of the (truncated) tent CDF, weight 1.
//! * Gaussian (w = e^{−d²/2σ²} − e^{−r²/2σ²} on |d| ≤ r = 4σ): q is the piecewise-linear
//!   interpolant of w at the edges of [`GAUSSIAN_BINS`] equal bins of [−r, r], restricted
//!   to [a, b] by inverting its CDF on [Q(a), Q(b)]; Z = ∫_a^b w (= σ√(π/2)·[erf(b/σ√2) −
//!   erf(a/σ√2)] − e^{−8}(b − a)) by 64-point Gauss–Legendre, exact to rounding. The
//!   interpolant vanishes at ±r like w does, so the weights are 1 ± 0.2% except in the
//!   outermost bins (down to 0.79 at ±r, where q has < 1e-4 of its mass); a piecewise-
//!   constant table would give weights from 0 to ≈2 there.
//!
//! Only pixels within r of an edge see a clipped support: the sampler keeps one interior
//! segment plus a table for the border pixels, and samples in O(1) (Gaussian: O(log bins)),
//! without allocating. All arithmetic is in f64; offsets are clamped to [a, b].

use crate::mc::quadrature::gauss_legendre;
use crate::scene::sensor::RFilter;

/// Bins of the Gaussian's piecewise-linear table over [−r, r] (65 nodes).
pub const GAUSSIAN_BINS: usize = 64;

/// Truncation of the Gaussian filter in standard deviations (Mitsuba's r = 4σ).
const GAUSSIAN_RADIUS_SIGMAS: f64 = 4.0;

/// A filter with invalid parameters (≤ 0, NaN, infinite) is treated as the box filter; the
/// scene loader rejects those already.
fn sanitize(filter: RFilter) -> RFilter {
    match filter {
        RFilter::Gaussian { stddev } if !(stddev > 0.0 && stddev.is_finite()) => RFilter::Box,
        RFilter::Tent { radius } if !(radius > 0.0 && radius.is_finite()) => RFilter::Box,
        f => f,
    }
}

fn radius_f64(filter: RFilter) -> f64 {
    match sanitize(filter) {
        RFilter::Box => 0.5,
        RFilter::Gaussian { stddev } => GAUSSIAN_RADIUS_SIGMAS * stddev as f64,
        RFilter::Tent { radius } => radius as f64,
    }
}

/// The filter's support radius r in pixels (w = 0 for |d| > r): ½ for the box, 4σ for the
/// Gaussian, the radius for the tent (invalid parameters: the box's ½).
pub fn radius(filter: RFilter) -> f32 {
    radius_f64(filter) as f32
}

/// w(d) in f64 (Mitsuba's definitions; invalid parameters: the box).
fn eval_f64(filter: RFilter, d: f64) -> f64 {
    match sanitize(filter) {
        RFilter::Box => {
            if d.abs() <= 0.5 {
                1.0
            } else {
                0.0
            }
        }
        RFilter::Tent { radius } => (1.0 - d.abs() / radius as f64).max(0.0),
        RFilter::Gaussian { stddev } => gaussian_w(stddev as f64, d),
    }
}

/// The 1-D filter weight w(d) at offset d pixels from the pixel centre.
pub fn eval(filter: RFilter, d: f32) -> f32 {
    eval_f64(filter, d as f64) as f32
}

/// e^{−d²/2σ²} − e^{−r²/2σ²} on |d| ≤ r = 4σ, as e^{−8}·expm1((r² − d²)/2σ²) (no
/// cancellation near ±r).
#[inline]
fn gaussian_w(sigma: f64, d: f64) -> f64 {
    let r = GAUSSIAN_RADIUS_SIGMAS * sigma;
    let d = d.abs();
    if d.is_nan() || d >= r {
        return 0.0;
    }
    let alpha = 0.5 / (sigma * sigma);
    let bias = (-alpha * r * r).exp();
    (bias * (alpha * (r - d) * (r + d)).exp_m1()).max(0.0)
}

/// Gauss–Legendre order for Z = ∫_a^b w.
const Z_NODES: usize = 64;

/// ∫_a^b w for the Gaussian by Gauss–Legendre with the given nodes and weights on [−1, 1]
/// (w is smooth on [−r, r], so 64 nodes are exact to rounding; statrs 0.19's erf is only
/// good to ~1e-10, hence no closed form).
fn gaussian_integral_gl(sigma: f64, a: f64, b: f64, nodes: &(Vec<f64>, Vec<f64>)) -> f64 {
    let r = GAUSSIAN_RADIUS_SIGMAS * sigma;
    let (a, b) = (a.max(-r), b.min(r));
    if a.is_nan() || b.is_nan() || b <= a {
        return 0.0;
    }
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    nodes.0.iter().zip(&nodes.1).map(|(&t, &w)| half * w * gaussian_w(sigma, mid + half * t)).sum()
}

/// Piecewise-linear interpolant of the Gaussian filter at the edges of equal bins.
#[derive(Clone, Debug, PartialEq)]
struct GaussTable {
    sigma: f64,
    r: f64,
    h: f64,
    /// w at the n + 1 edges −r + k h (0 at both ends).
    f: Vec<f64>,
    /// Unnormalised cumulative mass at the edges: m[0] = 0, m[k+1] = m[k] + h(f_k + f_{k+1})/2.
    m: Vec<f64>,
    /// lim w/q̃ at ±r (both vanish there): w'(r)/q̃'(r).
    end_ratio: f64,
    /// Gauss–Legendre nodes and weights on [−1, 1] for Z.
    gl: (Vec<f64>, Vec<f64>),
}

impl GaussTable {
    fn new(sigma: f64, bins: usize) -> GaussTable {
        let r = GAUSSIAN_RADIUS_SIGMAS * sigma;
        let h = 2.0 * r / bins as f64;
        let mut f: Vec<f64> = (0..=bins).map(|k| gaussian_w(sigma, -r + h * k as f64)).collect();
        f[0] = 0.0;
        f[bins] = 0.0;
        let mut m = Vec::with_capacity(bins + 1);
        let mut s = 0.0;
        m.push(0.0);
        for k in 0..bins {
            s += 0.5 * h * (f[k] + f[k + 1]);
            m.push(s);
        }
        // w'(r) = −(r/σ²)e^{−8}; q̃'(r) = −f_{n−1}/h.
        let bias = (-0.5 * GAUSSIAN_RADIUS_SIGMAS * GAUSSIAN_RADIUS_SIGMAS).exp();
        let end_ratio = (r / (sigma * sigma)) * bias * h / f[bins - 1];
        GaussTable { sigma, r, h, f, m, end_ratio, gl: gauss_legendre(Z_NODES) }
    }

    /// Z = ∫_a^b w.
    fn integral(&self, a: f64, b: f64) -> f64 {
        gaussian_integral_gl(self.sigma, a, b, &self.gl)
    }

    fn bins(&self) -> usize {
        self.f.len() - 1
    }

    /// Bin j and fraction t ∈ [0, 1] of x ∈ [−r, r].
    #[inline]
    fn locate(&self, x: f64) -> (usize, f64) {
        let n = self.bins();
        let s = (x + self.r) / self.h;
        let j = if s > 0.0 { (s as usize).min(n - 1) } else { 0 };
        let t = ((x - (-self.r + self.h * j as f64)) / self.h).clamp(0.0, 1.0);
        (j, t)
    }

    /// q̃(x), the unnormalised interpolant (0 outside [−r, r]).
    #[inline]
    fn density(&self, x: f64) -> f64 {
        if x.is_nan() || x.abs() > self.r {
            return 0.0;
        }
        let (j, t) = self.locate(x);
        (self.f[j] + (self.f[j + 1] - self.f[j]) * t).max(0.0)
    }

    /// ∫_{−r}^x q̃.
    #[inline]
    fn mass(&self, x: f64) -> f64 {
        if x.is_nan() || x <= -self.r {
            return 0.0;
        }
        if x >= self.r {
            return self.m[self.bins()];
        }
        let (j, t) = self.locate(x);
        let (f0, f1) = (self.f[j], self.f[j + 1]);
        self.m[j] + self.h * t * (f0 + 0.5 * (f1 - f0) * t)
    }

    /// The x with mass(x) = m, m ∈ [0, total].
    #[inline]
    fn inverse(&self, m: f64) -> f64 {
        let n = self.bins();
        let j = (self.m.partition_point(|&v| v <= m).max(1) - 1).min(n - 1);
        let (f0, f1) = (self.f[j], self.f[j + 1]);
        // h·(f0 t + (f1 − f0) t²/2) = m − m_j, solved in the cancellation-free form.
        let mm = ((m - self.m[j]) / self.h).max(0.0);
        let den = f0 + (f0 * f0 + 2.0 * (f1 - f0) * mm).max(0.0).sqrt();
        let t = if den > 0.0 { (2.0 * mm / den).clamp(0.0, 1.0) } else { 0.0 };
        -self.r + self.h * (j as f64 + t)
    }

    /// w(x)/q̃(x), continuous up to ±r.
    #[inline]
    fn ratio(&self, x: f64) -> f64 {
        let q = self.density(x);
        let w = gaussian_w(self.sigma, x);
        if q > 0.0 && w > 0.0 {
            w / q
        } else {
            self.end_ratio
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Shape {
    Box,
    Tent { radius: f64 },
    Gaussian(GaussTable),
}

impl Shape {
    /// Unnormalised CDF of the sampling density from −r (box: from −½).
    #[inline]
    fn mass(&self, x: f64) -> f64 {
        match self {
            Shape::Box => x.clamp(-0.5, 0.5) + 0.5,
            Shape::Tent { radius } => {
                let r = *radius;
                let x = x.clamp(-r, r);
                if x <= 0.0 {
                    (x + r) * (x + r) / (2.0 * r)
                } else {
                    r - (r - x) * (r - x) / (2.0 * r)
                }
            }
            Shape::Gaussian(t) => t.mass(x),
        }
    }

    /// Inverse of [`Shape::mass`].
    #[inline]
    fn inverse(&self, m: f64) -> f64 {
        match self {
            Shape::Box => m - 0.5,
            Shape::Tent { radius } => {
                let r = *radius;
                let m = m.clamp(0.0, r);
                if m <= 0.5 * r {
                    -r + (2.0 * r * m).sqrt()
                } else {
                    r - (2.0 * r * (r - m)).sqrt()
                }
            }
            Shape::Gaussian(t) => t.inverse(m),
        }
    }

    /// Unnormalised sampling density.
    #[inline]
    fn density(&self, x: f64) -> f64 {
        match self {
            Shape::Box => {
                if x.abs() <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            Shape::Tent { radius } => (1.0 - x.abs() / radius).max(0.0),
            Shape::Gaussian(t) => t.density(x),
        }
    }
}

/// One pixel's support [a, b] with its sampling constants.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    a: f64,
    b: f64,
    /// mass(a), mass(b).
    ma: f64,
    mb: f64,
    /// (mass(b) − mass(a)) / Z: weight = (w/q̃)·scale (1 for box and tent).
    scale: f64,
}

/// Per-axis filter importance sampler for a film of `resolution` pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct FilterSampler {
    filter: RFilter,
    resolution: u32,
    radius: f64,
    shape: Shape,
    interior: Segment,
    /// Segments of pixels 0..left, then of pixels resolution − right..resolution.
    border: Vec<Segment>,
    left: u32,
    right: u32,
}

impl FilterSampler {
    /// Precomputes the sampler of each pixel 0..resolution of one film axis (invalid filter
    /// parameters are treated as the box filter).
    pub fn new(filter: RFilter, resolution: u32) -> FilterSampler {
        let filter = sanitize(filter);
        let radius = radius_f64(filter);
        let shape = match filter {
            RFilter::Box => Shape::Box,
            RFilter::Tent { radius } => Shape::Tent { radius: radius as f64 },
            RFilter::Gaussian { stddev } => Shape::Gaussian(GaussTable::new(stddev as f64, GAUSSIAN_BINS)),
        };
        let mut s = FilterSampler {
            filter,
            resolution,
            radius,
            shape,
            interior: Segment { a: 0.0, b: 0.0, ma: 0.0, mb: 0.0, scale: 1.0 },
            border: Vec::new(),
            left: 0,
            right: 0,
        };
        s.interior = s.segment(-radius, radius);
        // Pixel i is clipped on the left iff i + ½ < r, on the right iff W − i − ½ < r.
        let clipped = (radius - 0.5).ceil().max(0.0);
        let left = if clipped >= resolution as f64 { resolution } else { clipped as u32 };
        let right = left.min(resolution - left);
        let w = resolution as f64;
        let range = |i: u32| {
            let c = i as f64 + 0.5;
            ((-radius).max(-c), radius.min(w - c))
        };
        let border: Vec<Segment> = (0..left)
            .chain(resolution - right..resolution)
            .map(|i| {
                let (a, b) = range(i);
                s.segment(a, b)
            })
            .collect();
        s.border = border;
        s.left = left;
        s.right = right;
        s
    }

    fn segment(&self, a: f64, b: f64) -> Segment {
        let (ma, mb) = (self.shape.mass(a), self.shape.mass(b));
        let scale = match &self.shape {
            Shape::Gaussian(t) => (mb - ma) / t.integral(a, b),
            _ => 1.0,
        };
        Segment { a, b, ma, mb, scale }
    }

    #[inline]
    fn seg(&self, i: u32) -> &Segment {
        debug_assert!(i < self.resolution, "pixel {i} outside a film of {} pixels", self.resolution);
        if i < self.left {
            &self.border[i as usize]
        } else if i >= self.resolution - self.right {
            &self.border[(self.left + (i - (self.resolution - self.right))) as usize]
        } else {
            &self.interior
        }
    }

    /// (offset, weight) in f64.
    #[inline]
    fn sample_f64(&self, i: u32, u: f32) -> (f64, f64) {
        let s = self.seg(i);
        let u = if u > 0.0 { (u as f64).min(1.0) } else { 0.0 };
        let d = self.shape.inverse(s.ma + u * (s.mb - s.ma)).clamp(s.a, s.b);
        let weight = match &self.shape {
            Shape::Gaussian(t) => t.ratio(d) * s.scale,
            _ => 1.0,
        };
        (d, weight)
    }

    /// Offset d from the centre of pixel i (in pixels, within the film) and its weight
    /// w(d)/(q(d)·Z), from one uniform u ∈ [0, 1] (NaN counts as 0). Panics if
    /// i ≥ resolution.
    #[inline]
    pub fn sample(&self, i: u32, u: f32) -> (f32, f32) {
        let (d, w) = self.sample_f64(i, u);
        (d as f32, w as f32)
    }

    /// As [`FilterSampler::sample`], returning the film coordinate i + ½ + d ∈ [0, resolution]
    /// (computed in f64, so rounding never leaves the film).
    #[inline]
    pub fn sample_position(&self, i: u32, u: f32) -> (f32, f32) {
        let (d, w) = self.sample_f64(i, u);
        let x = (i as f64 + 0.5 + d).clamp(0.0, self.resolution as f64);
        (x as f32, w as f32)
    }

    /// Density q of the offsets of pixel i at d (0 outside its range).
    pub fn pdf(&self, i: u32, d: f32) -> f32 {
        self.pdf_f64(i, d as f64) as f32
    }

    fn pdf_f64(&self, i: u32, d: f64) -> f64 {
        let s = self.seg(i);
        if !(s.a..=s.b).contains(&d) {
            return 0.0;
        }
        self.shape.density(d) / (s.mb - s.ma)
    }

    /// The offsets [a, b] = [max(−r, −c), min(r, W − c)] that pixel i can receive.
    pub fn range(&self, i: u32) -> (f32, f32) {
        let s = self.seg(i);
        (s.a as f32, s.b as f32)
    }

    /// The filter as sampled (invalid parameters replaced by the box).
    pub fn filter(&self) -> RFilter {
        self.filter
    }
    pub fn resolution(&self) -> u32 {
        self.resolution
    }
    /// The filter radius r in pixels.
    pub fn radius(&self) -> f32 {
        self.radius as f32
    }
    /// Number of pixels whose support is clipped by the film (with separate tables).
    pub fn border_pixels(&self) -> usize {
        self.border.len()
    }
}

/// The separable 2-D pixel filter sampler of a width × height film.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelFilter {
    x: FilterSampler,
    y: FilterSampler,
}

impl PixelFilter {
    pub fn new(filter: RFilter, width: u32, height: u32) -> PixelFilter {
        PixelFilter { x: FilterSampler::new(filter, width), y: FilterSampler::new(filter, height) }
    }

    /// A film position (pixels, inside [0, W] × [0, H]) for pixel (px, py) from u ∈ [0, 1]²,
    /// with its weight weight_x·weight_y: the mean of weight·L(position) over independent
    /// samples estimates Mitsuba's filtered pixel value without bias.
    #[inline]
    pub fn sample(&self, px: u32, py: u32, u: [f32; 2]) -> ([f32; 2], f32) {
        let (x, wx) = self.x.sample_position(px, u[0]);
        let (y, wy) = self.y.sample_position(py, u[1]);
        ([x, y], wx * wy)
    }

    pub fn x(&self) -> &FilterSampler {
        &self.x
    }
    pub fn y(&self) -> &FilterSampler {
        &self.y
    }
}

/// The filters the tests try (filter.rs and splat.rs).
#[cfg(test)]
pub(crate) const TEST_FILTERS: [RFilter; 6] = [
    RFilter::Box,
    RFilter::Tent { radius: 1.0 },
    RFilter::Tent { radius: 2.3 },
    RFilter::Gaussian { stddev: 0.5 },
    RFilter::Gaussian { stddev: 0.3 },
    RFilter::Gaussian { stddev: 0.8 },
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::chi2::{sidak_alpha, test_1d_sampler};
    use crate::mc::rng::Pcg32;
    use statrs::function::erf::erf;
    use std::sync::OnceLock;

    const FILTERS: [RFilter; 6] = super::TEST_FILTERS;

    fn gaussian_integral(sigma: f64, a: f64, b: f64) -> f64 {
        gaussian_integral_gl(sigma, a, b, gl(Z_NODES))
    }

    /// Gauss–Legendre nodes of order 8 or 64, computed once.
    fn gl(n: usize) -> &'static (Vec<f64>, Vec<f64>) {
        static GL8: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
        static GL64: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
        match n {
            8 => GL8.get_or_init(|| gauss_legendre(8)),
            64 => GL64.get_or_init(|| gauss_legendre(64)),
            _ => unreachable!(),
        }
    }

    /// ∫_a^b g by Gauss–Legendre, split at 0 (the tent's kink), 64 nodes per piece.
    fn integral(a: f64, b: f64, g: impl Fn(f64) -> f64) -> f64 {
        let (t, wt) = gl(64);
        let piece = |lo: f64, hi: f64| -> f64 {
            if hi <= lo {
                return 0.0;
            }
            let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            t.iter().zip(wt).map(|(&t, &w)| half * w * g(mid + half * t)).sum()
        };
        piece(a, b.min(0.0)) + piece(a.max(0.0), b)
    }

    /// Where the sampling density has kinks: 0 (tent) and the Gaussian table's nodes.
    fn kinks(filter: RFilter) -> Vec<f64> {
        match filter {
            RFilter::Gaussian { .. } => {
                let r = radius_f64(filter);
                (0..=GAUSSIAN_BINS).map(|k| -r + 2.0 * r * k as f64 / GAUSSIAN_BINS as f64).collect()
            }
            _ => vec![0.0],
        }
    }

    /// ∫_a^b g split at `kinks`, 8 Gauss–Legendre nodes per piece (exact for linear pieces).
    fn integral_pieces(a: f64, b: f64, kinks: &[f64], g: impl Fn(f64) -> f64) -> f64 {
        let (t, wt) = gl(8);
        let mut cuts: Vec<f64> = std::iter::once(a).chain(kinks.iter().copied().filter(|&k| k > a && k < b)).collect();
        cuts.push(b);
        cuts.windows(2)
            .map(|p| {
                let (mid, half) = (0.5 * (p[0] + p[1]), 0.5 * (p[1] - p[0]));
                t.iter().zip(wt).map(|(&t, &w)| half * w * g(mid + half * t)).sum::<f64>()
            })
            .sum()
    }

    fn test_l(x: f64) -> f64 {
        1.0 + (3.0 * x).sin() + x * x
    }

    #[test]
    fn render_filter_ranges_and_tables() {
        assert_eq!(radius(RFilter::Box), 0.5);
        assert_eq!(radius(RFilter::Gaussian { stddev: 0.5 }), 2.0);
        assert_eq!(radius(RFilter::Tent { radius: 1.5 }), 1.5);
        assert_eq!(radius(RFilter::Tent { radius: -1.0 }), 0.5);
        for filter in FILTERS.into_iter().chain([RFilter::Gaussian { stddev: 3.0 }]) {
            let r = radius_f64(filter);
            for res in [0u32, 1, 2, 3, 4, 5, 8, 17, 100] {
                let s = FilterSampler::new(filter, res);
                let mut clipped = 0;
                for i in 0..res {
                    let c = i as f64 + 0.5;
                    let (a, b) = ((-r).max(-c), r.min(res as f64 - c));
                    assert_eq!(s.range(i), (a as f32, b as f32), "{filter:?} res {res} pixel {i}");
                    clipped += usize::from(a > -r || b < r);
                    // The table's mass and Z are those of [a, b].
                    let seg = s.seg(i);
                    assert_eq!((seg.a, seg.b), (a, b));
                    let q = integral_pieces(a, b, &kinks(filter), |d| s.pdf_f64(i, d));
                    assert!((q - 1.0).abs() < 1e-12, "{filter:?} res {res} pixel {i}: ∫q = {q}");
                }
                // Only clipped pixels (and at most all of them) have their own table.
                assert!(s.border_pixels() >= clipped && s.border_pixels() <= res as usize);
                if res >= 2 * (r.ceil() as u32 + 1) {
                    assert_eq!(s.border_pixels(), clipped, "{filter:?} res {res}");
                }
            }
        }
        // The Gaussian's Z against σ√(π/2)·[erf(b/σ√2) − erf(a/σ√2)] − e^{−8}(b − a) with an
        // accurate erf (Python's math.erf), and against statrs's erf (good to ~1e-10).
        for (sigma, a, b, z) in [
            (0.5, -2.0, 2.0, 1.2518928987736184),
            (0.5, -0.5, 2.0, 1.0535909140189323),
            (0.3, -1.2, 0.5, 0.7154565850343003),
            (0.8, -2.5, 2.5, 2.0000597770427158),
            (3.0, -0.5, 4.5, 3.7535774382963463),
        ] {
            let got = gaussian_integral(sigma, a, b);
            assert!((got - z).abs() < 1e-14 * z, "σ {sigma} [{a}, {b}]: {got} vs {z}");
            let s2 = sigma * std::f64::consts::SQRT_2;
            let closed = sigma * (0.5 * std::f64::consts::PI).sqrt() * (erf(b / s2) - erf(a / s2)) - (-8f64).exp() * (b - a);
            assert!((closed - z).abs() < 1e-9 * z);
        }
        let s = FilterSampler::new(RFilter::Gaussian { stddev: 0.5 }, 5);
        assert!((s.seg(0).scale * gaussian_integral(0.5, -0.5, 2.0) - (s.seg(0).mb - s.seg(0).ma)).abs() < 1e-15);
    }

    #[test]
    fn render_filter_chi2_offsets() {
        let pixels = [0u32, 1, 2, 4];
        let tests = FILTERS.len() * pixels.len();
        let alpha = sidak_alpha(0.01, tests);
        for (k, filter) in FILTERS.into_iter().enumerate() {
            let s = FilterSampler::new(filter, 5);
            for (m, &i) in pixels.iter().enumerate() {
                let (a, b) = s.range(i);
                let r = test_1d_sampler(|u| s.sample(i, u as f32).0 as f64, |d| s.pdf_f64(i, d), (a as f64, b as f64), 48, 200_000, 1000 + (k * 10 + m) as u64);
                assert!(r.passes(alpha), "{filter:?} pixel {i} of 5: {r}");
            }
        }
    }

    #[test]
    fn render_filter_tent_and_box_inverse_cdf_is_exact() {
        // Interior tent: F(d) = (d + R)²/2R² for d ≤ 0, so sample(F⁻¹) recovers d.
        let radius = 1.5f64;
        let s = FilterSampler::new(RFilter::Tent { radius: radius as f32 }, 64);
        for k in 1..100 {
            let d = -radius + 2.0 * radius * k as f64 / 100.0;
            let f = if d <= 0.0 { (d + radius).powi(2) / (2.0 * radius * radius) } else { 1.0 - (radius - d).powi(2) / (2.0 * radius * radius) };
            // The CDF at the returned offset is the (f32) uniform given.
            let u = f as f32;
            let (got, w) = s.sample_f64(20, u);
            let cdf = if got <= 0.0 { (got + radius).powi(2) / (2.0 * radius * radius) } else { 1.0 - (radius - got).powi(2) / (2.0 * radius * radius) };
            assert!((cdf - u as f64).abs() < 1e-14, "tent: u = {u} gave {got} with F = {cdf}");
            assert!((got - d).abs() < 1e-5, "tent: u = {f} gave {got}, expected {d}");
            assert_eq!(w, 1.0);
        }
        let b = FilterSampler::new(RFilter::Box, 3);
        assert_eq!(b.border_pixels(), 0);
        for i in 0..3 {
            assert_eq!(b.sample(i, 0.0), (-0.5, 1.0));
            assert_eq!(b.sample(i, 0.25), (-0.25, 1.0));
            assert_eq!(b.sample(i, 1.0), (0.5, 1.0));
        }
    }

    /// Mean and standard error of weight·L(c + d) over n samples of pixel i.
    fn weighted_mean(s: &FilterSampler, i: u32, n: usize, seed: u64) -> (f64, f64) {
        let mut rng = Pcg32::new(seed, 7);
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let (x, w) = s.sample_position(i, rng.next_f32());
            let v = w as f64 * test_l(x as f64);
            sum += v;
            sum2 += v * v;
        }
        let mean = sum / n as f64;
        let var = (sum2 / n as f64 - mean * mean).max(0.0) * n as f64 / (n - 1) as f64;
        (mean, (var / n as f64).sqrt())
    }

    #[test]
    fn render_filter_unbiased_1d() {
        let res = 5u32;
        for (k, filter) in FILTERS.into_iter().enumerate() {
            let s = FilterSampler::new(filter, res);
            for i in [0u32, 2, 4] {
                let c = i as f64 + 0.5;
                let (a, b) = ((-radius_f64(filter)).max(-c), radius_f64(filter).min(res as f64 - c));
                let num = integral(a, b, |d| eval_f64(filter, d) * test_l(c + d));
                let den = integral(a, b, |d| eval_f64(filter, d));
                let exact = num / den;
                let (mean, se) = weighted_mean(&s, i, 200_000, 77 + k as u64 * 5 + i as u64);
                let z = (mean - exact) / se;
                assert!(z.abs() < 4.0, "{filter:?} pixel {i}: mean {mean} ± {se}, exact {exact} (z = {z:.2})");
            }
        }
    }

    #[test]
    fn render_filter_unbiased_2d() {
        let (width, height) = (5u32, 4u32);
        let l2 = |x: f64, y: f64| 1.0 + (3.0 * x + 2.0 * y).sin() + x * y;
        for (k, filter) in FILTERS.into_iter().enumerate() {
            let pf = PixelFilter::new(filter, width, height);
            let r = radius_f64(filter);
            for (px, py) in [(0u32, 0u32), (2, 1), (4, 3)] {
                let (cx, cy) = (px as f64 + 0.5, py as f64 + 0.5);
                let (ax, bx) = ((-r).max(-cx), r.min(width as f64 - cx));
                let (ay, by) = ((-r).max(-cy), r.min(height as f64 - cy));
                let num = integral(ay, by, |dy| eval_f64(filter, dy) * integral(ax, bx, |dx| eval_f64(filter, dx) * l2(cx + dx, cy + dy)));
                let den = integral(ax, bx, |d| eval_f64(filter, d)) * integral(ay, by, |d| eval_f64(filter, d));
                let exact = num / den;
                let mut rng = Pcg32::new(500 + k as u64, px as u64 * 16 + py as u64);
                let n = 200_000;
                let (mut sum, mut sum2) = (0.0, 0.0);
                for _ in 0..n {
                    let (p, w) = pf.sample(px, py, [rng.next_f32(), rng.next_f32()]);
                    let v = w as f64 * l2(p[0] as f64, p[1] as f64);
                    sum += v;
                    sum2 += v * v;
                }
                let mean = sum / n as f64;
                let se = ((sum2 / n as f64 - mean * mean).max(0.0) / (n - 1) as f64).sqrt();
                let z = (mean - exact) / se;
                assert!(z.abs() < 4.0, "{filter:?} pixel ({px}, {py}): mean {mean} ± {se}, exact {exact} (z = {z:.2})");
            }
        }
    }

    #[test]
    fn render_filter_weights_finite_positive_offsets_inside() {
        let edge_u = [0.0f32, f32::MIN_POSITIVE, 1e-7, 0.5, 1.0 - f32::EPSILON / 2.0, 1.0, -0.5, 2.0, f32::NAN];
        let mut rng = Pcg32::new(3, 11);
        let mut us: Vec<f32> = (0..2000).map(|_| rng.next_f32()).collect();
        us.extend(edge_u);
        for filter in FILTERS.into_iter().chain([RFilter::Gaussian { stddev: 2.0 }, RFilter::Tent { radius: 7.0 }]) {
            for res in [1u32, 2, 3, 5, 17] {
                let s = FilterSampler::new(filter, res);
                let pf = PixelFilter::new(filter, res, res + 1);
                for i in 0..res {
                    let (a, b) = s.range(i);
                    for &u in &us {
                        let (d, w) = s.sample(i, u);
                        assert!(w.is_finite() && w > 0.0, "{filter:?} res {res} pixel {i} u {u}: weight {w}");
                        if !matches!(filter, RFilter::Gaussian { .. }) {
                            assert_eq!(w, 1.0);
                        }
                        assert!(d >= a && d <= b, "{filter:?} res {res} pixel {i} u {u}: d {d} outside [{a}, {b}]");
                        let (x, wx) = s.sample_position(i, u);
                        assert_eq!(wx, w);
                        assert!((0.0..=res as f32).contains(&x), "position {x} outside [0, {res}]");
                        let (p, w2) = pf.sample(i, i, [u, 1.0 - u]);
                        assert!(w2.is_finite() && w2 > 0.0);
                        assert!((0.0..=res as f32).contains(&p[0]) && (0.0..=(res + 1) as f32).contains(&p[1]));
                    }
                }
            }
        }
    }

    /// Min and max weight over a dense grid of offsets of every pixel of a 9-pixel film, and
    /// the largest variance factor E_q[weight²] (1 for perfect importance sampling).
    fn gaussian_weight_stats(stddev: f32, bins: usize) -> (f64, f64, f64) {
        let sigma = stddev as f64;
        let table = GaussTable::new(sigma, bins);
        let r = table.r;
        let nodes: Vec<f64> = (0..=bins).map(|k| -r + table.h * k as f64).collect();
        let (mut lo, mut hi, mut var) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        let res = 9.0;
        for i in 0..9 {
            let c = i as f64 + 0.5;
            let (a, b) = ((-r).max(-c), r.min(res - c));
            let mass = table.mass(b) - table.mass(a);
            let z = gaussian_integral(sigma, a, b);
            let weight = |d: f64| table.ratio(d) * mass / z;
            for k in 0..=4096 {
                let w = weight(a + (b - a) * k as f64 / 4096.0);
                lo = lo.min(w);
                hi = hi.max(w);
            }
            let e2 = integral_pieces(a, b, &nodes, |d| weight(d).powi(2) * table.density(d) / mass);
            var = var.max(e2);
        }
        (lo, hi, var)
    }

    #[test]
    fn render_filter_gaussian_weights_near_one() {
        for bins in [32, 64, 128, 256] {
            let (lo, hi, e2) = gaussian_weight_stats(0.5, bins);
            eprintln!("gaussian σ = 0.5, {bins} bins: weights in [{lo:.5}, {hi:.5}], E[weight²] ≤ 1 + {:.2e}", e2 - 1.0);
        }
        for stddev in [0.5f32, 0.3, 0.8, 2.0] {
            let (lo, hi, e2) = gaussian_weight_stats(stddev, GAUSSIAN_BINS);
            // The interpolant is convex-chord above w only in the far tails (weight → ~0.79 at
            // ±r, where q carries < 1e-4 of the mass); elsewhere the weights are 1 ± 0.2%.
            assert!(lo > 0.75 && hi < 1.005, "σ {stddev}: weights in [{lo}, {hi}]");
            assert!(e2 - 1.0 < 1e-4 && e2 >= 1.0 - 1e-12, "σ {stddev}: E[weight²] = {e2}");
        }
        // The sampler's weights are w/(q·Z) with its own pdf.
        let s = FilterSampler::new(RFilter::Gaussian { stddev: 0.5 }, 5);
        let mut rng = Pcg32::new(9, 9);
        for i in 0..5 {
            let seg = *s.seg(i);
            for _ in 0..1000 {
                let (d, w) = s.sample_f64(i, rng.next_f32());
                let direct = gaussian_w(0.5, d) / (s.pdf_f64(i, d) * gaussian_integral(0.5, seg.a, seg.b));
                assert!((direct - w).abs() < 1e-9 * w, "pixel {i} d {d}: {direct} vs {w}");
            }
        }
    }
}
