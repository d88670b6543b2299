//! A signed-distance grid (Mitsuba 3's `sdfgrid`): values s_ijk at the nodes of an
//! n_x × n_y × n_z lattice spanning the unit cube (node (i, j, k) at (i/(n_x − 1),
//! j/(n_y − 1), k/(n_z − 1))), mapped to the world by `to_world`. The surface is the zero set
//! of the trilinear interpolant f; f > 0 is outside.
//!
//! Voxel coordinates v = diag(n − 1)·to_world⁻¹·p make voxel (i, j, k) the unit cube
//! [i, i + 1] × [j, j + 1] × [k, k + 1]; the ray parameter t is the same in every space (the
//! maps are affine). Inside a voxel, with local x, y, z ∈ [0, 1] and corner values s_abc,
//!   f = a₀ + a_x x + a_y y + a_z z + a_xy xy + a_xz xz + a_yz yz + a_xyz xyz
//! (a₀ = s₀₀₀, a_x = s₁₀₀ − s₀₀₀, …, a_xyz = s₁₁₁ − s₁₁₀ − s₁₀₁ − s₀₁₁ + s₁₀₀ + s₀₁₀ + s₀₀₁ − s₀₀₀),
//! and along the ray q(t) = q₀ + t d the interpolant is the cubic c₃t³ + c₂t² + c₁t + c₀
//! (Hansson-Söderlund, Evans and Akenine-Möller, "Ray Tracing of Signed Distance Function
//! Grids", JCGT 11(3), 2022). Its first root on the ray's segment in the voxel is found as
//! Mitsuba does: the roots of the derivative split the segment into monotone pieces; the
//! first piece whose ends differ in sign (f(a)·f(b) ≤ 0) holds it, refined here by bisection
//! in f64 to the last bits (Mitsuba: regula falsi to 1e-5).
//!
//! Only voxels whose eight values are not all > 0 nor all < 0 can hold surface; they are
//! the primitives of a BVH in voxel space, each bounded by Mitsuba's tight box (the box of
//! the zero crossings on the voxel's twelve edges and of its zero corners, Hansson-Söderlund
//! and Akenine-Möller 2023), widened by 10⁻⁴ voxel so rounding cannot cull a hit. The
//! nearest-first traversal with a shrinking t_max gives the nearest hit.
//!
//! Normals (Mitsuba's `compute_surface_interaction`):
//! - geometric: ∇f of the trilinear interpolant in the voxel ⌊v⌋ holding the hit (clamped to
//!   the grid), carried to the world as a normal (inverse transpose); also the shading
//!   normal under `normals = analytic`;
//! - `smooth` shading: the eight voxels around the node nearest to the hit
//!   (v₀₀₀ = round(v) − (1, 1, 1), …); each one's unit gradient of its own trilinear
//!   interpolant evaluated at the hit (through Mitsuba's clamped texture lookup, so a voxel
//!   past the grid's upper end gives a zero component there), voxels with a negative index
//!   left out (weight moved to the other side of their axis), blended trilinearly with
//!   weights v − round(v) + ½. (A voxel whose gradient there is zero adds nothing; Mitsuba
//!   divides by its zero length and shades with NaN.)
//!
//! No uv (0, 0), tangents zero: the shading frame is `coordinate_system(n)`. An sdfgrid has
//! no area measure in Mitsuba (surface area 0, no position sampling): it cannot emit.

use std::fmt;

use glam::{DAffine3, DMat3, DVec3, Vec3, Vec3A};

use super::bounds::Bounds3;
use super::bvh::{BuildPrim, Bvh};
use super::bvh8::{Bvh8, Lanes8};
use super::ray::{gamma, PreparedRay, Ray};
use super::transform::Transform;

/// The most voxels with surface a grid may have (each is a BVH primitive).
pub const MAX_SURFACE_VOXELS: usize = 1 << 25;

/// How the shading normal is found (Mitsuba's `normals`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SdfNormals {
    Analytic,
    Smooth,
}

#[derive(Clone)]
pub struct SdfGrid {
    /// Nodes along x, y, z (each ≥ 2).
    res: [usize; 3],
    /// `data[(z·n_y + y)·n_x + x]`.
    data: Box<[f32]>,
    normals: SdfNormals,
    /// World → voxel coordinates.
    to_voxel: DAffine3,
    /// World → unit cube's linear part, transposed (normals of unit-cube gradients).
    to_local_t: DMat3,
    to_world: Transform,
    bvh: Bvh8,
    bounds: Bounds3,
    voxels: usize,
}

