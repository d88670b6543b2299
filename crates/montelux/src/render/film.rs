//! The film. A pixel's value is Mitsuba 3's estimator Σ wᵢLᵢ / Σ wᵢ over the camera samples
//! that reach it, with R, G, B and luminance Y = 0.2126 R + 0.7152 G + 0.0722 B, a standard
//! error (delta method, mc/ratio.rs) and its sample count. Two reconstructions:
//! * `Splat` (default): a sample uniform in its pixel adds L to every pixel its filter
//!   reaches (splat.rs). Neighbours share samples, so pixels are less noisy at equal spp
//!   (Cornell box, Gaussian σ = ½: ≈ 5× lower variance than `Sampled`; the effective count
//!   (∫w)²/∫w² alone gives π) but correlated: a sum over pixels has a larger variance than
//!   the sum of their variances. The error bars are slightly conservative (a pixel's own
//!   samples are stratified to it, the delta method assumes i.i.d. positions).
//! * `Sampled`: filter importance sampling (filter.rs); each pixel is a plain mean of its
//!   own samples' weight·L (wᵢ = 1), unbiased and independent of its neighbours.
//!   The box filter gives the same image both ways.
//!
//! Memory: the store holds each pixel once (pixel_moments.rs): 32 B of f64 first moments,
//! plus 32 B of f32 second moments when error bars are asked; a tile owns its own pixels'
//! store, no margins. A worker renders a span of sample indices of a tile into a window of
//! f64 sums (tile_window.rs: the tile grown by the filter's reach) and folds the window
//! into the store of every tile it overlaps. The folds happen at fixed sample indices
//! (flushes.rs) and, at each, in tile order (render_loop.rs), so the image is bit-identical
//! on any thread count and pass schedule. Every pixel of a plain render has the same count,
//! kept once for the film.
//!
//! Adaptive rendering keeps a second estimate per pixel: samples of even index form the
//! image, samples of odd index (the pixel's own, box-weighted) only decide whether the pixel
//! needs more. The number of image samples then depends only on the odd samples, which are
//! independent of the even ones, so the image stays unbiased (a pixel stopped by its own
//! image samples would not be). The deciding estimate is a plain mean of Y (Welford's mean
//! and Σ(Y − mean)², f32: it only decides), and a pixel's count is its next sample index n
//! ((n + 1)/2 image samples, n/2 deciding ones).

use crate::image::{Image, ImageError};
use crate::scene::sensor::RFilter;

use super::pixel_moments::{fold, FirstMoments, SecondMoments};
use super::splat::Splat;
use super::tile_window::TileWindow;

pub use super::pixel_moments::{PixelSums, LUMINANCE};

/// How samples become pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Reconstruction {
    /// Every sample weighted into the pixels its filter reaches (Mitsuba's film).
    #[default]
    Splat,
    /// Filter importance sampling: independent pixels, each a plain mean.
    Sampled,
}

impl Reconstruction {
    pub fn name(&self) -> &'static str {
        match self {
            Reconstruction::Splat => "splat",
            Reconstruction::Sampled => "sampled",
        }
    }

    pub fn from_name(name: &str) -> Option<Reconstruction> {
        match name {
            "splat" => Some(Reconstruction::Splat),
            "sampled" => Some(Reconstruction::Sampled),
            _ => None,
        }
    }
}

/// A pixel of the finished image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelValue {
    /// R, G, B, Y.
    pub mean: [f64; 4],
    /// Standard error of each (NaN with fewer than 2 samples of its own, or without error
    /// bars).
    pub std_error: [f64; 4],
    /// Samples drawn in this pixel (image samples).
    pub count: u64,
}

impl PixelValue {
    fn of(first: &FirstMoments, second: Option<&SecondMoments>, count: u64) -> PixelValue {
        let std_error = match second {
            Some(s) if count >= 2 => s.variance_of_mean(first).map(f64::sqrt),
            _ => [f64::NAN; 4],
        };
        PixelValue { mean: first.mean(), std_error, count }
    }

