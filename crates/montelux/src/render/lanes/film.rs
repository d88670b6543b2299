//! A finished lane's sample into the tile's window, as the scalar `render_tile` adds it:
//! L (non-finite → 0) as (R, G, B, Y) in f64 (tile_window.rs `sample_values`), splatted
//! with the filter's separable weights w(x − cₚ) into every pixel p it reaches
//! (render/splat.rs) or, for the box filter and the filter-importance-sampled film, added
//! to its own pixel with weight 1 (the filter weight is already in L); the render's
//! companion films (render/companion.rs) get their values of the same sample at the same
//! place. Adaptive sampling's odd samples go to the pixel's pilot estimate instead.
//! Lane by lane: the f64 window sums are the film's, shared with the scalar kernel.

use glam::Vec3;

use crate::render::companion::Companion;
use crate::render::film::Tile;
use crate::render::splat::Splat;
use crate::render::tile_window::{sample_values, TileWindow};

/// Add tile pixel `i`'s sample at window position `position`: radiance `l` (the sensor's
/// weight included) times the filter weight `weight`, and its companions' values.
#[inline(always)]
pub fn finish_sample(splat: Option<&Splat>, window: &mut TileWindow, companions: &[Companion], i: u32, position: [f32; 2], l: Vec3, weight: f32) {
    window.add_sample(splat, i as usize, position, sample_values(l * weight));
    for (c, w) in companions.iter().zip(window.companions.iter_mut()) {
        w.add_sample(splat, i as usize, position, sample_values(c.value(l) * weight));
    }
}

/// Add sample `s` (odd) of tile pixel `i`, radiance `l`, to the pixel's pilot estimate of
/// adaptive sampling (its luminance, the pilot's sample ⌈s/2⌉).
#[inline(always)]
pub fn finish_pilot(tile: &mut Tile, i: u32, s: u32, l: Vec3) {
    tile.pilot[i as usize].add(sample_values(l)[3], s.div_ceil(2));
}
