//! A finished lane's sample into the tile's window, as the scalar `render_tile` adds it:
//! L (non-finite → 0) as (R, G, B, Y) in f64, Y = 0.2127 R + 0.7152 G + 0.0722 B, splatted
//! with the filter's separable weights w(x − cₚ) into every pixel p it reaches
//! (render/splat.rs) or, for the box filter and the filter-importance-sampled film, added
//! to its own pixel with weight 1 (the filter weight is already in L).
//! Adaptive sampling's odd samples go to the pixel's pilot estimate instead.
//! Lane by lane: the f64 window sums are the film's, shared with the scalar kernel.

use glam::Vec3;

use crate::render::film::{Tile, LUMINANCE};
use crate::render::splat::Splat;
use crate::render::tile_window::TileWindow;

/// L as the window's (R, G, B, Y) in f64 (non-finite → 0).
#[inline(always)]
fn values(l: Vec3) -> [f64; 4] {
    let l = if l.is_finite() { l.as_dvec3() } else { glam::DVec3::ZERO };
    [l.x, l.y, l.z, LUMINANCE[0] * l.x + LUMINANCE[1] * l.y + LUMINANCE[2] * l.z]
}

/// Add tile pixel `i`'s sample at window position `position` with radiance `l`.
#[inline(always)]
pub fn finish_sample(splat: Option<&Splat>, window: &mut TileWindow, i: u32, position: [f32; 2], l: Vec3) {
    let v = values(l);
    match splat {
        Some(sp) if !sp.is_box() => window.add_splat(sp, position[0] as f64, position[1] as f64, v),
        _ => window.add_own(i as usize, 1.0, v),
    }
}

/// Add sample `s` (odd) of tile pixel `i`, radiance `l`, to the pixel's pilot estimate of
/// adaptive sampling (its luminance, the pilot's sample ⌈s/2⌉).
#[inline(always)]
pub fn finish_pilot(tile: &mut Tile, i: u32, s: u32, l: Vec3) {
    tile.pilot[i as usize].add(values(l)[3], s.div_ceil(2));
}