impl fmt::Debug for SdfGrid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SdfGrid")
            .field("res", &self.res)
            .field("normals", &self.normals)
            .field("surface_voxels", &self.voxels)
            .field("bounds", &self.bounds)
            .finish()
    }
}

impl SdfGrid {
    /// A grid of `res` nodes (each ≥ 2; `data` as laid out in a `.vol` file, finite), the
    /// unit cube placed by `to_world` (invertible). Errors name what is wrong.
    pub fn new(res: [usize; 3], data: Vec<f32>, to_world: Transform, normals: SdfNormals) -> Result<SdfGrid, String> {
        if res.iter().any(|&r| r < 2) {
            return Err(format!("an SDF grid needs at least 2 values along each axis, got {} × {} × {}", res[0], res[1], res[2]));
        }
        if res.iter().try_fold(1usize, |a, &r| a.checked_mul(r)) != Some(data.len()) {
            return Err(format!("{} values for a {} × {} × {} grid", data.len(), res[0], res[1], res[2]));
        }
        if let Some(i) = data.iter().position(|v| !v.is_finite()) {
            return Err(format!("value {i} of the SDF grid is {}: values must be finite", data[i]));
        }
        let m = to_world.matrix.as_dmat4();
        let world = DAffine3::from_mat4(m);
        let det = world.matrix3.determinant();
        if !(det.is_finite() && det != 0.0) {
            return Err("to_world must be an invertible affine transform".into());
        }
        let to_local = world.inverse();
        let scale = DVec3::new((res[0] - 1) as f64, (res[1] - 1) as f64, (res[2] - 1) as f64);
        let to_voxel = DAffine3::from_scale(scale) * to_local;
        let mut grid = SdfGrid {
            res,
            data: data.into_boxed_slice(),
            normals,
            to_voxel,
            to_local_t: to_local.matrix3.transpose(),
            to_world,
            bvh: Bvh8::default(),
            bounds: Bounds3::EMPTY,
            voxels: 0,
        };
        let prims = grid.surface_voxels()?;
        if prims.is_empty() {
            return Err("the SDF grid has no voxel with surface (Mitsuba: \"SDFGrid should at least have one non-empty voxel\")".into());
        }
        grid.voxels = prims.len();
        let bvh = Bvh::build(prims, 4, 1);
        grid.bvh = Bvh8::from_binary(&bvh, 1, 4, 1);
        // world box of the unit cube (Mitsuba's bbox())
        let mut b = Bounds3::EMPTY;
        for c in 0..8 {
            let corner = Vec3::new((c & 1) as f32, ((c >> 1) & 1) as f32, ((c >> 2) & 1) as f32);
            b = b.extend(grid.to_world.point(corner));
        }
        let pad = Vec3::splat(gamma(4) * b.min.abs().max(b.max.abs()).max_element());
        grid.bounds = Bounds3 { min: b.min - pad, max: b.max + pad };
        Ok(grid)
    }

    /// The same grid under `t` ∘ to_world.
    pub fn transformed(&self, t: &Transform) -> Result<SdfGrid, String> {
        SdfGrid::new(self.res, self.data.to_vec(), t.compose(&self.to_world), self.normals)
    }

    pub fn res(&self) -> [usize; 3] {
        self.res
    }
    pub fn normals(&self) -> SdfNormals {
        self.normals
    }
    pub fn to_world(&self) -> &Transform {
        &self.to_world
    }
    /// Voxels that may hold surface (the BVH's primitives).
    pub fn surface_voxel_count(&self) -> usize {
        self.voxels
    }
    pub fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    #[inline]
    fn value(&self, x: usize, y: usize, z: usize) -> f64 {
        self.data[(z * self.res[1] + y) * self.res[0] + x] as f64
    }