    /// The variance of one of its samples, count · stderr² (what a plain mean of `count`
    /// samples with this error would have).
    pub fn sample_variance(&self) -> [f64; 4] {
        self.std_error.map(|s| s * s * self.count as f64)
    }
}

/// Adaptive rendering's deciding estimate of a pixel: Welford's running mean of Y and
/// Σ(Y − mean)² over its n deciding samples (f32; the count is the pixel's).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pilot {
    pub(super) mean: f32,
    pub(super) square: f32,
}

impl Pilot {
    /// Add the deciding sample y, the pixel's n-th (from 1).
    #[inline]
    pub fn add(&mut self, y: f64, n: u32) {
        let (mean, n) = (self.mean as f64, n.max(1) as f64);
        let next = mean + (y - mean) / n;
        self.square = (self.square as f64 + (y - mean) * (y - next)).max(0.0) as f32;
        self.mean = next as f32;
    }

    pub fn mean(&self) -> f64 {
        self.mean as f64
    }

    /// Standard error of the mean of n samples, √(Σ(Y − mean)² / (n(n − 1))); NaN below 2.
    pub fn std_error(&self, n: u32) -> f64 {
        if n < 2 {
            return f64::NAN;
        }
        let n = n as f64;
        (self.square as f64 / (n * (n - 1.0))).sqrt()
    }
}

/// A rectangle of pixels owned by one worker at a time: the store of its own pixels (no
/// margins) and, adaptive, their sample bookkeeping.
#[derive(Clone, Debug)]
pub struct Tile {
    pub x0: u32,
    pub y0: u32,
    pub width: u32,
    pub height: u32,
    /// First moments of each tile pixel, row-major.
    pub(super) first: Vec<FirstMoments>,
    /// Second moments of each tile pixel (empty without error bars).
    pub(super) second: Vec<SecondMoments>,
    /// Adaptive only (else empty): the deciding estimate of each tile pixel,
    pub pilot: Vec<Pilot>,
    /// the samples drawn so far per pixel (image and pilot together: the next sample index),
    pub next_sample: Vec<u32>,
    /// and whether the pixel still takes samples.
    pub active: Vec<bool>,
}

impl Tile {
    /// The empty tile over the rectangle [x0, y0, width, height].
    pub(super) fn empty(rect: [u32; 4], adaptive: bool, error_bars: bool) -> Tile {
        let [x0, y0, width, height] = rect;
        let n = (width * height) as usize;
        let per_pixel = |on: bool| if on { n } else { 0 };
        Tile {
            x0,
            y0,
            width,
            height,
            first: vec![FirstMoments::default(); n],
            second: vec![SecondMoments::default(); per_pixel(error_bars)],
            pilot: vec![Pilot::default(); per_pixel(adaptive)],
            next_sample: vec![0; per_pixel(adaptive)],
            active: vec![true; per_pixel(adaptive)],
        }
    }

    pub fn has_error_bars(&self) -> bool {
        !self.second.is_empty()
    }

    /// Fold the window's sums of the pixels it shares with this tile into the store.
    pub fn fold(&mut self, window: &TileWindow) {
        let (x0, x1) = (self.x0.max(window.x0), (self.x0 + self.width).min(window.x0 + window.width));
        let (y0, y1) = (self.y0.max(window.y0), (self.y0 + self.height).min(window.y0 + window.height));
        if x0 >= x1 || y0 >= y1 {
            return;
        }
        let errors = self.has_error_bars();
        for y in y0..y1 {
            let own = ((y - self.y0) * self.width + (x0 - self.x0)) as usize;
            let theirs = ((y - window.y0) * window.width + (x0 - window.x0)) as usize;
            let n = (x1 - x0) as usize;
            let sums = &window.sums[theirs..theirs + n];
            if errors {
                for ((f, s), part) in self.first[own..own + n].iter_mut().zip(&mut self.second[own..own + n]).zip(sums) {
                    fold(f, Some(s), part);
                }
            } else {
                for (f, part) in self.first[own..own + n].iter_mut().zip(sums) {
                    fold(f, None, part);
                }
            }
        }
    }

