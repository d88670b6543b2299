//! Linear curves as Embree's round linear curves (what Mitsuba 3's `linearcurve` traces): each
//! segment between control points (p₀, r₀), (p₁, r₁) is the union of the spheres of centre
//! c(v) = (1 − v)p₀ + v p₁ and radius r(v) = (1 − v)r₀ + v r₁, v ∈ [0, 1], i.e. the convex hull
//! of its two end spheres: a cone frustum tangent to both plus spherical caps (the joints of a
//! curve and its two ends are round).
//!
//! Intersection (f64, per segment), a = (p₁ − p₀)/L, s = (r₁ − r₀)/L, k² = 1 − s², and for a
//! point x: z = (x − p₀)·a, ρ its distance from the axis. The hull's lateral surface is the
//! cone k ρ = r₀ + s z with the tangent sphere's parameter v = (z + s r₀)/(L k²) ∈ [0, 1]; the
//! ray o + t d gives A t² + B t + C = 0 with A = k²|d⊥|² − s²(d·a)², B = 2(k² o⊥·d⊥ −
//! s(r₀ + s z_o)(d·a)), C = k²|o⊥|² − (r₀ + s z_o)² (⊥: the part normal to a, o taken from p₀).
//! The caps are the spheres (p₀, r₀) where n·a ≤ −s and (p₁, r₁) where n·a ≥ −s. The entry
//! point is the nearest front-facing (n·d < 0) root on these three pieces. A segment with
//! |r₁ − r₀| ≥ L is its larger end sphere. As Embree does, a hit on a segment that lies
//! inside the previous or next segment of the same curve is ignored: rays from inside the
//! fibre (the `hair` BSDF's transmission) do not stop on the joints' inner surfaces (without
//! this rule the hair validation scene came out 1–4% dark in the fibres).
//!
//! Back faces are culled, as Embree does (Mitsuba: "impossible to intersect the curve with a
//! ray whose origin is inside"): a ray from inside a segment does not hit it. That is what lets
//! the `hair` BSDF send light straight through the fibre.
//!
//! Surface (Mitsuba 3.9.1's): v_local = clamp((z + s r₀)/(L k²), 0, 1), n = (p − c(v))/|p − c(v)|,
//! the point re-projected to c(v) + r(v)n. uv = (u, (v_local + segment)/segments) with
//! u = atan2(n·ŵ_rot, n·ŵ_rad)/2π ∈ [0, 1), ŵ_rot the unit part of (0, 0, 1) normal to a ((0, 1,
//! 0) when a = ±z) and ŵ_rad = ŵ_rot × a. Mitsuba 3.9.1 reports no dp/du, dp/dv for curves
//! (zero), so the shading frame is `coordinate_system(n)`, as here.
//!
//! Segments sit in a BVH of their own (8-wide, as the meshes'), built from their boxes.

use std::f64::consts::TAU;
use std::sync::Arc;

use glam::{DVec3, Vec2, Vec3, Vec4};

use super::bounds::Bounds3;
use super::bvh8::{Bvh8, Lanes2x4};
use super::curve_segments::{curves_of, CurveSegments};
use super::ray::{gamma, PreparedRay, Ray};
use super::transform::Transform;

/// A set of linear curves: control points (x, y, z, radius) in world space and the segments
/// (index of each segment's first point).
#[derive(Clone, Debug)]
pub struct LinearCurve {
    points: Arc<Vec<Vec4>>,
    segments: Arc<Vec<u32>>,
    bvh: Arc<Bvh8>,
    bounds: Bounds3,
}

/// The end spheres of one segment, in f64.
#[derive(Clone, Copy, Debug)]
struct Segment {
    p0: DVec3,
    r0: f64,
    p1: DVec3,
    r1: f64,
}

impl Segment {
    /// (unit axis, length, s, L k²) when the segment is a proper frustum.
    fn cone(&self) -> Option<(DVec3, f64, f64, f64)> {
        let axis = self.p1 - self.p0;
        let l = axis.length();
        let dr = self.r1 - self.r0;
        if !(l > 0.0) || dr.abs() >= l {
            return None;
        }
        let s = dr / l;
        Some((axis / l, l, s, l * (1.0 - s * s)))
    }

