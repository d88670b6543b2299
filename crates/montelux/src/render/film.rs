//! The film. A pixel's value is Mitsuba 3's estimator Σ wᵢLᵢ / Σ wᵢ over the camera samples
//! that reach it, kept as a `RatioEstimate` (mc/ratio.rs) of R, G, B and luminance
//! Y = 0.2126 R + 0.7152 G + 0.0722 B, so every pixel comes with a standard error (delta
//! method) and its sample count. Two reconstructions:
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
//! Tiles: a worker owns a tile's pixels and a window of sums reaching the filter radius
//! beyond them. Samples are added sample index first, then pixel, so a window's sums do not
//! depend on how the passes split the sample indices, and the image adds the windows in
//! tile order: it is bit-identical on any thread count and pass schedule.
//!
//! Adaptive rendering keeps a second estimate per pixel: samples of even index form the
//! image, samples of odd index (the pixel's own, box-weighted) only decide whether the pixel
//! needs more. The number of image samples then depends only on the odd samples, which are
//! independent of the even ones, so the image stays unbiased (a pixel stopped by its own
//! image samples would not be).

use crate::image::{Image, ImageError};
use crate::mc::ratio::RatioEstimate;
use crate::scene::sensor::RFilter;

use super::splat::{Splat, MAX_TAPS};

/// Luminance weights of linear sRGB (Rec. 709 Y).
pub const LUMINANCE: [f64; 3] = [0.212671, 0.715160, 0.072169];

pub type PixelSums = RatioEstimate<4>;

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
    /// Standard error of each (NaN with fewer than 2 samples of its own).
    pub std_error: [f64; 4],
    /// Samples drawn in this pixel (image samples).
    pub count: u64,
}

impl PixelValue {
    fn of(sums: &PixelSums, count: u64) -> PixelValue {
        let std_error = if count < 2 { [f64::NAN; 4] } else { sums.std_error() };
        PixelValue { mean: sums.mean(), std_error, count }
    }

    /// The variance of one of its samples, count · stderr² (what a plain mean of `count`
    /// samples with this error would have).
    pub fn sample_variance(&self) -> [f64; 4] {
        self.std_error.map(|s| s * s * self.count as f64)
    }
}

/// A rectangle of pixels owned by one worker at a time, with its window of sums.
#[derive(Clone, Debug)]
pub struct Tile {
    pub x0: u32,
    pub y0: u32,
    pub width: u32,
    pub height: u32,
    /// The window [wx0, wx0 + ww) × [wy0, wy0 + wh): the tile grown by the filter's reach,
    /// clipped to the film.
    wx0: u32,
    wy0: u32,
    ww: u32,
    wh: u32,
    /// Sums of every window pixel, row-major.
    sums: Vec<PixelSums>,
    /// Image samples drawn in each tile pixel.
    pub count: Vec<u32>,
    /// Adaptive rendering: the deciding estimate (odd samples) of each tile pixel.
    pub pilot: Vec<PixelSums>,
    /// Samples drawn so far per pixel (image and pilot together): the next sample index.
    pub next_sample: Vec<u32>,
    /// Whether the pixel still takes samples.
    pub active: Vec<bool>,
}

impl Tile {
    /// Window index of tile pixel i.
    #[inline]
    fn own(&self, i: usize) -> usize {
        let (dx, dy) = (self.x0 - self.wx0 + i as u32 % self.width, self.y0 - self.wy0 + i as u32 / self.width);
        (dy * self.ww + dx) as usize
    }

    /// Tile pixel i's sample with its own weight w only (importance-sampled film; box).
    #[inline]
    pub fn add_own(&mut self, i: usize, w: f64, v: [f64; 4]) {
        let k = self.own(i);
        self.sums[k].add(w, v);
        self.count[i] += 1;
    }

    /// Tile pixel i's sample at film position (x, y) into every pixel the filter reaches.
    #[inline]
    pub fn add_splat(&mut self, splat: &Splat, i: usize, x: f64, y: f64, v: [f64; 4]) {
        let (mut wx, mut wy) = ([0.0; MAX_TAPS], [0.0; MAX_TAPS]);
        let (fx, nx) = splat.axis(x, self.wx0, self.wx0 + self.ww, &mut wx);
        let (fy, ny) = splat.axis(y, self.wy0, self.wy0 + self.wh, &mut wy);
        for (j, &wy) in wy[..ny].iter().enumerate() {
            if wy <= 0.0 {
                continue;
            }
            let row = ((fy - self.wy0 + j as u32) * self.ww + (fx - self.wx0)) as usize;
            for (k, &wx) in wx[..nx].iter().enumerate() {
                self.sums[row + k].add(wx * wy, v);
            }
        }
        self.count[i] += 1;
    }

