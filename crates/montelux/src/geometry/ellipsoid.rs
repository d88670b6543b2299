//! A set of ellipsoids (Mitsuba 3's `ellipsoids` and `ellipsoidsmesh`): ellipsoid i is
//! E_i = { c_i + M_i u : |u| ≤ 1 }, M_i = R(q_i) · diag(s_i · e_i) (rotation of the unit
//! quaternion q_i, scales s_i, extent e_i), and stays one under any affine map A
//! (c ← A c, M ← A_lin M: instances and to_world keep them exact).
//!
//! Analytic (`ellipsoids`): with o' = M⁻¹(o − c), d' = M⁻¹ d the ray meets the unit sphere
//! where |o' + t d'|² = 1, solved in f64 (the robust closest-approach discriminant of
//! `sphere.rs`); the normal at u = o' + t d' is M⁻ᵀ u, normalised (Mitsuba:
//! R (R⁻¹(p − c)/s²)). Mitsuba culls back faces: only the near root counts, and only when
//! it is ahead of the origin (t_near > 0) — a ray starting inside an ellipsoid does not
//! meet it. No uv (0, 0), no tangents.
//!
//! Mesh (`ellipsoidsmesh`): each ellipsoid is a triangle shell, the template's vertices v
//! scaled by 1/min(|v|, |face centroid|) over all faces (so every vertex and face centre
//! lies outside the unit sphere, as Mitsuba scales it), placed at c + M v. A triangle is hit
//! (watertight test) only from its front: d · ((p₁ − p₀) × (p₂ − p₀)) ≤ 0 (Mitsuba's
//! back-face cull). Flat normals, uv = (b₁, b₂), ∂p/∂u = p₁ − p₀, ∂p/∂v = p₂ − p₀, as a
//! mesh without normals or uvs. Shells: `ico_sphere` (the icosahedron, 20 faces: vertices
//! (0, ±1, 0) and two rings of five at y = ±1/√5, radius 2/√5, the lower ring at longitudes
//! atan2(z, x) = 36°, 108°, …, the upper at 72°, 144°, …, Mitsuba's table) and `box` (the cube [−1, 1]³, 12 faces).
//!
//! Both: the ellipsoids are the primitives of a BVH (boxes c ± (|row_k M|)_k); the hit's
//! primitive index is the ellipsoid's. They have no area measure here (Mitsuba's
//! `ellipsoids` has none; area emitters on either are refused by the reader).

use std::fmt;

use glam::{DMat3, DVec3, Mat3, Vec2, Vec3, Vec3A};

use super::bounds::Bounds3;
use super::bvh::{BuildPrim, Bvh};
use super::bvh8::{Bvh8, Lanes8};
use super::ray::{gamma, PreparedRay, Ray};
use super::sphere::quadratic_roots;
use super::transform::Transform;
use super::triangle::{intersect_triangle, triangle_normal};

/// One ellipsoid: centre and M = R·diag(scale) (see the module header).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    pub center: Vec3,
    pub m: Mat3,
}

impl Ellipsoid {
    /// From centre, rotation (x, y, z, w; normalised here) and scales (already times the extent).
    pub fn new(center: Vec3, quat: [f32; 4], scale: Vec3) -> Ellipsoid {
        let q = glam::DQuat::from_xyzw(quat[0] as f64, quat[1] as f64, quat[2] as f64, quat[3] as f64).normalize();
        let m = DMat3::from_quat(q) * DMat3::from_diagonal(scale.as_dvec3());
        Ellipsoid { center, m: m.as_mat3() }
    }

    /// Half-extents of its box: |row_k(M)|.
    fn half_extent(&self) -> Vec3 {
        let r = self.m.transpose();
        Vec3::new(r.x_axis.length(), r.y_axis.length(), r.z_axis.length())
    }

    /// Finite, invertible (a NaN extent or a zero scale leaves an ellipsoid out).
    fn is_valid(&self) -> bool {
        let det = self.m.as_dmat3().determinant();
        self.center.is_finite() && self.m.is_finite() && det.is_finite() && det != 0.0
    }
}