    /// The segment's parameter of the sphere through the surface point x.
    fn v_of(&self, x: DVec3) -> f64 {
        match self.cone() {
            Some((a, _, s, lk2)) => (((x - self.p0).dot(a) + s * self.r0) / lk2).clamp(0.0, 1.0),
            None => {
                if self.r1 > self.r0 {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// Whether x lies strictly inside the segment's hull (by a relative margin).
    fn contains(&self, x: DVec3) -> bool {
        let v = match self.cone() {
            Some((a, l, s, _)) => {
                let w = x - self.p0;
                let z = w.dot(a);
                let rho = (w - z * a).length();
                ((z + s * rho / (1.0 - s * s).sqrt()) / l).clamp(0.0, 1.0)
            }
            None => self.v_of(x),
        };
        let r = self.radius(v);
        (x - self.center(v)).length() < r * (1.0 - 1e-4)
    }

    fn center(&self, v: f64) -> DVec3 {
        self.p0 * (1.0 - v) + self.p1 * v
    }

    fn radius(&self, v: f64) -> f64 {
        self.r0 * (1.0 - v) + self.r1 * v
    }

    /// Nearest front-facing hit t ∈ (0, t_max) of the ray (o, d).
    fn intersect(&self, o: DVec3, d: DVec3, t_max: f64) -> Option<f64> {
        let mut best: Option<f64> = None;
        let mut take = |t: f64| {
            if t > 0.0 && t < t_max && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        };
        let cone = self.cone();
        // end spheres, each only on its cap
        for (c, r, end) in [(self.p0, self.r0, 0), (self.p1, self.r1, 1)] {
            if let Some(t) = sphere_entry(o, d, c, r) {
                let ok = match cone {
                    Some((a, _, s, _)) => {
                        let na = ((o + t * d) - c).dot(a) / r;
                        if end == 0 {
                            na <= -s
                        } else {
                            na >= -s
                        }
                    }
                    // one sphere holds the other: only the larger one
                    None => (end == 1) == (self.r1 > self.r0),
                };
                if ok {
                    take(t);
                }
            }
        }
        if let Some((a, _, s, lk2)) = cone {
            let k2 = 1.0 - s * s;
            let w = o - self.p0;
            let (zo, zd) = (w.dot(a), d.dot(a));
            let (wo, wd) = (w - zo * a, d - zd * a);
            let e = self.r0 + s * zo;
            let qa = k2 * wd.length_squared() - s * s * zd * zd;
            let qb = 2.0 * (k2 * wo.dot(wd) - s * e * zd);
            let qc = k2 * wo.length_squared() - e * e;
            for t in quadratic(qa, qb, qc) {
                let x = o + t * d;
                let z = (x - self.p0).dot(a);
                let v = (z + s * self.r0) / lk2;
                if self.r0 + s * z < 0.0 || !(0.0..=1.0).contains(&v) {
                    continue;
                }
                let n = x - self.center(v);
                if n.dot(d) < 0.0 {
                    take(t);
                    break;
                }
            }
        }
        best
    }
}

/// Entry t of the ray into the sphere (c, r) (the smaller root; None if it misses).
fn sphere_entry(o: DVec3, d: DVec3, c: DVec3, r: f64) -> Option<f64> {
    if !(r > 0.0) {
        return None;
    }
    let w = o - c;
    let a = d.length_squared();
    let b = w.dot(d);
    // discriminant in the closest-approach form (less cancellation for far origins)
    let f = w - (b / a) * d;
    let disc = a * (r * r - f.length_squared());
    if !(disc >= 0.0) {
        return None;
    }
    let q = -(b + b.signum() * disc.sqrt());
    let (t0, t1) = (q / a, (w.length_squared() - r * r) / q);
    let t = t0.min(t1);
    t.is_finite().then_some(t)
}

/// Real roots of a t² + b t + c, ascending (none for a = 0 with b = 0).
fn quadratic(a: f64, b: f64, c: f64) -> Vec<f64> {
    if a == 0.0 {
        return if b != 0.0 { vec![-c / b] } else { vec![] };
    }
    let disc = b * b - 4.0 * a * c;
    if !(disc >= 0.0) {
        return vec![];
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let (mut t0, mut t1) = (q / a, if q != 0.0 { c / q } else { -b / (2.0 * a) });
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    vec![t0, t1]
}

/// Mitsuba's frame about a unit axis: (ŵ_rot, ŵ_rad).
pub(crate) fn local_frame(a: DVec3) -> (DVec3, DVec3) {
    let guide = DVec3::Z;
    let rot = if a.dot(guide).abs() >= 1.0 { DVec3::Y } else { (guide - a * a.dot(guide)).normalize() };
    (rot, rot.cross(a))
}

impl LinearCurve {
    /// Curves from control points (x, y, z, r) in world space, `curves` giving each curve's
    /// (first point, point count ≥ 2).
    pub fn new(points: Vec<Vec4>, curves: &[(u32, u32)]) -> Result<LinearCurve, String> {
        let seg_bounds = |k: u32| -> Bounds3 {
            let (a, b) = (points[k as usize], points[k as usize + 1]);
            let lo = (a.truncate() - a.w).min(b.truncate() - b.w);
            let hi = (a.truncate() + a.w).max(b.truncate() + b.w);
            let pad = gamma(4) * lo.abs().max(hi.abs()) + 1e-30;
            Bounds3 { min: lo - pad, max: hi + pad }
        };
        let set = CurveSegments::new(&points, curves, 2, "a linear curve needs at least two control points", seg_bounds)?;
        Ok(LinearCurve { points: Arc::new(points), segments: Arc::new(set.segments), bvh: Arc::new(set.bvh), bounds: set.bounds })
    }

    /// The same curves with the points moved by `t` (the radii unchanged, as in Mitsuba).
    pub fn transformed(&self, t: &Transform) -> Result<LinearCurve, String> {
        let points: Vec<Vec4> = self.points.iter().map(|p| t.point(p.truncate()).extend(p.w)).collect();
        let curves = curves_of(&self.segments, 2);
        LinearCurve::new(points, &curves)
    }

    pub fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    pub fn points(&self) -> &[Vec4] {
        &self.points
    }

    fn segment(&self, k: usize) -> Segment {
        let i = self.segments[k] as usize;
        let (a, b) = (self.points[i].as_dvec4(), self.points[i + 1].as_dvec4());
        Segment { p0: a.truncate(), r0: a.w, p1: b.truncate(), r1: b.w }
    }

    /// Lateral area of the frusta, Σ π(r₀ + r₁)√(L² + (r₁ − r₀)²) (caps and overlaps at the
    /// joints not counted: informative only, curves are never sampled by area).
    pub fn area(&self) -> f32 {
        (0..self.segments.len())
            .map(|k| {
                let s = self.segment(k);
                std::f64::consts::PI * (s.r0 + s.r1) * ((s.p1 - s.p0).length_squared() + (s.r1 - s.r0).powi(2)).sqrt()
            })
            .sum::<f64>() as f32
    }

    /// One segment's hit t alone (for tests).
    pub fn intersect_segment(&self, k: usize, ray: &Ray, t_max: f32) -> Option<f32> {
        let t = self.segment(k).intersect(ray.o.as_dvec3(), ray.d.as_dvec3(), t_max as f64)?;
        if self.inside_neighbour(k, ray.o.as_dvec3() + t * ray.d.as_dvec3()) {
            return None;
        }
        let t32 = t as f32;
        (t32 > 0.0 && t32 < t_max).then_some(t32)
    }

    /// Nearest hit below t_max: (t, segment).
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, u32)> {
        let r = PreparedRay::new(ray);
        let (o, d) = (ray.o.as_dvec3(), ray.d.as_dvec3());
        let mut t_best = t_max;
        let mut best = None;
        self.bvh.traverse::<Lanes2x4, true, (), _>(&r, &mut t_best, &[], |first, count, t_cur| {
            for &k in &self.bvh.order[first..first + count] {
                if let Some(t) = self.segment(k as usize).intersect(o, d, *t_cur as f64) {
                    let t32 = t as f32;
                    if t32 > 0.0 && t32 < *t_cur && !self.inside_neighbour(k as usize, o + t * d) {
                        *t_cur = t32;
                        best = Some((t32, k));
                    }
                }
            }
            false
        });
        best
    }

    /// Whether x (on segment k) lies inside the segment before or after it on the same
    /// curve: Embree ignores such hits (a joint's inner surfaces, met by rays from inside
    /// the fibre), so that only the curve's outer surface is seen.
    fn inside_neighbour(&self, k: usize, x: DVec3) -> bool {
        let prev = k > 0 && self.segments[k - 1] + 1 == self.segments[k];
        let next = k + 1 < self.segments.len() && self.segments[k + 1] == self.segments[k] + 1;
        (prev && self.segment(k - 1).contains(x)) || (next && self.segment(k + 1).contains(x))
    }

    /// (p, p_error, n, uv) at the hit o + t d on segment `k`.
    pub fn surface(&self, o: Vec3, d: Vec3, t: f32, k: u32) -> (Vec3, Vec3, Vec3, Vec2) {
        let seg = self.segment(k as usize);
        let x = o.as_dvec3() + t as f64 * d.as_dvec3();
        let v = seg.v_of(x);
        let c = seg.center(v);
        let r = seg.radius(v);
        let n = (x - c).normalize_or(DVec3::Z);
        let p = c + r * n;
        let axis = (seg.p1 - seg.p0).normalize_or(DVec3::X);
        let (rot, rad) = local_frame(axis);
        let mut u = n.dot(rot).atan2(n.dot(rad));
        if u < 0.0 {
            u += TAU;
        }
        let uv = Vec2::new((u / TAU) as f32, ((v + k as f64) / self.segments.len() as f64) as f32);
        let pf = p.as_vec3();
        let err = gamma(6) * (pf.abs() + Vec3::splat(r as f32));
        (pf, err, n.as_vec3(), uv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Accel, Shape};
    use crate::mc::rng::Pcg32;

    fn capsule() -> LinearCurve {
        LinearCurve::new(vec![Vec4::new(-1.0, 0.0, 0.0, 0.5), Vec4::new(1.0, 0.0, 0.0, 0.5)], &[(0, 2)]).unwrap()
    }

    fn hit(c: &LinearCurve, o: Vec3, d: Vec3) -> Option<(f32, Vec3, Vec3, Vec2)> {
        let ray = Ray::new(o, d);
        let (t, k) = c.intersect(&ray, f32::INFINITY)?;
        let (p, _, n, uv) = c.surface(o, d, t, k);
        Some((t, p, n, uv))
    }

    #[test]
    fn geometry_linearcurve_capsule_closed_forms() {
        let c = capsule();
        // the cylinder part: x² + z² = r² at y = 0.2
        let (t, p, n, uv) = hit(&c, Vec3::new(0.3, 0.2, 5.0), -Vec3::Z).unwrap();
        let z = (0.25f64 - 0.04).sqrt();
        assert!((t as f64 - (5.0 - z)).abs() < 1e-6, "{t}");
        assert!((n - Vec3::new(0.0, 0.4, z as f32 / 0.5)).length() < 1e-6, "{n}");
        assert!((p - Vec3::new(0.3, 0.2, z as f32)).length() < 1e-6);
        // uv: u from ŵ_rot = z, ŵ_rad = z × x = y; v along the axis
        let u = (n.z as f64).atan2(n.y as f64) / TAU;
        assert!((uv.x as f64 - u).abs() < 1e-6 && (uv.y - 0.65).abs() < 1e-6, "{uv}");
        // the round end: the sphere (p₀, r₀)
        let (t, _, n, uv) = hit(&c, Vec3::new(-3.0, 0.1, 0.2), Vec3::X).unwrap();
        let x = -1.0 - (0.25f64 - 0.05).sqrt();
        assert!((t as f64 - (x + 3.0)).abs() < 1e-6, "{t}");
        assert!((n.as_dvec3() - DVec3::new(x + 1.0, 0.1, 0.2) / 0.5).length() < 1e-6 && uv.y == 0.0, "{n} {uv}");
        // from inside (centre, near the wall, in the cap): back faces culled, no hit
        for o in [Vec3::ZERO, Vec3::new(0.0, 0.0, 0.49), Vec3::new(1.3, 0.0, 0.1)] {
            for d in [Vec3::Z, -Vec3::Z, Vec3::X, Vec3::new(0.3, -0.5, 0.2)] {
                assert!(hit(&c, o, d).is_none(), "{o} {d}");
            }
        }
        // grazing: just inside and just outside the silhouette
        let (t, _, n, _) = hit(&c, Vec3::new(0.0, 0.5 - 1e-4, 5.0), -Vec3::Z).unwrap();
        assert!((t as f64 - (5.0 - (0.25f64 - (0.5 - 1e-4f64).powi(2)).sqrt())).abs() < 1e-5 && n.y > 0.99);
        assert!(hit(&c, Vec3::new(0.0, 0.5 + 1e-4, 5.0), -Vec3::Z).is_none());
        assert!(hit(&c, Vec3::new(1.5 + 1e-4, 0.0, 5.0), -Vec3::Z).is_none());
        assert!(hit(&c, Vec3::new(1.5 - 1e-4, 0.0, 5.0), -Vec3::Z).is_some());
        // misses: pointing away, passing by, stopped short by t_max
        assert!(hit(&c, Vec3::new(0.0, 0.0, 5.0), Vec3::Z).is_none());
        assert!(hit(&c, Vec3::new(0.0, 2.0, 5.0), -Vec3::Z).is_none());
        assert!(c.intersect(&Ray::with_t_max(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, 4.4), 4.4).is_none());
        assert!(c.intersect(&Ray::with_t_max(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, 4.6), 4.6).is_some());
    }

    #[test]
    fn geometry_linearcurve_cone_closed_forms() {
        // r from 0.2 to 0.6 over L = 2: s = 0.2, the cone k ρ = r₀ + s z (k = √0.96), its
        // normal (−s, 0, k) in the xz plane; values also as Mitsuba 3.9.1 reports them
        let c = LinearCurve::new(vec![Vec4::new(-1.0, 0.0, 0.0, 0.2), Vec4::new(1.0, 0.0, 0.0, 0.6)], &[(0, 2)]).unwrap();
        let k = 0.96f64.sqrt();
        let (t, _, n, uv) = hit(&c, Vec3::new(0.5, 0.0, 3.0), -Vec3::Z).unwrap();
        let rho = (0.2 + 0.2 * 1.5) / k;
        assert!((t as f64 - (3.0 - rho)).abs() < 1e-6 && (n.as_dvec3() - DVec3::new(-0.2, 0.0, k)).length() < 1e-6, "{t} {n}");
        // Mitsuba: t 2.489689, uv (0.25, 0.802083)
        assert!((t - 2.489689).abs() < 2e-6 && (uv - Vec2::new(0.25, 0.802083)).abs().max_element() < 2e-6, "{t} {uv}");
        // the larger end sphere; Mitsuba: t 2.434314 and 2.760208, v = 1
        let (t, _, n, uv) = hit(&c, Vec3::new(1.2, 0.0, 3.0), -Vec3::Z).unwrap();
        assert!((t - 2.434314).abs() < 2e-6 && uv.y == 1.0 && (n - Vec3::new(0.2, 0.0, 0.565686) / 0.6).length() < 1e-5, "{t} {n}");
        let (t, _, _, _) = hit(&c, Vec3::new(1.55, 0.0, 3.0), -Vec3::Z).unwrap();
        assert!((t - 2.760208).abs() < 2e-6, "{t}");
        // the small end is hidden in the cone where |x + 1| > r₀ s: Mitsuba misses at x = −1.2
        assert!(hit(&c, Vec3::new(-1.2, 0.0, 3.0), -Vec3::Z).is_none());
        // one sphere inside the other: the larger one alone
        let ball = LinearCurve::new(vec![Vec4::new(0.0, 0.0, 0.0, 1.0), Vec4::new(0.5, 0.0, 0.0, 0.2)], &[(0, 2)]).unwrap();
        let (t, _, n, uv) = hit(&ball, Vec3::new(0.0, 0.0, 3.0), -Vec3::Z).unwrap();
        assert!((t - 2.0).abs() < 1e-6 && (n - Vec3::Z).length() < 1e-6 && uv.y == 0.0);
    }

    #[test]
    fn geometry_linearcurve_joint_inner_surfaces_are_not_hit() {
        // an L of two segments (r 0.2): a ray from inside the first, towards the second,
        // enters the second's hull while still inside the first: no hit (Embree's rule),
        // and once out of the first it is inside the second (culled)
        let r = 0.2;
        let pts = vec![Vec4::new(0.0, 0.0, 0.0, r), Vec4::new(1.0, 0.0, 0.0, r), Vec4::new(1.0, 1.0, 0.0, r)];
        let o = Vec3::new(0.7, 0.0, 0.0);
        let d = Vec3::new(0.4, 0.5, 0.0);
        let one = LinearCurve::new(pts.clone(), &[(0, 3)]).unwrap();
        assert!(hit(&one, o, d).is_none());
        // the same points as two separate curves: the second's surface is met at x = 0.8
        let mut two_pts = pts.clone();
        two_pts.insert(2, pts[1]);
        let two = LinearCurve::new(two_pts, &[(0, 2), (2, 2)]).unwrap();
        let (t, p, _, _) = hit(&two, o, d).unwrap();
        assert!((p.x - 0.8).abs() < 1e-5 && (t - 0.25).abs() < 1e-5, "{t} {p}");
        // from outside the curve's outer surface is hit as usual
        assert!(hit(&one, Vec3::new(0.5, -2.0, 0.0), Vec3::Y).is_some_and(|h| (h.0 - 1.8).abs() < 1e-5));
    }

    #[test]
    fn geometry_linearcurve_hits_lie_on_the_surface_and_bvh_matches_brute_force() {
        // many random curves; every hit is on some segment's surface (distance from the
        // axis point c(v) = r(v), normal ⟂ to the sphere there), and the accel agrees with
        // testing every segment
        let mut rng = Pcg32::new(3, 8);
        let (points, curves) = crate::geometry::curve_segments::random_curves(&mut rng, 300, (2, 6), (0.01, 0.05), 0.2);
        let c = LinearCurve::new(points, &curves).unwrap();
        let accel = Accel::build(vec![Shape::LinearCurve(c.clone())]);
        let mut hits = 0;
        for _ in 0..4000 {
            let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 8.0 - 4.0;
            let target = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 4.0 - 2.0;
            let ray = Ray::new(o, target - o);
            let a = accel.intersect(&ray);
            let b = accel.intersect_brute(&ray);
            assert_eq!(a.map(|h| h.t), b.map(|h| h.t), "{ray:?}");
            if let Some(h) = a {
                hits += 1;
                let seg = c.segment(h.prim as usize);
                let x = h.p.as_dvec3();
                let v = seg.v_of(x);
                let dist = (x - seg.center(v)).length();
                assert!((dist - seg.radius(v)).abs() < 1e-5, "{dist} vs {}", seg.radius(v));
                assert!(h.n_geo.dot(ray.d) < 0.0, "front faces only");
                assert!((h.n_geo.as_dvec3() - (x - seg.center(v)) / dist).length() < 1e-4);
                assert_eq!(h.dp_du, Vec3::ZERO);
                // a ray leaving the hit point inwards or outwards does not hit it again
                let out = h.spawn_ray(h.n_geo);
                assert!(accel.intersect(&out).is_none_or(|g| g.t > 1e-4), "self-hit outward");
                let through = h.spawn_ray(ray.d);
                if let Some(g) = accel.intersect(&through) {
                    assert!(g.prim != h.prim || g.t > 1e-4, "self-hit through the fibre");
                }
            }
        }
        assert!(hits > 300, "{hits}");
    }
}
