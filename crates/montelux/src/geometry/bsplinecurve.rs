//! Cubic B-spline curves as Mitsuba 3's `bsplinecurve` (Embree's round B-spline curves in its
//! LLVM variants). Each segment k of a curve with control points (p_i, r_i) takes four of
//! them, q₀..q₃ = (p, r)_{k..k+3} (n points give n − 3 segments), and the uniform cubic
//! B-spline basis
//!
//!   c(u) = [(1 − u)³ q₀ + (3u³ − 6u² + 4) q₁ + (−3u³ + 3u² + 3u + 1) q₂ + u³ q₃] / 6,
//!
//! u ∈ [0, 1], gives the centre c(u) and the radius r(u) together (C² across segments).
//!
//! Surface (what Embree and Mitsuba 3.9.1 trace, checked against it): the sweep of the circle
//! of radius r(u) about c(u) in the plane normal to the tangent c′(u), i.e. the points x with
//!
//!   f = (x − c(u))·T(u) = 0,  g = √(|x − c(u)|² − f²) − r(u) = 0,  T = c′/|c′|.
//!
//! Not the envelope of spheres: with a varying radius the circle stays normal to the tangent
//! (a straight spline with linear r is an exact cone whose radius at u is r(u)). The tubes are
//! open: no end caps at u = 0 of a curve's first segment and u = 1 of its last (Mitsuba: "they
//! do not have endcaps ... watertight by setting the radii of the extremities to 0"). Back
//! faces are culled (Embree, and Mitsuba's `cull_backface`): a hit counts only where the
//! normal faces the ray, so a ray from inside the tube or into its open end sees through it.
//!
//! Normal (Mitsuba's, the exact normal of the sweep): with R = x − c(u),
//! n = normalize((|c′|² − R·c″) R − r r′ c′). uv = (angle, (u + segment)/segments) with the
//! angle atan2(R̂·ŵ_rot, R̂·ŵ_rad)/2π ∈ [0, 1) in linearcurve's frame about T. dp/du = 2π r
//! (T × R̂); dp/dv = segments · (c′ + r′R̂ + r ∂R̂/∂u) with ∂R̂/∂u from the Frenet frame
//! (curvature κ, torsion τ; zero where κ is below f32 epsilon), as Mitsuba's `partials`; the
//! shading frame's s is dp/du (around the fibre), so t = n × s runs along it.
//!
//! Intersection (f64, per segment; written from the math above): recursive halving of the
//! u range. A sub-range [a, b] lies within distance ε = (b − a)²/8 · max|c″| of its chord
//! c(a)c(b) (the interpolation error of the linear interpolant; c″ is linear in u), and its
//! radius is at most max(r(a), r(b)) + (b − a)²/8 · max|r″|, so the piece lies in a capsule
//! about the chord; a sub-range whose capsule the ray misses (closest approach of ray and
//! chord) is dropped. Ranges are halved until the chord error and the radius variation are
//! small against the radius (or 2¹⁰ pieces). On each leaf, Newton's method in (t, u) on (f, g)
//! starts at the ray's entry into the cylinder about the chord; a root counts if it
//! converged, u ∈ [0, 1] of the segment (any part of it, so that neighbouring pieces and
//! segments share their roots: no cracks at the piece or segment boundaries), t ∈ (0, t_max)
//! and it is front-facing. If the first try lands on a back face or fails, Newton restarts
//! before the capsule. The nearest such root wins. Self-intersecting sweeps (curvature radius
//! below r) are traced as they come, as in Embree.
//!
//! Segments sit in a BVH of their own (8-wide, as the meshes'), each bounded by its four
//! control points' box grown by their largest radius (the convex-hull property).

use std::f64::consts::TAU;
use std::sync::Arc;

use glam::{DVec3, DVec4, Vec2, Vec3, Vec4};

use super::bounds::Bounds3;
use super::bvh8::{Bvh8, Lanes2x4};
use super::curve_segments::{curves_of, CurveSegments};
use super::linearcurve::local_frame;
use super::ray::{gamma, PreparedRay, Ray};
use super::transform::Transform;

/// Deepest halving of a segment's u range (2¹⁰ pieces).
const MAX_DEPTH: u32 = 10;
const NEWTON_STEPS: usize = 40;

/// A set of cubic B-spline curves: control points (x, y, z, radius) in world space and the
/// segments (index of each segment's first control point).
#[derive(Clone, Debug)]
pub struct BSplineCurve {
    points: Arc<Vec<Vec4>>,
    segments: Arc<Vec<u32>>,
    bvh: Arc<Bvh8>,
    bounds: Bounds3,
}

/// Centre, radius and their u-derivatives at one parameter.
#[derive(Clone, Copy, Debug)]
struct Eval {
    c: DVec3,
    c1: DVec3,
    c2: DVec3,
    c3: DVec3,
    r: f64,
    r1: f64,
    r2: f64,
}

/// The four control points (x, y, z, r) of one segment, in f64.
#[derive(Clone, Copy, Debug)]
struct Segment {
    q: [DVec4; 4],
}

impl Segment {
    fn eval(&self, u: f64) -> Eval {
        let [q0, q1, q2, q3] = self.q;
        let (u2, m) = (u * u, 1.0 - u);
        let u3 = u2 * u;
        let p = (q0 * (m * m * m) + q1 * (3.0 * u3 - 6.0 * u2 + 4.0) + q2 * (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) + q3 * u3) / 6.0;
        let d1 = (q0 * (-3.0 * m * m) + q1 * (9.0 * u2 - 12.0 * u) + q2 * (-9.0 * u2 + 6.0 * u + 3.0) + q3 * (3.0 * u2)) / 6.0;
        let d2 = q0 * m + q1 * (3.0 * u - 2.0) + q2 * (1.0 - 3.0 * u) + q3 * u;
        let d3 = -q0 + 3.0 * q1 - 3.0 * q2 + q3;
        Eval { c: p.truncate(), c1: d1.truncate(), c2: d2.truncate(), c3: d3.truncate(), r: p.w, r1: d1.w, r2: d2.w }
    }

