//! A majorant grid: upper bounds σ̄ of a volume's values (times a scale) over the cells of a
//! coarse grid of its unit cube, so that distance sampling by delta / ratio tracking pays
//! for the density where the ray is, not for the densest voxel of the whole volume.
//!
//! Cells. A grid of r_x × r_y × r_z voxels gets n_a = clamp(⌈r_a / 8⌉, 1, 64) cells per
//! axis a: about 8³ voxels a cell (a trilinear cell bound then spans ~11 voxels a side, so
//! a bound is rarely more than a voxel's reach looser than the data), at most 64³ cells
//! (1 MiB, cheap to build and to keep in cache beside a grid of up to 512³ voxels; a larger
//! grid gets proportionally coarser cells). Cell c of axis a covers the unit-cube interval
//! [c, c + 1)/n_a; its bound is the largest channel of every voxel a lookup in it can
//! read, with the wrap mode applied to the index (gridvolume.rs):
//!   `trilinear`: indices ⌊u r − ½⌋ and ⌊u r − ½⌋ + 1 for u in the interval,
//!   `nearest`:   index ⌊u r⌋,
//! widened by one voxel on each side, so that the rounding of a cell crossing (the ray is
//! walked in f32) or of the lookup's own coordinates can never leave a point with a value
//! above its segment's bound. The 3-D maxima are separable (max over x, then y, then z), so
//! building costs about 1.5 reads per voxel (50 ms for 256³ voxels). The one-voxel margin
//! holds while the rounding of a world position (|p|·1.2·10⁻⁷) stays below a voxel, i.e.
//! for a volume not placed 10⁶ of its voxels away from the world origin. Each bound is
//! σ̄ = scale·M·(1 + 10⁻⁵) + 2⁻¹²⁶ for M > 0 (0 otherwise): a trilinear value is a convex
//! combination of voxels, but in f32 one that may exceed M by a few ulps (≤ 10⁻⁶ relative
//! for normal numbers; among subnormals an ulp is 2⁻¹⁴⁹ absolute, which the smallest normal
//! number 2⁻¹²⁶ covers, a case the fuzzer found); the two keep σ̄ ≥ σ_t exactly, at no
//! measurable cost. The whole-volume bound `max` is the same of the data's
//! maximum (a grid's `max_value` is ignored here: the bound comes from the voxels).
//!
//! Walk. The ray x(t) = o + t·d (world space, d of any length) is mapped to the unit cube
//! without normalising d, u(t) = L·o + t·(L·d), so t is the same parameter in both. The
//! part of [t₀, t₁) inside the unit cube is traversed cell by cell by a 3-D DDA
//! (Amanatides & Woo; each crossing computed from its plane, not accumulated); the parts
//! before and after it get the whole-volume bound `max` (values outside the cube come from
//! the wrap mode, bounded by the data's maximum). Segments are contiguous, in order, cover
//! [t₀, t₁) exactly (empty ones are skipped), and the walk stops when f returns false. A
//! constant volume is one segment [t₀, t₁) with σ̄ = max(0, scale·max channel), exact.

use std::fmt;
use std::sync::Arc;

use glam::{Affine3A, Vec3};
use rayon::prelude::*;

use crate::scene::volumes::gridvolume::{Filter, GridVolume};
use crate::scene::volumes::Volume;

/// Voxels per cell along an axis (before the cap).
const VOXELS_PER_CELL: usize = 8;
/// Most cells along an axis.
const MAX_CELLS: usize = 64;
/// Relative headroom of every bound over the data (see the header).
const HEADROOM: f32 = 1.0 + 1e-5;

/// Upper bounds of a volume's values (times a scale) over coarse cells of its unit cube.
#[derive(Clone, PartialEq)]
pub struct MajorantGrid {
    /// The bound of the whole volume.
    max: f32,
    /// The cells (None: a constant volume).
    cells: Option<Arc<Cells>>,
}

#[derive(PartialEq)]
struct Cells {
    res: [usize; 3],
    /// σ̄ of cell (x, y, z) at (z·n_y + y)·n_x + x.
    values: Vec<f32>,
    /// World → unit cube.
    to_local: Affine3A,
}

