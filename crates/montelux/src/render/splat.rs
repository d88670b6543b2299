//! Splatting: a camera sample at film position x (pixels, uniform in its pixel) adds its
//! radiance to every pixel p whose centre c = p + ½ lies within the filter radius r, with
//! the separable weight w(x − c) = w(dx)·w(dy) (Mitsuba 3's film; w as in filter.rs). Each
//! pixel is then the ratio Σ wᵢLᵢ / Σ wᵢ over the samples that reached it (film.rs), the
//! estimator Mitsuba's references are made with: neighbours share samples, so at equal spp
//! a pixel averages ≈ (∫w)²/∫w² times more of them (π for the Gaussian of σ = ½).
//!
//! The footprint on one axis: pixels q with |q + ½ − x| < r, i.e. q from ⌊x − r − ½⌋ + 1 to
//! ⌈x + r − ½⌉ − 1 (the tent and the Gaussian vanish at ±r), clipped to the film; the box
//! filter gives the sample to its own pixel only. Filters wider than `MAX_TAPS` pixels per
//! axis are not splatted (the film falls back to filter importance sampling).

use crate::scene::sensor::RFilter;

/// Most pixels per axis one sample can reach.
pub const MAX_TAPS: usize = 16;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Box,
    Tent,
    /// w(d) = bias · expm1(α (r² − d²)), α = 1/2σ², bias = e^{−α r²}; step = e^{−2α}.
    Gaussian {
        alpha: f64,
        bias: f64,
        step: f64,
    },
}

/// The splatting weights of one reconstruction filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Splat {
    kind: Kind,
    radius: f64,
}

impl Splat {
    /// None when the filter reaches more than `MAX_TAPS` pixels per axis.
    pub fn new(filter: RFilter) -> Option<Splat> {
        let radius = super::filter::radius(filter) as f64;
        let kind = match filter {
            RFilter::Tent { radius } if radius > 0.0 && radius.is_finite() => Kind::Tent,
            RFilter::Gaussian { stddev } if stddev > 0.0 && stddev.is_finite() => {
                let alpha = 0.5 / (stddev as f64 * stddev as f64);
                Kind::Gaussian { alpha, bias: (-alpha * radius * radius).exp(), step: (-2.0 * alpha).exp() }
            }
            _ => Kind::Box,
        };
        if kind != Kind::Box && (2.0 * radius).ceil() as usize > MAX_TAPS {
            return None;
        }
        Some(Splat { kind, radius: if kind == Kind::Box { 0.5 } else { radius } })
    }

    pub fn is_box(&self) -> bool {
        self.kind == Kind::Box
    }

    /// Pixels beyond its own a sample can reach, per side: ⌈r − ½⌉.
    pub fn pad(&self) -> u32 {
        if self.is_box() {
            0
        } else {
            (self.radius - 0.5).ceil().max(0.0) as u32
        }
    }

    /// w(d), the filter at offset d from a pixel centre.
    #[inline]
    pub fn weight(&self, d: f64) -> f64 {
        let d = d.abs();
        if !(d < self.radius) {
            return if self.is_box() && d <= 0.5 { 1.0 } else { 0.0 };
        }
        match self.kind {
            Kind::Box => 1.0,
            Kind::Tent => 1.0 - d / self.radius,
            Kind::Gaussian { alpha, bias, .. } => (bias * (alpha * (self.radius - d) * (self.radius + d)).exp_m1()).max(0.0),
        }
    }

    /// The pixels of one axis that a sample at x (in [lo, hi), the window) reaches: the first
    /// pixel and the weights, in `weights[..count]`, of it and those after it.
    #[inline]
    pub fn axis(&self, x: f64, lo: u32, hi: u32, weights: &mut [f64; MAX_TAPS]) -> (u32, usize) {
        if self.is_box() {
            let p = (x.floor().max(lo as f64) as u32).min(hi.saturating_sub(1));
            weights[0] = 1.0;
            return (p, 1);
        }
        let first = ((x - self.radius - 0.5).floor() + 1.0).max(lo as f64) as u32;
        let last = ((x + self.radius - 0.5).ceil() - 1.0).min(hi as f64 - 1.0);
        if last < first as f64 {
            return (first, 0);
        }
        let count = ((last as u32 - first + 1) as usize).min(MAX_TAPS);
        let d0 = x - (first as f64 + 0.5);
        match self.kind {
            Kind::Gaussian { alpha, bias, step } => {
                // e^{−α(d₀ − k)²} by the recurrence g_{k+1} = g_k·q_k, q_k = e^{α(2(d₀ − k) − 1)},
                // q_{k+1} = q_k·e^{−2α}: two exponentials per axis instead of one per pixel
                let (mut g, mut q) = ((-alpha * d0 * d0).exp(), (alpha * (2.0 * d0 - 1.0)).exp());
                for w in weights[..count].iter_mut() {
                    *w = (g - bias).max(0.0);
                    g *= q;
                    q *= step;
                }
            }
            _ => {
                for (k, w) in weights[..count].iter_mut().enumerate() {
                    *w = self.weight(d0 - k as f64);
                }
            }
        }
        (first, count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn render_splat_footprint_is_every_pixel_with_nonzero_weight() {
        for filter in super::super::filter::TEST_FILTERS.into_iter().chain([RFilter::Gaussian { stddev: 1.7 }]) {
            let s = Splat::new(filter).unwrap();
            let reference = |d: f64| super::super::filter::eval(filter, d as f32) as f64;
            for k in 0..4000 {
                let x = 20.0 * k as f64 / 4000.0 + 1e-3 * (k % 7) as f64;
                let (lo, hi) = (0u32, 20u32);
                let mut w = [0.0; MAX_TAPS];
                let (first, count) = s.axis(x, lo, hi, &mut w);
                for q in lo..hi {
                    let inside = q >= first && ((q - first) as usize) < count;
                    let expected = if s.is_box() { f64::from(q == (x.floor() as u32).min(hi - 1)) } else { reference(x - (q as f64 + 0.5)) };
                    let got = if inside { w[(q - first) as usize] } else { 0.0 };
                    assert!((got - expected).abs() <= 1e-6, "{filter:?} x {x} pixel {q}: {got} vs {expected}");
                    if inside {
                        assert!(q as i64 >= x.floor() as i64 - s.pad() as i64 && q as i64 <= x.floor() as i64 + s.pad() as i64);
                    }
                }
            }
        }
        assert!(Splat::new(RFilter::Gaussian { stddev: 3.0 }).is_none(), "r = 12 needs 24 taps");
        assert_eq!(Splat::new(RFilter::Gaussian { stddev: 0.5 }).unwrap().pad(), 2);
        assert_eq!(Splat::new(RFilter::Tent { radius: 1.0 }).unwrap().pad(), 1);
    }
}