    /// The eight corner values of voxel (x, y, z), corner c = (c & 1, c >> 1 & 1, c >> 2 & 1).
    #[inline]
    fn corners(&self, x: usize, y: usize, z: usize) -> [f64; 8] {
        std::array::from_fn(|c| self.value(x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1)))
    }

    #[inline]
    fn voxel_of(&self, id: u32) -> [usize; 3] {
        let (vx, vy) = (self.res[0] - 1, self.res[1] - 1);
        let id = id as usize;
        [id % vx, (id / vx) % vy, id / (vx * vy)]
    }

    /// The voxels that may hold surface, with their tight boxes (voxel space).
    fn surface_voxels(&self) -> Result<Vec<BuildPrim>, String> {
        let [vx, vy, vz] = [self.res[0] - 1, self.res[1] - 1, self.res[2] - 1];
        let mut prims = Vec::new();
        for z in 0..vz {
            for y in 0..vy {
                for x in 0..vx {
                    let f = self.corners(x, y, z);
                    if f.iter().all(|&v| v > 0.0) || f.iter().all(|&v| v < 0.0) {
                        continue;
                    }
                    if prims.len() >= MAX_SURFACE_VOXELS {
                        return Err(format!("the SDF grid has more than {MAX_SURFACE_VOXELS} voxels with surface"));
                    }
                    let (lo, hi) = tight_box(&f);
                    let o = Vec3A::new(x as f32, y as f32, z as f32);
                    let pad = Vec3A::splat(1e-4);
                    let id = (x + vx * (y + vy * z)) as u32;
                    prims.push(BuildPrim::new(o + lo - pad, o + hi + pad, id));
                }
            }
        }
        Ok(prims)
    }

    /// The ray in voxel coordinates (f64, and prepared in f32 for the BVH).
    #[inline]
    fn voxel_ray(&self, ray: &Ray, t_max: f32) -> (DVec3, DVec3, Option<PreparedRay>) {
        let o = self.to_voxel.transform_point3(ray.o.as_dvec3());
        let d = self.to_voxel.transform_vector3(ray.d.as_dvec3());
        let r = Ray { o: o.as_vec3(), d: d.as_vec3(), t_max };
        (o, d, r.is_valid().then(|| PreparedRay::new(&r)))
    }

    /// The nearest t ∈ (0, t_max) where the ray meets the surface, with the voxel's id.
    #[inline(always)]
    pub(crate) fn intersect<L: Lanes8>(&self, ray: &Ray, t_max: f32) -> Option<(f32, u32)> {
        let (o, d, Some(r)) = self.voxel_ray(ray, t_max) else { return None };
        let mut best = None;
        let mut t_max = t_max;
        self.bvh.traverse::<L, true, (), _>(&r, &mut t_max, &[], |first, count, t_max| {
            for &id in &self.bvh.order[first..first + count] {
                if let Some(t) = self.intersect_voxel(id, o, d, *t_max) {
                    *t_max = t;
                    best = Some((t, id));
                }
            }
            false
        });
        best
    }

    /// Whether the surface is met for t ∈ (0, t_max).
    #[inline(always)]
    pub(crate) fn occluded<L: Lanes8>(&self, ray: &Ray, t_max: f32) -> bool {
        let (o, d, Some(r)) = self.voxel_ray(ray, t_max) else { return false };
        let mut t = t_max;
        self.bvh.traverse::<L, false, (), _>(&r, &mut t, &[], |first, count, t_max| {
            self.bvh.order[first..first + count].iter().any(|&id| self.intersect_voxel(id, o, d, *t_max).is_some())
        })
    }

    /// The first root of the interpolant along o + t d (voxel space) inside voxel `id`, for
    /// t ∈ (0, t_max).
    fn intersect_voxel(&self, id: u32, o: DVec3, d: DVec3, t_max: f32) -> Option<f32> {
        let [x, y, z] = self.voxel_of(id);
        let lo = DVec3::new(x as f64, y as f64, z as f64);
        // the ray's segment in the voxel's box
        let inv = d.recip();
        let (ta, tb) = ((lo - o) * inv, (lo + DVec3::ONE - o) * inv);
        let (tn, tf) = (ta.min(tb), ta.max(tb));
        let enter = tn.x.max(tn.y).max(tn.z).max(0.0);
        let exit = tf.x.min(tf.y).min(tf.z).min(t_max as f64);
        // NaN-safe: a ray parallel to a face through it gives NaN bounds, and no segment
        if !(enter < exit) {
            return None;
        }
        let [s000, s100, s010, s110, s001, s101, s011, s111] = self.corners(x, y, z);
        let a0 = s000;
        let ax = s100 - s000;
        let ay = s010 - s000;
        let az = s001 - s000;
        let axy = s110 - s100 - s010 + s000;
        let axz = s101 - s100 - s001 + s000;
        let ayz = s011 - s010 - s001 + s000;
        let axyz = s111 - s110 - s101 - s011 + s100 + s010 + s001 - s000;
        let q = o + enter * d - lo;
        let (ox, oy, oz) = (q.x, q.y, q.z);
        let (dx, dy, dz) = (d.x, d.y, d.z);
        let c0 = a0 + ax * ox + ay * oy + az * oz + axy * ox * oy + axz * ox * oz + ayz * oy * oz + axyz * ox * oy * oz;
        let c1 = ax * dx
            + ay * dy
            + az * dz
            + axy * (ox * dy + oy * dx)
            + axz * (ox * dz + oz * dx)
            + ayz * (oy * dz + oz * dy)
            + axyz * (dx * oy * oz + ox * dy * oz + ox * oy * dz);
        let c2 = axy * dx * dy + axz * dx * dz + ayz * dy * dz + axyz * (ox * dy * dz + dx * oy * dz + dx * dy * oz);
        let c3 = axyz * dx * dy * dz;
        let s = first_root([c0, c1, c2, c3], exit - enter)?;
        let t = (enter + s) as f32;
        (t > 0.0 && t < t_max).then_some(t)
    }

    /// The surface at the hit o + t d found in voxel `id`: (p, p_error, geometric normal,
    /// shading normal), unit normals pointing to f > 0.
    pub fn surface(&self, o: Vec3, d: Vec3, t: f32) -> (Vec3, Vec3, Vec3, Vec3) {
        let pw = o.as_dvec3() + t as f64 * d.as_dvec3();
        let p = pw.as_vec3();
        let v = self.to_voxel.transform_point3(pw);
        let g = self.gradient_in_voxel(v, self.voxel_index(v));
        let n_geo = (self.to_local_t * g).normalize();
        let n_geo = if n_geo.is_finite() { n_geo } else { (-d.as_dvec3()).normalize() };
        let n_sh = match self.normals {
            SdfNormals::Analytic => n_geo,
            SdfNormals::Smooth => {
                let n = (self.to_local_t * self.smooth_local(v)).normalize();
                if n.is_finite() {
                    n
                } else {
                    n_geo
                }
            }
        };
        // the point's rounding to f32 and the root's (refined to the last bits of f64)
        let p_error = gamma(6) * (p.abs() + o.abs() + (t * d).abs());
        (p, p_error, n_geo.as_vec3(), n_sh.as_vec3())
    }

    /// ⌊v⌋ clamped to the voxels (Mitsuba's `sdf_grad` voxel).
    #[inline]
    fn voxel_index(&self, v: DVec3) -> [i64; 3] {
        std::array::from_fn(|k| (v[k].floor().clamp(0.0, (self.res[k] - 2) as f64)) as i64)
    }

    /// Mitsuba's clamped linear texture lookup at voxel-space point v: the trilinear
    /// interpolant with v clamped to the grid.
    fn lookup(&self, v: DVec3) -> f64 {
        let mut i = [0usize; 3];
        let mut f = [0f64; 3];
        for k in 0..3 {
            let hi = (self.res[k] - 1) as f64;
            let c = if v[k].is_nan() { 0.0 } else { v[k].clamp(0.0, hi) };
            let b = c.floor().min(hi - 1.0);
            i[k] = b as usize;
            f[k] = c - b;
        }
        let s = self.corners(i[0], i[1], i[2]);
        let lerp = |a: f64, b: f64, w: f64| a + (b - a) * w;
        let x00 = lerp(s[0], s[1], f[0]);
        let x10 = lerp(s[2], s[3], f[0]);
        let x01 = lerp(s[4], s[5], f[0]);
        let x11 = lerp(s[6], s[7], f[0]);
        lerp(lerp(x00, x10, f[1]), lerp(x01, x11, f[1]), f[2])
    }

    /// Mitsuba's `voxel_grad`: the gradient (unit-cube coordinates) of voxel `c`'s
    /// interpolant at v, by differences across the voxel through `lookup`.
    fn gradient_in_voxel(&self, v: DVec3, c: [i64; 3]) -> DVec3 {
        let c = DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64);
        let dx = self.lookup(DVec3::new(c.x + 1.0, v.y, v.z)) - self.lookup(DVec3::new(c.x, v.y, v.z));
        let dy = self.lookup(DVec3::new(v.x, c.y + 1.0, v.z)) - self.lookup(DVec3::new(v.x, c.y, v.z));
        let dz = self.lookup(DVec3::new(v.x, v.y, c.z + 1.0)) - self.lookup(DVec3::new(v.x, v.y, c.z));
        // per voxel-space unit → per unit-cube unit
        DVec3::new(dx * (self.res[0] - 1) as f64, dy * (self.res[1] - 1) as f64, dz * (self.res[2] - 1) as f64)
    }

    /// Mitsuba's `smooth_sh` at voxel-space point v (unit-cube coordinates, not normalised).
    fn smooth_local(&self, v: DVec3) -> DVec3 {
        let r = DVec3::new(v.x.round_ties_even(), v.y.round_ties_even(), v.z.round_ties_even());
        let base = [r.x as i64 - 1, r.y as i64 - 1, r.z as i64 - 1];
        let mut n = [DVec3::ZERO; 8];
        let mut ok = [false; 8];
        for c in 0..8 {
            let idx = [base[0] + (c & 1) as i64, base[1] + ((c >> 1) & 1) as i64, base[2] + ((c >> 2) & 1) as i64];
            ok[c] = idx.iter().all(|&i| i >= 0);
            if ok[c] {
                // a zero gradient (a voxel past the grid's corner) adds nothing (Mitsuba's
                // normalize(0) is NaN, which spoils the blend)
                n[c] = self.gradient_in_voxel(v, idx).normalize_or_zero();
            }
        }
        let mut w = v - r + DVec3::splat(0.5);
        // an axis whose voxels on one side are all left out takes the other side's
        for axis in 0..3 {
            let bit = 1 << axis;
            let side = |one: bool| (0..8).filter(|c| ((c & bit) != 0) == one).all(|c| !ok[c]);
            if side(false) {
                w[axis] = 1.0;
            }
            if side(true) {
                w[axis] = 0.0;
            }
        }
        let mut out = DVec3::ZERO;
        for c in 0..8 {
            if !ok[c] {
                continue;
            }
            let f = |axis: usize| if (c >> axis) & 1 == 1 { w[axis] } else { 1.0 - w[axis] };
            out += f(0) * f(1) * f(2) * n[c];
        }
        out
    }
}

