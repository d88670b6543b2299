//! The film: every pixel accumulates an Estimate (Welford, f64) of its weighted samples
//! w·L in R, G, B and luminance Y = 0.2126 R + 0.7152 G + 0.0722 B, so the image comes with
//! a per-pixel standard error s/√n and sample count n. Stored in tiles so that threads own
//! disjoint pixels; a pixel's samples are always added in sample-index order, so its value
//! is the same whichever thread or pass schedule produced it.
//!
//! Adaptive rendering keeps two estimates per pixel: samples of even index form the image,
//! samples of odd index only decide whether the pixel needs more. The number of image
//! samples then depends only on the odd samples, which are independent of the even ones,
//! so the image mean stays unbiased (a pixel stopped by its own image samples would not be).

use crate::image::{Image, ImageError};
use crate::mc::estimate::EstimateN;

/// Luminance weights of linear sRGB (Rec. 709 Y).
pub const LUMINANCE: [f64; 3] = [0.212671, 0.715160, 0.072169];

pub type PixelEstimate = EstimateN<4>;

/// A rectangle of pixels owned by one worker at a time.
#[derive(Clone, Debug)]
pub struct Tile {
    pub x0: u32,
    pub y0: u32,
    pub width: u32,
    pub height: u32,
    /// The image estimate of each pixel, row-major within the tile.
    pub pixels: Vec<PixelEstimate>,
    /// Adaptive rendering: the deciding estimate (odd samples) of each pixel.
    pub pilot: Vec<PixelEstimate>,
    /// Samples drawn so far per pixel (image and pilot together): the next sample index.
    pub next_sample: Vec<u32>,
    /// Whether the pixel still takes samples.
    pub active: Vec<bool>,
}

#[derive(Clone, Debug)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub tiles: Vec<Tile>,
    pub adaptive: bool,
}

pub const TILE_SIZE: u32 = 16;

impl Film {
    pub fn new(width: u32, height: u32, adaptive: bool) -> Film {
        let mut tiles = Vec::new();
        for y0 in (0..height).step_by(TILE_SIZE as usize) {
            for x0 in (0..width).step_by(TILE_SIZE as usize) {
                let (w, h) = (TILE_SIZE.min(width - x0), TILE_SIZE.min(height - y0));
                let n = (w * h) as usize;
                tiles.push(Tile {
                    x0,
                    y0,
                    width: w,
                    height: h,
                    pixels: vec![PixelEstimate::new(); n],
                    pilot: if adaptive { vec![PixelEstimate::new(); n] } else { Vec::new() },
                    next_sample: vec![0; n],
                    active: vec![true; n],
                });
            }
        }
        Film { width, height, tiles, adaptive }
    }

    /// Visit every pixel as (x, y, image estimate).
    pub fn for_each_pixel(&self, mut f: impl FnMut(u32, u32, &PixelEstimate)) {
        for t in &self.tiles {
            for (i, e) in t.pixels.iter().enumerate() {
                let (dx, dy) = (i as u32 % t.width, i as u32 / t.width);
                f(t.x0 + dx, t.y0 + dy, e);
            }
        }
    }

    fn gather(&self, channels: usize, value: impl Fn(&PixelEstimate) -> [f32; 4]) -> Vec<f32> {
        let mut out = vec![0.0f32; (self.width * self.height) as usize * channels];
        self.for_each_pixel(|x, y, e| {
            let v = value(e);
            let i = (y * self.width + x) as usize * channels;
            out[i..i + channels].copy_from_slice(&v[..channels]);
        });
        out
    }

    /// Mean RGB, row-major H × W × 3.
    pub fn mean_rgb(&self) -> Vec<f32> {
        self.gather(3, |e| {
            let m = e.mean();
            [m[0] as f32, m[1] as f32, m[2] as f32, 0.0]
        })
    }

    /// Standard error of the mean per channel, H × W × 3; NaN where a pixel has fewer than
    /// 2 samples (its error is unknown, not zero).
    pub fn stderr_rgb(&self) -> Vec<f32> {
        self.gather(3, |e| {
            if e.count() < 2 {
                return [f32::NAN; 4];
            }
            let s = e.std_error();
            let f = |v: f64| if v.is_finite() { v as f32 } else { f32::NAN };
            [f(s[0]), f(s[1]), f(s[2]), 0.0]
        })
    }

    /// Image samples per pixel, H × W.
    pub fn counts(&self) -> Vec<u32> {
        self.gather(1, |e| [e.count() as f32, 0.0, 0.0, 0.0]).into_iter().map(|c| c as u32).collect()
    }

    /// All image samples.
    pub fn total_samples(&self) -> u64 {
        self.tiles.iter().flat_map(|t| t.pixels.iter()).map(|e| e.count()).sum()
    }

    /// Samples drawn, image and pilot.
    pub fn drawn_samples(&self) -> u64 {
        self.tiles.iter().flat_map(|t| t.next_sample.iter()).map(|&n| n as u64).sum()
    }

    /// The fewest image samples of any pixel.
    pub fn min_spp(&self) -> u64 {
        self.tiles.iter().flat_map(|t| t.pixels.iter()).map(|e| e.count()).min().unwrap_or(0)
    }

    /// Mean luminance of the image.
    pub fn mean_luminance(&self) -> f64 {
        let n = (self.width as f64 * self.height as f64).max(1.0);
        self.tiles.iter().flat_map(|t| t.pixels.iter()).map(|e| e.mean()[3]).sum::<f64>() / n
    }

    /// Mean over pixels of the relative standard error of luminance, s_Y/Y, over pixels
    /// with Y > 0 and at least 2 samples; NaN when there are none (e.g. at 1 spp).
    pub fn mean_relative_stderr(&self) -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for e in self.tiles.iter().flat_map(|t| t.pixels.iter()) {
            let y = e.mean()[3];
            let s = e.std_error()[3];
            if y > 0.0 && s.is_finite() && e.count() >= 2 {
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
        if !with_error {
            return Image::rgb(w, h, self.mean_rgb());
        }
        let (mean, err, counts) = (self.mean_rgb(), self.stderr_rgb(), self.counts());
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