/// Which surface represents each ellipsoid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShellKind {
    /// The exact quadric (`ellipsoids`).
    Analytic,
    /// An icosahedron (`ellipsoidsmesh`, `shell` = `ico_sphere`, the default).
    IcoSphere,
    /// A cube (`shell` = `box`).
    Box,
}

/// The template shell (vertices before scaling, outward-wound faces).
fn template(kind: ShellKind) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    match kind {
        ShellKind::Analytic => (Vec::new(), Vec::new()),
        ShellKind::IcoSphere => {
            let (y, r) = (1.0 / 5f64.sqrt(), 2.0 / 5f64.sqrt());
            let ring = |k: usize, y: f64, offset: f64| {
                let a = (offset + 72.0 * k as f64).to_radians();
                DVec3::new(r * a.cos(), y, r * a.sin())
            };
            let mut v = vec![DVec3::new(0.0, -1.0, 0.0)];
            // lower ring at −y: longitudes 36° + 72°k (atan2(z, x)), upper at 72° + 72°k,
            // as Mitsuba's table (its vertex 1 is (0.7236, −0.4472, 0.5257))
            v.extend((0..5).map(|k| ring(k, -y, 36.0)));
            v.extend((0..5).map(|k| ring(k, y, 72.0)));
            v.push(DVec3::new(0.0, 1.0, 0.0));
            // Mitsuba's faces (the same triangles, wound outward)
            let mut f = Vec::new();
            for k in 0..5u32 {
                let (l0, l1) = (1 + k, 1 + (k + 1) % 5);
                let (u0, u1) = (6 + k, 6 + (k + 1) % 5);
                f.push([0, l0, l1]);
                f.push([l0, u0, l1]);
                f.push([l1, u0, u1]);
                f.push([u0, 11, u1]);
            }
            (v, f)
        }
        ShellKind::Box => {
            let mut v = Vec::new();
            let mut f = Vec::new();
            for axis in 0..3 {
                for sign in [-1.0, 1.0] {
                    let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
                    let corner = |a: f64, b: f64| {
                        let mut p = DVec3::ZERO;
                        p[axis] = sign;
                        p[u] = a;
                        p[w] = b;
                        p
                    };
                    let base = v.len() as u32;
                    v.extend([corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)]);
                    // (u, w, axis) is right-handed: counter-clockwise in (u, w) faces +axis
                    if sign > 0.0 {
                        f.push([base, base + 1, base + 2]);
                        f.push([base, base + 2, base + 3]);
                    } else {
                        f.push([base, base + 2, base + 1]);
                        f.push([base, base + 3, base + 2]);
                    }
                }
            }
            (v, f)
        }
    }
}

/// The template scaled so that every vertex and face centre lies outside the unit sphere.
fn shell(kind: ShellKind) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (v, f) = template(kind);
    let mut s = f64::MAX;
    for t in &f {
        let [a, b, c] = t.map(|i| v[i as usize]);
        s = s.min(a.length()).min(b.length()).min(c.length()).min(((a + b + c) / 3.0).length());
    }
    (v.iter().map(|p| (*p / s).as_vec3()).collect(), f)
}

#[derive(Clone)]
pub struct Ellipsoids {
    kind: ShellKind,
    items: Vec<Ellipsoid>,
    /// Shell faces (template indices) and every ellipsoid's shell vertices, world space.
    faces: Vec<[u32; 3]>,
    verts_per: usize,
    verts: Vec<Vec3>,
    bvh: Bvh8,
    bounds: Bounds3,
}

impl fmt::Debug for Ellipsoids {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Ellipsoids").field("kind", &self.kind).field("count", &self.items.len()).field("bounds", &self.bounds).finish()
    }
}

