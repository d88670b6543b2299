//! A majorant grid (skeleton: filled in by the volumes work).

use glam::Vec3;

use crate::scene::volumes::Volume;

/// Upper bounds of a volume's values (times a scale) over coarse cells of its unit cube.
#[derive(Clone, Debug, PartialEq)]
pub struct MajorantGrid {
    max: f32,
}

impl MajorantGrid {
    /// The grid of `volume`'s values times `scale`.
    pub fn build(volume: &Volume, scale: f32) -> MajorantGrid {
        MajorantGrid { max: volume.max() * scale }
    }
    /// The largest majorant.
    pub fn max(&self) -> f32 {
        self.max
    }
    /// Walk the cells the ray o + t·d (world space) crosses for t in [t0, t1), in order:
    /// `f(t_enter, t_exit, majorant)`; stop when f returns false.
    pub fn walk(&self, o: Vec3, d: Vec3, t0: f32, t1: f32, mut f: impl FnMut(f32, f32, f32) -> bool) {
        let _ = (o, d);
        f(t0, t1, self.max);
    }
}
