//! What linear and B-spline curves share (linearcurve.rs, bsplinecurve.rs): control points
//! (x, y, z, r) grouped into curves of consecutive points, each curve's segments the runs of
//! `span` consecutive points (2 for a linear curve, 4 for a cubic B-spline), one starting at
//! every point but the curve's last span − 1; a BVH over the segments' boxes; and the
//! curves back from the segment list (to build the same curves moved by a transform).

use glam::{Vec3A, Vec4};

use super::bounds::Bounds3;
use super::bvh::{BuildPrim, Bvh};
use super::bvh8::Bvh8;

/// Most segments per BVH leaf.
const MAX_LEAF: usize = 4;

/// The segments of a set of curves and the BVH over them.
pub(crate) struct CurveSegments {
    /// The first control point of each segment.
    pub segments: Vec<u32>,
    pub bvh: Bvh8,
    pub bounds: Bounds3,
}

impl CurveSegments {
    /// The segments of `curves` ((first point, point count) each) over `points`, with
    /// `span` points per segment, boxed by `segment_bounds` (of a segment's first point);
    /// `too_short` names what a curve of fewer than `span` points is refused as.
    pub fn new(points: &[Vec4], curves: &[(u32, u32)], span: u32, too_short: &str, segment_bounds: impl Fn(u32) -> Bounds3) -> Result<CurveSegments, String> {
        let mut segments = Vec::new();
        for &(first, count) in curves {
            if count < span || first as usize + count as usize > points.len() {
                return Err(format!("{too_short} (curve at point {first} has {count})"));
            }
            segments.extend(first..first + count - (span - 1));
        }
        if let Some(p) = points.iter().find(|p| !p.is_finite() || p.w < 0.0) {
            return Err(format!("control point {p} is not finite or has a negative radius"));
        }
        if segments.is_empty() {
            return Err("no curve segments".into());
        }
        let prims: Vec<BuildPrim> = segments
            .iter()
            .enumerate()
            .map(|(i, &first)| {
                let b = segment_bounds(first);
                BuildPrim::new(Vec3A::from(b.min), Vec3A::from(b.max), i as u32)
            })
            .collect();
        let bounds = prims.iter().fold(Bounds3::EMPTY, |b, p| b.union(&Bounds3 { min: p.lo().into(), max: p.hi().into() }));
        let bvh = Bvh8::from_binary(&Bvh::build(prims, MAX_LEAF, 1), 1, MAX_LEAF, 1);
        Ok(CurveSegments { segments, bvh, bounds })
    }
}

/// The curves ((first point, point count) each) whose segments of `span` points are
/// `segments`: consecutive first points belong to one curve.
pub(crate) fn curves_of(segments: &[u32], span: u32) -> Vec<(u32, u32)> {
    let mut curves = Vec::new();
    let mut k = 0;
    while k < segments.len() {
        let first = segments[k];
        let mut count = span;
        while k + 1 < segments.len() && segments[k + 1] == segments[k] + 1 {
            k += 1;
            count += 1;
        }
        curves.push((first, count));
        k += 1;
    }
    curves
}

/// Random curves for the tests of both kinds: `count` curves of `min_points` + (a random
/// number below `extra_points`) points, starting in [−2, 2]³, each point a random step of
/// up to ±`step` per axis from the last, radius r₀ + Δr·ξ.
#[cfg(test)]
pub(crate) fn random_curves(
    rng: &mut crate::mc::rng::Pcg32,
    count: usize,
    (min_points, extra_points): (u32, u32),
    (r0, dr): (f32, f32),
    step: f32,
) -> (Vec<Vec4>, Vec<(u32, u32)>) {
    use glam::Vec3;
    let mut points = Vec::new();
    let mut curves = Vec::new();
    for _ in 0..count {
        let first = points.len() as u32;
        let mut p = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 4.0 - 2.0;
        let n = min_points + (rng.next_u32() % extra_points);
        for _ in 0..n {
            points.push(p.extend(r0 + dr * rng.next_f32()));
            p += Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * (2.0 * step) - step;
        }
        curves.push((first, n));
    }
    (points, curves)
}