    /// (f, g) of the surface equations at (t, u) and their Jacobian rows ∂/∂u, ∂/∂t.
    fn residual(&self, o: DVec3, d: DVec3, t: f64, u: f64) -> Option<([f64; 2], [[f64; 2]; 2], Eval)> {
        let e = self.eval(u);
        let l = e.c1.length();
        if !(l > 0.0) {
            return None;
        }
        let tn = e.c1 / l;
        let dt_du = (e.c2 - tn * tn.dot(e.c2)) / l;
        let rr = o + t * d - e.c;
        let f = rr.dot(tn);
        let df_du = -l + rr.dot(dt_du);
        let df_dt = d.dot(tn);
        let k = (rr.length_squared() - f * f).max(0.0);
        let sk = k.sqrt();
        if !(sk > 0.0) {
            return None;
        }
        let g = sk - e.r;
        // ∂K/∂u = 2(−R·c′ − f ∂f/∂u), ∂K/∂t = 2(R·d − f ∂f/∂t); ∂√K = ∂K/(2√K)
        let dg_du = (-rr.dot(e.c1) - f * df_du) / sk - e.r1;
        let dg_dt = (rr.dot(d) - f * df_dt) / sk;
        Some(([f, g], [[df_du, df_dt], [dg_du, dg_dt]], e))
    }

    /// Newton's method from (t, u): the converged (t, u), if it did.
    fn newton(&self, o: DVec3, d: DVec3, mut t: f64, mut u: f64, tol: f64) -> Option<(f64, f64)> {
        for _ in 0..NEWTON_STEPS {
            let (fg, j, _) = self.residual(o, d, t, u)?;
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if !(det.abs() > 0.0) || !det.is_finite() {
                return None;
            }
            let du = (fg[0] * j[1][1] - fg[1] * j[0][1]) / det;
            let dt = (j[0][0] * fg[1] - j[1][0] * fg[0]) / det;
            // keep u near the segment (the cubic is meaningless far outside it)
            let du = du.clamp(-0.25, 0.25);
            u = (u - du).clamp(-0.5, 1.5);
            t -= dt;
            if !t.is_finite() {
                return None;
            }
            if du.abs() < 1e-14 && (dt * d.length()).abs() < tol * 1e-3 {
                break;
            }
        }
        let (fg, _, _) = self.residual(o, d, t, u)?;
        (fg[0].abs() < tol && fg[1].abs() < tol).then_some((t, u))
    }

    /// Whether the circle-sweep normal at the surface point x (parameter u) faces the ray.
    fn front_facing(&self, x: DVec3, u: f64, d: DVec3) -> bool {
        self.normal(x, &self.eval(u)).dot(d) < 0.0
    }

    /// Mitsuba's normal (unnormalised) at x about the circle of `e`.
    fn normal(&self, x: DVec3, e: &Eval) -> DVec3 {
        let rr = x - e.c;
        (e.c1.length_squared() - rr.dot(e.c2)) * rr - (e.r * e.r1) * e.c1
    }

    /// Nearest front-facing hit (t, u) with t ∈ (0, t_max) and u ∈ [u_lo, u_hi].
    fn intersect(&self, o: DVec3, d: DVec3, t_max: f64, u_lo: f64, u_hi: f64) -> Option<(f64, f64)> {
        let dl = d.length();
        if !(dl > 0.0) {
            return None;
        }
        let mut best: Option<(f64, f64)> = None;
        let mut stack: Vec<(f64, f64, u32)> = Vec::with_capacity(2 * MAX_DEPTH as usize + 2);
        stack.push((0.0, 1.0, 0));
        while let Some((a, b, depth)) = stack.pop() {
            let (ea, eb) = (self.eval(a), self.eval(b));
            let h2 = (b - a) * (b - a) / 8.0;
            let eps = h2 * ea.c2.length().max(eb.c2.length());
            let r_hi = ea.r.max(eb.r) + h2 * ea.r2.abs().max(eb.r2.abs());
            let r_lo = (ea.r.min(eb.r) - h2 * ea.r2.abs().max(eb.r2.abs())).max(0.0);
            let cap = r_hi + eps;
            if !(cap > 0.0) {
                continue;
            }
            let t_lim = best.map_or(t_max, |b| b.0);
            let Some((dist2, tc, sc)) = ray_segment_closest(o, d, ea.c, eb.c, t_lim + 2.0 * cap / dl) else { continue };
            if dist2 > cap * cap * (1.0 + 1e-9) {
                continue;
            }
            let leaf = depth >= MAX_DEPTH || (eps <= 0.25 * cap && r_hi - r_lo <= 0.5 * cap);
            if !leaf {
                let m = 0.5 * (a + b);
                // nearer half last, so it is popped first
                let first_near = sc < 0.5;
                let (near, far) = if first_near { ((a, m), (m, b)) } else { ((m, b), (a, m)) };
                stack.push((far.0, far.1, depth + 1));
                stack.push((near.0, near.1, depth + 1));
                continue;
            }
            // start: the entry into the cylinder about the chord, radius r at the closest point
            let tol = 1e-9 * (cap + ea.c.abs().max_element() + o.abs().max_element() + tc.abs() * dl);
            let u0 = a + sc * (b - a);
            let rho = self.eval(u0).r.max(0.0);
            let axis = (eb.c - ea.c).normalize_or(ea.c1.normalize_or(DVec3::X));
            let w = o - ea.c;
            let (wp, dp) = (w - axis * w.dot(axis), d - axis * d.dot(axis));
            let (qa, qb, qc) = (dp.length_squared(), 2.0 * wp.dot(dp), wp.length_squared() - rho * rho);
            let disc = qb * qb - 4.0 * qa * qc;
            let t_entry = if qa > 0.0 && disc >= 0.0 { (-qb - disc.sqrt()) / (2.0 * qa) } else { tc };
            let starts = [t_entry, tc - cap / dl, tc - 2.0 * cap / dl];
            for t0 in starts {
                let x0 = o + t0 * d;
                let s0 = ((x0 - ea.c).dot(eb.c - ea.c) / (eb.c - ea.c).length_squared().max(1e-300)).clamp(0.0, 1.0);
                let Some((t, u)) = self.newton(o, d, t0, a + s0 * (b - a), tol) else { continue };
                if !(u >= u_lo && u <= u_hi && t > 0.0 && t < t_max) {
                    continue;
                }
                if !self.front_facing(o + t * d, u, d) {
                    continue;
                }
                if best.is_none_or(|b| t < b.0) {
                    best = Some((t, u.clamp(0.0, 1.0)));
                }
                break;
            }
        }
        best
    }
}