    /// Tile pixel i's value, given its image count.
    fn value(&self, i: usize, count: u64) -> PixelValue {
        PixelValue::of(&self.first[i], self.second.get(i), count)
    }
}

#[derive(Clone, Debug)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub tiles: Vec<Tile>,
    /// Tiles per row.
    pub tiles_x: u32,
    pub adaptive: bool,
    /// Set when splatting (None: importance-sampled).
    pub splat: Option<Splat>,
    /// Without adaptive rendering: the samples every pixel has drawn.
    pub samples: u32,
}

pub const TILE_SIZE: u32 = 16;

/// The windows of tiles being rendered at once take at most this much (render_loop.rs).
pub const WINDOW_BUDGET: u64 = 64 << 20;

impl Film {
    /// Bytes the store holds per pixel: the first moments, the second moments with error
    /// bars, and adaptive's deciding estimate, next sample index and active flag.
    pub fn bytes_per_pixel(adaptive: bool, error_bars: bool) -> u64 {
        let mut bytes = std::mem::size_of::<FirstMoments>();
        if error_bars {
            bytes += std::mem::size_of::<SecondMoments>();
        }
        if adaptive {
            bytes += std::mem::size_of::<Pilot>() + std::mem::size_of::<u32>() + std::mem::size_of::<bool>();
        }
        bytes as u64
    }

    /// The splat a film of this filter and reconstruction has (None: importance-sampled).
    pub fn splat_for(filter: RFilter, reconstruction: Reconstruction) -> Option<Splat> {
        Self::splat_of(filter, reconstruction)
    }

    /// Pixels beyond its own a sample of such a film reaches, per side.
    pub fn pad_of(filter: RFilter, reconstruction: Reconstruction) -> u32 {
        Self::splat_of(filter, reconstruction).map_or(0, |s| s.pad())
    }

    /// The splat of the reconstruction (None: importance-sampled, or a filter too wide).
    fn splat_of(filter: RFilter, reconstruction: Reconstruction) -> Option<Splat> {
        match reconstruction {
            Reconstruction::Splat => Splat::new(filter),
            Reconstruction::Sampled => None,
        }
    }

    /// Bytes a render of this film must be able to allocate: the store
    /// (`bytes_per_pixel`), the tiles' bookkeeping, the windows of the tiles in flight (at
    /// most `WINDOW_BUDGET`), and turning it into an image at the end (`to_image`: R, G, B,
    /// plus stderr.R/G/B and spp with error bars, f32). A face that keeps further copies
    /// (an encoder's, numpy arrays) adds them.
    pub fn memory_estimate(width: u32, height: u32, adaptive: bool, error_bars: bool, filter: RFilter, reconstruction: Reconstruction) -> u64 {
        let pad = Self::splat_of(filter, reconstruction).map_or(0, |s| s.pad()) as u64;
        let pixels = width as u64 * height as u64;
        let tiles = (width as u64).div_ceil(TILE_SIZE as u64) * (height as u64).div_ceil(TILE_SIZE as u64);
        let window = (TILE_SIZE as u64 + 2 * pad).pow(2) * std::mem::size_of::<PixelSums>() as u64;
        let windows = (tiles * window).min(WINDOW_BUDGET.max(window));
        let image = pixels * 4 * if error_bars { 7 } else { 3 };
        pixels * Self::bytes_per_pixel(adaptive, error_bars) + tiles * std::mem::size_of::<Tile>() as u64 + windows + image
    }