impl fmt::Debug for MajorantGrid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.cells {
            None => write!(f, "MajorantGrid {{ max: {} }}", self.max),
            Some(c) => write!(f, "MajorantGrid {{ max: {}, cells: {:?} }}", self.max, c.res),
        }
    }
}

/// v·HEADROOM + the smallest normal number for v > 0, else 0 (at most f32::MAX).
fn bound(v: f32) -> f32 {
    if v > 0.0 {
        (v * HEADROOM + f32::MIN_POSITIVE).min(f32::MAX)
    } else {
        0.0
    }
}

/// Per cell of one axis, the wrapped voxel indices a lookup in it may read (the header).
fn support(grid: &GridVolume, axis: usize, cells: usize) -> Vec<Vec<usize>> {
    let r = grid.res()[axis];
    let (rf, nf) = (r as f64, cells as f64);
    (0..cells)
        .map(|c| {
            let (lo, hi) = (c as f64 / nf, (c + 1) as f64 / nf);
            let (a, b) = match grid.filter() {
                Filter::Trilinear => ((lo * rf - 0.5).floor() as i64, (hi * rf - 0.5).floor() as i64 + 1),
                Filter::Nearest => ((lo * rf).floor() as i64, (hi * rf).floor() as i64),
            };
            let (a, b) = (a - 1, b + 1);
            let mut idx: Vec<usize> = if b - a + 1 >= 2 * r as i64 { (0..r).collect() } else { (a..=b).map(|i| grid.wrap().index(i, r)).collect() };
            idx.sort_unstable();
            idx.dedup();
            idx
        })
        .collect()
}

impl MajorantGrid {
    /// The grid of `volume`'s values times `scale` (≥ 0).
    pub fn build(volume: &Volume, scale: f32) -> MajorantGrid {
        match volume {
            Volume::Const { value, .. } => MajorantGrid { max: (scale * value.max_element()).max(0.0), cells: None },
            Volume::Grid(g) => Self::build_grid(g, scale),
        }
    }

    fn build_grid(g: &GridVolume, scale: f32) -> MajorantGrid {
        let r = g.res();
        let n = r.map(|ra| ra.div_ceil(VOXELS_PER_CELL).clamp(1, MAX_CELLS));
        let [sx, sy, sz] = [support(g, 0, n[0]), support(g, 1, n[1]), support(g, 2, n[2])];
        // max over x: a[(z·r_y + y)·n_x + cx]
        let mut a = vec![0.0f32; n[0] * r[1] * r[2]];
        a.par_chunks_mut(n[0]).enumerate().for_each(|(row, out)| {
            let (y, z) = (row % r[1], row / r[1]);
            for (cx, o) in out.iter_mut().enumerate() {
                *o = sx[cx].iter().map(|&x| g.voxel_max(x, y, z)).fold(f32::NEG_INFINITY, f32::max);
            }
        });
        // max over y: b[(z·n_y + cy)·n_x + cx]
        let mut b = vec![0.0f32; n[0] * n[1] * r[2]];
        for z in 0..r[2] {
            for cy in 0..n[1] {
                for cx in 0..n[0] {
                    b[(z * n[1] + cy) * n[0] + cx] = sy[cy].iter().map(|&y| a[(z * r[1] + y) * n[0] + cx]).fold(f32::NEG_INFINITY, f32::max);
                }
            }
        }
        // max over z, times the scale
        let mut values = vec![0.0f32; n[0] * n[1] * n[2]];
        for cz in 0..n[2] {
            for cy in 0..n[1] {
                for cx in 0..n[0] {
                    let m = sz[cz].iter().map(|&z| b[(z * n[1] + cy) * n[0] + cx]).fold(f32::NEG_INFINITY, f32::max);
                    values[(cz * n[1] + cy) * n[0] + cx] = bound(scale * m);
                }
            }
        }
        let max = bound(scale * g.data_max());
        MajorantGrid { max, cells: Some(Arc::new(Cells { res: n, values, to_local: g.to_local() })) }
    }