impl Ellipsoids {
    /// The ellipsoids `items` (invalid ones — non-finite or flat — are never hit) shown as
    /// `kind`. An error if none is valid.
    pub fn new(items: Vec<Ellipsoid>, kind: ShellKind) -> Result<Ellipsoids, String> {
        if items.len() >= u32::MAX as usize / 64 {
            return Err(format!("{} ellipsoids: too many", items.len()));
        }
        let (template, faces) = shell(kind);
        let verts_per = template.len();
        let mut verts = Vec::with_capacity(items.len() * verts_per);
        let mut prims = Vec::with_capacity(items.len());
        let mut bounds = Bounds3::EMPTY;
        for (i, e) in items.iter().enumerate() {
            let (lo, hi) = if kind == ShellKind::Analytic {
                let h = e.half_extent() * (1.0 + 4.0 * gamma(4));
                (e.center - h, e.center + h)
            } else {
                let mut b = Bounds3::EMPTY;
                for v in &template {
                    let p = e.center + e.m * *v;
                    verts.push(p);
                    b = b.extend(p);
                }
                (b.min, b.max)
            };
            if !(e.is_valid() && lo.is_finite() && hi.is_finite()) {
                continue;
            }
            bounds = bounds.union(&Bounds3 { min: lo, max: hi });
            prims.push(BuildPrim::new(Vec3A::from(lo), Vec3A::from(hi), i as u32));
        }
        if prims.is_empty() {
            return Err("no ellipsoid with a finite centre and non-zero, finite scales".into());
        }
        let bvh = Bvh8::from_binary(&Bvh::build(prims, 4, 1), 1, 4, 1);
        Ok(Ellipsoids { kind, items, faces, verts_per, verts, bvh, bounds })
    }

    /// The same ellipsoids under `t`.
    pub fn transformed(&self, t: &Transform) -> Result<Ellipsoids, String> {
        let a = Mat3::from_mat4(t.matrix);
        let items = self.items.iter().map(|e| Ellipsoid { center: t.point(e.center), m: a * e.m }).collect();
        Ellipsoids::new(items, self.kind)
    }

    pub fn kind(&self) -> ShellKind {
        self.kind
    }
    pub fn items(&self) -> &[Ellipsoid] {
        &self.items
    }
    pub fn count(&self) -> usize {
        self.items.len()
    }
    pub fn bounds(&self) -> Bounds3 {
        self.bounds
    }
    /// Triangles of one shell (0 for the analytic kind).
    pub fn faces_per_ellipsoid(&self) -> usize {
        self.faces.len()
    }

    /// Near root t ∈ (0, t_max) of ellipsoid i (back faces culled).
    #[inline]
    fn intersect_analytic(&self, i: usize, ray: &Ray, t_max: f32) -> Option<f32> {
        let e = &self.items[i];
        let inv = e.m.as_dmat3().inverse();
        let o = inv * (ray.o.as_dvec3() - e.center.as_dvec3());
        let d = inv * ray.d.as_dvec3();
        let a = d.length_squared();
        let b = 2.0 * d.dot(o);
        let c = o.length_squared() - 1.0;
        let f = (o - (b / (2.0 * a)) * d).length();
        let (t0, _) = quadratic_roots(a, b, c, 4.0 * a * (1.0 + f) * (1.0 - f))?;
        let t = t0 as f32;
        (t0 > 0.0 && t > 0.0 && t < t_max).then_some(t)
    }

    /// The shell triangles of ellipsoid i hit from the front: the nearest (t, face, b₁, b₂).
    #[inline]
    fn intersect_shell(&self, i: usize, r: &PreparedRay, d: Vec3, t_max: f32) -> Option<(f32, u32, f32, f32)> {
        let v = &self.verts[i * self.verts_per..(i + 1) * self.verts_per];
        let mut best = None;
        let mut t_max = t_max;
        for (k, face) in self.faces.iter().enumerate() {
            let [p0, p1, p2] = face.map(|j| v[j as usize]);
            if d.dot((p1 - p0).cross(p2 - p0)) > 0.0 {
                continue;
            }
            if let Some(h) = intersect_triangle(r, p0, p1, p2, t_max) {
                t_max = h.t;
                best = Some((h.t, k as u32, h.b1, h.b2));
            }
        }
        best
    }