    /// A film for the filter; `Splat` reconstruction of a filter too wide to splat (more
    /// than `splat::MAX_TAPS` pixels) falls back to `Sampled`. Without `error_bars` only the
    /// first moments are kept (every standard error is then NaN).
    pub fn new(width: u32, height: u32, adaptive: bool, error_bars: bool, filter: RFilter, reconstruction: Reconstruction) -> Film {
        let splat = Self::splat_of(filter, reconstruction);
        let count = (width.div_ceil(TILE_SIZE) * height.div_ceil(TILE_SIZE)) as usize;
        let tiles = (0..count).map(|t| Tile::empty(Self::tile_rect(width, height, t), adaptive, error_bars)).collect();
        Film { width, height, tiles, tiles_x: width.div_ceil(TILE_SIZE), adaptive, splat, samples: 0 }
    }

    /// The rectangle [x0, y0, width, height] of tile `index` of a film of this size (tiles
    /// row-major, `TILE_SIZE` square, clipped at the right and bottom edges).
    pub fn tile_rect(width: u32, height: u32, index: usize) -> [u32; 4] {
        let tiles_x = width.div_ceil(TILE_SIZE).max(1) as usize;
        let (x0, y0) = ((index % tiles_x) as u32 * TILE_SIZE, (index / tiles_x) as u32 * TILE_SIZE);
        [x0, y0, TILE_SIZE.min(width - x0), TILE_SIZE.min(height - y0)]
    }

    pub fn reconstruction(&self) -> Reconstruction {
        if self.splat.is_some() {
            Reconstruction::Splat
        } else {
            Reconstruction::Sampled
        }
    }

    /// Whether the film keeps its pixels' second moments (their standard errors).
    pub fn has_error_bars(&self) -> bool {
        self.tiles.first().is_some_and(Tile::has_error_bars)
    }

    /// Pixels beyond its own a sample reaches, per side.
    pub fn pad(&self) -> u32 {
        self.splat.map_or(0, |s| s.pad())
    }

    /// Image samples of tile pixel i.
    #[inline]
    fn count_of(&self, tile: &Tile, i: usize) -> u32 {
        if self.adaptive {
            tile.next_sample[i].div_ceil(2)
        } else {
            self.samples
        }
    }

    /// The tile of pixel (x, y) and its index there.
    #[inline]
    pub(super) fn locate_mut(&mut self, x: u32, y: u32) -> (&mut Tile, usize) {
        let t = &mut self.tiles[((y / TILE_SIZE) * self.tiles_x + x / TILE_SIZE) as usize];
        let i = ((y - t.y0) * t.width + (x - t.x0)) as usize;
        (t, i)
    }

    pub(super) fn locate(&self, x: u32, y: u32) -> (&Tile, usize) {
        let t = &self.tiles[((y / TILE_SIZE) * self.tiles_x + x / TILE_SIZE) as usize];
        (t, ((y - t.y0) * t.width + (x - t.x0)) as usize)
    }