/// Mitsuba's tight box of a voxel's zero set (voxel-local [0, 1]³): the zero corners'
/// faces and the zero crossings on the twelve edges.
fn tight_box(f: &[f64; 8]) -> (Vec3A, Vec3A) {
    let corner = |c: usize| Vec3A::new((c & 1) as f32, ((c >> 1) & 1) as f32, ((c >> 2) & 1) as f32);
    let zero = |c: usize| f[c] == 0.0;
    let mut lo = Vec3A::ONE;
    let mut hi = Vec3A::ZERO;
    for axis in 0..3 {
        let bit = 1 << axis;
        if (0..8).any(|c| c & bit == 0 && zero(c)) {
            lo[axis] = 0.0;
        }
        if (0..8).any(|c| c & bit != 0 && zero(c)) {
            hi[axis] = 1.0;
        }
    }
    for c1 in 0..8 {
        for shift in 0..3 {
            if c1 & (1 << shift) != 0 {
                continue;
            }
            let c2 = c1 | (1 << shift);
            if f[c1] * f[c2] <= 0.0 && f[c1] != f[c2] {
                let s = (f[c1] / (f[c1] - f[c2])) as f32;
                let p = corner(c1) + s * (corner(c2) - corner(c1));
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
    }
    // a voxel with surface but no crossing found (cannot happen for a sign change) keeps
    // its whole box
    if lo.cmpgt(hi).any() {
        return (Vec3A::ZERO, Vec3A::ONE);
    }
    (lo, hi)
}

/// Real roots of a t² + b t + c, ascending (a = 0: the linear root, twice).
fn quadratic(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a == 0.0 {
        return (b != 0.0).then(|| {
            let t = -c / b;
            (t, t)
        });
    }
    let disc = b * b - 4.0 * a * c;
    if !(disc >= 0.0) {
        return None;
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some((t0.min(t1), t0.max(t1)))
}

/// The first root of Σ c_k s^k on [0, len]: the derivative's roots split it into monotone
/// pieces, the first piece with f(a)·f(b) ≤ 0 is bisected (module header).
fn first_root(c: [f64; 4], len: f64) -> Option<f64> {
    let f = |s: f64| ((c[3] * s + c[2]) * s + c[1]) * s + c[0];
    let mut cuts = [len; 2];
    if let Some((r0, r1)) = quadratic(3.0 * c[3], 2.0 * c[2], c[1]) {
        cuts = [r0, r1];
    }
    let mut a = 0.0;
    let mut fa = f(a);
    for b in cuts.into_iter().filter(|&r| r > 0.0 && r < len).chain([len]) {
        if b <= a {
            continue;
        }
        let fb = f(b);
        if fa * fb <= 0.0 {
            return Some(bisect(&f, a, b, fa));
        }
        a = b;
        fa = fb;
    }
    None
}

/// The root in [a, b] of f (f(a)·f(b) ≤ 0), to the resolution of f64.
fn bisect(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64) -> f64 {
    if fa == 0.0 {
        return a;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fa < 0.0) == (fm < 0.0) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
#[path = "sdfgrid_tests.rs"]
mod tests;