    /// Tile pixel i's current image sums (its own window cell; final only once merged with
    /// the neighbouring tiles' windows, see `Film::pixels`).
    pub fn own_sums(&self, i: usize) -> &PixelSums {
        &self.sums[self.own(i)]
    }
}

#[derive(Clone, Debug)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub tiles: Vec<Tile>,
    pub adaptive: bool,
    /// Set when splatting (None: importance-sampled).
    pub splat: Option<Splat>,
}

pub const TILE_SIZE: u32 = 16;

impl Film {
    /// A film for the filter; `Splat` reconstruction of a filter too wide to splat (more
    /// than `splat::MAX_TAPS` pixels) falls back to `Sampled`.
    /// Bytes the film of `new` will hold, plus what turning it into an image takes at the
    /// end (the pixel values and the output channels): what a render must be able to
    /// allocate. Exact for the tiles (their windows are ww(column) × wh(row)).
    pub fn memory_estimate(width: u32, height: u32, adaptive: bool, filter: RFilter, reconstruction: Reconstruction) -> u64 {
        let pad = match reconstruction {
            Reconstruction::Splat => Splat::new(filter).map_or(0, |s| s.pad()),
            Reconstruction::Sampled => 0,
        };
        let spans = |len: u32| -> u64 { (0..len).step_by(TILE_SIZE as usize).map(|a| ((a + TILE_SIZE + pad).min(len) - a.saturating_sub(pad)) as u64).sum() };
        let window_pixels = spans(width) * spans(height);
        let pixels = width as u64 * height as u64;
        let sums = std::mem::size_of::<PixelSums>() as u64;
        let per_pixel = 4 + 4 + 1 + if adaptive { sums } else { 0 };
        // the end: PixelValue per pixel, then R G B, stderr.R/G/B, spp as f32
        let finish = pixels * (std::mem::size_of::<PixelValue>() as u64 + 7 * 4 * 2);
        window_pixels * sums + pixels * per_pixel + finish
    }

    pub fn new(width: u32, height: u32, adaptive: bool, filter: RFilter, reconstruction: Reconstruction) -> Film {
        let splat = match reconstruction {
            Reconstruction::Splat => Splat::new(filter),
            Reconstruction::Sampled => None,
        };
        let pad = splat.map_or(0, |s| s.pad());
        let mut tiles = Vec::new();
        for y0 in (0..height).step_by(TILE_SIZE as usize) {
            for x0 in (0..width).step_by(TILE_SIZE as usize) {
                let (w, h) = (TILE_SIZE.min(width - x0), TILE_SIZE.min(height - y0));
                let n = (w * h) as usize;
                let (wx0, wy0) = (x0.saturating_sub(pad), y0.saturating_sub(pad));
                let (ww, wh) = ((x0 + w + pad).min(width) - wx0, (y0 + h + pad).min(height) - wy0);
                tiles.push(Tile {
                    x0,
                    y0,
                    width: w,
                    height: h,
                    wx0,
                    wy0,
                    ww,
                    wh,
                    sums: vec![PixelSums::new(); (ww * wh) as usize],
                    count: vec![0; n],
                    pilot: if adaptive { vec![PixelSums::new(); n] } else { Vec::new() },
                    next_sample: vec![0; n],
                    active: vec![true; n],
                });
            }
        }
        Film { width, height, tiles, adaptive, splat }
    }

    pub fn reconstruction(&self) -> Reconstruction {
        if self.splat.is_some() {
            Reconstruction::Splat
        } else {
            Reconstruction::Sampled
        }
    }

    /// Every pixel, row-major: the tiles' windows added in tile order.
    pub fn pixels(&self) -> Vec<PixelValue> {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut sums = vec![PixelSums::new(); w * h];
        let mut counts = vec![0u64; w * h];
        for t in &self.tiles {
            for (k, s) in t.sums.iter().enumerate() {
                let (x, y) = (t.wx0 as usize + k % t.ww as usize, t.wy0 as usize + k / t.ww as usize);
                sums[y * w + x].merge(s);
            }
            for (i, &c) in t.count.iter().enumerate() {
                let (x, y) = ((t.x0 + i as u32 % t.width) as usize, (t.y0 + i as u32 / t.width) as usize);
                counts[y * w + x] = c as u64;
            }
        }
        sums.iter().zip(&counts).map(|(s, &c)| PixelValue::of(s, c)).collect()
    }