    /// Every pixel, row-major, computed as it is read (nothing is allocated).
    pub fn pixel_values(&self) -> impl Iterator<Item = PixelValue> + '_ {
        (0..self.height).flat_map(move |y| {
            (0..self.width).map(move |x| {
                let (t, i) = self.locate(x, y);
                t.value(i, self.count_of(t, i) as u64)
            })
        })
    }

    /// Every pixel, row-major.
    pub fn pixels(&self) -> Vec<PixelValue> {
        self.pixel_values().collect()
    }

    /// `channels` f32 values per pixel, row-major, from each pixel's value.
    fn gather<const C: usize>(&self, value: impl Fn(&PixelValue) -> [f32; C]) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.width as usize * self.height as usize * C);
        for p in self.pixel_values() {
            out.extend_from_slice(&value(&p));
        }
        out
    }

    /// Mean RGB, row-major H × W × 3.
    pub fn mean_rgb(&self) -> Vec<f32> {
        self.gather(|e| [e.mean[0] as f32, e.mean[1] as f32, e.mean[2] as f32])
    }

    /// Standard error of the mean per channel, H × W × 3; NaN where a pixel has fewer than
    /// 2 samples (its error is unknown, not zero) or the film has no error bars.
    pub fn stderr_rgb(&self) -> Vec<f32> {
        self.gather(|e| {
            let f = |v: f64| if v.is_finite() { v as f32 } else { f32::NAN };
            [f(e.std_error[0]), f(e.std_error[1]), f(e.std_error[2])]
        })
    }

    /// Image samples per pixel, H × W.
    pub fn counts(&self) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.width as usize * self.height as usize);
        for y in 0..self.height {
            for x in 0..self.width {
                let (t, i) = self.locate(x, y);
                out.push(self.count_of(t, i));
            }
        }
        out
    }

    pub fn pixel_count(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    /// All image samples.
    pub fn total_samples(&self) -> u64 {
        if !self.adaptive {
            return self.samples as u64 * self.pixel_count();
        }
        self.tiles.iter().flat_map(|t| t.next_sample.iter()).map(|&n| n.div_ceil(2) as u64).sum()
    }

    /// Samples drawn, image and pilot.
    pub fn drawn_samples(&self) -> u64 {
        if !self.adaptive {
            return self.samples as u64 * self.pixel_count();
        }
        self.tiles.iter().flat_map(|t| t.next_sample.iter()).map(|&n| n as u64).sum()
    }

    /// The fewest image samples of any pixel.
    pub fn min_spp(&self) -> u64 {
        if !self.adaptive {
            return if self.pixel_count() > 0 { self.samples as u64 } else { 0 };
        }
        self.tiles.iter().flat_map(|t| t.next_sample.iter()).map(|&n| n.div_ceil(2) as u64).min().unwrap_or(0)
    }

    /// Mean luminance of the image.
    pub fn mean_luminance(&self) -> f64 {
        self.tiles.iter().flat_map(|t| t.first.iter()).map(|f| f.mean()[3]).sum::<f64>() / (self.pixel_count() as f64).max(1.0)
    }

    pub fn mean_luminance_of(pixels: &[PixelValue]) -> f64 {
        pixels.iter().map(|e| e.mean[3]).sum::<f64>() / (pixels.len() as f64).max(1.0)
    }

    /// Mean over pixels of the relative standard error of luminance, s_Y/Y, over pixels
    /// with Y > 0 and at least 2 samples; NaN when there are none (e.g. at 1 spp).
    pub fn mean_relative_stderr(&self) -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for e in self.pixel_values() {
            let (y, s) = (e.mean[3], e.std_error[3]);
            if y > 0.0 && s.is_finite() && e.count >= 2 {
                sum += s / y;
                n += 1;
            }
        }
        if n == 0 {
            f64::NAN
        } else {
            sum / n as f64
        }
    }

    /// The image as R, G, B plus, with `with_error`, the channels `stderr.R`, `stderr.G`,
    /// `stderr.B` (standard error of each pixel's mean) and `spp` (its sample count),
    /// written straight from the store (one allocation: the image).
    pub fn to_image(&self, with_error: bool) -> Result<Image, ImageError> {
        let (w, h) = (self.width as usize, self.height as usize);
        if !with_error {
            return Image::rgb(w, h, self.mean_rgb());
        }
        let f = |v: f64| if v.is_finite() { v as f32 } else { f32::NAN };
        let data = self.gather(|e| {
            let (m, s) = (e.mean, e.std_error);
            [m[0] as f32, m[1] as f32, m[2] as f32, f(s[0]), f(s[1]), f(s[2]), e.count as f32]
        });
        let names = ["R", "G", "B", "stderr.R", "stderr.G", "stderr.B", "spp"].map(String::from).to_vec();
        Image::from_data(w, h, names, data)
    }
}