/// Closest approach of the ray o + t d (t ∈ [0, t_hi]) and the segment p q: (squared
/// distance, t, s ∈ [0, 1] along p q).
fn ray_segment_closest(o: DVec3, d: DVec3, p: DVec3, q: DVec3, t_hi: f64) -> Option<(f64, f64, f64)> {
    let e = q - p;
    let w = o - p;
    let (aa, bb, cc) = (d.dot(d), d.dot(e), e.dot(e));
    let (dd, ee) = (d.dot(w), e.dot(w));
    if !(aa > 0.0) {
        return None;
    }
    let t_hi = if t_hi.is_finite() { t_hi.max(0.0) } else { f64::MAX };
    let point_dist = |t: f64, s: f64| ((o + t * d) - (p + s * e)).length_squared();
    // the line-line closest point, then clamping each parameter in turn
    let det = aa * cc - bb * bb;
    let mut s = if cc > 0.0 && det > 1e-14 * aa * cc { ((aa * ee - bb * dd) / det).clamp(0.0, 1.0) } else { 0.0 };
    let mut t = ((bb * s - dd) / aa).clamp(0.0, t_hi);
    if cc > 0.0 {
        s = ((t * bb + ee) / cc).clamp(0.0, 1.0);
        t = ((bb * s - dd) / aa).clamp(0.0, t_hi);
        if cc > 0.0 {
            s = ((t * bb + ee) / cc).clamp(0.0, 1.0);
        }
    }
    let d2 = point_dist(t, s);
    d2.is_finite().then_some((d2, t, s))
}

impl BSplineCurve {
    /// Curves from control points (x, y, z, r) in world space, `curves` giving each curve's
    /// (first point, point count ≥ 4).
    pub fn new(points: Vec<Vec4>, curves: &[(u32, u32)]) -> Result<BSplineCurve, String> {
        let seg_bounds = |k: u32| -> Bounds3 {
            let q = &points[k as usize..k as usize + 4];
            let r = q.iter().fold(0f32, |m, p| m.max(p.w));
            let lo = q.iter().fold(Vec3::splat(f32::INFINITY), |m, p| m.min(p.truncate())) - r;
            let hi = q.iter().fold(Vec3::splat(f32::NEG_INFINITY), |m, p| m.max(p.truncate())) + r;
            let pad = gamma(6) * lo.abs().max(hi.abs()) + 1e-30;
            Bounds3 { min: lo - pad, max: hi + pad }
        };
        let set = CurveSegments::new(&points, curves, 4, "a B-spline curve needs at least four control points", seg_bounds)?;
        Ok(BSplineCurve { points: Arc::new(points), segments: Arc::new(set.segments), bvh: Arc::new(set.bvh), bounds: set.bounds })
    }

    /// The same curves with the points moved by `t` (the radii unchanged, as in Mitsuba).
    pub fn transformed(&self, t: &Transform) -> Result<BSplineCurve, String> {
        let points: Vec<Vec4> = self.points.iter().map(|p| t.point(p.truncate()).extend(p.w)).collect();
        let curves = curves_of(&self.segments, 4);
        BSplineCurve::new(points, &curves)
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
        Segment { q: [0, 1, 2, 3].map(|j| self.points[i + j].as_dvec4()) }
    }

    /// The u range a hit on segment k may have: [0, 1], a hair wider at joints inside a
    /// curve (whose neighbour also finds the root), exactly [0, 1] at the curve's open ends.
    fn u_range(&self, k: usize) -> (f64, f64) {
        let prev = k > 0 && self.segments[k - 1] + 1 == self.segments[k];
        let next = k + 1 < self.segments.len() && self.segments[k + 1] == self.segments[k] + 1;
        (if prev { -1e-9 } else { 0.0 }, if next { 1.0 + 1e-9 } else { 1.0 })
    }

    /// ∫ 2π r |c′| du over the segments (Gauss–Legendre, 4 nodes a segment; informative
    /// only: curves are never sampled by area).
    pub fn area(&self) -> f32 {
        let nodes = [(0.0694318442029737, 0.1739274225687269), (0.3300094782075719, 0.3260725774312731)];
        (0..self.segments.len())
            .map(|k| {
                let s = self.segment(k);
                nodes
                    .iter()
                    .flat_map(|&(x, w)| [(x, w), (1.0 - x, w)])
                    .map(|(x, w)| {
                        let e = s.eval(x);
                        w * TAU * e.r * e.c1.length()
                    })
                    .sum::<f64>()
            })
            .sum::<f64>() as f32
    }

    /// One segment's hit (t, u) alone (for tests).
    pub fn intersect_segment(&self, k: usize, ray: &Ray, t_max: f32) -> Option<(f32, f32)> {
        let (lo, hi) = self.u_range(k);
        let (t, u) = self.segment(k).intersect(ray.o.as_dvec3(), ray.d.as_dvec3(), t_max as f64, lo, hi)?;
        let t32 = t as f32;
        (t32 > 0.0 && t32 < t_max).then_some((t32, u as f32))
    }