    fn gather(pixels: &[PixelValue], channels: usize, value: impl Fn(&PixelValue) -> [f32; 4]) -> Vec<f32> {
        let mut out = Vec::with_capacity(pixels.len() * channels);
        for p in pixels {
            out.extend_from_slice(&value(p)[..channels]);
        }
        out
    }

    /// Mean RGB, row-major H × W × 3.
    pub fn mean_rgb(&self) -> Vec<f32> {
        Self::mean_rgb_of(&self.pixels())
    }

    fn mean_rgb_of(pixels: &[PixelValue]) -> Vec<f32> {
        Self::gather(pixels, 3, |e| [e.mean[0] as f32, e.mean[1] as f32, e.mean[2] as f32, 0.0])
    }

    /// Standard error of the mean per channel, H × W × 3; NaN where a pixel has fewer than
    /// 2 samples (its error is unknown, not zero).
    pub fn stderr_rgb(&self) -> Vec<f32> {
        Self::stderr_rgb_of(&self.pixels())
    }

    fn stderr_rgb_of(pixels: &[PixelValue]) -> Vec<f32> {
        Self::gather(pixels, 3, |e| {
            let f = |v: f64| if v.is_finite() { v as f32 } else { f32::NAN };
            [f(e.std_error[0]), f(e.std_error[1]), f(e.std_error[2]), 0.0]
        })
    }

    /// Image samples per pixel, H × W.
    pub fn counts(&self) -> Vec<u32> {
        let mut out = vec![0u32; (self.width * self.height) as usize];
        for t in &self.tiles {
            for (i, &c) in t.count.iter().enumerate() {
                out[((t.y0 + i as u32 / t.width) * self.width + t.x0 + i as u32 % t.width) as usize] = c;
            }
        }
        out
    }

    /// All image samples.
    pub fn total_samples(&self) -> u64 {
        self.tiles.iter().flat_map(|t| t.count.iter()).map(|&c| c as u64).sum()
    }

    /// Samples drawn, image and pilot.
    pub fn drawn_samples(&self) -> u64 {
        self.tiles.iter().flat_map(|t| t.next_sample.iter()).map(|&n| n as u64).sum()
    }

    /// The fewest image samples of any pixel.
    pub fn min_spp(&self) -> u64 {
        self.tiles.iter().flat_map(|t| t.count.iter()).map(|&c| c as u64).min().unwrap_or(0)
    }

    /// Mean luminance of the image.
    pub fn mean_luminance(&self) -> f64 {
        Self::mean_luminance_of(&self.pixels())
    }

    pub fn mean_luminance_of(pixels: &[PixelValue]) -> f64 {
        pixels.iter().map(|e| e.mean[3]).sum::<f64>() / (pixels.len() as f64).max(1.0)
    }

    /// Mean over pixels of the relative standard error of luminance, s_Y/Y, over pixels
    /// with Y > 0 and at least 2 samples; NaN when there are none (e.g. at 1 spp).
    pub fn mean_relative_stderr(&self) -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for e in self.pixels() {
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
    /// `stderr.B` (standard error of each pixel's mean) and `spp` (its sample count).
    pub fn to_image(&self, with_error: bool) -> Result<Image, ImageError> {
        let (w, h) = (self.width as usize, self.height as usize);
        let pixels = self.pixels();
        if !with_error {
            return Image::rgb(w, h, Self::mean_rgb_of(&pixels));
        }
        let (mean, err, counts) = (Self::mean_rgb_of(&pixels), Self::stderr_rgb_of(&pixels), self.counts());
        let mut data = Vec::with_capacity(w * h * 7);
        for i in 0..w * h {
            data.extend_from_slice(&mean[3 * i..3 * i + 3]);
            data.extend_from_slice(&err[3 * i..3 * i + 3]);
            data.push(counts[i] as f32);
        }
        let names = ["R", "G", "B", "stderr.R", "stderr.G", "stderr.B", "spp"].map(String::from).to_vec();
        Image::from_data(w, h, names, data)
    }
}
