//! A finished lane's sample into the tile's window, as the scalar `render_tile` adds it:
//! L (non-finite → 0) as (R, G, B, Y) in f64, Y = 0.2127 R + 0.7152 G + 0.0722 B, splatted
//! with the filter's separable weights w(x − cₚ) into every pixel p it reaches
//! (render/splat.rs) or, for the box filter and the filter-importance-sampled film, added
//! to its own pixel with weight 1 (the filter weight is already in L).
//! Lane by lane: the f64 window sums are the film's, shared with the scalar kernel.

use glam::Vec3;

use crate::render::film::LUMINANCE;
use crate::render::splat::Splat;
use crate::render::tile_window::TileWindow;

/// Add tile pixel `i`'s sample at window position `position` with radiance `l`.
#[inline(always)]
pub fn finish_sample(splat: Option<&Splat>, window: &mut TileWindow, i: u32, position: [f32; 2], l: Vec3) {
    let l = if l.is_finite() { l.as_dvec3() } else { glam::DVec3::ZERO };
    let v = [l.x, l.y, l.z, LUMINANCE[0] * l.x + LUMINANCE[1] * l.y + LUMINANCE[2] * l.z];
    match splat {
        Some(sp) if !sp.is_box() => window.add_splat(sp, position[0] as f64, position[1] as f64, v),
        _ => window.add_own(i as usize, 1.0, v),
    }
}