    /// Nearest hit below t_max: (t, segment, segment-local u).
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, u32, f32)> {
        let r = PreparedRay::new(ray);
        let (o, d) = (ray.o.as_dvec3(), ray.d.as_dvec3());
        let mut t_best = t_max;
        let mut best = None;
        self.bvh.traverse::<Lanes2x4, true, (), _>(&r, &mut t_best, &[], |first, count, t_cur| {
            for &k in &self.bvh.order[first..first + count] {
                let (lo, hi) = self.u_range(k as usize);
                if let Some((t, u)) = self.segment(k as usize).intersect(o, d, *t_cur as f64, lo, hi) {
                    let t32 = t as f32;
                    if t32 > 0.0 && t32 < *t_cur {
                        *t_cur = t32;
                        best = Some((t32, k, u as f32));
                    }
                }
            }
            false
        });
        best
    }

    /// (p, p_error, n, uv, dp/du, dp/dv) at the hit o + t d on segment `k`, `u_hint` its
    /// segment-local u (refined here on the circle plane through the point).
    pub fn surface(&self, o: Vec3, d: Vec3, t: f32, k: u32, u_hint: f32) -> (Vec3, Vec3, Vec3, Vec2, Vec3, Vec3) {
        let seg = self.segment(k as usize);
        let x = o.as_dvec3() + t as f64 * d.as_dvec3();
        // the u whose circle plane holds x: (x − c(u))·c′(u) = 0
        let mut u = (u_hint as f64).clamp(0.0, 1.0);
        for _ in 0..4 {
            let e = seg.eval(u);
            let rr = x - e.c;
            let f = rr.dot(e.c1);
            let df = -e.c1.length_squared() + rr.dot(e.c2);
            if !(df.abs() > 0.0) {
                break;
            }
            u = (u - f / df).clamp(0.0, 1.0);
        }
        let e = seg.eval(u);
        let n = seg.normal(x, &e).normalize_or(DVec3::Z);
        let l = e.c1.length();
        let tn = e.c1.normalize_or(DVec3::X);
        // the radial direction in the circle's plane
        let rr = x - e.c;
        let rad = (rr - tn * rr.dot(tn)).normalize_or(n);
        let p = e.c + e.r * rad;
        let (rot, radial) = local_frame(tn);
        let mut ang = rad.dot(rot).atan2(rad.dot(radial));
        if ang < 0.0 {
            ang += TAU;
        }
        let segs = self.segments.len() as f64;
        let uv = Vec2::new((ang / TAU) as f32, ((u + k as f64) / segs) as f32);
        // partials (Mitsuba's): dp/du = 2π r (T × rad), dp/dv = N (c′ + r′ rad + r ∂rad/∂v)
        let cross = e.c1.cross(e.c2);
        let cl = cross.length();
        let kappa = cl / (l * l * l);
        // a straight stretch (κ below f32 epsilon, as Mitsuba): κ = τ = 0, ∂rad/∂v = 0
        let radv = if !(kappa >= f32::EPSILON as f64 / 2.0) || !kappa.is_finite() {
            DVec3::ZERO
        } else {
            let tau = if cl < 1e-6 || e.c3.length() < 1e-6 { 0.0 } else { e.c3.dot(cross) / (cl * cl) };
            let fn_ = cross.cross(e.c1).normalize();
            let fb = tn.cross(fn_).normalize();
            let (ct, st) = (fn_.dot(rad), fb.dot(rad));
            l * ct * (-kappa * tn + tau * fb) + l * st * (-tau * fn_)
        };
        let dp_du = TAU * e.r * tn.cross(rad);
        let dp_dv = segs * (e.c1 + e.r1 * rad + e.r * radv);
        let pf = p.as_vec3();
        let err = gamma(8) * (pf.abs() + Vec3::splat(e.r as f32)) + Vec3::splat(1e-7 * e.r as f32);
        (pf, err, n.as_vec3(), uv, dp_du.as_vec3(), dp_dv.as_vec3())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Accel, Shape};
    use crate::mc::rng::Pcg32;

    fn curve(pts: &[[f32; 4]]) -> BSplineCurve {
        BSplineCurve::new(pts.iter().map(|p| Vec4::from(*p)).collect(), &[(0, pts.len() as u32)]).unwrap()
    }

    /// (t, p, n, uv, segment, dp_du, dp_dv) of the nearest hit.
    fn hit(c: &BSplineCurve, o: Vec3, d: Vec3) -> Option<(f32, Vec3, Vec3, Vec2, u32, Vec3, Vec3)> {
        let (t, k, u) = c.intersect(&Ray::new(o, d), f32::INFINITY)?;
        let (p, _, n, uv, du, dv) = c.surface(o, d, t, k, u);
        Some((t, p, n, uv, k, du, dv))
    }

    #[test]
    fn geometry_bsplinecurve_straight_cylinder_and_cone_closed_forms() {
        // collinear, equally spaced control points: c(u) = (−0.5 + u, 0, 0); constant r: a
        // cylinder of radius 0.3 over x ∈ [−0.5, 0.5], open at both ends
        let cyl = curve(&[[-1.5, 0.0, 0.0, 0.3], [-0.5, 0.0, 0.0, 0.3], [0.5, 0.0, 0.0, 0.3], [1.5, 0.0, 0.0, 0.3]]);
        assert_eq!(cyl.segment_count(), 1);
        let (t, p, n, uv, k, du, dv) = hit(&cyl, Vec3::new(0.2, 0.1, 4.0), -Vec3::Z).unwrap();
        let z = (0.09f64 - 0.01).sqrt();
        assert!((t as f64 - (4.0 - z)).abs() < 1e-6, "{t}");
        assert!((n.as_dvec3() - DVec3::new(0.0, 0.1, z) / 0.3).length() < 1e-6 && (p.as_dvec3() - DVec3::new(0.2, 0.1, z)).length() < 1e-6, "{n} {p}");
        // u: atan2(n·ŵ_rot, n·ŵ_rad) with ŵ_rot = z, ŵ_rad = z × x = y; v = u_local = 0.7
        let ang = (z / 0.3).atan2(0.1 / 0.3) / TAU;
        assert!(k == 0 && (uv.x as f64 - ang).abs() < 1e-6 && (uv.y - 0.7).abs() < 1e-6, "{uv}");
        // dp/du = 2π r (T × rad), dp/dv = c′ (a straight line: no rotation of the frame)
        assert!((du.as_dvec3() - TAU * 0.3 * DVec3::X.cross(n.as_dvec3())).length() < 1e-5 && (dv - Vec3::X).length() < 1e-6, "{du} {dv}");
        // open ends: past x = ±0.5 nothing, even within the radius; nor into the open mouth
        assert!(hit(&cyl, Vec3::new(0.5 + 1e-4, 0.0, 4.0), -Vec3::Z).is_none());
        assert!(hit(&cyl, Vec3::new(0.5 - 1e-4, 0.0, 4.0), -Vec3::Z).is_some());
        assert!(hit(&cyl, Vec3::new(-0.5 - 1e-4, 0.0, 4.0), -Vec3::Z).is_none());
        assert!(hit(&cyl, Vec3::new(-3.0, 0.0, 0.1), Vec3::X).is_none());
        assert!(hit(&cyl, Vec3::new(-3.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.05)).is_none());
        // from inside: back faces culled
        for d in [Vec3::Z, -Vec3::Y, Vec3::X, Vec3::new(0.3, 0.5, -0.2)] {
            assert!(hit(&cyl, Vec3::new(0.1, 0.0, 0.0), d).is_none(), "{d}");
        }
        // grazing: just inside and outside the silhouette; misses and t_max
        let (t, _, n, _, _, _, _) = hit(&cyl, Vec3::new(0.0, 0.3 - 1e-4, 4.0), -Vec3::Z).unwrap();
        assert!((t as f64 - (4.0 - (0.09f64 - (0.3 - 1e-4f64).powi(2)).sqrt())).abs() < 1e-5 && n.y > 0.99, "{t}");
        assert!(hit(&cyl, Vec3::new(0.0, 0.3 + 1e-4, 4.0), -Vec3::Z).is_none());
        assert!(hit(&cyl, Vec3::new(0.0, 0.0, 4.0), Vec3::Z).is_none());
        assert!(cyl.intersect(&Ray::with_t_max(Vec3::new(0.0, 0.0, 4.0), -Vec3::Z, 3.6), 3.6).is_none());
        assert!(cyl.intersect(&Ray::with_t_max(Vec3::new(0.0, 0.0, 4.0), -Vec3::Z, 3.8), 3.8).is_some());

        // radii 0.1, 0.35, 0.6, 0.85: r(u) = 0.35 + 0.25u along x = −0.5 + u, the cone whose
        // circle at x has radius r (circles normal to the axis, not a sphere envelope); its
        // normal is (−r′, 0, 1)/√(1 + r′²) at the top. Mitsuba 3.9.1: t 2.525, 2.45, 2.6375,
        // n (−0.242536, 0, 0.970142), uv (0.25, 0.5), (0.25, 0.8); misses past x = ±0.5;
        // dp_du (0, −2.98451, 0), dp_dv (1, 0, 0.25) at x = 0
        let cone = curve(&[[-1.5, 0.0, 0.0, 0.1], [-0.5, 0.0, 0.0, 0.35], [0.5, 0.0, 0.0, 0.6], [1.5, 0.0, 0.0, 0.85]]);
        for (x, t_mi, v) in [(0.0f32, 2.525f32, 0.5f32), (0.3, 2.45, 0.8), (-0.45, 2.6375, 0.05)] {
            let (t, _, n, uv, _, du, dv) = hit(&cone, Vec3::new(x, 0.0, 3.0), -Vec3::Z).unwrap();
            assert!((t - t_mi).abs() < 2e-6 && (n - Vec3::new(-0.242536, 0.0, 0.970142)).length() < 2e-6, "{t} {n}");
            assert!((uv - Vec2::new(0.25, v)).abs().max_element() < 2e-6, "{uv}");
            if x == 0.0 {
                assert!((du - Vec3::new(0.0, -2.98451, 0.0)).length() < 1e-5 && (dv - Vec3::new(1.0, 0.0, 0.25)).length() < 1e-6, "{du} {dv}");
            }
        }
        // off the top: Mitsuba t 2.56916, n (−0.242536, 0.408481, 0.879954), uv (0.18083, 0.5)
        let (t, _, n, uv, _, _, _) = hit(&cone, Vec3::new(0.0, 0.2, 3.0), -Vec3::Z).unwrap();
        assert!((t - 2.56916).abs() < 1e-5 && (n - Vec3::new(-0.242536, 0.408481, 0.879954)).length() < 1e-5 && (uv.x - 0.18083).abs() < 1e-5, "{t} {n} {uv}");
        for o in [Vec3::new(0.51, 0.0, 3.0), Vec3::new(0.55, 0.0, 3.0), Vec3::new(-0.55, 0.0, 3.0)] {
            assert!(hit(&cone, o, -Vec3::Z).is_none(), "{o}");
        }
        assert!(hit(&cone, Vec3::new(-2.0, 0.0, 0.0), Vec3::X).is_none() && hit(&cone, Vec3::new(3.0, 0.0, 0.0), -Vec3::X).is_none());
    }

    /// Mitsuba 3.9.1 (llvm_ad_rgb, Embree) `scene.ray_intersect` on the two-segment curve of
    /// `mitsuba_curve`: rays from 4 units away aimed near c(u) of random segments and u (numpy
    /// seed 7, offsets 0.6 r), printed with %.7g: t, si.n, si.uv, si.prim_index, si.dp_du, si.dp_dv.
    fn mitsuba_curve() -> BSplineCurve {
        curve(&[[-1.5, 0.0, 0.0, 0.1], [-0.5, 0.8, 0.0, 0.25], [0.5, -0.4, 0.3, 0.15], [1.5, 0.6, -0.2, 0.3], [2.2, 0.0, 0.4, 0.2]])
    }

    /// (origin, direction, t, n, uv, segment, dp_du, dp_dv)
    type MitsubaHit = ([f32; 3], [f32; 3], f32, [f32; 3], [f32; 2], u32, [f32; 3], [f32; 3]);

    #[rustfmt::skip]
    const MITSUBA_HITS: [MitsubaHit; 20] = [
    ([-1.030553, 0.4435951, 3.198023], [0.5783944, -0.06927994, -0.8128101], 3.608501, [0.03981594, 0.2239898, 0.9737778], [0.2217219, 0.7697947], 1, [0.7389539, -1.205574, 0.2470935], [4.420101, -3.126042, 0.5383271]),
    ([1.711049, -3.712904, -0.1300574], [-0.1327589, 0.9901904, 0.04356756], 3.718153, [0.4297217, -0.9023853, 0.03224904], [0.4973523, 0.8062556], 1, [-0.2580214, -0.1743896, -1.441572], [1.149972, 0.3689889, -4.99853]),
    ([2.939507, -2.061246, -0.002077941], [-0.8088399, 0.5880283, -0.0008578359], 3.555136, [-0.2053729, -0.5398057, -0.8163528], [0.6543072, 0.3045008], 0, [0.6102621, 0.8153158, -0.6926458], [2.471757, -0.6271997, -0.2071009]),
    ([0.5244222, -3.969336, 0.420487], [-0.06875687, 0.9958916, -0.05892777], 3.820466, [-0.3702267, -0.9215412, 0.1170212], [0.4813489, 0.4167892], 0, [-0.03463471, -0.1370822, -1.189098], [2.477258, -1.008074, -0.1011398]),
    ([2.868801, 1.676941, -1.887323], [-0.8151376, -0.3173778, 0.4845844], 3.752929, [0.4295098, 0.4991167, -0.752598], [0.8612499, 0.1113305], 0, [0.355632, 0.9484628, 0.8319725], [2.272155, -0.9190807, 0.6871983]),
    ([0.7214704, 1.740049, 3.710504], [0.06157424, -0.4336166, -0.8989912], 3.80405, [0.1487923, 0.07029659, 0.9863667], [0.2505164, 0.7061378], 1, [0.6066626, -1.223709, -0.004302635], [2.444817, 0.04100877, -0.3717204]),
    ([-1.999006, -0.6046336, 3.465403], [0.5078105, 0.1801213, -0.842428], 3.786559, [-0.4608739, -0.5828413, 0.6692468], [0.3828581, 0.2602833], 0, [-0.3691861, -0.7644271, -0.9199703], [1.102768, -3.447213, -2.242729]),
    ([-2.485346, -0.5835224, -0.2078551], [0.9753582, 0.2068971, 0.07661516], 2.723893, [-0.1735081, -0.4867068, -0.8561608], [0.664935, 0.3543779], 0, [0.5518747, 0.8864227, -0.615752], [2.181666, -0.8581505, 0.04570581]),
    ([0.6560324, -1.438207, 3.873164], [0.005441111, 0.3396205, -0.9405468], 3.801188, [0.197009, -0.6057698, 0.7708635], [0.3583259, 0.5651006], 1, [0.005997201, -0.9717752, -0.7651854], [2.562822, 0.2266554, -0.4768663]),
    ([1.313991, 1.939112, -3.658889], [0.02796805, -0.4075592, 0.9127504], 3.725947, [-0.08351004, 0.3479357, -0.9337916], [0.8082339, 0.9907324], 1, [-0.4100766, 1.456232, 0.5792731], [2.510209, 0.8815796, 0.103991]),
    ([0.1591628, 3.288195, 2.350456], [0.2384479, -0.7714115, -0.589972], 3.761242, [-0.4095528, 0.7724319, 0.4854023], [0.07993834, 0.8261814], 1, [0.5798507, -0.4999423, 1.284812], [2.914245, 0.2126593, 2.120452]),
    ([1.202095, -2.612924, 3.112848], [-0.194216, 0.6349658, -0.7477289], 3.808223, [-0.09728993, -0.8565337, 0.5068379], [0.4152922, 0.4892382], 0, [-0.1721543, -0.5908856, -1.031615], [2.806045, -0.481511, -0.2750978]),
    ([-0.7452782, 0.7737112, -3.46709], [0.4768469, -0.1646414, 0.8634294], 3.781817, [-0.24841, -0.1286872, -0.9600688], [0.7516729, 0.8068955], 1, [-0.7244545, 1.285322, 0.01516288], [-0.2812147, 5.105818, -0.6116199]),
    ([1.495494, 0.699376, -3.474501], [-0.50486, -0.05197266, 0.8616351], 3.857583, [0.1650952, 0.168213, -0.9718271], [0.7819935, 0.004786297], 0, [0.2368995, 1.26259, 0.2587857], [2.261215, -0.3835755, 0.3177452]),
    ([-2.029535, 2.778153, -1.216687], [0.6190728, -0.7073725, 0.3411349], 3.603264, [0.4514916, 0.5086794, -0.7330761], [0.8672166, 0.3089282], 0, [0.4143646, 0.8159765, 0.821406], [2.088285, -0.6472085, 0.8370483]),
    ([3.519965, -0.3877726, 2.59907], [-0.7816963, 0.07593083, -0.6190197], 3.671021, [0.1669664, -0.3984197, 0.901878], [0.3182383, 0.555076], 1, [0.04490045, -1.121635, -0.5038131], [2.485571, 0.1484793, -0.3945665]),
    ([0.2405748, -0.5581414, -3.783598], [0.2465665, 0.1858298, 0.9511426], 3.749063, [-0.09180455, -0.3406119, -0.9357111], [0.7090916, 0.8447369], 1, [-0.7712028, 1.24712, -0.3783048], [1.054906, 2.557667, -1.034526]),
    ([0.2264128, 3.192416, -2.774185], [-0.1142353, -0.7182574, 0.6863356], 3.882388, [0.2683227, 0.1242566, -0.9552818], [0.7882546, 0.1149389], 0, [0.5672114, 1.140023, 0.3076071], [2.225018, -0.7756464, 0.52408]),
    ([0.1383963, -3.085187, 2.168827], [-0.1321438, 0.8538524, -0.5034621], 3.894863, [-0.4558272, -0.680051, 0.5742404], [0.4016677, 0.1110343], 0, [-0.2065455, -0.7515591, -1.053997], [1.72111, -1.150683, 0.003492177]),
    ([4.575393, -1.321821, 0.8790938], [-0.9196454, 0.3112848, -0.239487], 3.967567, [0.0779029, -0.7158395, -0.6939057], [0.6311461, 0.6998214], 1, [-0.6358587, 0.7996334, -0.8962956], [1.700184, 1.450031, -1.304991]),
    ];
    #[rustfmt::skip]
    const MITSUBA_MISSES: [([f32; 3], [f32; 3]); 4] = [
        ([-1.847813, -0.09029915, -2.272766], [0.8413678, 0.03264158, 0.5394765]),
        ([-3.337068, -0.3865166, 0.9791462], [0.9588225, 0.08060874, -0.2723265]),
        ([5.169209, -0.7477379, -0.7713486], [-0.9518389, 0.2498517, 0.177699]),
        ([-1.9359, 0.7252237, 3.761949], [0.3192275, -0.1319665, -0.9384448]),
    ];

    #[test]
    fn geometry_bsplinecurve_matches_mitsuba_ray_queries() {
        let c = mitsuba_curve();
        assert_eq!(c.segment_count(), 2);
        for (o, d, t_mi, n_mi, uv_mi, k_mi, du_mi, dv_mi) in MITSUBA_HITS {
            let (o, d) = (Vec3::from(o), Vec3::from(d));
            let (t, _, n, uv, k, du, dv) = hit(&c, o, d).unwrap_or_else(|| panic!("no hit for {o} {d}"));
            assert_eq!(k, k_mi, "{o} {d}");
            assert!((t - t_mi).abs() < 1e-4 * t_mi, "t {t} vs {t_mi}");
            assert!((n - Vec3::from(n_mi)).length() < 1e-4, "n {n} vs {n_mi:?}");
            assert!((uv - Vec2::from(uv_mi)).abs().max_element() < 1e-4, "uv {uv} vs {uv_mi:?}");
            assert!((du - Vec3::from(du_mi)).length() < 1e-4 * du.length().max(1.0), "dp_du {du} vs {du_mi:?}");
            assert!((dv - Vec3::from(dv_mi)).length() < 1e-4 * dv.length().max(1.0), "dp_dv {dv} vs {dv_mi:?}");
        }
        for (o, d) in MITSUBA_MISSES {
            assert!(hit(&c, Vec3::from(o), Vec3::from(d)).is_none(), "{o:?} {d:?}");
        }
    }

    /// A dense ray grid over a closed circle-like spline of constant radius (8 segments)
    /// against the brute-force envelope: with constant r the circle sweep is the boundary of
    /// the union of spheres about c(u), whose entry t along the ray is sampled at 512 u a
    /// segment (error ~ (Δu|c′|)²/8r ≈ 1e-6). Every ray off a thin silhouette band agrees on
    /// hit or miss and on t: no holes at piece or segment boundaries, no double or far roots.
    #[test]
    fn geometry_bsplinecurve_circle_is_watertight_against_dense_sampling() {
        let r = 0.2f32;
        let mut pts: Vec<[f32; 4]> = (0..8)
            .map(|i| {
                let a = TAU as f32 * i as f32 / 8.0;
                [a.cos(), a.sin(), 0.1 * (2.0 * a).sin(), r]
            })
            .collect();
        pts.extend_from_within(0..3);
        let c = curve(&pts);
        assert_eq!(c.segment_count(), 8);
        let segs: Vec<Segment> = (0..8).map(|k| c.segment(k)).collect();
        let d = Vec3::new(0.3, -0.2, -1.0).normalize();
        let dd = d.as_dvec3();
        let n = 110;
        let (mut compared, mut hits, mut near_joint) = (0, 0, 0);
        for i in 0..n {
            for j in 0..n {
                let o = Vec3::new(-1.5 + 3.0 * (i as f32 + 0.5) / n as f32, -1.5 + 3.0 * (j as f32 + 0.5) / n as f32, 0.0) - 4.0 * d;
                let od = o.as_dvec3();
                let (mut dmin, mut t_ref) = (f64::INFINITY, f64::INFINITY);
                for s in &segs {
                    for m in 0..=512 {
                        let e = s.eval(m as f64 / 512.0);
                        let tc = (e.c - od).dot(dd);
                        let q = (od + tc * dd - e.c).length_squared();
                        dmin = dmin.min(q.sqrt());
                        let rr = r as f64;
                        if q < rr * rr {
                            t_ref = t_ref.min(tc - (rr * rr - q).sqrt());
                        }
                    }
                }
                if (dmin - r as f64).abs() < 2e-5 {
                    continue; // the silhouette band, where sampling cannot decide
                }
                compared += 1;
                let got = c.intersect(&Ray::new(o, d), f32::INFINITY);
                match got {
                    None => assert!(t_ref.is_infinite(), "hole at {o}: reference t {t_ref}"),
                    Some((t, k, u)) => {
                        assert!(t_ref.is_finite(), "hit at {o} (t {t}, segment {k}) where the reference misses");
                        // the sampled spheres' union lies inside the true one by ≲ 1e-6 along
                        // the normal: t_ref is later, by that over the cosine at most
                        let (_, _, nrm, _, _, _) = c.surface(o, d, t, k, u);
                        let tol = 3e-6 / nrm.dot(d).abs().max(0.02) as f64;
                        assert!(t_ref - (t as f64) > -1e-6 && t_ref - (t as f64) < tol, "{o}: t {t} vs {t_ref}");
                        hits += 1;
                        if !(0.01..=0.99).contains(&u) {
                            near_joint += 1;
                        }
                    }
                }
            }
        }
        assert!(compared > 11000 && hits > 2000 && near_joint > 20, "{compared} {hits} {near_joint}");
    }

    /// The same over an open curve whose radius varies (0.05 to 0.3, 4 segments), against
    /// the circles themselves: a ray meets the solid tube iff for some u its crossing of the
    /// plane normal to c′(u) lies within r(u) of c(u) (sampled at 1024 u a segment; the view
    /// keeps |d·T| well above 0 so that crossing is well defined). Rays whose crossing set
    /// reaches the open ends are left out (they may look into the tube); the hit must lie on
    /// the surface, face the ray, and be the first crossing (t within the sampling error).
    #[test]
    fn geometry_bsplinecurve_varying_radius_is_watertight_against_dense_sampling() {
        let pts = [
            [-1.6f32, 0.0, 0.0, 0.1],
            [-1.0, 0.5, 0.1, 0.3],
            [-0.3, -0.4, 0.0, 0.05],
            [0.4, 0.3, -0.2, 0.25],
            [1.0, -0.2, 0.2, 0.1],
            [1.6, 0.4, 0.0, 0.3],
            [2.2, 0.0, 0.1, 0.2],
        ];
        let c = curve(&pts);
        let ns = c.segment_count();
        assert_eq!(ns, 4);
        let segs: Vec<Segment> = (0..ns).map(|k| c.segment(k)).collect();
        let d = Vec3::new(0.8, 0.0, -1.0).normalize();
        let dd = d.as_dvec3();
        const M: usize = 1024;
        for s in &segs {
            for m in 0..=M {
                let e = s.eval(m as f64 / M as f64);
                assert!(dd.dot(e.c1.normalize()).abs() > 0.2);
            }
        }
        let (nx, ny) = (150, 60);
        let (mut compared, mut hits) = (0, 0);
        for i in 0..nx {
            for j in 0..ny {
                let o = Vec3::new(-1.8 + 4.2 * (i as f32 + 0.5) / nx as f32, -0.8 + 1.6 * (j as f32 + 0.5) / ny as f32, 0.0) - 4.0 * d;
                let od = o.as_dvec3();
                let (mut hmin, mut t_ref, mut at_end) = (f64::INFINITY, f64::INFINITY, false);
                for (k, s) in segs.iter().enumerate() {
                    for m in 0..=M {
                        let u = m as f64 / M as f64;
                        let e = s.eval(u);
                        let t = (e.c - od).dot(e.c1) / dd.dot(e.c1);
                        let h = ((od + t * dd - e.c).length_squared() - e.r * e.r) / (e.r * e.r);
                        hmin = hmin.min(h);
                        if h < 0.0 && t > 0.0 {
                            t_ref = t_ref.min(t);
                            let g = (u + k as f64) / ns as f64;
                            at_end |= !(0.02..=0.98).contains(&g);
                        }
                    }
                }
                if hmin.abs() < 1e-3 || at_end {
                    continue;
                }
                compared += 1;
                match c.intersect(&Ray::new(o, d), f32::INFINITY) {
                    None => assert!(t_ref.is_infinite(), "hole at {o}: reference t {t_ref}"),
                    Some((t, k, u)) => {
                        assert!(t_ref.is_finite(), "hit at {o} (t {t}, segment {k}) where the reference misses");
                        assert!((t as f64 - t_ref).abs() < 3e-3, "{o}: t {t} vs {t_ref}");
                        let x = od + t as f64 * dd;
                        let (fg, _, _) = segs[k as usize].residual(x, dd, 0.0, u as f64).unwrap();
                        assert!(fg[0].abs() < 1e-5 && fg[1].abs() < 1e-5, "{o}: off the surface {fg:?}");
                        assert!(segs[k as usize].front_facing(x, u as f64, dd));
                        hits += 1;
                    }
                }
            }
        }
        assert!(compared > 7000 && hits > 1000, "{compared} {hits}");
    }

    #[test]
    fn geometry_bsplinecurve_hits_lie_on_the_surface_and_bvh_matches_brute_force() {
        // many random curves: the accel agrees with testing every segment, hits are on the
        // surface and front-facing, and rays leaving a hit do not hit it again
        let mut rng = Pcg32::new(5, 9);
        let (points, curves) = crate::geometry::curve_segments::random_curves(&mut rng, 200, (4, 5), (0.02, 0.06), 0.25);
        let c = BSplineCurve::new(points, &curves).unwrap();
        let accel = Accel::build(vec![Shape::BSplineCurve(c.clone())]);
        let mut hits = 0;
        for _ in 0..3000 {
            let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 8.0 - 4.0;
            let target = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 4.0 - 2.0;
            let ray = Ray::new(o, target - o);
            let a = accel.intersect(&ray);
            let b = accel.intersect_brute(&ray);
            assert_eq!(a.map(|h| h.t), b.map(|h| h.t), "{ray:?}");
            if let Some(h) = a {
                hits += 1;
                let seg = c.segment(h.prim as usize);
                let u = (h.uv.y as f64 * c.segment_count() as f64 - h.prim as f64).clamp(0.0, 1.0);
                let (fg, _, _) = seg.residual(h.p.as_dvec3(), ray.d.as_dvec3(), 0.0, u).unwrap();
                assert!(fg[0].abs() < 1e-4 && fg[1].abs() < 1e-5, "{fg:?}");
                assert!(h.n_geo.dot(ray.d) < 0.0, "front faces only");
                assert!(h.dp_du.dot(h.n_geo).abs() < 1e-4 * h.dp_du.length(), "dp_du tangent");
                let out = h.spawn_ray(h.n_geo);
                assert!(accel.intersect(&out).is_none_or(|g| g.t > 1e-4), "self-hit outward");
                let through = h.spawn_ray(ray.d);
                if let Some(g) = accel.intersect(&through) {
                    assert!(g.prim != h.prim || g.t > 1e-4, "self-hit through the fibre");
                }
            }
        }
        assert!(hits > 300, "{hits}");
        // transformed: the radii stay, the segments too
        let moved = c.transformed(&Transform::translate(Vec3::new(1.0, 0.0, 0.0))).unwrap();
        assert_eq!(moved.segment_count(), c.segment_count());
        assert_eq!(moved.points()[3].w, c.points()[3].w);
        assert!(BSplineCurve::new(vec![Vec4::ZERO; 3], &[(0, 3)]).is_err());
    }
}