    /// The nearest hit with t ∈ (0, t_max): (t, internal primitive id, b₁, b₂); the id is
    /// `ellipsoid · faces + face` for shells (the ellipsoid for the analytic kind).
    #[inline(always)]
    pub(crate) fn intersect<L: Lanes8>(&self, ray: &Ray, r: &PreparedRay, t_max: f32) -> Option<(f32, u32, f32, f32)> {
        let mut best = None;
        let mut t_max = t_max;
        let nf = self.faces.len() as u32;
        self.bvh.traverse::<L, true, (), _>(r, &mut t_max, &[], |first, count, t_max| {
            for &i in &self.bvh.order[first..first + count] {
                if self.kind == ShellKind::Analytic {
                    if let Some(t) = self.intersect_analytic(i as usize, ray, *t_max) {
                        *t_max = t;
                        best = Some((t, i, 0.0, 0.0));
                    }
                } else if let Some((t, k, b1, b2)) = self.intersect_shell(i as usize, r, ray.d, *t_max) {
                    *t_max = t;
                    best = Some((t, i * nf + k, b1, b2));
                }
            }
            false
        });
        best
    }

    /// Whether anything is hit with t ∈ (0, t_max).
    #[inline(always)]
    pub(crate) fn occluded<L: Lanes8>(&self, ray: &Ray, r: &PreparedRay, t_max: f32) -> bool {
        let mut t = t_max;
        self.bvh.traverse::<L, false, (), _>(r, &mut t, &[], |first, count, t_max| {
            self.bvh.order[first..first + count].iter().any(|&i| {
                if self.kind == ShellKind::Analytic {
                    self.intersect_analytic(i as usize, ray, *t_max).is_some()
                } else {
                    self.intersect_shell(i as usize, r, ray.d, *t_max).is_some()
                }
            })
        })
    }

    /// The ellipsoid of an internal primitive id.
    pub fn ellipsoid_of(&self, prim: u32) -> u32 {
        if self.kind == ShellKind::Analytic {
            prim
        } else {
            prim / self.faces.len() as u32
        }
    }

    /// Surface at the hit o + t d of internal primitive `prim` (barycentrics b₁, b₂ for
    /// shells): (p, p_error, n_geo, n_shading, uv, dp_du, dp_dv).
    #[allow(clippy::type_complexity)]
    pub fn surface(&self, o: Vec3, d: Vec3, t: f32, prim: u32, b1: f32, b2: f32) -> (Vec3, Vec3, Vec3, Vec3, Vec2, Vec3, Vec3) {
        if self.kind == ShellKind::Analytic {
            let e = &self.items[prim as usize];
            let p = o.as_dvec3() + t as f64 * d.as_dvec3();
            let inv = e.m.as_dmat3().inverse();
            let u = inv * (p - e.center.as_dvec3());
            let n = (inv.transpose() * u).normalize();
            let n = if n.is_finite() { n.as_vec3() } else { -d.normalize() };
            // re-projected onto the quadric: p = c + M u/|u|
            let q = e.center.as_dvec3() + e.m.as_dmat3() * (u / u.length());
            let q = if q.is_finite() { q.as_vec3() } else { p.as_vec3() };
            let err = gamma(8) * (q.abs() + e.center.abs() + (e.m.abs() * Vec3::ONE));
            return (q, err, n, n, Vec2::ZERO, Vec3::ZERO, Vec3::ZERO);
        }
        let nf = self.faces.len() as u32;
        let (i, k) = ((prim / nf) as usize, (prim % nf) as usize);
        let v = &self.verts[i * self.verts_per..(i + 1) * self.verts_per];
        let [p0, p1, p2] = self.faces[k].map(|j| v[j as usize]);
        let b0 = 1.0 - b1 - b2;
        let p = b0 * p0 + b1 * p1 + b2 * p2;
        let err = gamma(7) * ((b0 * p0).abs() + (b1 * p1).abs() + (b2 * p2).abs());
        let n = triangle_normal(p0, p1, p2);
        (p, err, n, n, Vec2::new(b1, b2), p1 - p0, p2 - p0)
    }
}

#[cfg(test)]
#[path = "ellipsoid_tests.rs"]
mod tests;
