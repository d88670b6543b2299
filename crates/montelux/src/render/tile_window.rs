//! A tile's window: the f64 sums (a RatioEstimate of R, G, B, Y per pixel, mc/ratio.rs) of
//! the samples a worker draws in one tile over one span of sample indices, for every pixel
//! they reach: the tile grown by the filter's reach (splat.rs, ⌈r − ½⌉ pixels a side),
//! clipped to the film. It lives only while the tile renders; the render loop then folds it
//! into the store of each tile it overlaps (pixel_moments.rs) and reuses it.
//!
//! Samples are added sample index first, then pixel (render_loop.rs), so a window's sums
//! are a function of the tile and the span alone.

use glam::Vec3;

use super::pixel_moments::{PixelSums, LUMINANCE};
use super::splat::{Splat, MAX_TAPS};

/// A sample's radiance L as the window's (R, G, B, Y) in f64 (non-finite → 0), Y = the
/// film's luminance of L.
#[inline(always)]
pub fn sample_values(l: Vec3) -> [f64; 4] {
    let l = if l.is_finite() { l.as_dvec3() } else { glam::DVec3::ZERO };
    [l.x, l.y, l.z, LUMINANCE[0] * l.x + LUMINANCE[1] * l.y + LUMINANCE[2] * l.z]
}

#[derive(Clone, Debug, Default)]
pub struct TileWindow {
    /// The window [x0, x0 + width) × [y0, y0 + height) of the film.
    pub x0: u32,
    pub y0: u32,
    pub width: u32,
    pub height: u32,
    /// The tile it belongs to: its origin and width.
    tile_x0: u32,
    tile_y0: u32,
    tile_width: u32,
    /// Sums of every window pixel, row-major.
    pub sums: Vec<PixelSums>,
    /// Whether any sample was added since `reset`.
    pub touched: bool,
    /// The same tile's windows of the companion films of the render (companion.rs), if any.
    pub companions: Vec<TileWindow>,
}

impl TileWindow {
    /// Pixels of the window of a tile, the largest with this pad.
    pub fn largest_cells(tile_size: u32, pad: u32) -> usize {
        ((tile_size + 2 * pad) as usize).pow(2)
    }

    /// Empty sums over the window of the tile `[x0, x0 + width) × [y0, y0 + height)` on a
    /// film of `film_width` × `film_height` with `pad` pixels of reach.
    pub fn reset(&mut self, tile: [u32; 4], pad: u32, film_width: u32, film_height: u32) {
        let [tile_x0, tile_y0, tile_width, tile_height] = tile;
        let (x0, y0) = (tile_x0.saturating_sub(pad), tile_y0.saturating_sub(pad));
        let (x1, y1) = ((tile_x0 + tile_width + pad).min(film_width), (tile_y0 + tile_height + pad).min(film_height));
        (self.x0, self.y0, self.width, self.height) = (x0, y0, x1 - x0, y1 - y0);
        (self.tile_x0, self.tile_y0, self.tile_width) = (tile_x0, tile_y0, tile_width);
        let cells = (self.width * self.height) as usize;
        self.sums.clear();
        self.sums.resize(cells, PixelSums::new());
        self.touched = false;
        for c in &mut self.companions {
            c.reset(tile, pad, film_width, film_height);
        }
    }

    /// Window index of tile pixel i.
    #[inline]
    fn own(&self, i: usize) -> usize {
        let (dx, dy) = (self.tile_x0 - self.x0 + i as u32 % self.tile_width, self.tile_y0 - self.y0 + i as u32 / self.tile_width);
        (dy * self.width + dx) as usize
    }

    /// Tile pixel i's sample with its own weight w only (importance-sampled film; box).
    #[inline]
    pub fn add_own(&mut self, i: usize, w: f64, v: [f64; 4]) {
        let k = self.own(i);
        self.sums[k].add(w, v);
        self.touched = true;
    }