    /// The largest majorant (the whole volume's bound).
    pub fn max(&self) -> f32 {
        self.max
    }

    /// Cells per axis (None for a constant volume).
    pub fn res(&self) -> Option<[usize; 3]> {
        self.cells.as_ref().map(|c| c.res)
    }

    /// Walk the cells the ray o + t·d (world space) crosses for t in [t0, t1), in order:
    /// `f(t_enter, t_exit, majorant)`; stop when f returns false.
    pub fn walk(&self, o: Vec3, d: Vec3, t0: f32, t1: f32, mut f: impl FnMut(f32, f32, f32) -> bool) {
        if !(t0 < t1) {
            return;
        }
        let Some(cells) = &self.cells else {
            f(t0, t1, self.max);
            return;
        };
        let ol = cells.to_local.transform_point3(o);
        let dl = cells.to_local.transform_vector3(d);
        if !(ol.is_finite() && dl.is_finite()) {
            f(t0, t1, self.max);
            return;
        }
        // [ta, tb): the part inside the unit cube
        let (mut ta, mut tb) = (t0, t1);
        for a in 0..3 {
            if dl[a] == 0.0 {
                if !(ol[a] >= 0.0 && ol[a] <= 1.0) {
                    tb = ta;
                }
            } else {
                let (p, q) = (-ol[a] / dl[a], (1.0 - ol[a]) / dl[a]);
                let (near, far) = if p < q { (p, q) } else { (q, p) };
                ta = ta.max(near);
                tb = tb.min(far);
            }
        }
        if !(ta < tb) {
            f(t0, t1, self.max);
            return;
        }
        if ta > t0 && !f(t0, ta, self.max) {
            return;
        }
        let t = match cells.dda(ol, dl, ta, tb, &mut f) {
            Some(t) => t,
            None => return,
        };
        // what the DDA left (it stepped out early by rounding), then the part after the cube
        if t < tb && !f(t, tb, self.max) {
            return;
        }
        if tb < t1 {
            f(tb, t1, self.max);
        }
    }
}

impl Cells {
    /// The cells along u(t) = ol + t·dl for t in [ta, tb) (inside the unit cube): the t it
    /// reached (tb, or less if it stepped out of the grid early), None if f stopped it.
    fn dda(&self, ol: Vec3, dl: Vec3, ta: f32, tb: f32, f: &mut impl FnMut(f32, f32, f32) -> bool) -> Option<f32> {
        let n = self.res;
        let nf = Vec3::new(n[0] as f32, n[1] as f32, n[2] as f32);
        let p = ol + dl * ta;
        let mut idx = [0i64; 3];
        let mut step = [0i64; 3];
        let mut next = [f32::INFINITY; 3];
        let crossing = |a: usize, i: i64, s: i64| ((i + (s > 0) as i64) as f32 / nf[a] - ol[a]) / dl[a];
        for a in 0..3 {
            idx[a] = ((p[a] * nf[a]).floor() as i64).clamp(0, n[a] as i64 - 1);
            if dl[a] != 0.0 {
                step[a] = if dl[a] > 0.0 { 1 } else { -1 };
                next[a] = crossing(a, idx[a], step[a]);
            }
        }
        let mut t = ta;
        for _ in 0..n[0] + n[1] + n[2] + 3 {
            let a = if next[0] <= next[1] && next[0] <= next[2] {
                0
            } else if next[1] <= next[2] {
                1
            } else {
                2
            };
            let exit = next[a].min(tb).max(t);
            if exit > t {
                let m = self.values[((idx[2] as usize) * n[1] + idx[1] as usize) * n[0] + idx[0] as usize];
                if !f(t, exit, m) {
                    return None;
                }
                t = exit;
            }
            if t >= tb {
                break;
            }
            idx[a] += step[a];
            if step[a] == 0 || idx[a] < 0 || idx[a] >= n[a] as i64 {
                break;
            }
            next[a] = crossing(a, idx[a], step[a]);
        }
        Some(t)
    }
}

#[cfg(test)]
#[path = "majorant_tests.rs"]
mod tests;