    /// A sample with values `v` at film position `pos` (window pixels) of tile pixel i: splatted
    /// (`splat`, not the box), else into its own pixel with weight 1 (the filter weight, if
    /// any, already in v).
    #[inline]
    pub fn add_sample(&mut self, splat: Option<&Splat>, i: usize, pos: [f32; 2], v: [f64; 4]) {
        match splat {
            Some(sp) if !sp.is_box() => self.add_splat(sp, pos[0] as f64, pos[1] as f64, v),
            _ => self.add_own(i, 1.0, v),
        }
    }

    /// A sample at film position (x, y) into every window pixel the filter reaches. Where
    /// the CPU has AVX2 the same code runs compiled for it (four f64 channels per
    /// instruction): the same IEEE operations in the same order, without FMA, so the sums
    /// are bit-identical on either path.
    #[inline]
    pub fn add_splat(&mut self, splat: &Splat, x: f64, y: f64, v: [f64; 4]) {
        #[cfg(target_arch = "x86_64")]
        if crate::geometry::bvh8::has_avx2() {
            // SAFETY: the CPU has AVX2 (detected at run time).
            unsafe { self.add_splat_avx2(splat, x, y, v) };
            return;
        }
        self.add_splat_lanewise(splat, x, y, v);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn add_splat_avx2(&mut self, splat: &Splat, x: f64, y: f64, v: [f64; 4]) {
        self.add_splat_lanewise(splat, x, y, v);
    }

    #[inline(always)]
    fn add_splat_lanewise(&mut self, splat: &Splat, x: f64, y: f64, v: [f64; 4]) {
        let (mut wx, mut wy) = ([0.0; MAX_TAPS], [0.0; MAX_TAPS]);
        let (fx, nx) = splat.axis(x, self.x0, self.x0 + self.width, &mut wx);
        let (fy, ny) = splat.axis(y, self.y0, self.y0 + self.height, &mut wy);
        for (j, &wy) in wy[..ny].iter().enumerate() {
            if wy <= 0.0 {
                continue;
            }
            let row = ((fy - self.y0 + j as u32) * self.width + (fx - self.x0)) as usize;
            for (k, &wx) in wx[..nx].iter().enumerate() {
                self.sums[row + k].add(wx * wy, v);
            }
        }
        self.touched = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::sensor::RFilter;

    /// The AVX2 copy of the splat and the portable one leave bit-identical sums (PartialEq
    /// on f64 fields: every bit of every pixel), for every filter, at windows clipped by
    /// the film's edges, with values of very different sizes.
    #[test]
    fn render_tile_window_splat_same_bits_on_every_isa_path() {
        #[cfg(target_arch = "x86_64")]
        if !crate::geometry::bvh8::has_avx2() {
            eprintln!("SKIP: no AVX2 here, only the portable copy exists");
            return;
        }
        let mut rng = crate::mc::rng::Pcg32::new(7, 3);
        for filter in super::super::filter::TEST_FILTERS.into_iter().chain([RFilter::Gaussian { stddev: 1.7 }]) {
            let splat = Splat::new(filter).unwrap();
            for tile in [[0, 0, 16, 16], [16, 8, 16, 16], [40, 30, 8, 10]] {
                let (mut portable, mut dispatched) = (TileWindow::default(), TileWindow::default());
                portable.reset(tile, splat.pad(), 48, 40);
                dispatched.reset(tile, splat.pad(), 48, 40);
                for _ in 0..2000 {
                    let x = tile[0] as f64 + tile[2] as f64 * rng.next_f64();
                    let y = tile[1] as f64 + tile[3] as f64 * rng.next_f64();
                    let scale = 10f64.powi((rng.next_f64() * 8.0) as i32 - 4);
                    let v = std::array::from_fn(|_| scale * rng.next_f64());
                    portable.add_splat_lanewise(&splat, x, y, v);
                    dispatched.add_splat(&splat, x, y, v);
                }
                assert!(portable.sums == dispatched.sums, "{filter:?} tile {tile:?}");
                assert!(portable.sums.iter().any(|s| s.weight_sum() > 0.0));
            }
        }
    }
}
